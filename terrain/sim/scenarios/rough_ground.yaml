# Rough ground: short, high bumps and scattered low rocks that roll and pitch the camera while the
# robot drives (Ravari et al. 2009 name this as what misleads the motion method; IMU rates help).
name: rough_ground
description: Bumpy gravel and grass with low rocks; the camera rolls and tilts as the robot drives.
seed: 6
terrain:
  size: [40, 30]
  resolution: 0.3
  hill_amplitude: 0.3
  hill_wavelength: 12
  bump_amplitude: 0.12
  bump_wavelength: 1.0
  material: gravel
  patch_material: grass
  patch_fraction: 0.4
rocks: {density: 0.3, min_diameter: 0.05, max_diameter: 0.3, height_ratio: 0.4}
obstacles:
  - {type: tree, count: 8, radius_min: 0.15, radius_max: 0.3, height_min: 3, height_max: 5, min_spacing: 4, keep_clear: 4}
  - {type: box, count: 4, radius_min: 0.3, radius_max: 0.5, height_min: 0.6, height_max: 1.0, min_spacing: 4, keep_clear: 4}
lighting: {sun_elevation_deg: 50, sun_azimuth_deg: 140}
camera: {width: 640, height: 480, hfov_deg: 45, mount_height: 0.6, tilt_deg: 8}
robot: {start: [-16, 0, 0], max_speed: 0.4, max_turn_rate_deg: 30, ground_clearance: 0.12}
drive: {frames: 60, dt: 0.2, speed: 0.4}
