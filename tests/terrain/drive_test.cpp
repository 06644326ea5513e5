// The closed-loop drive: a blind straight drive into a wall collides, route following reaches the
// goal, the outputs (report, path, top view) are written, and bad options are refused.
#include "terrafis/sim/drive.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace terrafis::terrain {
namespace {

namespace fs = std::filesystem;

std::string WriteScenario(const std::string& name, const std::string& yaml) {
  const fs::path dir = fs::temp_directory_path() / "terrafis_drive_test";
  fs::create_directories(dir);
  const fs::path p = dir / (name + ".yaml");
  std::ofstream(p) << yaml;
  return p.string();
}

// Flat ground, a wall 4 m ahead of the start across the whole path, a goal beyond it.
const char* kWallAhead = R"(name: wall_ahead
seed: 3
terrain: {size: [30, 24], resolution: 0.5, hill_amplitude: 0, bump_amplitude: 0}
rocks: {density: 0}
obstacles:
  - {type: wall, x: -4, y: -5, x2: -4, y2: 5, thickness: 0.3, height: 1}
camera: {width: 160, height: 120, hfov_deg: 45}
robot: {start: [-8, 0, 0], max_speed: 0.5, max_turn_rate_deg: 45}
goal: {x: 6, y: 0, radius: 1}
drive: {frames: 60, dt: 0.25, speed: 0.5, route: [[-8, 0], [-7, 3], [-6, 6], [-2, 6], [2, 6], [4, 3], [6, 0]]}
)";

TEST(Drive, StraightIntoAWallCollidesAndFails) {
  DriveOptions o;
  o.scenario = WriteScenario("wall_ahead", kWallAhead);
  o.frame_rate = 4;
  auto straight = MakeController("straight", {}, nullptr);
  ASSERT_TRUE(straight);
  DriveReport r;
  std::string error;
  ASSERT_TRUE(RunDrive(o, straight.get(), &r, &error)) << error;
  EXPECT_GT(r.collisions, 0);
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.reached_goal);
  EXPECT_LE(r.min_clearance, 0.05);
  // Blocked at the wall: the robot's front is at the wall, 4 m minus the footprint from the start.
  EXPECT_LT(r.path.back().pose.x, -4.0);
  EXPECT_GT(r.path.back().pose.x, -5.0);
  EXPECT_NEAR(r.duration, 15.0, 1e-9);
  EXPECT_LT(r.heading_change_deg, 1.0);
}

TEST(Drive, RouteFollowingGoesAroundTheWallToTheGoalAndWritesItsOutputs) {
  const fs::path out = fs::temp_directory_path() / "terrafis_drive_test" / "route_out";
  fs::remove_all(out);
  DriveOptions o;
  o.scenario = WriteScenario("wall_ahead", kWallAhead);
  o.frame_rate = 4;
  o.time_limit = 80;
  o.out_dir = out.string();
  int progress_calls = 0;
  o.progress = [&](int step, int steps, const DriveSample&) {
    ++progress_calls;
    EXPECT_LE(step, steps);
  };
  auto route = MakeController("route", {{"speed", "0.5"}}, nullptr);
  ASSERT_TRUE(route);
  DriveReport r;
  std::string error;
  ASSERT_TRUE(RunDrive(o, route.get(), &r, &error)) << error;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_TRUE(r.reached_goal);
  EXPECT_TRUE(r.success);
  EXPECT_GT(r.min_clearance, 0.3);
  EXPECT_LE(std::hypot(r.path.back().pose.x - 6, r.path.back().pose.y), 1.0);
  // Route length ≈ 6.3 + 8 + 7.2 m; the run ends on entering the goal's 1 m circle.
  EXPECT_GT(r.distance, 18.0);
  EXPECT_LT(r.distance, 23.0);
  EXPECT_EQ(progress_calls + 1, static_cast<int>(r.path.size()));
  ASSERT_TRUE(fs::exists(out / "top_view.png"));
  ASSERT_TRUE(fs::exists(out / "path.csv"));
  std::ifstream report_file(out / "report.json");
  const auto j = nlohmann::json::parse(report_file);
  EXPECT_EQ(j["controller"], "route");
  EXPECT_EQ(j["collisions"], 0);
  EXPECT_EQ(j["success"], true);
  std::ifstream csv(out / "path.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "time,x,y,yaw_deg,odom_x,odom_y,odom_yaw_deg,speed,turn_rate_deg,clearance,collided");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, static_cast<int>(r.path.size()));
  for (const auto& entry : fs::directory_iterator(out))
    EXPECT_EQ(entry.path().extension().string().find("tmp"), std::string::npos) << entry.path();
}

TEST(Drive, RefusesUnknownControllersAndBadOptions) {
  std::string error;
  EXPECT_FALSE(MakeController("teleport", {}, &error));
  EXPECT_EQ(
      error, "unknown controller 'teleport' (known: " + [] {
        std::string s;
        for (const auto& n : ControllerNames()) s += (s.empty() ? "" : ", ") + n;
        return s;
      }() + ")");
  EXPECT_FALSE(MakeController("straight", {{"speed", "fast"}}, &error));
  EXPECT_EQ(error, "option 'speed': not a number: 'fast'");
  EXPECT_FALSE(MakeController("straight", {{"sped", "1"}}, &error));
  EXPECT_EQ(error, "controller 'straight' has no option 'sped'");
  DriveOptions o;
  o.scenario = "grassland_sparse";
  o.frame_rate = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "frame_rate must be in (0, 100] Hz");
  auto straight = MakeController("straight", {}, nullptr);
  DriveReport r;
  o.frame_rate = 10;
  o.scenario = "/nonexistent/scenario.yaml";
  EXPECT_FALSE(RunDrive(o, straight.get(), &r, &error));
  EXPECT_NE(error.find("/nonexistent/scenario.yaml"), std::string::npos) << error;
}

}  // namespace
}  // namespace terrafis::terrain
