# Accuracy of the normal estimators on balls, an ellipsoid, tori, a box and closed meshes of
# ../shared/meshes (skipped with a note when absent), against two truths: `true` (the analytic
# gradient of primitives, the closest-point pseudo-normal of meshes: normal_err_*) and
# `true:phong` (the smooth surface a mesh stands for: corner normals interpolated over the
# closest face; on primitives the same as `true`: normal_err_phong_*). The sphere mesh also
# comes as a family (quadric decimation, Loop subdivision) to show how the tessellation moves
# the two truths apart.
name: normals
description: >-
  Normal accuracy: true / true:phong / zh / tw (r = 1..3, cube and ball windows) / pca against
  the true normals and the Phong-interpolated true normals, on primitives, closed meshes and a
  family of tessellations of the sphere mesh, at 32^3, 64^3 and 96^3.
scene:
  - {name: ball, solids: [{ball: {radius: 1}}]}
  - name: ellipsoid
    solids: [{ellipsoid: {radii: [1, 0.6, 0.4]}, rotate: {axis: [1, 1, 0], angle: 30}}]
  - name: torus
    solids: [{torus: {major: 1, minor: 0.35}, rotate: {axis: [1, 0, 0], angle: 30}}]
  - name: box
    solids: [{box: {half: [1, 0.7, 0.5]}, rotate: {random: 7}}]
  - name: spot
    solids: [{mesh: "repo:../shared/meshes/spot.obj", optional: true}]
  - name: torus-mesh
    solids: [{mesh: "repo:../shared/meshes/torus.obj", optional: true}]
  - name: cube-mesh
    solids: [{mesh: "repo:../shared/meshes/cube.obj", optional: true,
              rotate: {axis: [1, 2, 3], angle: 25}}]
  - name: sphere-mesh
    solids: [{mesh: "repo:../shared/meshes/sphere.obj", optional: true}]
  - name: sphere-mesh-d320
    solids: [{mesh: "repo:../shared/meshes/sphere.obj", optional: true, decimate: 320}]
  - name: sphere-mesh-d320-s2
    solids: [{mesh: "repo:../shared/meshes/sphere.obj", optional: true, decimate: 320,
              subdivide: 2}]
grid:
  resolution: [32, 64, 96]
normals:
  - true
  - "true:phong"
  - zh
  - "tw:r=1,win=ball"
  - "tw:r=2"
  - "tw:r=2,win=ball"
  - "tw:r=3"
  - "tw:r=3,win=ball"
  - "tw:r=3,win=ball,w=gauss"
  - "pca:r=2"
  - "pca:r=3"
