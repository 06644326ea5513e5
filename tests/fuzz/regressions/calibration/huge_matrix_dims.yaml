%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 1000000
   cols: 1000000
   dt: d
   data: [ 4.5701760896521053e+02, 0., 3.1950000000000000e+02, 0.,
       4.5701760896521053e+02, 2.3950000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -1.0000000000000001e-01, 1.0000000000000000e-02, 0., 0., 0. ]
stereo: 0
camera_height: 6.0000000000000009e-01
camera_forward: 2.0000000000000001e-01
camera_tilt_deg: 10.
body_from_camera: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [ 0., -1.7364817766693033e-01, 9.8480775301220802e-01,
       2.0000000000000001e-01, -1., 0., 0., 0., 0.,
       -9.8480775301220802e-01, -1.7364817766693033e-01,
       6.0000000000000009e-01, 0., 0., 0., 1. ]
