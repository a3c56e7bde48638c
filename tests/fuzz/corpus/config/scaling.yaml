# Cost against resolution: voxelization, classification, normals and visibility of the paper's
# two spheres from 64^3 to 512^3 (time_* columns; `steps` counts ray voxels). Not part of the
# main job (512^3 needs ~1 GB of memory and minutes): run it with `vox run scaling`.
name: scaling
description: >-
  Cost of each stage against resolution (two spheres, 64^3 .. 512^3), 26-, 6- and mixed rays.
scene: paper:two-spheres
grid:
  resolution: [64, 128, 256, 512]
normals: "tw:r=2"
cameras:
  - {ortho: [0, 0, -1], name: ortho}
  - {persp: [0.5, 0.5, 3], name: persp}
criteria: halfspace
rays: [26, 6, mixed]
references: none
images:
  cells: false
