# A slanted ramp: a 12 m strip climbing at 15° ahead of the robot on otherwise gently rolling gravel,
# for slope estimation (Howard et al. 2001) and attitude ground truth.
name: slanted_ramp
description: 15° ramp rising ahead, 10 m wide, on gravel; stereo rig.
seed: 5
terrain:
  size: [60, 40]
  resolution: 0.4
  hill_amplitude: 0.15
  hill_wavelength: 20
  material: gravel
  patch_material: sand
  patch_fraction: 0.2
  ramps: [{x: -13, y: 0, heading_deg: 0, length: 12, width: 10, angle_deg: 15}]
rocks: {density: 0.1, min_diameter: 0.05, max_diameter: 0.3}
lighting: {sun_elevation_deg: 45, sun_azimuth_deg: 220}
camera: {width: 640, height: 480, hfov_deg: 45, mount_height: 0.8, tilt_deg: 5, baseline: 0.15}
robot: {start: [-25, 0, 0], max_speed: 0.4, max_turn_rate_deg: 30}
drive: {frames: 60, dt: 0.5, speed: 0.4}
