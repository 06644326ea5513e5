// The motion navigator (Ravari et al. 2009): the two rule files against hand computation, and the
// navigator on rendered frames of a robot driving at an obstacle, which it must steer away from.
#include "terrafis/terrain/motion_navigator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"
#include "terrafis/sim/simulator.h"

namespace terrafis::terrain {
namespace {

const std::string kRules = std::string(TERRAFIS_SOURCE_DIR) + "/rules/";

struct Fis {
  fis::Program program;
  double Eval(double a, double b) {
    fis::Scratch scratch(program);
    double in[2] = {a, b};
    double out = std::numeric_limits<double>::quiet_NaN();
    fis::Evaluate(program, in, &out, scratch);
    return out;
  }
};

Fis Load(const std::string& name) {
  fis::RulesFile file = fis::ReadRulesFile(kRules + name);
  EXPECT_TRUE(file.ok()) << fis::FormatAll(file.diagnostics());
  fis::CompileResult compiled = fis::Compile(file.model());
  EXPECT_TRUE(compiled.ok);
  return {compiled.program};
}

// Where one term of each input is full, one rule fires at degree 1 and the mean of maxima is the
// peak (or the middle of the plateau) of its output term.
TEST(MotionRules, ScoringCornersOfTableI) {
  Fis scoring = Load("motion_scoring.rules");
  ASSERT_EQ(scoring.program.num_inputs(), 2u);
  EXPECT_EQ(scoring.program.inputs()[0].name, "dv");
  EXPECT_EQ(scoring.program.inputs()[1].name, "v_y");
  const double dv_max = scoring.program.inputs()[0].max;
  const double vy_max = scoring.program.inputs()[1].max;
  // Ground (moved down: clamped to flat) scores excellent at any speed.
  EXPECT_DOUBLE_EQ(scoring.Eval(-0.2, 0), 1.0);
  EXPECT_DOUBLE_EQ(scoring.Eval(-0.2, vy_max), 1.0);
  // A hill that is near scores zero; a far hill good (our completion of Table I).
  EXPECT_DOUBLE_EQ(scoring.Eval(dv_max, vy_max), 0.0);
  EXPECT_DOUBLE_EQ(scoring.Eval(dv_max, 0), 0.5);
}

TEST(MotionRules, SteeringTurnsTowardTheBetterSide) {
  Fis steering = Load("motion_steering.rules");
  EXPECT_EQ(steering.program.inputs()[0].name, "left_minus_middle");
  // PB, Z -> NB: the left column much better, turn left hard (-MAX_ROTATION).
  EXPECT_DOUBLE_EQ(steering.Eval(0.8, 0), -1.0);
  EXPECT_DOUBLE_EQ(steering.Eval(0, 0.8), 1.0);
  // PS, Z (both full at 0.1, 0) -> NS = -0.5.
  EXPECT_DOUBLE_EQ(steering.Eval(0.1, 0), -0.5);
  // The middle at least as good as both sides: straight on.
  // (Z's mean of maxima is 0 up to the rounding of the interval ends.)
  EXPECT_NEAR(steering.Eval(-0.5, -0.5), 0.0, 1e-12);
  EXPECT_NEAR(steering.Eval(0, 0), 0.0, 1e-12);
}

// The alternative completion of Table II: the paper's 7 rules as in motion_steering.rules, the
// open cells turning away from the worse side.
TEST(MotionRules, AvoidingSteeringTurnsAwayFromTheWorseSide) {
  Fis paper = Load("motion_steering.rules");
  Fis avoid = Load("motion_steering_avoid.rules");
  // NB/Z (left much worse, right as the middle): straight in the paper's completion, PS = +0.5
  // (right) here; its mirror image Z/NB -> NS = -0.5.
  EXPECT_NEAR(paper.Eval(-0.5, 0), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(avoid.Eval(-0.5, 0), 0.5);
  EXPECT_DOUBLE_EQ(avoid.Eval(0, -0.5), -0.5);
  // NS/Z (both full at -0.1, 0) -> PS.
  EXPECT_DOUBLE_EQ(avoid.Eval(-0.1, 0), 0.5);
  // Cells that are Table II's own give the same in both files: PB/Z -> NB, NS/PS -> PS,
  // PS/PS -> Z, NS/NS -> Z.
  for (const auto& [a, b] : std::vector<std::pair<double, double>>{
           {0.8, 0}, {-0.1, 0.1}, {0.1, 0.1}, {-0.1, -0.1}, {0, 0}})
    EXPECT_NEAR(avoid.Eval(a, b), paper.Eval(a, b), 1e-12) << a << ", " << b;
}

// A flat grass world with one tall obstacle ahead, to the right (side < 0) or left (side > 0).
// The ground is one material (no seeded sand patches), so that the left and right cases are
// mirror images up to the grass texture: with the obstacle in the middle column both side columns
// score better than the middle by about the same amount, Table II's PS/PS -> Z goes straight, and
// the turn comes only once one side is clearly better. With random patches that balance was
// tipped by the ground (patches left and right differ) rather than by the obstacle: with the tree
// 0.3 m left the navigator did not turn within 60 frames, and 0.2 m right it still does not.
std::unique_ptr<Simulator> ObstacleWorld(double side, const std::string& obstacle = "tree") {
  const std::string yaml =
      "name: motion_obstacle\nseed: 3\n"
      "terrain: {size: [30, 20], hill_amplitude: 0, bump_amplitude: 0, material: grass,\n"
      "          patch_fraction: 0}\n"
      "rocks: {density: 0}\n"
      "obstacles:\n"
      "  - {type: " +
      obstacle + ", x: 5, y: " + std::to_string(side) +
      ", radius: 0.4, height: " + (obstacle == "tree" ? "4" : "2") +
      "}\n"
      "camera: {width: 640, height: 480, hfov_deg: 45, mount_height: 0.6, tilt_deg: 8}\n"
      "robot: {start: [0, 0, 0]}\n";
  Scenario scenario;
  std::string error;
  EXPECT_TRUE(ParseScenario(yaml, "motion_obstacle", &scenario, &error)) << error;
  SimulatorOptions so;
  so.depth = false;
  so.labels = false;
  so.right_view = false;
  auto sim = Simulator::Create(scenario, 0, so, &error);
  EXPECT_NE(sim, nullptr) << error;
  return sim;
}

struct DriveSummary {
  int decisions = 0;
  double mean_left_minus_right = 0;  // S_L - S_R over the decisions
  double rotation_sum = 0;
  double last_left = 0, last_right = 0;
  int tie_broken = 0;
  int both_sides_better = 0;  // decisions where S_L and S_R both beat S_M by > 0.05
};

// Drives straight at 0.3 m/s for `frames` frames at 10 Hz, feeding the navigator.
DriveSummary DriveStraightAt(double side, int frames,
                             const MotionNavigatorOptions& options = PaperMotionOptions(),
                             const std::string& obstacle = "tree") {
  auto sim = ObstacleWorld(side, obstacle);
  std::string error;
  auto nav = MotionNavigator::Create(options, &error);
  EXPECT_NE(nav, nullptr) << error;
  DriveSummary s;
  double left_minus_right = 0;
  for (int i = 0; i < frames; ++i) {
    Frame frame;
    EXPECT_TRUE(sim->Render(&frame, &error)) << error;
    const MotionStep& step = nav->Update(frame.views[0].color);
    if (i < 10) {
      EXPECT_FALSE(step.decided) << "decision during initialisation at frame " << i;
    }
    if (step.decided) {
      ++s.decisions;
      s.rotation_sum += step.rotation_deg;
      s.last_left = step.column_score[0];
      s.last_right = step.column_score[2];
      if (step.tie_broken) ++s.tie_broken;
      left_minus_right += step.column_score[0] - step.column_score[2];
      if (step.column_score[0] - step.column_score[1] > 0.05 &&
          step.column_score[2] - step.column_score[1] > 0.05)
        ++s.both_sides_better;
    }
    sim->Step({0.3, 0}, 0.1);
  }
  if (s.decisions > 0) s.mean_left_minus_right = left_minus_right / s.decisions;
  return s;
}

// Table II turns only toward a side column that scores better than the middle one, so the
// obstacle stands in the middle column, a little off the axis.
TEST(MotionNavigator, SteersAwayFromAnObstacleOnTheRight) {
  const DriveSummary s = DriveStraightAt(-0.3, 60);
  EXPECT_EQ(s.decisions, 25);  // every 2nd frame after the 10 of initialisation
  EXPECT_LT(s.rotation_sum, 0) << "should turn left";
  EXPECT_GT(s.last_left, s.last_right);
}

// The mirror image of the case above (see ObstacleWorld for why the ground has no patches).
TEST(MotionNavigator, SteersAwayFromAnObstacleOnTheLeft) {
  const DriveSummary s = DriveStraightAt(0.3, 60);
  EXPECT_EQ(s.decisions, 25);
  EXPECT_GT(s.rotation_sum, 0) << "should turn right";
  EXPECT_GT(s.last_right, s.last_left);
}

// An obstacle dead ahead: both side columns beat the middle one. Table II (PS/PS -> Z) keeps the
// paper's navigator nearly straight; the tie-break (an option) turns it by MAX_ROTATION per
// decision toward one side while the middle stays the worst column.
TEST(MotionNavigator, TieBreakTurnsAtAnObstacleDeadAhead) {
  const DriveSummary paper = DriveStraightAt(0, 60);
  MotionNavigatorOptions o = PaperMotionOptions();
  o.tie_break = true;
  const DriveSummary tie = DriveStraightAt(0, 60, o);
  EXPECT_EQ(paper.tie_broken, 0);
  EXPECT_GT(paper.both_sides_better, 0) << "the obstacle should darken the middle column";
  // The drive is open loop (straight), so both see the same frames; every decision where both
  // sides beat the middle by the margin and FIS 2 said less than half a degree is a tie-break.
  EXPECT_GT(tie.tie_broken, 0);
  EXPECT_GT(std::abs(tie.rotation_sum), std::abs(paper.rotation_sum) + 0.5 * tie.tie_broken);
}

TEST(MotionNavigator, ImuDiscountSkipsTiltingFrames) {
  auto sim = ObstacleWorld(-0.9);
  MotionNavigatorOptions o = PaperMotionOptions();
  o.imu_discount = true;
  o.imu_max_rate_deg = 4;
  std::string error;
  auto nav = MotionNavigator::Create(o, &error);
  ASSERT_NE(nav, nullptr) << error;
  int decided_while_tilting = 0, discounted = 0, decisions = 0;
  for (int i = 0; i < 30; ++i) {
    Frame frame;
    ASSERT_TRUE(sim->Render(&frame, &error)) << error;
    MotionSensors sensors;
    sensors.has_imu = true;
    // Every third frame the camera pitches at 10 deg/s.
    const bool tilting = i % 3 == 0;
    sensors.pitch_rate = tilting ? 10 * M_PI / 180 : 0;
    const MotionStep& step = nav->Update(frame.views[0].color, sensors);
    EXPECT_EQ(step.discounted, tilting);
    if (step.discounted) ++discounted;
    if (step.decided && tilting) ++decided_while_tilting;
    if (step.decided) ++decisions;
    sim->Step({0.3, 0}, 0.1);
  }
  EXPECT_EQ(discounted, 10);
  EXPECT_EQ(decided_while_tilting, 0);
  // Frames 10..29 would give 10 decisions; the ones due on a tilting frame move to the next.
  EXPECT_GE(decisions, 7);
}

}  // namespace
}  // namespace terrafis::terrain
