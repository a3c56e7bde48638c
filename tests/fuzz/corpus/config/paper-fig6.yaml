# The paper's Fig. 6 (Thürmer, Pousset, Braquelaire, DGCI 2000): two spheres in 75^3, the
# nearer partly hiding the farther. Rows: the paper's method (halfspace), strict and tangent;
# columns: an orthographic and a perspective camera; 26-connected rays. Metrics against the
# exact mesh reference. The panel uses `true` normals (criterion effects alone); the `tw`
# rows show the same with estimated normals, as the paper computed them.
name: paper-fig6
description: >-
  Fig. 6: two spheres in 75^3, orthographic (0,0,-1) and perspective from (0.5,0.5,3),
  criteria halfspace / strict / tangent, 26-rays, exact mesh reference.
scene: paper:two-spheres
grid:
  resolution: 75
normals: [true, "tw:r=2"]
cameras:
  - {ortho: [0, 0, -1], name: ortho}
  - {persp: [0.5, 0.5, 3], look_at: [0.5, 0.5, 0.5], up: [0, 1, 0], name: persp}
criteria: [halfspace, strict, tangent]
rays: 26
references: mesh
metrics:
  tau_image_px: 1
  tau_depth_voxels: 1.5
  coverage_refine: 2
images:
  pixels_per_voxel: 3
  splat_px: 3.75
  panels:
    - name: fig6
      title: "Fig. 6: two spheres 75^3, 26-rays, true normals"
      rows: criterion
      cols: camera
      where: {normals: true}
      exact_row: true
    - name: fig6-tw
      title: "Fig. 6 with tw:r=2 normals"
      rows: criterion
      cols: camera
      where: {normals: "tw:r=2"}
