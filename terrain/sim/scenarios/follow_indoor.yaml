# Teach and replay, indoor-like (Chen & Birchfield 2009, Table 1 "indoor"): a 15 m path with one
# bend inside a walled 24 m × 14 m yard full of boxes and drums, on fine-grained textured ground,
# so that the tracker finds rich texture on both sides of the image. Low speed as indoors.
name: follow_indoor
description: 15 m path with a bend in a walled yard with boxes and drums; rich ground texture.
seed: 11
terrain:
  size: [30, 20]
  resolution: 0.5
  hill_amplitude: 0.02
  hill_wavelength: 20
  material: gravel
  patch_material: sand
  patch_fraction: 0.4
  texture_scale: 1.0
obstacles:
  - {type: wall, x: -12, y: 7, x2: 12, y2: 7, thickness: 0.2, height: 2.5}
  - {type: wall, x: -12, y: -7, x2: 12, y2: -7, thickness: 0.2, height: 2.5}
  - {type: wall, x: 12, y: -7, x2: 12, y2: 7, thickness: 0.2, height: 2.5}
  - {type: wall, x: -12, y: -7, x2: -12, y2: 7, thickness: 0.2, height: 2.5}
  - {type: box, x: -4, y: 3.5, size_x: 1.0, size_y: 0.8, height: 0.9, yaw_deg: 10}
  - {type: box, x: 0, y: -2.5, size_x: 1.2, size_y: 0.6, height: 0.8, yaw_deg: -15}
  - {type: box, x: 5, y: 6, size_x: 1.5, size_y: 0.8, height: 1.2, yaw_deg: 0}
  - {type: box, x: 9, y: 0, size_x: 0.8, size_y: 1.6, height: 1.0, yaw_deg: 25}
  - {type: box, x: 10.5, y: 5, size_x: 0.8, size_y: 0.8, height: 1.6, yaw_deg: 40}
  - {type: box, x: 3, y: -5.5, size_x: 2.0, size_y: 0.8, height: 1.1, yaw_deg: 5}
  - {type: cylinder, x: -2, y: -4, radius: 0.3, height: 0.9}
  - {type: cylinder, x: 6, y: 0.5, radius: 0.3, height: 0.9}
  - {type: cylinder, x: 10, y: -4, radius: 0.35, height: 1.2}
  - {type: cylinder, x: -7, y: -4.5, radius: 0.3, height: 1.0}
  - {type: cylinder, x: -6, y: 5, radius: 0.3, height: 1.0}
  - {type: cylinder, x: 1, y: 5, radius: 0.25, height: 1.4}
  - {type: box, x: -5, y: -2.5, size_x: 0.6, size_y: 0.6, height: 1.4, yaw_deg: 30}
  - {type: box, x: -1, y: 3, size_x: 0.6, size_y: 0.6, height: 1.6, yaw_deg: 45}
  - {type: box, x: 2.5, y: -1, size_x: 0.7, size_y: 0.5, height: 1.3, yaw_deg: -30}
  - {type: box, x: 7.5, y: 5.5, size_x: 0.6, size_y: 0.6, height: 1.8, yaw_deg: 15}
  - {type: cylinder, x: 4, y: 1, radius: 0.2, height: 1.6}
  - {type: cylinder, x: 8, y: 2.5, radius: 0.2, height: 1.5}
  - {type: cylinder, x: -3, y: -1.8, radius: 0.2, height: 1.5}
  - {type: cylinder, x: -6, y: 2, radius: 0.2, height: 1.7}
lighting: {sun_elevation_deg: 60, sun_azimuth_deg: 150, ambient: 0.5}
camera: {width: 320, height: 240, hfov_deg: 50, mount_height: 0.5, tilt_deg: 0}
robot: {start: [-8, 0, 0], max_speed: 0.5, max_turn_rate_deg: 30}
goal: {x: 6.5, y: 3, radius: 0.5}
drive:
  frames: 300
  dt: 0.2
  speed: 0.25
  route: [[-8, 0], [-3, 0], [1, 1.5], [4, 3], [6.5, 3]]
