%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: 3d
   data: [ 4.5701760896521053e+02, 0., 3.1950000000000000e+02, 0.,
