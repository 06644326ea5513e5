// Teach and replay in the simulator (Chen & Birchfield 2009): a scripted teaching drive along a
// route, closed-loop replays of the taught path with fresh odometry noise and lateral start
// offsets, and the paper's evaluation protocol (accuracy, repeatability, lateral error,
// convergence, roll compensation). Behind `terrafis sim teach` and `terrafis follow evaluate`.
#pragma once

#include <cstdint>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "terrafis/sim/drive.h"
#include "terrafis/sim/scenario.h"
#include "terrafis/terrain/path_follower.h"

namespace terrafis::terrain {

struct TeachRunOptions {
  std::uint64_t world_seed = 0;                  // 0 = the scenario's seed
  std::uint64_t noise_seed = 0;                  // robot noise; 0 = the world seed
  std::vector<std::pair<double, double>> route;  // empty = the scenario's drive.route
  // Turn-rate limit of the teaching drive (deg/s; 0 = the robot's). The paper taught at 4–6°/s;
  // fast turns sweep the features out of a 320×240 view in a few frames. The pure pursuit of the
  // shipped follow_* routes stays below 12°/s, so there the limit changes nothing (6°/s made the
  // rough drive leave its route).
  double max_turn_rate_deg = 12;
  TeachOptions teach;
  std::string frames_dir;  // "" = keep nothing; else left_NNNNNN.png + odometry.csv written here
  bool IsValid(std::string* why) const;
};

struct TeachRun {
  TaughtPath path;
  std::vector<Pose> truth;  // true pose at every frame
  std::vector<Pose> odometry;
  std::vector<int> milestone_frames;  // frame index of each segment's milestone image
  int frames = 0;
};

// Drives the route by pure pursuit at the scenario's drive.speed, one frame every drive.dt.
bool TeachInSimulator(const Scenario& scenario, const TeachRunOptions& options, TeachRun* run,
                      std::string* error);

struct ReplayRunOptions {
  std::uint64_t world_seed = 0;  // must be the teaching world; 0 = the scenario's seed
  std::uint64_t noise_seed = 1;  // odometry / IMU noise of this replay
  double lateral_offset = 0;     // m to the left (> 0) of the taught start
  // Initial heading change (rad, CCW > 0); NaN = face the point `aim_distance` straight ahead of
  // the taught start (the background), so that the views overlap as in the paper's offset
  // experiment.
  double heading_offset = 0;
  double aim_distance = 50;
  double time_limit_factor = 2.0;  // × the taught duration
  // Extra roll of the replay camera (rad): the image is rotated about its centre by
  // added_roll · sin(2π · distance / added_roll_wavelength) before the follower sees it. The
  // teaching drive rolled over the same bumps at the same places, so the roll left between the
  // taught and the replayed images is small; this makes it as large as the paper's.
  double added_roll = 0;
  double added_roll_wavelength = 4;  // m of true distance driven
  FollowerOptions follower;
  bool IsValid(std::string* why) const;
};

struct ReplayRun {
  std::vector<Pose> truth;
  std::vector<FollowStep> steps;
  bool finished = false;  // passed the last milestone before the time limit
  int collisions = 0;
  Pose final_pose;
  std::map<std::string, double> statistics;
};

bool ReplayInSimulator(const Scenario& scenario, const TaughtPath& path,
                       const std::vector<Pose>& taught_truth, const ReplayRunOptions& options,
                       ReplayRun* run, std::string* error);

// Signed lateral distance (m, > 0 = left) of (x, y) from the taught polyline, and the distance
// along it of the closest point.
void LateralError(const std::vector<Pose>& taught, double x, double y, double* lateral,
                  double* along);

struct EvaluationOptions {
  std::vector<std::string> scenarios;  // default: follow_indoor, follow_paved, follow_rough
  int replays = 10;
  std::vector<double> offsets{0, 0.5, 1.0, 1.5, 2.0};
  std::string offset_scenario = "follow_paved";
  std::uint64_t offset_seed = 2001;  // noise seed of the first offset replay (then +1 per offset)
  std::string rough_scenario = "follow_rough";  // with and without roll compensation
  std::string out_dir;       // report.json + report.md, steps/ (per-replay CSV, taught paths)
  FollowerOptions follower;  // for every replay (roll_compensation is set by the study)
  double teach_turn_rate_deg = TeachRunOptions().max_turn_rate_deg;  // of the teaching drives
  // The roll study is repeated with this extra replay camera roll (rad; 0 = not repeated).
  double added_roll = 3 * std::numbers::pi / 180;
  bool IsValid(std::string* why) const;
};

// The full protocol; returns a Markdown report (also written to out_dir).
bool RunFollowEvaluation(const EvaluationOptions& options, std::string* report, std::string* error);

}  // namespace terrafis::terrain
