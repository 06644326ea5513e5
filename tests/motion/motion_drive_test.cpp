// The motion navigator in closed loop (`terrafis sim drive --controller motion`): on a few seeded
// worlds of the shipped grassland scenarios it drives without collision where the straight
// baseline collides; the full sweep is tools/motion_sweep.sh (ctest -L report).
#include <gtest/gtest.h>

#include <algorithm>

#include "terrafis/terrain/drive.h"
#include "terrafis/terrain/motion_navigator.h"

namespace terrafis::terrain {
namespace {

DriveReport Drive(const std::string& scenario, std::uint64_t seed, const std::string& controller,
                  const ControllerOptions& options, double seconds) {
  DriveOptions o;
  o.scenario = scenario;
  o.seed = seed;
  o.time_limit = seconds;
  std::string error;
  auto c = MakeController(controller, options, &error);
  EXPECT_NE(c, nullptr) << error;
  DriveReport report;
  if (c) {
    EXPECT_TRUE(RunDrive(o, c.get(), &report, &error)) << error;
  }
  return report;
}

TEST(MotionDrive, ControllerIsInTheTable) {
  const std::vector<std::string> names = ControllerNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "motion"), names.end());
  std::string error;
  EXPECT_EQ(MakeController("motion", {{"forward_speed", "fast"}}, &error), nullptr);
  EXPECT_EQ(error, "motion option forward_speed: 'fast' is not a finite number");
}

struct Case {
  const char* scenario;
  std::uint64_t seed;
};

class MotionDriveSeeds : public ::testing::TestWithParam<Case> {};

TEST_P(MotionDriveSeeds, AvoidsWhatTheStraightBaselineHits) {
  const Case c = GetParam();
  // Long enough for the baseline to reach its first obstacle (28 s on dense seed 1) and for the
  // navigator to drive past it; short enough for the normal suite (two drives of 350 frames).
  const double seconds = 35;
  const DriveReport straight = Drive(c.scenario, c.seed, "straight", {{"speed", "0.3"}}, seconds);
  const DriveReport motion = Drive(c.scenario, c.seed, "motion", {}, seconds);
  EXPECT_GT(straight.collisions, 0) << straight.BriefReport();
  EXPECT_EQ(motion.collisions, 0) << motion.BriefReport();
  EXPECT_GT(motion.distance, 0.8 * 0.3 * seconds) << motion.BriefReport();  // it kept driving
  EXPECT_GT(motion.controller_statistics.at("decisions"), 0);
}

INSTANTIATE_TEST_SUITE_P(Grassland, MotionDriveSeeds,
                         ::testing::Values(Case{"grassland_dense", 1}));

}  // namespace
}  // namespace terrafis::terrain
