# The `vox run` sweep of the cluster test (cluster_test.sh): small, but long enough (a few
# seconds per shard of 4) for a task to be requeued mid-way.
name: cluster-sweep
description: >-
  The paper's two spheres at six resolutions, two cameras, 26- and 6-rays (the cluster test).
scene: paper:two-spheres
grid:
  resolution: [64, 96, 128, 160, 192, 224]
normals: "tw:r=2"
cameras:
  - {ortho: [0, 0, -1], name: ortho}
  - {persp: [0.5, 0.5, 3], name: persp}
criteria: halfspace
rays: [26, 6]
references: mesh
images:
  cells: false
