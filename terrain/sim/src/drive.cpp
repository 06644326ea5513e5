// The closed-loop drive: render → controller → step, recorded for the report, path.csv and the
// top-view plot of `terrafis sim drive`.
#include "terrafis/sim/drive.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "terrafis/terrain/atomic_file.h"

namespace terrafis::terrain {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

double WrapAngle(double a) { return std::remainder(a, 2 * std::numbers::pi); }

std::string Fixed(double v, int digits) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(digits);
  out << v;
  return out.str();
}
}  // namespace

bool DriveOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* message) {
    if (why) *why = message;
    return false;
  };
  if (scenario.empty()) return fail("a scenario is required");
  if (!(time_limit >= 0 && time_limit <= 36000)) return fail("time_limit must be in [0, 36000] s");
  if (!(frame_rate > 0 && frame_rate <= 100)) return fail("frame_rate must be in (0, 100] Hz");
  return true;
}

std::string DriveReport::BriefReport() const {
  std::string s = controller + " on " + scenario + " (seed " + std::to_string(seed) +
                  "): " + (success ? "success" : "failure") + ", " + std::to_string(collisions) +
                  " collisions, " + Fixed(distance, 2) + " m in " + Fixed(duration, 1) +
                  " s, min clearance " + Fixed(min_clearance, 2) + " m, heading change " +
                  Fixed(heading_change_deg, 1) + " deg";
  if (reached_goal) s += ", goal reached";
  return s;
}

std::string DriveReport::Json() const {
  nlohmann::json j;
  j["scenario"] = scenario;
  j["controller"] = controller;
  j["seed"] = seed;
  j["collisions"] = collisions;
  j["distance"] = distance;
  j["min_clearance"] = std::isfinite(min_clearance) ? nlohmann::json(min_clearance) : nullptr;
  j["reached_goal"] = reached_goal;
  j["success"] = success;
  j["duration"] = duration;
  j["heading_change_deg"] = heading_change_deg;
  j["controller_statistics"] = controller_statistics;
  if (!path.empty()) {
    j["final_pose"] = {{"x", path.back().pose.x},
                       {"y", path.back().pose.y},
                       {"yaw_deg", path.back().pose.yaw / kDeg}};
  }
  return j.dump(1);
}

bool RunDrive(const DriveOptions& options, Controller* controller, DriveReport* report,
              std::string* error) {
  std::string why;
  if (!options.IsValid(&why)) {
    if (error) *error = why;
    return false;
  }
  if (controller == nullptr) {
    if (error) *error = "no controller";
    return false;
  }
  Scenario scenario;
  if (!LoadScenario(ResolveScenarioPath(options.scenario), &scenario, error)) return false;
  SimulatorOptions sim_options;
  // Controllers see images only; the depth and label passes are truth for tests, not needed here.
  sim_options.depth = false;
  sim_options.labels = false;
  const std::uint64_t seed = options.seed ? options.seed : scenario.seed;
  auto sim = Simulator::Create(scenario, seed, sim_options, error);
  if (!sim) return false;

  DriveReport r;
  r.scenario = scenario.name;
  // The controller is told the mission as an operator would give it, not the scenario's world.
  Mission mission;
  mission.cruise_speed = scenario.drive.speed;
  mission.max_turn_rate_deg = scenario.robot.max_turn_rate_deg;
  mission.route = scenario.drive.route;
  r.controller = controller->Name();
  r.seed = seed;
  r.min_clearance = std::numeric_limits<double>::infinity();
  const double dt = 1.0 / options.frame_rate;
  const double limit =
      options.time_limit > 0 ? options.time_limit : scenario.drive.frames * scenario.drive.dt;
  const int steps = static_cast<int>(std::ceil(limit / dt - 1e-9));
  const World& world = sim->world();
  const double footprint = sim->robot().FootprintRadius();
  auto clearance_now = [&] {
    const Pose& p = sim->robot().pose();
    return world.ClearanceTo(p.x, p.y) - footprint;
  };
  {
    DriveSample start;
    start.pose = sim->robot().pose();
    start.odometry = sim->robot().odometry();
    start.clearance = clearance_now();
    r.path.push_back(start);
    r.min_clearance = std::min(r.min_clearance, start.clearance);
  }
  for (int step = 0; step < steps; ++step) {
    Frame frame;
    if (!sim->Render(&frame, error)) return false;
    ControllerInput in;
    in.frame = step;
    in.time = step * dt;
    in.left = &frame.views[0].color;
    in.right = frame.views[1].color.Empty() ? nullptr : &frame.views[1].color;
    in.odometry = sim->robot().odometry();
    in.imu = sim->robot().imu();
    in.rig = &sim->rig();
    in.mission = &mission;
    const DriveCommand command = controller->Decide(in);
    const double yaw_before = sim->robot().pose().yaw;
    const StepResult result = sim->Step(command, dt);
    DriveSample s;
    s.time = (step + 1) * dt;
    s.pose = sim->robot().pose();
    s.odometry = sim->robot().odometry();
    s.command = sim->robot().applied();
    s.clearance = clearance_now();
    s.collided = result.collided;
    r.path.push_back(s);
    r.distance += result.distance;
    r.heading_change_deg += std::abs(WrapAngle(s.pose.yaw - yaw_before)) / kDeg;
    r.min_clearance = std::min(r.min_clearance, s.clearance);
    if (result.collided) ++r.collisions;
    r.duration = s.time;
    if (options.progress) options.progress(step + 1, steps, s);
    if (scenario.goal.enabled && std::hypot(s.pose.x - scenario.goal.x,
                                            s.pose.y - scenario.goal.y) <= scenario.goal.radius) {
      r.reached_goal = true;
      break;
    }
    if (result.collided && options.stop_on_collision) break;
  }
  r.success = r.reached_goal || (r.collisions == 0 && r.duration >= limit - 1e-9);
  r.controller_statistics = controller->Statistics();

  if (!options.out_dir.empty()) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(options.out_dir, ec);
    if (ec) {
      if (error) *error = options.out_dir + ": cannot create directory: " + ec.message();
      return false;
    }
    const fs::path dir(options.out_dir);
    std::string csv =
        "time,x,y,yaw_deg,odom_x,odom_y,odom_yaw_deg,speed,turn_rate_deg,clearance,collided\n";
    for (const DriveSample& s : r.path) {
      csv += Fixed(s.time, 3) + "," + Fixed(s.pose.x, 4) + "," + Fixed(s.pose.y, 4) + "," +
             Fixed(s.pose.yaw / kDeg, 3) + "," + Fixed(s.odometry.x, 4) + "," +
             Fixed(s.odometry.y, 4) + "," + Fixed(s.odometry.yaw / kDeg, 3) + "," +
             Fixed(s.command.speed, 4) + "," + Fixed(s.command.turn_rate / kDeg, 3) + "," +
             Fixed(s.clearance, 4) + "," + (s.collided ? "1" : "0") + "\n";
    }
    if (!WriteFileAtomically((dir / "path.csv").string(), csv, error)) return false;
    if (!WriteFileAtomically((dir / "report.json").string(), r.Json() + "\n", error)) return false;
    if (!WriteTopViewPng(world, r, (dir / "top_view.png").string(), error)) return false;
  }
  if (report) *report = std::move(r);
  return true;
}

bool WriteTopViewPng(const World& world, const DriveReport& report, const std::string& path,
                     std::string* error) {
  const Scenario& sc = world.scenario();
  // Frame the driven area (path, goal, route) with a margin, not the whole terrain: a 100 m world
  // would shrink a 10 m drive to a few pixels.
  double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min;
  double y_min = x_min, y_max = -x_min;
  auto grow = [&](double x, double y, double r) {
    x_min = std::min(x_min, x - r);
    x_max = std::max(x_max, x + r);
    y_min = std::min(y_min, y - r);
    y_max = std::max(y_max, y + r);
  };
  for (const DriveSample& s : report.path) grow(s.pose.x, s.pose.y, 4);
  for (const auto& [x, y] : sc.drive.route) grow(x, y, 2);
  if (sc.goal.enabled) grow(sc.goal.x, sc.goal.y, sc.goal.radius + 2);
  if (!std::isfinite(x_min)) grow(sc.robot.start_x, sc.robot.start_y, 5);
  const int size = 800;
  const double scale = size / std::max(x_max - x_min, y_max - y_min);
  const int width = std::max(100, static_cast<int>(std::ceil((x_max - x_min) * scale)));
  const int height = std::max(100, static_cast<int>(std::ceil((y_max - y_min) * scale)));
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(214, 232, 200));  // RGB: pale grass
  auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround((x - x_min) * scale)),
                     static_cast<int>(std::lround((y_max - y) * scale)));
  };
  auto metres = [&](double m) { return std::max(1, static_cast<int>(std::lround(m * scale))); };
  for (const Rock& rock : world.rocks()) {
    const bool hazard = rock.height >= sc.robot.ground_clearance;
    cv::circle(img, px(rock.position.x(), rock.position.y()), metres(rock.diameter / 2),
               hazard ? cv::Scalar(110, 90, 80) : cv::Scalar(170, 160, 150), cv::FILLED,
               cv::LINE_AA);
  }
  for (const Obstacle& o : world.obstacles()) {
    const cv::Scalar colour =
        o.type == ObstacleType::kTree ? cv::Scalar(40, 110, 40) : cv::Scalar(120, 80, 60);
    if (o.type == ObstacleType::kBox || o.type == ObstacleType::kWall) {
      const double c = std::cos(o.yaw), s = std::sin(o.yaw);
      std::vector<cv::Point> corners;
      for (auto [sx, sy] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
        const double lx = sx * o.half_x, ly = sy * o.half_y;
        corners.push_back(px(o.center.x() + c * lx - s * ly, o.center.y() + s * lx + c * ly));
      }
      cv::fillConvexPoly(img, corners, colour, cv::LINE_AA);
    } else {
      cv::circle(img, px(o.center.x(), o.center.y()), metres(o.radius), colour, cv::FILLED,
                 cv::LINE_AA);
    }
  }
  if (sc.goal.enabled) {
    cv::circle(img, px(sc.goal.x, sc.goal.y), metres(sc.goal.radius), cv::Scalar(30, 90, 220), 2,
               cv::LINE_AA);
  }
  for (std::size_t i = 1; i < sc.drive.route.size(); ++i) {
    cv::line(img, px(sc.drive.route[i - 1].first, sc.drive.route[i - 1].second),
             px(sc.drive.route[i].first, sc.drive.route[i].second), cv::Scalar(90, 90, 200), 1,
             cv::LINE_AA);
  }
  for (std::size_t i = 1; i < report.path.size(); ++i) {
    const auto& a = report.path[i - 1].pose;
    const auto& b = report.path[i].pose;
    cv::line(img, px(a.x, a.y), px(b.x, b.y), cv::Scalar(20, 20, 20), 2, cv::LINE_AA);
  }
  for (const DriveSample& s : report.path) {
    if (!s.collided) continue;
    const cv::Point p = px(s.pose.x, s.pose.y);
    cv::drawMarker(img, p, cv::Scalar(220, 30, 30), cv::MARKER_TILTED_CROSS, 12, 2);
  }
  if (!report.path.empty()) {
    cv::circle(img, px(report.path.front().pose.x, report.path.front().pose.y), 5,
               cv::Scalar(30, 30, 200), cv::FILLED, cv::LINE_AA);
  }
  cv::putText(img, report.BriefReport().substr(0, 110), cv::Point(8, 18), cv::FONT_HERSHEY_SIMPLEX,
              0.42, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  // Scale bar: 1 m.
  cv::line(img, cv::Point(10, height - 12), cv::Point(10 + metres(1), height - 12),
           cv::Scalar(0, 0, 0), 2);
  cv::putText(img, "1 m", cv::Point(14 + metres(1), height - 8), cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  Image8 out;
  out.width = img.cols;
  out.height = img.rows;
  out.channels = 3;
  out.pixels.assign(img.data, img.data + img.total() * 3);
  return WritePng(out, path, error);
}

}  // namespace terrafis::terrain
