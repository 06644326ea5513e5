// World, robot and label-formula tests of the simulator (no rendering).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "terrafis/sim/labelset.h"
#include "terrafis/sim/robot.h"
#include "terrafis/sim/world.h"
#include "terrafis/terrain/camera.h"

namespace terrafis::terrain {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Scenario FromYaml(const std::string& text) {
  Scenario s;
  std::string error;
  EXPECT_TRUE(ParseScenario(text, "test.yaml", &s, &error)) << error;
  return s;
}

World MakeWorld(const Scenario& s, std::uint64_t seed = 1) {
  World w;
  std::string error;
  EXPECT_TRUE(World::Build(s, seed, &w, &error)) << error;
  return w;
}

const char* kFlat = "terrain: {size: [40, 40], resolution: 0.5, hill_amplitude: 0}\n";

TEST(SimScenario, UnknownKeyIsReportedWithPosition) {
  Scenario s;
  std::string error;
  EXPECT_FALSE(ParseScenario("seed: 3\nterrain:\n  sise: [10, 10]\n", "bad.yaml", &s, &error));
  EXPECT_EQ(error, "bad.yaml:3:3: error: unknown key 'sise' in terrain\n  sise: [10, 10]\n  ^");
}

TEST(SimScenario, WrongTypeAndInvalidValues) {
  Scenario s;
  std::string error;
  EXPECT_FALSE(ParseScenario("rocks: {density: lots}\n", "bad.yaml", &s, &error));
  EXPECT_EQ(error,
            "bad.yaml:1:18: error: 'rocks.density' has the wrong type\nrocks: {density: lots}\n    "
            "             ^");
  EXPECT_FALSE(ParseScenario("camera: {hfov_deg: 200}\n", "bad.yaml", &s, &error));
  EXPECT_EQ(error, "bad.yaml: error: camera.hfov_deg must be in (1, 170)");
}

TEST(SimScenario, ShippedScenariosLoadAndBuild) {
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(ShippedScenarioDir())) {
    if (entry.path().extension() != ".yaml") continue;
    Scenario s;
    std::string error;
    ASSERT_TRUE(LoadScenario(entry.path().string(), &s, &error)) << error;
    World w;
    ASSERT_TRUE(World::Build(s, s.seed, &w, &error)) << entry.path() << ": " << error;
    // The robot must not start inside an obstacle.
    EXPECT_FALSE(
        w.Collides(s.robot.start_x, s.robot.start_y, 0.4, s.robot.ground_clearance, nullptr))
        << entry.path();
    ++n;
  }
  EXPECT_GE(n, 6);
}

TEST(SimWorld, GroundHeightFollowsSlopeAndMeshTriangles) {
  const Scenario s = FromYaml(
      "terrain: {size: [40, 40], resolution: 0.5, hill_amplitude: 0, slope_deg: 10, "
      "slope_azimuth_deg: 0}\n");
  const World w = MakeWorld(s);
  // A plane: heights are exact at any point, and the normal tilts by the slope.
  EXPECT_NEAR(w.GroundHeight(3.3, -2.1), 3.3 * std::tan(10 * kDeg), 1e-9);
  EXPECT_NEAR(std::acos(w.GroundNormal(1.2, 4.4).z()) / kDeg, 10.0, 1e-9);
  // Bumpy terrain: the height at a grid sample is the sample, midway along the diagonal the mean.
  const World b =
      MakeWorld(FromYaml("terrain: {size: [20, 20], resolution: 0.5, bump_amplitude: 0.1}\n"));
  const double x = b.grid_x0() + 10 * b.resolution(), y = b.grid_y0() + 7 * b.resolution();
  EXPECT_DOUBLE_EQ(b.GroundHeight(x, y), b.GridHeight(10, 7));
  EXPECT_NEAR(b.GroundHeight(x + 0.25, y + 0.25), 0.5 * (b.GridHeight(10, 7) + b.GridHeight(11, 8)),
              1e-12);
}

TEST(SimWorld, RockSizesFollowThePowerLaw) {
  const Scenario s =
      FromYaml(std::string(kFlat) +
               "rocks: {density: 2, min_diameter: 0.05, max_diameter: 0.5, exponent: 2.5}\n");
  const World w = MakeWorld(s, 11);
  // Count = density × region area (the region keeps 0.5 m from the edges) minus the start's
  // clearing.
  const double area = 39.0 * 39.0;
  EXPECT_NEAR(static_cast<double>(w.rocks().size()), 2 * area, 0.01 * 2 * area);
  std::vector<double> d;
  for (const Rock& r : w.rocks()) {
    ASSERT_GE(r.diameter, 0.05);
    ASSERT_LE(r.diameter, 0.5);
    d.push_back(r.diameter);
  }
  std::sort(d.begin(), d.end());
  // Median of p(D) ∝ D^-2.5 on [a, b] by hand: a^-1.5 − F (a^-1.5 − b^-1.5) with F = 0.5, to the
  // power -1/1.5.
  const double a = std::pow(0.05, -1.5), b = std::pow(0.5, -1.5);
  const double median = std::pow(a - 0.5 * (a - b), -1 / 1.5);
  EXPECT_NEAR(d[d.size() / 2], median, 0.004);
}

TEST(SimWorld, SameSeedSameWorld) {
  Scenario s;
  std::string error;
  ASSERT_TRUE(LoadScenario(ResolveScenarioPath("grassland_dense"), &s, &error)) << error;
  const World a = MakeWorld(s, 5), b = MakeWorld(s, 5), c = MakeWorld(s, 6);
  ASSERT_EQ(a.rocks().size(), b.rocks().size());
  ASSERT_EQ(a.obstacles().size(), b.obstacles().size());
  for (std::size_t k = 0; k < a.obstacles().size(); ++k)
    EXPECT_EQ(a.obstacles()[k].center, b.obstacles()[k].center);
  for (std::size_t k = 0; k < a.rocks().size(); ++k)
    EXPECT_EQ(a.rocks()[k].position, b.rocks()[k].position);
  EXPECT_NE(a.obstacles()[0].center, c.obstacles()[0].center);
}

RobotSpec Quiet(RobotSpec r) {
  r.odometry_noise = 0;
  r.imu_attitude_noise_deg = r.imu_rate_noise_deg = r.imu_rate_bias_deg = 0;
  return r;
}

TEST(SimRobot, StraightTurnAndArcKinematics) {
  const Scenario s = FromYaml(std::string(kFlat) +
                              "robot: {start: [0, 0, 0], max_speed: 0.5, max_turn_rate_deg: 45}\n");
  const World w = MakeWorld(s);
  Robot r(Quiet(s.robot), &w, 1);
  for (int k = 0; k < 20; ++k) r.Step({0.4, 0}, 0.1);
  EXPECT_NEAR(r.pose().x, 0.8, 1e-9);
  EXPECT_NEAR(r.pose().y, 0.0, 1e-12);
  EXPECT_NEAR(r.distance_travelled(), 0.8, 1e-9);
  // Turning in place.
  r.Reset(0, 0, 0);
  r.Step({0, 30 * kDeg}, 1.0);
  EXPECT_NEAR(r.pose().yaw / kDeg, 30, 1e-9);
  EXPECT_NEAR(r.pose().x, 0, 1e-12);
  EXPECT_NEAR(r.imu().yaw_rate / kDeg, 30, 1e-9);
  // An arc of radius v/w: x = R sin(wt), y = R (1 − cos(wt)).
  r.Reset(0, 0, 0);
  const double v = 0.3, om = 20 * kDeg, t = 3.0;
  r.Step({v, om}, t);
  const double R = v / om;
  EXPECT_NEAR(r.pose().x, R * std::sin(om * t), 1e-9);
  EXPECT_NEAR(r.pose().y, R * (1 - std::cos(om * t)), 1e-9);
  EXPECT_NEAR(r.odometry().x, r.pose().x, 1e-12);  // noiseless odometry is exact
}

TEST(SimRobot, SpeedTurnRateAndWheelLimits) {
  const Scenario s = FromYaml(std::string(kFlat) +
                              "robot: {max_speed: 0.5, max_turn_rate_deg: 45, wheel_base: 0.5}\n");
  const World w = MakeWorld(s);
  Robot r(Quiet(s.robot), &w, 1);
  r.Step({2.0, 0}, 0.1);
  EXPECT_DOUBLE_EQ(r.applied().speed, 0.5);
  r.Step({0, 3.0}, 0.1);
  EXPECT_NEAR(r.applied().turn_rate, 45 * kDeg, 1e-12);
  // Full speed while turning: the outer wheel would need 0.5 + 0.25·ω m/s; both wheels slow in
  // proportion, so the curvature ω/v is kept and the outer wheel runs at exactly 0.5 m/s.
  r.Step({0.5, 45 * kDeg}, 0.1);
  const double scale = 0.5 / (0.5 + 0.25 * 45 * kDeg);
  EXPECT_NEAR(r.applied().speed, 0.5 * scale, 1e-12);
  EXPECT_NEAR(r.applied().turn_rate, 45 * kDeg * scale, 1e-12);
  EXPECT_NEAR(r.applied().speed + 0.25 * r.applied().turn_rate, 0.5, 1e-12);
}

TEST(SimRobot, AttitudeFollowsTheSlope) {
  const Scenario s = FromYaml(
      "terrain: {size: [40, 40], resolution: 0.5, hill_amplitude: 0, slope_deg: 12, "
      "slope_azimuth_deg: 0}\n");
  const World w = MakeWorld(s);
  const Pose up = Robot::Settle(w, s.robot, 0, 0, 0);  // facing uphill
  EXPECT_NEAR(up.pitch / kDeg, 12, 1e-6);
  EXPECT_NEAR(up.roll / kDeg, 0, 1e-9);
  const Pose across = Robot::Settle(w, s.robot, 0, 0, 90 * kDeg);  // uphill on the right side
  EXPECT_NEAR(across.pitch / kDeg, 0, 1e-6);
  EXPECT_NEAR(across.roll / kDeg, -std::atan(std::tan(12 * kDeg)) / kDeg, 1e-6);
  // Body z axis tilted by the slope; the camera's optical axis is pitched up with the body.
  const Eigen::Vector3d z = up.WorldFromBody().linear() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(std::acos(z.z()) / kDeg, 12, 1e-6);
  EXPECT_GT((up.WorldFromBody().linear() * Eigen::Vector3d::UnitX()).z(), 0);
}

TEST(SimRobot, OdometryNoiseAccumulates) {
  const Scenario s =
      FromYaml(std::string(kFlat) + "robot: {start: [-15, 0, 0], odometry_noise: 0.05}\n");
  const World w = MakeWorld(s);
  Robot r(s.robot, &w, 4);
  for (int k = 0; k < 100; ++k) r.Step({0.3, 0.05}, 0.2);
  const double err = std::hypot(r.odometry().x - r.pose().x, r.odometry().y - r.pose().y);
  EXPECT_GT(err, 1e-4);
  EXPECT_LT(err, 1.0);
}

TEST(SimRobot, CollisionStopsAtWall) {
  const Scenario s =
      FromYaml(std::string(kFlat) +
               "obstacles: [{type: wall, x: 3, y: -5, x2: 3, y2: 5, thickness: 0.2, height: 1}]\n"
               "robot: {start: [0, 0, 0], length: 0.6, width: 0.5}\n");
  const World w = MakeWorld(s);
  Robot r(Quiet(s.robot), &w, 1);
  bool hit = false;
  std::string what;
  for (int k = 0; k < 100 && !hit; ++k) {
    const StepResult res = r.Step({0.5, 0}, 0.1);
    hit = res.collided;
    what = res.collided_with;
  }
  ASSERT_TRUE(hit);
  EXPECT_EQ(what, "obstacle 0");
  const double stop = 3 - 0.1 - r.FootprintRadius();
  EXPECT_LE(r.pose().x, stop);
  EXPECT_GT(r.pose().x, stop - 0.5 * 0.02 - 1e-9);  // within one 20 ms sub-step at 0.5 m/s
  EXPECT_EQ(r.collisions(), 1);
  EXPECT_LT(w.ClearanceTo(r.pose().x, r.pose().y) - r.FootprintRadius(), 0.011);
}

TEST(SimRobot, TallRocksBlockLowRocksTiltTheBody) {
  const Scenario s = FromYaml(std::string(kFlat) +
                              "rocks: {fixed: [{x: 2, y: 0.2, diameter: 0.4, height: 0.1}, {x: 5, "
                              "y: 0, diameter: 0.4, height: 0.3}]}\n"
                              "robot: {start: [0, 0, 0], ground_clearance: 0.15}\n");
  const World w = MakeWorld(s);
  Robot r(Quiet(s.robot), &w, 1);
  double max_roll = 0, max_pitch = 0;
  bool hit = false;
  std::string what;
  for (int k = 0; k < 600 && !hit; ++k) {
    const StepResult res = r.Step({0.3, 0}, 0.05);
    max_roll = std::max(max_roll, std::abs(r.pose().roll));
    max_pitch = std::max(max_pitch, std::abs(r.pose().pitch));
    hit = res.collided;
    what = res.collided_with;
  }
  ASSERT_TRUE(hit);
  EXPECT_EQ(what, "rock 1");
  EXPECT_GT(r.pose().x, 3.0);  // drove over the low rock
  // The left wheels climbed the low rock: the body rolled (left side up) and pitched.
  EXPECT_GT(max_roll, 2 * kDeg);
  EXPECT_GT(max_pitch, 1 * kDeg);
}

TEST(SimCamera, PixelRayInvertsProjection) {
  PinholeCamera c = PinholeCamera::FromHorizontalFov(640, 480, 60);
  // 45° horizontal FOV as in Ravari et al.: f = 320 / tan(22.5°).
  EXPECT_NEAR(PinholeCamera::FromHorizontalFov(640, 480, 45).fx, 320 / std::tan(22.5 * kDeg), 1e-9);
  EXPECT_NEAR(c.HorizontalFovDeg(), 60, 1e-9);
  c.k1 = -0.25;
  c.k2 = 0.08;
  c.p1 = 0.001;
  c.p2 = -0.0005;
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(1.5, -1.0, 4), Eigen::Vector3d(-2, 1.2, 5)}) {
    Eigen::Vector2d px;
    ASSERT_TRUE(c.Project(p, &px));
    const Eigen::Vector3d back = c.PixelRay(px.x(), px.y()) * p.z();
    EXPECT_NEAR((back - p).norm(), 0.0, 1e-6) << p.transpose();
  }
}

TEST(SimLabels, FormulaByHand) {
  LabelLimits lim;  // max slope 25°, clearance 0.15 m, width 0.5 m
  lim.small_rock_reference = 2.0;
  lim.large_rock_reference = 0.3;
  TerrainFacts f;
  f.slope_deg = 5;
  f.separation_m = 8;
  EXPECT_DOUBLE_EQ(TraversabilityLabel(f, lim), 10.0);
  f.slope_deg = 25;
  EXPECT_DOUBLE_EQ(TraversabilityLabel(f, lim), 0.0);
  f.slope_deg = 18.75;  // halfway between S/2 and S → h = 0.5
  EXPECT_DOUBLE_EQ(TraversabilityLabel(f, lim), 5.0);
  f.slope_deg = 0;
  f.small_rocks_per_m2 = 0.8;  // r = 0.35 · 0.4 = 0.14 → 8.6
  EXPECT_DOUBLE_EQ(TraversabilityLabel(f, lim), 8.6);
  f.large_rocks_per_m2 = 0.3;
  f.separation_m = 0.4;  // close hazards: g = 1 → r = 0.14 + 0.65 = 0.79 → 2.1
  EXPECT_DOUBLE_EQ(TraversabilityLabel(f, lim), 2.1);
  f.separation_m = 1.0;  // g = 1 − 0.5/2 = 0.75 → r = 0.14 + 0.4875 = 0.6275 → 3.725 → 3.7
  EXPECT_DOUBLE_EQ(TraversabilityLabel(f, lim), 3.7);
  f.large_rocks_per_m2 = 3.0;  // saturates at the reference
  EXPECT_DOUBLE_EQ(TraversabilityLabel(f, lim), 3.7);
}

}  // namespace
}  // namespace terrafis::terrain
