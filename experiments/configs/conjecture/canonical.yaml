# The conjecture study (docs/conjecture.md): `vox conjecture` (this file is its default).
# Not a `vox run` config: it lives in a subfolder, which the harness does not embed.
kind: conjecture
name: conjecture
description: >-
  Shape families at 16^3, 24^3 and 32^3 (plain and 6-dilated), each shape seen from 4 random
  orthographic and 4 random perspective views; halfspace visibility with 6- and 26-rays and
  the same tw normals, compared with each other and with the exact references.
seed: 2000
resolutions: [16, 24, 32]
views: {ortho: 4, persp: 4}
persp_distance: [1.2, 3.0]
normals: tw
criterion: halfspace
budget: {cases: 10080, seconds: 900}
mesh_reference: {enabled: true, detail: 4}
witnesses: {per_shape: 1, max_trials: 400, shrink_seconds: 30}
families:
  - {family: ball, count: 30}
  - {family: ellipsoid, count: 30}
  - {family: box, count: 30}
  - {family: aabox, count: 30}
  - {family: torus, count: 30}
  - {family: cylinder, count: 30}
  - {family: slab, count: 30}
  - {family: shell, count: 30}
  - {family: union, count: 30}
  - {family: difference, count: 30}
  - {family: polycube, count: 30}
  - {family: mesh, count: 2, files: ["repo:meshes", "repo:../shared/meshes"]}
  - {family: ball, count: 30, dilate6: true}
  - {family: ellipsoid, count: 30, dilate6: true}
  - {family: box, count: 30, dilate6: true}
  - {family: torus, count: 30, dilate6: true}
  - {family: union, count: 30, dilate6: true}
  - {family: difference, count: 30, dilate6: true}
  - {family: polycube, count: 30, dilate6: true}
