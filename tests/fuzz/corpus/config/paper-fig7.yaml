# The paper's Fig. 7: two cuboids in 50^3, the nearer occluding the farther's left edge.
# 26-connected rays can slip through the thin diagonal steps of the occluder's surface where
# 6-connected rays cannot; the panel magnifies the corner where the near cuboid hides the far
# one's left edge. The axis-aligned view is the paper's; the oblique one shows side faces.
name: paper-fig7
description: >-
  Fig. 7: two cuboids in 50^3, the paper's halfspace criterion with 26- and 6-connected rays,
  orthographic (0,0,-1), oblique orthographic (0.3,0.2,-1) and perspective from (0.5,0.5,3),
  exact mesh reference.
scene: paper:two-cuboids
grid:
  resolution: 50
normals: true
cameras:
  - {ortho: [0, 0, -1], name: ortho}
  - {ortho: [0.3, 0.2, -1], up: [0, 1, 0], name: oblique}
  - {persp: [0.5, 0.5, 3], look_at: [0.5, 0.5, 0.5], up: [0, 1, 0], name: persp}
criteria: halfspace
rays: [26, 6]
references: mesh
images:
  pixels_per_voxel: 4
  splat_px: 6
  errors: true
  panels:
    - name: fig7
      title: "Fig. 7: 26 vs 6 rays"
      rows: camera
      cols: rays
      crop: [0.3, 0.3, 0.35, 0.4]
      magnify: 3
