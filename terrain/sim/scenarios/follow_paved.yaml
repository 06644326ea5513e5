# Teach and replay on paved-like ground (Chen & Birchfield 2009, Table 1 "paved"): a 60 m path,
# 30 m straight then a gentle left bend, on flat fine gravel. The background — a line of walls,
# boxes and trees — stands about 50 m ahead of the start, as in the paper's lateral-offset
# experiment; trees line both sides of the path, at least 4 m off it.
name: follow_paved
description: 60 m path (30 m straight, then a bend) on flat gravel; background about 50 m ahead.
seed: 12
terrain:
  size: [80, 60]
  resolution: 1.0
  hill_amplitude: 0.03
  hill_wavelength: 30
  material: gravel
  patch_material: sand
  patch_fraction: 0.25
  texture_scale: 1.5
obstacles:
  - {type: wall, x: 20, y: -12, x2: 20, y2: 2, thickness: 0.3, height: 3}
  - {type: wall, x: 30, y: 4, x2: 30, y2: 24, thickness: 0.3, height: 3}
  - {type: box, x: 14, y: 11, size_x: 2, size_y: 2, height: 2.5, yaw_deg: 20}
  - {type: box, x: 24, y: -4, size_x: 2, size_y: 1.5, height: 2.0, yaw_deg: -10}
  - {type: box, x: -10, y: 5, size_x: 1.5, size_y: 1.0, height: 1.2, yaw_deg: 30}
  - {type: box, x: 2, y: -5, size_x: 1.5, size_y: 1.0, height: 1.0, yaw_deg: -20}
  - {type: cylinder, x: -18, y: -4, radius: 0.35, height: 1.1}
  - {type: cylinder, x: -4, y: 4, radius: 0.35, height: 1.1}
  - {type: cylinder, x: 8, y: -1.2, radius: 0.35, height: 1.1}
  # Trees stand at least 4 m off the path, so that a replay off by a metre or two does not hit one.
  - {type: tree, count: 15, radius_min: 0.15, radius_max: 0.3, height_min: 4, height_max: 8,
     region: [-38, 38, -28, -5], min_spacing: 5, keep_clear: 4}
  - {type: tree, count: 12, radius_min: 0.15, radius_max: 0.3, height_min: 4, height_max: 8,
     region: [-38, 5, 6, 28], min_spacing: 5, keep_clear: 4}
lighting: {sun_elevation_deg: 45, sun_azimuth_deg: 200}
camera: {width: 320, height: 240, hfov_deg: 50, mount_height: 0.6, tilt_deg: 6}
robot: {start: [-30, 0, 0], max_speed: 0.8, max_turn_rate_deg: 30}
goal: {x: 25, y: 14, radius: 1}
drive:
  frames: 600
  dt: 0.2
  speed: 0.6
  route: [[-30, 0], [0, 0], [15, 6], [25, 14]]
