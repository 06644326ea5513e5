// What a robot knows of itself and is told to do: its pose, its IMU's reading and a velocity
// command. The same types serve the robot's own code and the simulated robot
// (terrafis/sim/robot.h).
#pragma once

#include <Eigen/Geometry>

namespace terrafis::terrain {

// Planar pose plus the attitude the terrain imposes. Angles in radians.
//   yaw: counter-clockwise from world +x; pitch > 0: nose up; roll > 0: left side up.
struct Pose {
  double x = 0, y = 0, z = 0;
  double yaw = 0, pitch = 0, roll = 0;
  // Maps body coordinates (x forward, y left, z up) to world coordinates.
  Eigen::Isometry3d WorldFromBody() const;
};

struct ImuReading {
  double roll = 0, pitch = 0, yaw = 0;                 // rad, with noise
  double roll_rate = 0, pitch_rate = 0, yaw_rate = 0;  // rad/s, with noise (yaw rate also biased)
};

// A velocity command: forward speed (m/s) and turn rate (rad/s, > 0 = left / counter-clockwise).
struct DriveCommand {
  double speed = 0;
  double turn_rate = 0;
  // Wheel speeds (m/s) → command for a track width `wheel_base`.
  static DriveCommand FromWheels(double left, double right, double wheel_base);
};

}  // namespace terrafis::terrain
