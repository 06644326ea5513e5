// Closed-loop driving in the simulator: a Controller (terrafis/terrain/controller.h) sees each
// rendered frame (with odometry and
// IMU, never the ground truth) and returns a drive command; RunDrive steps the world, renders at
// the camera rate and records the run (path, collisions, clearance, success) for reports and the
// top-view plot. Behind `terrafis sim drive SCENARIO --controller NAME`.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "terrafis/sim/robot.h"
#include "terrafis/sim/scenario.h"
#include "terrafis/sim/simulator.h"
#include "terrafis/terrain/controller.h"

namespace terrafis::terrain {

struct DriveSample {
  double time = 0;
  Pose pose;      // true
  Pose odometry;  // dead-reckoned
  DriveCommand command;
  double clearance = 0;
  bool collided = false;
};

struct DriveOptions {
  std::string scenario;    // path or shipped name
  std::uint64_t seed = 0;  // 0 = the scenario's seed
  double time_limit = 0;   // s; 0 = the scenario's drive duration
  double frame_rate = 10;  // frames the controller sees per simulated second
  bool stop_on_collision = false;
  std::string out_dir;  // "" = write nothing; else report.json, path.csv, top_view.png
  // Called after every step (e.g. a progress line on a terminal); may be empty.
  std::function<void(int step, int steps, const DriveSample& sample)> progress;
  bool IsValid(std::string* why) const;
};

struct DriveReport {
  std::string scenario, controller;
  std::uint64_t seed = 0;
  int collisions = 0;             // steps blocked by an obstacle or rock
  double distance = 0;            // travelled (m)
  double min_clearance = 0;       // m
  bool reached_goal = false;      // entered the scenario's goal region
  bool success = false;           // reached the goal, or ran out of time without collision
  double duration = 0;            // simulated seconds
  double heading_change_deg = 0;  // sum of |Δyaw| over the run (zigzag measure)
  std::vector<DriveSample> path;
  std::map<std::string, double> controller_statistics;
  std::string BriefReport() const;  // one line
  std::string Json() const;
};

// Runs one closed-loop drive; false with a reason when the scenario or rendering fails.
bool RunDrive(const DriveOptions& options, Controller* controller, DriveReport* report,
              std::string* error);

// Top view of the world (obstacles, rocks, goal, route) with the driven path, as a PNG.
bool WriteTopViewPng(const World& world, const DriveReport& report, const std::string& path,
                     std::string* error);

// Controllers by name for the CLI (`straight`, `route`, and each navigator's), configured by the
// `--set key=value` pairs of the command line. The table is terrain/sim/src/controllers.cpp: an
// explicit list, because self-registering objects are dropped when linking a static library.
std::unique_ptr<Controller> MakeController(const std::string& name,
                                           const ControllerOptions& options, std::string* error);
std::vector<std::string> ControllerNames();

}  // namespace terrafis::terrain
