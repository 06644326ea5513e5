// Teach-and-replay path following (Chen & Birchfield 2009): the funnel-lane law against hand
// computation, RANSAC roll recovery on synthetic points, the .tfpath format and its errors, and a
// closed-loop teach → replay on the short indoor-like simulated path (with odometry noise, a
// lateral start offset and a lighting change between teaching and replay), on paved ground from a
// lateral offset, and on rough terrain with the camera rolled.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "terrafis/sim/path_follow_sim.h"
#include "terrafis/sim/scenario.h"
#include "terrafis/sim/simulator.h"
#include "terrafis/terrain/feature_tracker.h"
#include "terrafis/terrain/path_follower.h"

namespace terrafis::terrain {
namespace {

TEST(FunnelLane, FollowsThePaperCases) {
  const double g = 0.01, r2 = std::sqrt(2.0);
  // Right of centre, outside the milestone coordinate (Constraint 1 violated): γ·min{u_C, f}.
  EXPECT_DOUBLE_EQ(detail::FunnelHeading(50, 30, g), g * (20 / r2));
  EXPECT_DOUBLE_EQ(detail::FunnelHeading(12, 2, g), g * (10 / r2));
  // f larger than u_C: the vote is capped by u_C itself.
  EXPECT_DOUBLE_EQ(detail::FunnelHeading(10, -30, g), g * 10);
  // Left of centre, mirrored: γ·max{u_C, f}.
  EXPECT_DOUBLE_EQ(detail::FunnelHeading(-50, -30, g), -g * (20 / r2));
  EXPECT_DOUBLE_EQ(detail::FunnelHeading(-10, 30, g), -g * 10);
  // Inside the funnel: no turn.
  EXPECT_EQ(detail::FunnelHeading(20, 30, g), 0);
  EXPECT_EQ(detail::FunnelHeading(-20, -30, g), 0);
  EXPECT_EQ(detail::FunnelHeading(0, 30, g), 0);
}

TEST(FollowerOptionsCheck, RejectsANegativeParallaxWeight) {
  FollowerOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.parallax_weight = 0;  // the paper's plain mean of the votes
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.parallax_weight = -1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "parallax_weight must not be negative");
  o.parallax_weight = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(o.IsValid(&why));
}

// 60 features rotated by `roll` about the image point (cx, cy), a quarter of them mismatched
// anywhere in the image.
void RotatedFrame(double roll, double cx, double cy, std::vector<std::array<double, 2>>* cur,
                  std::vector<std::array<double, 2>>* ref) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ux(-150, 150), uy(-110, 110), noise(-0.3, 0.3);
  for (int i = 0; i < 60; ++i) {
    const double x = ux(rng), y = uy(rng);
    ref->push_back({x + cx, y + cy});
    if (i % 4 == 0) {
      cur->push_back({ux(rng) + cx, uy(rng) + cy});
    } else {
      cur->push_back({std::cos(roll) * x - std::sin(roll) * y + cx + noise(rng),
                      std::sin(roll) * x + std::cos(roll) * y + cy + noise(rng)});
    }
  }
}

TEST(RollRansac, RecoversARotationDespiteOutliers) {
  const double roll = 3 * std::numbers::pi / 180;
  std::vector<std::array<double, 2>> cur, ref;
  RotatedFrame(roll, 160, 120, &cur, &ref);
  const double estimate = detail::EstimateRoll(cur, ref, 200, 0.01, 7);
  EXPECT_NEAR(estimate, roll, 0.2 * std::numbers::pi / 180);
}

TEST(RollRansac, RowsAlsoRecoverThePureRotation) {
  const double roll = 3 * std::numbers::pi / 180;
  std::vector<std::array<double, 2>> cur, ref;
  RotatedFrame(roll, 159.5, 119.5, &cur, &ref);
  EXPECT_NEAR(detail::EstimateRollFromRows(cur, ref, 159.5, 80, 1.0, 7), roll,
              0.2 * std::numbers::pi / 180);
}

// The frames of a sharp turn over short segments (the end of follow_rough): a third of the
// features are distant and rolled by 3°, but their horizontal positions are off by 5–15 px each
// (a yaw behind the taught one, parallax); the rest are near ground, matched or tracked wrongly
// in both directions. The distant features' vertical shifts still lie on one line, which the row
// form finds; pair directions mix in the horizontal errors and reach no consensus (the
// pair-angle form returns 0, i.e. leaves the roll in).
TEST(RollRansac, RowsFindTheRollWhereHorizontalShiftsDisagree) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> across(-140, 140), shift(5, 15), noise(-0.3, 0.3);
  std::uniform_real_distribution<double> row_far(-70, -30), row_near(60, 110);
  std::uniform_real_distribution<double> junk_u(-60, 40), junk_v(-40, 30);
  const double roll = 3 * std::numbers::pi / 180;
  const double cx = 159.5, cy = 119.5;
  std::vector<std::array<double, 2>> cur, ref;
  for (int i = 0; i < 24; ++i) {
    if (i % 3 == 0) {
      // Spread across the image, as the distant trees on both sides of the turn are.
      const double x = -140 + 280 * (i / 3) / 7.0 + noise(rng);
      const double y = row_far(rng);
      ref.push_back({x + cx, y + cy});
      cur.push_back({std::cos(roll) * x - std::sin(roll) * y + cx + shift(rng) + noise(rng),
                     std::sin(roll) * x + std::cos(roll) * y + cy + noise(rng)});
    } else {
      const double x = across(rng), y = row_near(rng);
      ref.push_back({x + cx, y + cy});
      cur.push_back({x + cx + junk_u(rng), y + cy + junk_v(rng)});
    }
  }
  EXPECT_NEAR(detail::EstimateRollFromRows(cur, ref, cx, 80, 1.0, 7), roll,
              0.2 * std::numbers::pi / 180);
  EXPECT_EQ(detail::EstimateRoll(cur, ref, 80, 0.01, 7), 0);
}

TaughtPath SmallPath() {
  TaughtPath p;
  p.image_width = 320;
  p.image_height = 240;
  p.patch_size = 3;
  for (int k = 0; k < 2; ++k) {
    TaughtSegment s;
    s.length = 1.5 + k;
    s.heading_change = -0.1 * k;
    s.max_heading_variation = 0.12;
    s.speed = 0.4;
    s.heading_poly = {0.001, -0.2, 0.05, 0.03 * k};
    s.before_distance = 1.25 + k;
    s.before_heading = -0.075 * k;
    for (int i = 0; i < 3; ++i) {
      TaughtFeature f;
      f.first_x = 10.25 * i;
      f.first_y = 20 + i;
      f.milestone_x = -3.5 + i;
      f.milestone_y = 200.125;
      f.before_x = -3.75 + i;
      f.first_patch.assign(9, static_cast<std::uint8_t>(i * 40));
      f.milestone_patch.assign(9, static_cast<std::uint8_t>(255 - i));
      s.features.push_back(f);
    }
    p.segments.push_back(s);
  }
  return p;
}

TEST(TaughtPathFormat, RoundTrips) {
  const TaughtPath p = SmallPath();
  TaughtPath q;
  std::string error;
  ASSERT_TRUE(ParseTaughtPath(FormatTaughtPath(p), "mem", &q, &error)) << error;
  ASSERT_EQ(q.segments.size(), 2u);
  EXPECT_EQ(q.image_width, 320);
  EXPECT_EQ(q.patch_size, 3);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(q.segments[k].length, p.segments[k].length);
    EXPECT_EQ(q.segments[k].heading_change, p.segments[k].heading_change);
    EXPECT_EQ(q.segments[k].heading_poly, p.segments[k].heading_poly);
    EXPECT_EQ(q.segments[k].before_distance, p.segments[k].before_distance);
    EXPECT_EQ(q.segments[k].before_heading, p.segments[k].before_heading);
    ASSERT_EQ(q.segments[k].features.size(), 3u);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(q.segments[k].features[i].first_x, p.segments[k].features[i].first_x);
      EXPECT_EQ(q.segments[k].features[i].milestone_y, p.segments[k].features[i].milestone_y);
      EXPECT_EQ(q.segments[k].features[i].before_x, p.segments[k].features[i].before_x);
      EXPECT_EQ(q.segments[k].features[i].first_patch, p.segments[k].features[i].first_patch);
      EXPECT_EQ(q.segments[k].features[i].milestone_patch,
                p.segments[k].features[i].milestone_patch);
    }
  }
  EXPECT_EQ(FormatTaughtPath(q), FormatTaughtPath(p));
}

TEST(TaughtPathFormat, ReportsTheLineOfAnError) {
  std::string text = FormatTaughtPath(SmallPath()), error;
  TaughtPath q;
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  EXPECT_FALSE(ParseTaughtPath(replaced("tfpath 2", "tfpath 1"), "p.tfpath", &q, &error));
  EXPECT_EQ(error, "p.tfpath:1: error: unsupported tfpath version 1 (this build reads version 2)");
  EXPECT_FALSE(ParseTaughtPath(replaced("patch 3", "ptch 3"), "p.tfpath", &q, &error));
  EXPECT_EQ(error, "p.tfpath:4: error: expected 'patch', got 'ptch'");
  EXPECT_FALSE(ParseTaughtPath(replaced("length 1.5", "length 1.5x"), "p.tfpath", &q, &error));
  EXPECT_EQ(error, "p.tfpath:7: error: expected a number, got '1.5x'");
  EXPECT_FALSE(ParseTaughtPath(replaced("000000000000000000", "00000000000000000g"), "p.tfpath", &q,
                               &error));
  EXPECT_EQ(error, "p.tfpath:14: error: patch has a character that is not a hex digit");
  EXPECT_FALSE(ParseTaughtPath(replaced("before_milestone 1.25", "before_milestone"), "p.tfpath",
                               &q, &error));
  EXPECT_EQ(error, "p.tfpath:11: error: 'before_milestone' takes 2 value(s), got 1");
  EXPECT_FALSE(ParseTaughtPath(text.substr(0, text.size() - 4), "p.tfpath", &q, &error));
  EXPECT_EQ(error, "p.tfpath:28: error: unexpected end of file: expected 'end'");
  EXPECT_FALSE(ParseTaughtPath("", "e.tfpath", &q, &error));
  EXPECT_EQ(error, "e.tfpath:1: error: empty file: expected 'tfpath 2'");
}

// One taught path shared by the closed-loop tests (teaching costs a few seconds).
class IndoorPath : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new Scenario;
    std::string error;
    ASSERT_TRUE(LoadScenario(ResolveScenarioPath("follow_indoor"), scenario_, &error)) << error;
    run_ = new TeachRun;
    ASSERT_TRUE(TeachInSimulator(*scenario_, TeachRunOptions(), run_, &error)) << error;
  }
  static void TearDownTestSuite() {
    delete scenario_;
    delete run_;
  }
  // Distance of the replay's final position to the taught end, and its largest lateral error.
  static void Measure(const ReplayRun& replay, double* final_error, double* max_lateral) {
    const Pose& end = run_->truth.back();
    *final_error = std::hypot(replay.final_pose.x - end.x, replay.final_pose.y - end.y);
    *max_lateral = 0;
    for (const auto& p : replay.truth) {
      double lateral = 0;
      LateralError(run_->truth, p.x, p.y, &lateral, nullptr);
      *max_lateral = std::max(*max_lateral, std::abs(lateral));
    }
  }
  static Scenario* scenario_;
  static TeachRun* run_;
};
Scenario* IndoorPath::scenario_ = nullptr;
TeachRun* IndoorPath::run_ = nullptr;

TEST_F(IndoorPath, TeachingSplitsThePathIntoSegments) {
  const TaughtPath& p = run_->path;
  EXPECT_EQ(p.image_width, 320);
  ASSERT_GE(p.segments.size(), 3u);
  EXPECT_EQ(run_->milestone_frames.size(), p.segments.size());
  double length = 0;
  for (std::size_t i = 0; i < run_->truth.size() + 0 && i + 1 < run_->truth.size(); ++i)
    length += std::hypot(run_->truth[i + 1].x - run_->truth[i].x,
                         run_->truth[i + 1].y - run_->truth[i].y);
  EXPECT_NEAR(length, 15, 1.0);                    // the route is about 15 m
  EXPECT_NEAR(p.Length(), length, 0.05 * length);  // odometry noise is 2 %
  for (const auto& s : p.segments) {
    EXPECT_GE(s.features.size(), 6u);
    EXPECT_LE(s.features.size(), 60u);
    EXPECT_GT(s.length, 0);
    // The reference of δ⁻ is the teaching frame before the milestone: inside the segment.
    EXPECT_GE(s.before_distance, 0);
    EXPECT_LT(s.before_distance, s.length);
  }
}

TEST_F(IndoorPath, ReplayWithOdometryNoiseReachesTheTaughtEnd) {
  ReplayRunOptions o;
  o.noise_seed = 101;
  ReplayRun replay;
  std::string error;
  ASSERT_TRUE(ReplayInSimulator(*scenario_, run_->path, run_->truth, o, &replay, &error)) << error;
  EXPECT_TRUE(replay.finished);
  EXPECT_EQ(replay.collisions, 0);
  double final_error = 0, max_lateral = 0;
  Measure(replay, &final_error, &max_lateral);
  EXPECT_LT(final_error, 0.4);
  EXPECT_LT(max_lateral, 0.3);
  // Eq. 4, not the overrun fallback, moves the replay from milestone to milestone.
  EXPECT_GT(replay.statistics["milestone_transitions"],
            3 * replay.statistics["forced_transitions"]);
}

// The final milestone has no next segment to make up for a late eq. 4 transition: stopping at
// the frame nearest to the last segment's taught length ends closer to the taught end than
// waiting for δ and δ⁻ to drop, and closer than the paper's indoor accuracy (0.14 m).
TEST_F(IndoorPath, ReplayStopsAtTheTaughtEndRatherThanPastIt) {
  double final_error[2] = {0, 0};
  for (int stop = 0; stop < 2; ++stop) {
    ReplayRunOptions o;
    o.noise_seed = 105;
    o.follower.stop_at_final_length = stop == 1;
    ReplayRun replay;
    std::string error;
    ASSERT_TRUE(ReplayInSimulator(*scenario_, run_->path, run_->truth, o, &replay, &error))
        << error;
    ASSERT_TRUE(replay.finished);
    double max_lateral = 0;
    Measure(replay, &final_error[stop], &max_lateral);
    if (stop == 0) {
      EXPECT_EQ(replay.statistics["final_stop_by_length"], 0);
    }
  }
  EXPECT_LT(final_error[1], final_error[0]);
  EXPECT_LT(final_error[1], 0.14);
}

TEST_F(IndoorPath, ReplayFromALateralOffsetConverges) {
  ReplayRunOptions o;
  o.noise_seed = 102;
  o.lateral_offset = 0.5;
  o.heading_offset = 0;  // parallel to the taught start: the views overlap
  ReplayRun replay;
  std::string error;
  ASSERT_TRUE(ReplayInSimulator(*scenario_, run_->path, run_->truth, o, &replay, &error)) << error;
  EXPECT_TRUE(replay.finished);
  EXPECT_EQ(replay.collisions, 0);
  // The lateral error halves on the way (the paper: within about 20 m; the path is 15 m).
  double smallest = 1e9;
  for (const auto& p : replay.truth) {
    double lateral = 0;
    LateralError(run_->truth, p.x, p.y, &lateral, nullptr);
    smallest = std::min(smallest, std::abs(lateral));
  }
  EXPECT_LE(smallest, 0.25);
}

TEST_F(IndoorPath, RansacFindsARollAddedToTheReplayCamera) {
  ReplayRunOptions o;
  o.noise_seed = 104;
  o.added_roll = 3 * std::numbers::pi / 180;  // ±3°, a sinusoid over 4 m
  ReplayRun replay;
  std::string error;
  ASSERT_TRUE(ReplayInSimulator(*scenario_, run_->path, run_->truth, o, &replay, &error)) << error;
  EXPECT_TRUE(replay.finished);
  // |3° · sin| averages 1.91° over whole periods; frames without a consensus remove nothing.
  EXPECT_GT(replay.statistics["mean_abs_roll_deg"], 1.2);
  EXPECT_LT(replay.statistics["mean_abs_roll_deg"], 2.5);
  double final_error = 0, max_lateral = 0;
  Measure(replay, &final_error, &max_lateral);
  EXPECT_LT(final_error, 0.5);
}

TEST_F(IndoorPath, ReplayUnderDifferentLightingStillFollows) {
  Scenario dim = *scenario_;
  dim.lighting.sun_intensity = 0.55;
  dim.lighting.ambient = 0.3;
  dim.lighting.sun_azimuth_deg += 70;
  ReplayRunOptions o;
  o.noise_seed = 103;
  ReplayRun replay;
  std::string error;
  ASSERT_TRUE(ReplayInSimulator(dim, run_->path, run_->truth, o, &replay, &error)) << error;
  EXPECT_TRUE(replay.finished);
  EXPECT_GT(replay.statistics["mean_features"], 10);
  double final_error = 0, max_lateral = 0;
  Measure(replay, &final_error, &max_lateral);
  EXPECT_LT(final_error, 0.5);
  EXPECT_LT(max_lateral, 0.4);
}

TEST_F(IndoorPath, RelocalizesAtAMilestone) {
  // Render the view at a milestone of the middle of the path and ask which segment it belongs to.
  const int k = static_cast<int>(run_->path.segments.size()) / 2;
  const Pose at = run_->truth[run_->milestone_frames[k]];
  SimulatorOptions so;
  so.depth = so.labels = so.right_view = false;
  std::string error;
  auto sim = Simulator::Create(*scenario_, scenario_->seed, so, &error);
  ASSERT_TRUE(sim) << error;
  sim->robot().Reset(at.x, at.y, at.yaw);
  Frame f;
  ASSERT_TRUE(sim->Render(&f, &error)) << error;
  PathFollower follower(run_->path, FollowerOptions());
  EXPECT_EQ(follower.Relocalize(f.views[0].color), k);
  EXPECT_EQ(follower.segment(), k);
}

}  // namespace
}  // namespace terrafis::terrain

namespace terrafis::terrain {
namespace {

// The teaching tracker's brightness normalisation (standing in for the affine α·J + β model of
// the paper's KLT) under a lighting change between two consecutive frames: the view at one pose
// under the scenario's light, the next pose 5 cm ahead with sun and ambient light both at 60 %
// (a global gain, which is what α models; a moved sun changes shading and shadows locally, which
// no global model can undo).
// (With a global normalisation only 8 of 39 tracks survived: the sky does not dim with the sun.
// The tracker's normalisation is local for that reason.)
TEST(TeachingTracker, KeepsItsFeaturesThroughALightingChange) {
  Scenario bright;
  std::string error;
  ASSERT_TRUE(LoadScenario(ResolveScenarioPath("follow_indoor"), &bright, &error)) << error;
  Scenario dim = bright;
  dim.lighting.sun_intensity *= 0.6;
  dim.lighting.ambient *= 0.6;
  SimulatorOptions so;
  so.depth = so.labels = so.right_view = false;
  auto a = Simulator::Create(bright, bright.seed, so, &error);
  ASSERT_TRUE(a) << error;
  auto b = Simulator::Create(dim, dim.seed, so, &error);
  ASSERT_TRUE(b) << error;
  const double x = bright.robot.start_x + 2, y = bright.robot.start_y;
  a->robot().Reset(x, y, 0);
  b->robot().Reset(x + 0.05, y, 0);
  Frame fa, fb;
  ASSERT_TRUE(a->Render(&fa, &error)) << error;
  ASSERT_TRUE(b->Render(&fb, &error)) << error;
  auto survivors = [&](bool normalise, std::size_t* detected) {
    FeatureTrackerOptions o = TeachOptions::DefaultTracker();
    o.normalize_brightness = normalise;
    FeatureTracker tracker(o);
    *detected = tracker.Update(fa.views[0].color).size();
    return tracker.Update(fb.views[0].color).size();
  };
  std::size_t detected = 0, detected_raw = 0;
  const std::size_t kept = survivors(true, &detected);
  const std::size_t kept_raw = survivors(false, &detected_raw);
  ASSERT_GE(detected, 10u);
  // Fewer than half surviving would end the taught segment at the lighting change.
  EXPECT_GE(kept, detected * 8 / 10) << "detected " << detected;
  // Without normalisation the same change loses more tracks.
  EXPECT_LT(kept_raw, kept) << "without: " << kept_raw << " of " << detected_raw;
}

}  // namespace
}  // namespace terrafis::terrain

namespace terrafis::terrain {
namespace {

// Convergence from a lateral offset on paved ground (Chen & Birchfield 2009, section 6: the
// error halves within about 20 m): the first 25 m of follow_paved, taught straight, replayed from
// 1.5 m to the left, facing the background 50 m ahead. The near trees carry what the robot
// knows about its lateral position; weighting each funnel vote by the feature's taught parallax
// (FollowerOptions::parallax_weight) lets them outvote the distant background, which mostly
// pulls the robot parallel to the path.
TEST(PavedOffset, LateralErrorHalvesWithin20Metres) {
  Scenario s;
  std::string error;
  ASSERT_TRUE(LoadScenario(ResolveScenarioPath("follow_paved"), &s, &error)) << error;
  TeachRunOptions teach;
  teach.route = {{-5, 0}};  // from the start (-30, 0): 25 m straight
  TeachRun run;
  ASSERT_TRUE(TeachInSimulator(s, teach, &run, &error)) << error;
  constexpr double kOffset = 1.5;
  auto halved_after = [&](double parallax_weight) {
    ReplayRunOptions o;
    o.noise_seed = 2004;
    o.lateral_offset = kOffset;
    o.heading_offset = std::nan("");  // face the point 50 m straight ahead of the taught start
    o.follower.parallax_weight = parallax_weight;
    ReplayRun replay;
    EXPECT_TRUE(ReplayInSimulator(s, run.path, run.truth, o, &replay, &error)) << error;
    EXPECT_EQ(replay.collisions, 0);
    for (const auto& p : replay.truth) {
      double lateral = 0, along = 0;
      LateralError(run.truth, p.x, p.y, &lateral, &along);
      if (std::abs(lateral) <= kOffset / 2) return along;
    }
    return std::numeric_limits<double>::infinity();
  };
  const double weighted = halved_after(FollowerOptions().parallax_weight);
  const double plain = halved_after(0);
  EXPECT_LE(weighted, 20) << "the plain mean halved it after " << plain << " m";
  EXPECT_LT(weighted, plain);
}

// Roll on rough terrain (Chen & Birchfield 2009, section 5): follow_rough replayed with the
// camera rolled a further ±3° (a 4 m sinusoid). The final error is made in the last 4 m, a 90°
// turn over 0.25 m segments, where the features' horizontal shifts disagree by tens of pixels.
// Estimating the roll from the vertical shifts (FollowerOptions::roll_from_rows, off by default
// for the lateral offsets' sake; see its comment) still finds it
// there; the pairs' change of direction mostly finds no consensus and leaves the roll in, and the
// parallax-weighted votes then end the replays further from the taught end. Three noise seeds of
// the ten of the report (README, "Roll compensation").
TEST(RoughRoll, RollFromRowsIsFoundInTheFinalTurnAndEndsCloser) {
  Scenario s;
  std::string error;
  ASSERT_TRUE(LoadScenario(ResolveScenarioPath("follow_rough"), &s, &error)) << error;
  TeachRun run;
  ASSERT_TRUE(TeachInSimulator(s, TeachRunOptions(), &run, &error)) << error;
  double taught_length = 0;
  for (std::size_t i = 1; i < run.truth.size(); ++i)
    taught_length +=
        std::hypot(run.truth[i].x - run.truth[i - 1].x, run.truth[i].y - run.truth[i - 1].y);
  const Pose& end = run.truth.back();
  struct Result {
    double final_error = 0;    // mean over the seeds (m)
    double found_in_turn = 0;  // share of the last 4 m's frames with a roll estimate
  };
  auto replay = [&](bool rows) {
    Result r;
    int turn_frames = 0, found = 0;
    constexpr int kSeeds = 3;
    for (int k = 0; k < kSeeds; ++k) {
      ReplayRunOptions o;
      o.noise_seed = 1001 + k;
      o.added_roll = 3 * std::numbers::pi / 180;
      o.follower.roll_from_rows = rows;
      ReplayRun replay;
      EXPECT_TRUE(ReplayInSimulator(s, run.path, run.truth, o, &replay, &error)) << error;
      EXPECT_TRUE(replay.finished);
      r.final_error +=
          std::hypot(replay.final_pose.x - end.x, replay.final_pose.y - end.y) / kSeeds;
      for (std::size_t i = 0; i < replay.steps.size() && i < replay.truth.size(); ++i) {
        double lateral = 0, along = 0;
        LateralError(run.truth, replay.truth[i].x, replay.truth[i].y, &lateral, &along);
        if (along < taught_length - 4) continue;
        ++turn_frames;
        found += replay.steps[i].roll != 0;
      }
    }
    r.found_in_turn = turn_frames > 0 ? static_cast<double>(found) / turn_frames : 0;
    return r;
  };
  const Result rows = replay(true), angles = replay(false);
  EXPECT_GT(rows.found_in_turn, 0.2);
  EXPECT_GT(rows.found_in_turn, 2 * angles.found_in_turn)
      << "pair angles found it in " << angles.found_in_turn;
  EXPECT_LT(rows.final_error, angles.final_error)
      << "rows " << rows.final_error << " m, pair angles " << angles.final_error << " m";
}

}  // namespace
}  // namespace terrafis::terrain
