// The motion navigator in closed loop (`terrafis sim drive --controller motion`): on a few seeded
// worlds of the shipped grassland scenarios it drives without collision where the straight
// baseline collides; the full sweep is tools/motion_sweep.sh (ctest -L report).
#include <gtest/gtest.h>

#include <algorithm>

#include "terrafis/sim/drive.h"
#include "terrafis/terrain/motion_navigator.h"

namespace terrafis::terrain {
namespace {

// Every drive ends at its first collision, as in tools/motion_sweep.sh. The blind baseline needs
// no pictures, so it renders one frame per second (its motion is stepped the same way).
DriveReport Drive(const std::string& scenario, std::uint64_t seed, const std::string& controller,
                  const ControllerOptions& options, double seconds) {
  DriveOptions o;
  o.scenario = scenario;
  o.seed = seed;
  o.time_limit = seconds;
  o.stop_on_collision = true;
  if (controller == "straight") o.frame_rate = 1;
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

// A regression guard on worlds where the baseline meets the drum on the way and the navigator as
// shipped (the default options, README "motion") passes; how often that holds over 20 worlds is the
// sweep's figure. Dense seed 1 is one the navigator hit before the feature deficit: a smooth drum
// left of the way that gave its column no features.
TEST_P(MotionDriveSeeds, AvoidsWhatTheStraightBaselineHits) {
  const Case c = GetParam();
  // The sweep's drive length: the drum on the way stands 5-8 m ahead (9 m at 0.3 m/s).
  const double seconds = 30;
  const DriveReport straight = Drive(c.scenario, c.seed, "straight", {{"speed", "0.3"}}, seconds);
  const DriveReport motion = Drive(c.scenario, c.seed, "motion", {}, seconds);
  EXPECT_GT(straight.collisions, 0) << straight.BriefReport();
  EXPECT_EQ(motion.collisions, 0) << motion.BriefReport();
  EXPECT_GT(motion.distance, 0.8 * 0.3 * seconds) << motion.BriefReport();  // it kept driving
  EXPECT_GT(motion.controller_statistics.at("decisions"), 0);
}

INSTANTIATE_TEST_SUITE_P(Grassland, MotionDriveSeeds,
                         ::testing::Values(Case{"grassland_sparse", 1}, Case{"grassland_dense", 1},
                                           Case{"grassland_dense", 2}));

}  // namespace
}  // namespace terrafis::terrain
