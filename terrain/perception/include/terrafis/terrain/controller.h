// The interface between the robot's navigation and whatever drives it: a Controller sees one
// camera frame at a time with the robot's own sensors (odometry, IMU) and its mission, and answers
// with a drive command. The navigators (motion_navigator.h, path_follower.h) implement it; on a
// robot its driver loop calls Decide, in the simulator the closed-loop harness does
// (terrafis/sim/drive.h).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "terrafis/terrain/camera.h"
#include "terrafis/terrain/image.h"
#include "terrafis/terrain/robot_state.h"

namespace terrafis::terrain {

// What the robot is asked to do, as its operator would give it: never the world.
struct Mission {
  double cruise_speed = 0.3;      // m/s
  double max_turn_rate_deg = 45;  // deg/s, the robot's limit
  std::vector<std::pair<double, double>>
      route;  // waypoints (x, y) in the odometry frame; may be empty
};

// What a controller may use: the images and the robot's own sensors. Truth is kept out on purpose.
struct ControllerInput {
  int frame = 0;
  double time = 0;                // s since the start
  const Image8* left = nullptr;   // mono camera or left of the stereo rig
  const Image8* right = nullptr;  // null for mono rigs
  Pose odometry;                  // dead-reckoned (planar)
  ImuReading imu;
  const CameraRig* rig = nullptr;
  const Mission* mission = nullptr;
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string Name() const = 0;
  // Called once per frame; the command holds until the next frame.
  virtual DriveCommand Decide(const ControllerInput& input) = 0;
  // Extra per-run figures for the report (e.g. decisions made, heading changes); default none.
  virtual std::map<std::string, double> Statistics() const { return {}; }
};

// A controller's settings as key=value pairs (the CLI's `--set key=value`).
using ControllerOptions = std::map<std::string, std::string>;

}  // namespace terrafis::terrain
