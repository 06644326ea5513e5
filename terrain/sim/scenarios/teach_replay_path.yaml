# A path for teach and replay (Chen & Birchfield 2009): a 45 m route with three bends past trees,
# walls and boxes on mixed grass and gravel; the taught drive follows `drive.route`.
name: teach_replay_path
description: 45 m route with bends between trees, walls and boxes; landmarks at many distances.
seed: 4
terrain:
  size: [60, 50]
  resolution: 0.5
  hill_amplitude: 0.3
  hill_wavelength: 20
  bump_amplitude: 0.02
  material: grass
  patch_material: gravel
  patch_fraction: 0.3
rocks: {density: 0.08, min_diameter: 0.05, max_diameter: 0.3}
obstacles:
  - {type: wall, x: -10, y: 4, x2: 2, y2: 4, thickness: 0.25, height: 1.8}
  - {type: wall, x: 8, y: -8, x2: 8, y2: 2, thickness: 0.25, height: 1.5}
  - {type: box, x: -4, y: -4, size_x: 1.5, size_y: 1.0, height: 1.2, yaw_deg: 20}
  - {type: box, x: 14, y: 8, size_x: 2.0, size_y: 1.2, height: 1.0, yaw_deg: -30}
  - {type: cylinder, x: 3, y: -3.5, radius: 0.35, height: 1.1}
  - {type: tree, count: 25, radius_min: 0.15, radius_max: 0.3, height_min: 3, height_max: 7,
     region: [-28, 28, -23, 23], min_spacing: 4, keep_clear: 4}
lighting: {sun_elevation_deg: 55, sun_azimuth_deg: 160}
camera: {width: 640, height: 480, hfov_deg: 45, mount_height: 0.6, tilt_deg: 5}
robot: {start: [-20, 0, 0], max_speed: 0.5, max_turn_rate_deg: 30}
goal: {x: 18, y: 14, radius: 1.5}
drive:
  frames: 330
  dt: 0.4
  speed: 0.4
  route: [[-20, 0], [-12, 0], [-6, 1], [0, 0], [4, -1], [6, 4], [10, 8], [14, 10], [18, 14]]
