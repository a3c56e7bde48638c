# The `vox conjecture` study of the cluster test (cluster_test.sh): a few shapes at two
# resolutions, so that balanced shards differ from index % N.
kind: conjecture
name: cluster-study
seed: 7
resolutions: [12, 20]
views: {ortho: 2, persp: 2}
mesh_reference: {enabled: true, detail: 3}
witnesses: {per_kind: 1, shrink_seconds: 30, max_trials: 200, classes: claimed}
families:
  - {family: ball, count: 3}
  - {family: aabox, count: 4}
  - {family: polycube, count: 3}
  - {family: slab, count: 2}
