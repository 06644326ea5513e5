# Teach and replay on rough terrain (Chen & Birchfield 2009, Table 1 "rough terrain"): a 40 m
# path over short bumps that roll the camera by a few degrees, with low rocks, grass and sand,
# trees and boxes around; the case for roll compensation.
name: follow_rough
description: 40 m path over bumpy grass and sand with low rocks; the camera rolls a few degrees.
seed: 13
terrain:
  size: [50, 36]
  resolution: 0.4
  hill_amplitude: 0.25
  hill_wavelength: 14
  bump_amplitude: 0.08
  bump_wavelength: 1.2
  material: grass
  patch_material: sand
  patch_fraction: 0.4
rocks: {density: 0.15, min_diameter: 0.05, max_diameter: 0.15, height_ratio: 0.4, keep_clear: 1.5}
obstacles:
  # Trees stand beside the route (y from 0 to 7), at least 3 m off it, so that none blocks it.
  - {type: tree, count: 7, radius_min: 0.15, radius_max: 0.3, height_min: 3, height_max: 6,
     region: [-24, 24, -17, -3], min_spacing: 4, keep_clear: 3}
  - {type: tree, count: 7, radius_min: 0.15, radius_max: 0.3, height_min: 3, height_max: 6,
     region: [-24, 24, 10, 17], min_spacing: 4, keep_clear: 3}
  - {type: box, x: -8, y: 4, size_x: 1.2, size_y: 1.0, height: 1.0, yaw_deg: 20}
  - {type: box, x: 4, y: -3, size_x: 1.5, size_y: 1.0, height: 1.2, yaw_deg: -30}
  - {type: box, x: 14, y: 9, size_x: 1.5, size_y: 1.5, height: 1.5, yaw_deg: 10}
  - {type: cylinder, x: 20, y: 2, radius: 0.35, height: 1.1}
lighting: {sun_elevation_deg: 50, sun_azimuth_deg: 120}
camera: {width: 320, height: 240, hfov_deg: 50, mount_height: 0.6, tilt_deg: 8}
robot: {start: [-20, 0, 0], max_speed: 0.6, max_turn_rate_deg: 30, ground_clearance: 0.12}
goal: {x: 19, y: 7, radius: 1}
drive:
  frames: 400
  dt: 0.2
  speed: 0.4
  route: [[-20, 0], [-5, 0], [5, 5], [15, 5], [19, 7]]
