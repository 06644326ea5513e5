// Scene-level tests of the simulator: the per-frame triangle budget of every shipped scenario,
// sun shadows, several camera rigs, one renderer reused across worlds, and where the shipped
// scenarios are looked up.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "terrafis/sim/simulator.h"

namespace terrafis::terrain {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Scenario FromYaml(const std::string& text) {
  Scenario s;
  std::string error;
  EXPECT_TRUE(ParseScenario(text, "test.yaml", &s, &error)) << error;
  return s;
}

// Issue 6's budget: a typical scene has at most 50 k triangles per frame. Checked for every
// shipped scenario at every frame of its scripted drive (route or fixed command), for every rig.
TEST(SimScene, EveryShippedScenarioDrawsAtMost50kTrianglesPerFrame) {
  std::unique_ptr<Renderer> renderer;
  int scenarios = 0;
  for (const auto& entry : std::filesystem::directory_iterator(ShippedScenarioDir())) {
    if (entry.path().extension() != ".yaml") continue;
    ++scenarios;
    Scenario s;
    std::string error;
    ASSERT_TRUE(LoadScenario(entry.path().string(), &s, &error)) << error;
    std::string why;
    if (!renderer) renderer = CreateOsMesaRenderer(&why);
    ASSERT_TRUE(renderer) << why;
    SimulatorOptions o;
    auto sim = Simulator::CreateWithRenderer(s, s.seed, o, std::move(renderer), &error);
    ASSERT_TRUE(sim) << error;
    std::size_t next = 0, worst = 0;
    for (int f = 0; f < s.drive.frames; ++f) {
      for (int r = 0; r < sim->rig_count(); ++r)
        for (int c = 0; c < (sim->rig(r).IsStereo() ? 2 : 1); ++c) {
          RenderView v = sim->ViewForRig(r, c);
          worst = std::max(worst, sim->TrianglesDrawnFor(v));
        }
      DriveCommand cmd{s.drive.speed, s.drive.turn_rate_deg * kDeg};
      if (!s.drive.route.empty())
        cmd = FollowRoute(sim->robot().pose(), s.drive.route, s.drive.speed,
                          s.robot.max_turn_rate_deg * kDeg, &next);
      sim->Step(cmd, s.drive.dt);
    }
    EXPECT_LE(worst, 50000u) << entry.path().filename() << " draws up to " << worst
                             << " triangles per frame";
    // The renderer draws what the budget counts.
    Frame frame;
    ASSERT_TRUE(sim->Render(&frame, &error)) << error;
    EXPECT_EQ(frame.views[0].triangles_drawn, sim->drawn_triangle_count()) << entry.path();
    renderer = sim->ReleaseRenderer();
  }
  EXPECT_GE(scenarios, 6);
}

// A tall box on flat ground with the sun low in the east: the ground just west of it is in shadow
// (darker than with shadows off); ground far from it is not affected.
TEST(SimScene, BoxCastsAShadowAwayFromTheSun) {
  auto make = [](bool shadows) {
    return FromYaml(
        "terrain: {size: [30, 30], resolution: 0.5, hill_amplitude: 0, material: sand, "
        "patch_fraction: 0}\n"
        "obstacles:\n  - {type: box, x: 6, y: 0, size_x: 1, size_y: 1.5, height: 2}\n"
        "rocks: {density: 0}\n"
        "lighting: {sun_elevation_deg: 40, sun_azimuth_deg: 0, haze: 0, shadows: " +
        std::string(shadows ? "true" : "false") +
        "}\n"
        "robot: {start: [0, 0, 0]}\n"
        "camera: {mount_height: 1.5, tilt_deg: 25}\n");
  };
  Frame lit, dark;
  std::string error;
  {
    auto sim = Simulator::Create(make(false), 1, SimulatorOptions(), &error);
    ASSERT_TRUE(sim) << error;
    ASSERT_TRUE(sim->Render(&lit, &error)) << error;
  }
  auto sim = Simulator::Create(make(true), 1, SimulatorOptions(), &error);
  ASSERT_TRUE(sim) << error;
  ASSERT_TRUE(sim->Render(&dark, &error)) << error;
  // Ground points: in the shadow = 0.2..1.5 m west of the box's west face (the sun is east at 40°,
  // a 2 m box shades 2.4 m of ground), |y| < 0.5; outside = beside the shadow (|y| > 0.75 is lit).
  const PinholeCamera& cam = sim->rig().camera;
  const Eigen::Isometry3d cw = dark.truth.world_from_camera[0].inverse();
  auto mean_gray = [&](const Frame& f, double x0, double x1, double y0, double y1) {
    double sum = 0;
    int n = 0;
    for (double x = x0; x <= x1; x += 0.05)
      for (double y = y0; y <= y1; y += 0.05) {
        Eigen::Vector2d px;
        if (!cam.Project(cw * Eigen::Vector3d(x, y, sim->world().GroundHeight(x, y)), &px))
          continue;
        const int u = static_cast<int>(std::lround(px.x())),
                  v = static_cast<int>(std::lround(px.y()));
        if (u < 0 || v < 0 || u >= cam.width || v >= cam.height) continue;
        if (LabelImage::ClassOf(f.views[0].labels.At(u, v)) != PixelClass::kGround) continue;
        const std::uint8_t* p = f.views[0].color.Row(v) + 3 * u;
        sum += (p[0] + p[1] + p[2]) / 3.0;
        ++n;
      }
    EXPECT_GT(n, 50);
    return n ? sum / n : 0.0;
  };
  const double shade_lit = mean_gray(lit, 4.0, 5.3, -0.5, 0.5);
  const double shade_dark = mean_gray(dark, 4.0, 5.3, -0.5, 0.5);
  const double side_lit = mean_gray(lit, 4.5, 5.3, -1.8, -1.2);
  const double side_dark = mean_gray(dark, 4.5, 5.3, -1.8, -1.2);
  EXPECT_LT(shade_dark, 0.75 * shade_lit) << shade_dark << " vs " << shade_lit;
  EXPECT_NEAR(side_dark, side_lit, 0.03 * side_lit);
}

// Three stereo rigs, left / front / right (Howard et al. 2001): each is turned by its yaw, has its
// own calibration, and sees its own sector (a box on the left shows in the left rig only).
TEST(SimScene, ThreeRigsLookIntoTheirSectors) {
  const Scenario s = FromYaml(
      "terrain: {size: [30, 30], resolution: 0.5, hill_amplitude: 0}\n"
      "obstacles:\n  - {type: box, x: 3, y: 4, size_x: 1, size_y: 1, height: 1}\n"
      "rocks: {density: 0}\n"
      "robot: {start: [0, 0, 0]}\n"
      "camera: {baseline: 0.2, rigs: [{name: front, yaw_deg: 0}, {name: left, yaw_deg: 50}, "
      "{name: right, yaw_deg: -50}]}\n");
  std::string error;
  auto sim = Simulator::Create(s, 1, SimulatorOptions(), &error);
  ASSERT_TRUE(sim) << error;
  ASSERT_EQ(sim->rig_count(), 3);
  EXPECT_EQ(sim->rig().name, "front");
  EXPECT_EQ(sim->rig(1).name, "left");
  std::vector<Frame> frames;
  ASSERT_TRUE(sim->RenderRigs(&frames, &error)) << error;
  ASSERT_EQ(frames.size(), 3u);
  const std::uint32_t box = LabelImage::Encode(PixelClass::kObstacle, 0);
  int box_pixels[3] = {0, 0, 0};
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(frames[r].truth.rig, r);
    EXPECT_FALSE(frames[r].views[1].color.Empty());
    for (std::uint32_t l : frames[r].views[0].labels.labels) box_pixels[r] += l == box;
    // The optical axis points along the rig's yaw (the robot faces +x).
    const Eigen::Vector3d axis = frames[r].truth.world_from_camera[0].linear().col(2);
    EXPECT_NEAR(std::atan2(axis.y(), axis.x()) / kDeg, sim->rig(r).yaw_deg, 1e-9);
    // The baseline is perpendicular to the rig's axis.
    const Eigen::Vector3d b = frames[r].truth.world_from_camera[1].translation() -
                              frames[r].truth.world_from_camera[0].translation();
    EXPECT_NEAR(b.norm(), 0.2, 1e-9);
    EXPECT_NEAR(b.dot(axis), 0.0, 1e-9);
  }
  EXPECT_EQ(box_pixels[0], 0);
  EXPECT_GT(box_pixels[1], 500);
  EXPECT_EQ(box_pixels[2], 0);
  // The single-rig API renders rig 0 exactly as RenderRigs does.
  auto single = Simulator::Create(s, 1, SimulatorOptions(), &error);
  ASSERT_TRUE(single) << error;
  Frame f;
  ASSERT_TRUE(single->Render(&f, &error)) << error;
  EXPECT_TRUE(f.views[0].color.pixels == frames[0].views[0].color.pixels);
  EXPECT_EQ(FrameTruthJson(f.truth), FrameTruthJson(frames[0].truth));
  // Calibrations: the left rig's mounting is turned by 50°.
  const std::string path =
      (std::filesystem::temp_directory_path() / "terrafis_rig_left_calib.yaml").string();
  ASSERT_TRUE(sim->rig(1).WriteCalibration(path, &error)) << error;
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("rig_name: left"), std::string::npos) << text;
  EXPECT_NE(text.find("rig_yaw_deg: 50."), std::string::npos) << text;
  std::filesystem::remove(path);
}

// One renderer serves several worlds in turn and gives the same frames as a fresh one.
TEST(SimScene, ReusedRendererGivesTheSameFramesAsAFreshOne) {
  Scenario s;
  std::string error;
  ASSERT_TRUE(LoadScenario(ResolveScenarioPath("slanted_ramp"), &s, &error)) << error;
  Frame reused, fresh;
  {
    auto a = Simulator::Create(s, 11, SimulatorOptions(), &error);
    ASSERT_TRUE(a) << error;
    Frame ignored;
    ASSERT_TRUE(a->Render(&ignored, &error)) << error;
    auto b = Simulator::CreateWithRenderer(s, 12, SimulatorOptions(), a->ReleaseRenderer(), &error);
    ASSERT_TRUE(b) << error;
    ASSERT_TRUE(b->Render(&reused, &error)) << error;
    // A simulator whose renderer was given away says so instead of crashing.
    EXPECT_FALSE(a->Render(&ignored, &error));
    EXPECT_EQ(error, "the simulator's renderer was released");
  }
  auto c = Simulator::Create(s, 12, SimulatorOptions(), &error);
  ASSERT_TRUE(c) << error;
  ASSERT_TRUE(c->Render(&fresh, &error)) << error;
  EXPECT_TRUE(reused.views[0].color.pixels == fresh.views[0].color.pixels);
  EXPECT_TRUE(reused.views[1].color.pixels == fresh.views[1].color.pixels);
  EXPECT_TRUE(reused.views[0].depth.depth == fresh.views[0].depth.depth);
  EXPECT_EQ(FrameTruthJson(reused.truth), FrameTruthJson(fresh.truth));
}

// $TERRAFIS_SCENARIO_DIR overrides where shipped scenarios are found; without it a build-tree
// binary uses the source tree's terrain/sim/scenarios (the installed lookup is tested by the
// consumer test, from an installed binary).
TEST(SimScene, ScenarioDirectoryOverride) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "terrafis_scenario_override_test";
  fs::create_directories(dir);
  std::ofstream(dir / "mars_yard.yaml") << "name: overridden\n";
  ASSERT_EQ(setenv("TERRAFIS_SCENARIO_DIR", dir.c_str(), 1), 0);
  EXPECT_EQ(ShippedScenarioDir(), dir.string());
  EXPECT_EQ(ResolveScenarioPath("mars_yard"), (dir / "mars_yard.yaml").string());
  unsetenv("TERRAFIS_SCENARIO_DIR");
  EXPECT_EQ(fs::weakly_canonical(ShippedScenarioDir()),
            fs::weakly_canonical(fs::path(TERRAFIS_SOURCE_DIR) / "terrain" / "sim" / "scenarios"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace terrafis::terrain
