# The Mars-yard of mars_yard.yaml seen by three stereo rigs, left / front / right, covering about
# 145° of the terrain ahead as Howard et al. (2001) assess three sectors with three stereo pairs.
name: mars_yard_sectors
description: Rock field on reddish sand; three stereo rigs (left, front, right sectors).
seed: 3
terrain:
  size: [40, 40]
  resolution: 0.4
  hill_amplitude: 0.5
  hill_wavelength: 15
  bump_amplitude: 0.04
  bump_wavelength: 1.2
  material: sand
  patch_material: gravel
  patch_fraction: 0.35
rocks:
  density: 0.6
  min_diameter: 0.06
  max_diameter: 0.9
  exponent: 2.6
  height_ratio: 0.55
  region: [-18, 18, -18, 18]
  keep_clear: 1.2
lighting: {sun_elevation_deg: 35, sun_azimuth_deg: 200, ambient: 0.5, haze: 0.006, mars: true}
backdrop: {distance: 300, height: 30}
camera:
  {width: 640, height: 480, hfov_deg: 45, mount_height: 1.0, tilt_deg: 10, baseline: 0.2,
   rigs: [{name: front, yaw_deg: 0}, {name: left, yaw_deg: 50}, {name: right, yaw_deg: -50}]}
robot: {start: [-15, 0, 0], max_speed: 0.2, max_turn_rate_deg: 20, ground_clearance: 0.2, max_slope_deg: 25}
drive: {frames: 10, dt: 0.5, speed: 0.15, turn_rate_deg: 1}
