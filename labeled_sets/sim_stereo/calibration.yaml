%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 7.7254833995939043e+02, 0., 3.1950000000000000e+02, 0.,
       7.7254833995939043e+02, 2.3950000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
stereo: 1
M1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 7.7254833995939043e+02, 0., 3.1950000000000000e+02, 0.,
       7.7254833995939043e+02, 2.3950000000000000e+02, 0., 0., 1. ]
D1: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
M2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 7.7254833995939043e+02, 0., 3.1950000000000000e+02, 0.,
       7.7254833995939043e+02, 2.3950000000000000e+02, 0., 0., 1. ]
D2: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -2.0000000000000001e-01, 0., 0. ]
R1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
R2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
P1: !!opencv-matrix
   rows: 3
   cols: 4
   dt: d
   data: [ 7.7254833995939043e+02, 0., 3.1950000000000000e+02, 0., 0.,
       7.7254833995939043e+02, 2.3950000000000000e+02, 0., 0., 0., 1.,
       0. ]
P2: !!opencv-matrix
   rows: 3
   cols: 4
   dt: d
   data: [ 7.7254833995939043e+02, 0., 3.1950000000000000e+02,
       -1.5450966799187810e+02, 0., 7.7254833995939043e+02,
       2.3950000000000000e+02, 0., 0., 0., 1., 0. ]
Q: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [ 1., 0., 0., -3.1950000000000000e+02, 0., 1., 0.,
       -2.3950000000000000e+02, 0., 0., 0., 7.7254833995939043e+02, 0.,
       0., 5., 0. ]
baseline: 2.0000000000000001e-01
camera_height: 1.
camera_forward: 2.0000000000000001e-01
camera_tilt_deg: 10.
body_from_camera: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [ 0., -1.7364817766693033e-01, 9.8480775301220802e-01,
       2.0000000000000001e-01, -1., 0., 0., 1.0000000000000001e-01, 0.,
       -9.8480775301220802e-01, -1.7364817766693033e-01, 1., 0., 0., 0.,
       1. ]
rover:
   clearance: 0.2
   wheel_diameter: 0.2
   width: 0.5
   rated_slope_deg: 25
