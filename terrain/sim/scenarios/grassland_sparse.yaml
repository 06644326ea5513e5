# Grassland with sparse obstacles (trees, drums, boxes), after Ravari et al. (2009), Fig. 6: the robot
# starts at the west edge facing east and should cross to the goal region in the east.
# Drums (cylinders) are 1.5-2.5 m and boxes 1.2-2 m tall, taller than the 0.6 m camera: the
# monocular motion navigator (Ravari et al. 2009) sees an obstacle by its points above the
# camera's horizontal plane moving up the image, which lower ones never do.
name: grassland_sparse
description: Open grassland, gently rolling, a few trees and obstacles scattered between start and goal.
seed: 1
terrain:
  size: [60, 40]
  resolution: 0.5
  hill_amplitude: 0.4
  hill_wavelength: 18
  bump_amplitude: 0.03
  bump_wavelength: 1.5
  material: grass
  patch_material: sand
  patch_fraction: 0.12
rocks:
  density: 0.05
  min_diameter: 0.05
  max_diameter: 0.25
  exponent: 2.5
obstacles:
  # The obstacle on the way: a drum 5-8 m ahead within 0.8 m of the straight line to the goal,
  # so that driving straight meets it in most seeds (as in Ravari et al. 2009, Fig. 6, where the
  # robot has to steer around what stands in its way). It is listed first so that the others keep
  # their spacing from it; with a 0.39 m robot radius a drum of radius 0.25-0.4 blocks a straight
  # drive when it stands within 0.64-0.79 m of the line. Drives of 30 s at 0.3 m/s (9 m) reach it.
  - {type: cylinder, count: 1, radius_min: 0.25, radius_max: 0.4, height_min: 1.5, height_max: 2.5,
     region: [-21, -18, -0.8, 0.8], min_spacing: 4, keep_clear: 4}
  - {type: tree, count: 10, radius_min: 0.15, radius_max: 0.3, height_min: 3, height_max: 6,
     region: [-22, 26, -15, 15], min_spacing: 4, keep_clear: 4}
  - {type: cylinder, count: 5, radius_min: 0.25, radius_max: 0.4, height_min: 1.5, height_max: 2.5,
     region: [-22, 26, -15, 15], min_spacing: 4, keep_clear: 4}
  - {type: box, count: 4, radius_min: 0.3, radius_max: 0.6, height_min: 1.2, height_max: 2,
     region: [-22, 26, -15, 15], min_spacing: 4, keep_clear: 4}
lighting: {sun_elevation_deg: 48, sun_azimuth_deg: 150, ambient: 0.45, haze: 0.004}
camera: {width: 640, height: 480, hfov_deg: 45, mount_height: 0.6, tilt_deg: 8}
robot: {start: [-26, 0, 0], max_speed: 0.5, max_turn_rate_deg: 30}
goal: {x: 26, y: 0, radius: 3}
drive: {frames: 40, dt: 0.2, speed: 0.4}
