// Teach and replay in the simulator (Chen & Birchfield 2009): the scripted teaching drive, the
// closed-loop replay with its own noise seed and start offset, the lateral error against the
// taught trajectory and the `follow` drive controller.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "terrafis/sim/path_follow_sim.h"
#include "terrafis/sim/simulator.h"
#include "terrafis/terrain/atomic_file.h"

namespace terrafis::terrain {

namespace fs = std::filesystem;

bool TeachRunOptions::IsValid(std::string* why) const {
  if (!(max_turn_rate_deg >= 0)) {
    if (why) *why = "max_turn_rate_deg must not be negative";
    return false;
  }
  return teach.IsValid(why);
}

bool ReplayRunOptions::IsValid(std::string* why) const {
  if (!follower.IsValid(why)) return false;
  if (!(time_limit_factor > 0) || !(aim_distance > 0) || !std::isfinite(lateral_offset)) {
    if (why) *why = "time_limit_factor and aim_distance must be positive, lateral_offset finite";
    return false;
  }
  if (!(std::abs(added_roll) < 0.5) || !(added_roll_wavelength > 0)) {
    if (why) *why = "added_roll must be below 0.5 rad, added_roll_wavelength positive";
    return false;
  }
  return true;
}

namespace {

// The frame rotated about its centre by `angle` (rad, counter-clockwise in the image as seen),
// borders replicated: the camera roll a replay adds on top of the terrain's.
Image8 RotateImage(const Image8& frame, double angle) {
  const int type = frame.channels == 3 ? CV_8UC3 : CV_8UC1;
  cv::Mat view(frame.height, frame.width, type, const_cast<std::uint8_t*>(frame.pixels.data()));
  const cv::Point2f centre((frame.width - 1) / 2.0f, (frame.height - 1) / 2.0f);
  const cv::Mat rotation = cv::getRotationMatrix2D(centre, angle * 180 / CV_PI, 1.0);
  Image8 out = frame;
  cv::Mat target(out.height, out.width, type, out.pixels.data());
  cv::warpAffine(view, target, rotation, view.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

std::unique_ptr<Simulator> MakeSimulator(const Scenario& scenario, std::uint64_t world_seed,
                                         std::uint64_t noise_seed, std::string* error) {
  SimulatorOptions so;
  so.depth = false;
  so.labels = false;
  so.right_view = false;
  const std::uint64_t seed = world_seed ? world_seed : scenario.seed;
  auto sim = Simulator::Create(scenario, seed, so, error);
  if (!sim) return nullptr;
  // Same world, independent robot noise: the replays of one taught path differ only in this.
  const Pose start = sim->robot().pose();
  sim->robot() = Robot(scenario.robot, &sim->world(), noise_seed ? noise_seed : seed);
  sim->robot().Reset(start.x, start.y, start.yaw);
  return sim;
}

}  // namespace

bool TeachInSimulator(const Scenario& scenario, const TeachRunOptions& options, TeachRun* run,
                      std::string* error) {
  std::string why;
  if (!options.IsValid(&why)) {
    if (error) *error = why;
    return false;
  }
  const auto& route = options.route.empty() ? scenario.drive.route : options.route;
  if (route.empty()) {
    if (error) *error = scenario.name + ": no route to teach (drive.route is empty)";
    return false;
  }
  auto sim = MakeSimulator(scenario, options.world_seed, options.noise_seed, error);
  if (!sim) return false;
  if (!options.frames_dir.empty()) {
    std::error_code ec;
    fs::create_directories(options.frames_dir, ec);
    if (ec) {
      if (error) *error = options.frames_dir + ": cannot create directory: " + ec.message();
      return false;
    }
  }
  PathTeacher teacher(options.teach);
  *run = TeachRun();
  std::ostringstream odometry_csv;
  odometry_csv << "frame,time,x,y,yaw_deg\n";
  const double dt = scenario.drive.dt;
  std::size_t next = 0;
  // A route the drive cannot finish (a waypoint it keeps circling) is an error, not a hang: three
  // times the frames the route needs at the teaching speed.
  double route_length = 0;
  {
    const Pose start = sim->robot().pose();
    double px = start.x, py = start.y;
    for (const auto& [wx, wy] : route) {
      route_length += std::hypot(wx - px, wy - py);
      px = wx;
      py = wy;
    }
  }
  const int max_frames =
      100 + static_cast<int>(3 * route_length / std::max(0.01, scenario.drive.speed * dt));
  bool reached = false;
  for (int frame = 0; frame < max_frames; ++frame) {
    Frame f;
    if (!sim->Render(&f, error)) return false;
    const Pose odometry = sim->robot().odometry();
    const int segments_before = teacher.segments_so_far();
    if (!teacher.AddFrame(f.views[0].color, odometry, f.truth.time, error)) return false;
    if (teacher.segments_so_far() > segments_before) run->milestone_frames.push_back(frame);
    run->truth.push_back(sim->robot().pose());
    run->odometry.push_back(odometry);
    ++run->frames;
    if (!options.frames_dir.empty()) {
      char name[32];
      std::snprintf(name, sizeof name, "left_%06d.png", frame);
      if (!WritePng(f.views[0].color, (fs::path(options.frames_dir) / name).string(), error))
        return false;
      char row[160];
      std::snprintf(row, sizeof row, "%d,%.6f,%.6f,%.6f,%.6f\n", frame, f.truth.time, odometry.x,
                    odometry.y, odometry.yaw * 180 / std::numbers::pi);
      odometry_csv << row;
    }
    const double turn_deg =
        options.max_turn_rate_deg > 0
            ? std::min(options.max_turn_rate_deg, scenario.robot.max_turn_rate_deg)
            : scenario.robot.max_turn_rate_deg;
    const DriveCommand cmd = FollowRoute(sim->robot().pose(), route, scenario.drive.speed,
                                         turn_deg * std::numbers::pi / 180, &next);
    if (next >= route.size()) {  // the last waypoint is reached
      reached = true;
      break;
    }
    sim->Step(cmd, dt);
  }
  if (!reached) {
    if (error)
      *error = scenario.name + ": the teaching drive did not reach the last waypoint within " +
               std::to_string(max_frames) + " frames (it is at " +
               std::to_string(sim->robot().pose().x) + ", " +
               std::to_string(sim->robot().pose().y) + ", heading for waypoint " +
               std::to_string(next + 1) + " of " + std::to_string(route.size()) + ")";
    return false;
  }
  if (!options.frames_dir.empty() &&
      !WriteFileAtomically((fs::path(options.frames_dir) / "odometry.csv").string(),
                           odometry_csv.str(), error))
    return false;
  const int segments_before = teacher.segments_so_far();
  run->path = teacher.Finish();
  if (static_cast<int>(run->path.segments.size()) > segments_before)
    run->milestone_frames.push_back(run->frames - 1);
  if (run->path.segments.empty()) {
    if (error) *error = scenario.name + ": the teaching drive produced no segment";
    return false;
  }
  return true;
}

void LateralError(const std::vector<Pose>& taught, double x, double y, double* lateral,
                  double* along) {
  double best = std::numeric_limits<double>::infinity(), best_signed = 0, best_along = 0, s = 0;
  for (std::size_t i = 0; i + 1 < taught.size(); ++i) {
    const double ax = taught[i].x, ay = taught[i].y;
    const double dx = taught[i + 1].x - ax, dy = taught[i + 1].y - ay;
    const double len2 = dx * dx + dy * dy, len = std::sqrt(len2);
    const double t = len2 > 0 ? std::clamp(((x - ax) * dx + (y - ay) * dy) / len2, 0.0, 1.0) : 0;
    const double px = ax + t * dx, py = ay + t * dy;
    const double d = std::hypot(x - px, y - py);
    if (d < best) {
      best = d;
      const double cross = len > 0 ? (dx * (y - ay) - dy * (x - ax)) / len : 0;
      best_signed = cross >= 0 ? d : -d;
      best_along = s + t * len;
    }
    s += len;
  }
  if (lateral) *lateral = std::isfinite(best) ? best_signed : 0;
  if (along) *along = best_along;
}

bool ReplayInSimulator(const Scenario& scenario, const TaughtPath& path,
                       const std::vector<Pose>& taught_truth, const ReplayRunOptions& options,
                       ReplayRun* run, std::string* error) {
  std::string why;
  if (!options.IsValid(&why)) {
    if (error) *error = why;
    return false;
  }
  if (taught_truth.empty()) {
    if (error) *error = "no taught trajectory";
    return false;
  }
  auto sim = MakeSimulator(scenario, options.world_seed, options.noise_seed, error);
  if (!sim) return false;
  const Pose& start = taught_truth.front();
  const double x = start.x - options.lateral_offset * std::sin(start.yaw);
  const double y = start.y + options.lateral_offset * std::cos(start.yaw);
  double yaw = start.yaw + (std::isnan(options.heading_offset) ? 0 : options.heading_offset);
  if (std::isnan(options.heading_offset)) {
    // Face the point `aim_distance` straight ahead of the taught start (the background), so that
    // the start view overlaps the taught one.
    yaw = std::atan2(start.y + options.aim_distance * std::sin(start.yaw) - y,
                     start.x + options.aim_distance * std::cos(start.yaw) - x);
  }
  sim->robot().Reset(x, y, yaw);
  PathFollower follower(path, options.follower);
  *run = ReplayRun();
  const double dt = scenario.drive.dt;
  const int limit = static_cast<int>(options.time_limit_factor * taught_truth.size()) + 10;
  constexpr int kGiveUpBlocked = 25;
  int blocked = 0;
  double driven = 0;  // true distance, for the added camera roll
  for (int frame = 0; frame < limit; ++frame) {
    Frame f;
    if (!sim->Render(&f, error)) return false;
    const Pose pose = sim->robot().pose();
    if (!run->truth.empty()) {
      const Pose& last = run->truth.back();
      driven += std::hypot(pose.x - last.x, pose.y - last.y);
    }
    run->truth.push_back(pose);
    const Image8& view = f.views[0].color;
    const FollowStep step =
        options.added_roll == 0
            ? follower.Update(view, sim->robot().odometry())
            : follower.Update(
                  RotateImage(view, options.added_roll * std::sin(2 * std::numbers::pi * driven /
                                                                  options.added_roll_wavelength)),
                  sim->robot().odometry());
    run->steps.push_back(step);
    if (step.finished) {
      run->finished = true;
      break;
    }
    if (sim->Step(step.command, dt).collided) {
      ++run->collisions;
      if (++blocked > kGiveUpBlocked) break;  // stuck against an obstacle: the replay failed
    } else {
      blocked = 0;
    }
  }
  run->final_pose = sim->robot().pose();
  run->statistics = follower.Statistics();
  return true;
}

}  // namespace terrafis::terrain
