// Differential-drive robot on the simulated terrain: speed and turn-rate limits, wheel odometry
// with noise, an IMU (attitude and angular rates) with noise, attitude from the terrain under its
// wheels (so the camera rolls and tilts over bumps), and collision with obstacles and tall rocks.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <random>
#include <string>

#include "terrafis/sim/scenario.h"
#include "terrafis/sim/world.h"
#include "terrafis/terrain/robot_state.h"

namespace terrafis::terrain {

struct StepResult {
  bool collided = false;  // the motion was blocked (the robot stays where it was)
  std::string collided_with;
  double distance = 0;  // true distance travelled this step (m)
};

class Robot {
 public:
  Robot(const RobotSpec& spec, const World* world, std::uint64_t seed);

  // Applies the limits, integrates for `dt` seconds (sub-stepped), updates odometry and IMU.
  StepResult Step(const DriveCommand& command, double dt);
  // Places the robot (resets odometry to this pose).
  void Reset(double x, double y, double yaw);

  const Pose& pose() const { return pose_; }
  const Pose& odometry() const { return odometry_; }  // dead-reckoned, planar (z/pitch/roll = 0)
  const ImuReading& imu() const { return imu_; }
  const DriveCommand& applied() const { return applied_; }  // command after the limits
  const RobotSpec& spec() const { return spec_; }
  double FootprintRadius() const;
  double time() const { return time_; }
  double distance_travelled() const { return distance_; }
  int collisions() const { return collisions_; }

  // Attitude (z, pitch, roll) of a robot at (x, y, yaw) resting on the world's support surface.
  static Pose Settle(const World& world, const RobotSpec& spec, double x, double y, double yaw);

 private:
  RobotSpec spec_;
  const World* world_;
  std::mt19937_64 rng_;
  Pose pose_, odometry_;
  ImuReading imu_;
  DriveCommand applied_;
  double gyro_bias_ = 0;
  double time_ = 0, distance_ = 0;
  int collisions_ = 0;
};

}  // namespace terrafis::terrain
