// Rules from data (tuner/learn.h): Wang & Mendel's (1992) generation on a hand-worked example
// (every degree below computed by hand), a smooth surface learned from 400 samples and predicted
// on 400 others, and the data it refuses.
#include "terrafis/tuner/learn.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"

namespace terrafis::tuner {
namespace {

// One input x on [0, 1] with LOW = left_shoulder 0 0.5, MEDIUM = triangle 0 0.5 1 and HIGH =
// right_shoulder 0.5 1, the output y the same on [0, 1]. By hand:
//   x 0.1 (LOW 0.8),    y 0.05 (LOW 0.9):  LOW -> LOW,       degree 0.72
//   x 0.2 (LOW 0.6),    y 0.9  (HIGH 0.8): LOW -> HIGH,      degree 0.48: a conflict, 0.72 wins
//   x 0.5 (MEDIUM 1),   y 0.5  (MEDIUM 1): MEDIUM -> MEDIUM, degree 1
//   x 1.0 (HIGH 1),     y 0.0  (LOW 1):    HIGH -> LOW,      degree 1
//   x 0.9 (HIGH 0.8),   y 1.0  (HIGH 1):   HIGH -> HIGH,     degree 0.8: a conflict, 1 wins
TEST(LearnGrid, WangMendelOnAHandWorkedExample) {
  LearnData data;
  data.input_names = {"x"};
  data.output_name = "y";
  data.inputs = {{0.1}, {0.2}, {0.5}, {1.0}, {0.9}, {0.0}};
  data.targets = {0.05, 0.9, 0.5, 0.0, 1.0, 0.2};  // the last pins the ranges to [0, 1]
  GridLearnOptions options;
  options.input_terms = 3;
  options.output_terms = 3;
  std::string text, error;
  LearnSummary summary;
  ASSERT_TRUE(LearnGridPartition(data, options, &text, &summary, &error)) << error;
  // x 0.0 (LOW 1), y 0.2 (LOW 0.6): LOW -> LOW with 0.6, below 0.72: no new conflict.
  ASSERT_EQ(summary.learned.size(), 3u);
  EXPECT_EQ(summary.learned[0].antecedent, std::vector<int>{0});
  EXPECT_EQ(summary.learned[0].consequent, 0);
  EXPECT_NEAR(summary.learned[0].degree, 0.72, 1e-12);
  EXPECT_EQ(summary.learned[1].antecedent, std::vector<int>{1});
  EXPECT_EQ(summary.learned[1].consequent, 1);
  EXPECT_NEAR(summary.learned[1].degree, 1.0, 1e-12);
  EXPECT_EQ(summary.learned[2].antecedent, std::vector<int>{2});
  EXPECT_EQ(summary.learned[2].consequent, 0);
  EXPECT_NEAR(summary.learned[2].degree, 1.0, 1e-12);
  EXPECT_EQ(summary.conflicts, 2);
  EXPECT_EQ(summary.BriefReport(),
            "6 samples, 3 rules in 3 of 3 grid cells, 2 conflicting samples resolved by degree");
  const fis::RulesFile file = fis::ParseRules(text, "learned.rules");
  ASSERT_TRUE(file.ok()) << fis::FormatAll(file.diagnostics()) << text;
  // No rule concludes HIGH: the checker says so, as `terrafis learn` prints.
  ASSERT_EQ(file.diagnostics().size(), 1u) << fis::FormatAll(file.diagnostics());
  EXPECT_EQ(file.diagnostics()[0].message, "term 'HIGH' of output 'y' is not used by any rule");
  EXPECT_NE(text.find("  table {\n"
                      "    x       ->  y\n"
                      "    LOW     ->  LOW\n"
                      "    MEDIUM  ->  MEDIUM\n"
                      "    HIGH    ->  LOW\n"
                      "  }\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("term LOW    left_shoulder  0 0.5 tune"), std::string::npos) << text;
}

double Surface(double a, double b) {
  return 0.5 + 0.4 * std::sin(std::numbers::pi * a) * std::cos(std::numbers::pi * b);
}

TEST(LearnGrid, ASmoothSurfaceFrom400SamplesPredictsUnseenPointsWithin5Percent) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  LearnData data;
  data.input_names = {"a", "b"};
  data.output_name = "z";
  for (int i = 0; i < 400; ++i) {
    const double a = u(rng), b = u(rng);
    data.inputs.push_back({a, b});
    data.targets.push_back(Surface(a, b));
  }
  GridLearnOptions options;
  options.input_terms = 7;
  options.output_terms = 9;
  std::string text, error;
  LearnSummary summary;
  ASSERT_TRUE(LearnGridPartition(data, options, &text, &summary, &error)) << error;
  EXPECT_EQ(summary.rules, 49);
  const fis::RulesFile file = fis::ParseRules(text, "surface.rules");
  ASSERT_TRUE(file.ok()) << fis::FormatAll(file.diagnostics());
  fis::CompileResult r = fis::Compile(file.model());
  ASSERT_TRUE(r.ok);
  fis::Scratch scratch(r.program);
  double squared = 0;
  constexpr int kUnseen = 400;
  std::mt19937_64 other(2);
  for (int i = 0; i < kUnseen; ++i) {
    const double in[2] = {0.02 + 0.96 * u(other), 0.02 + 0.96 * u(other)};
    double z = 0;
    fis::Evaluate(r.program, in, &z, scratch);
    squared += (z - Surface(in[0], in[1])) * (z - Surface(in[0], in[1]));
  }
  const double rmse = std::sqrt(squared / kUnseen);
  // The surface spans 0.1..0.9: 0.04 is 5 % of it (measured: about 0.03).
  EXPECT_LT(rmse, 0.04);
  std::printf("unseen RMSE %.4f\n", rmse);
}

LearnData SurfaceData(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  LearnData data;
  data.input_names = {"a", "b"};
  data.output_name = "z";
  for (int i = 0; i < n; ++i) {
    const double a = u(rng), b = u(rng);
    data.inputs.push_back({a, b});
    data.targets.push_back(Surface(a, b));
  }
  return data;
}

// RMSE of a learned file against the surface at 400 unseen points inside the data's range.
double UnseenRmse(const std::string& text) {
  const fis::RulesFile file = fis::ParseRules(text, "surface.rules");
  EXPECT_TRUE(file.ok()) << fis::FormatAll(file.diagnostics()) << text;
  fis::CompileResult r = fis::Compile(file.model());
  EXPECT_TRUE(r.ok);
  if (!r.ok) return INFINITY;
  fis::Scratch scratch(r.program);
  double squared = 0;
  constexpr int kUnseen = 400;
  std::mt19937_64 other(2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < kUnseen; ++i) {
    const double in[2] = {0.02 + 0.96 * u(other), 0.02 + 0.96 * u(other)};
    double z = 0;
    fis::Evaluate(r.program, in, &z, scratch);
    squared += (z - Surface(in[0], in[1])) * (z - Surface(in[0], in[1]));
  }
  return std::sqrt(squared / kUnseen);
}

TEST(LearnClusters, SubtractiveClusteringGivesATakagiSugenoSystemWithin5Percent) {
  const LearnData data = SurfaceData(400, 1);
  ClusterLearnOptions options;
  options.radius = 0.5;
  std::string text, error;
  ClusterLearnSummary summary;
  ASSERT_TRUE(LearnSubtractiveClustering(data, options, &text, &summary, &error)) << error;
  EXPECT_GE(summary.clusters, 3);
  EXPECT_NE(text.find("type tsk"), std::string::npos) << text;
  EXPECT_NE(text.find(" linear "), std::string::npos) << text;
  const double rmse = UnseenRmse(text);
  // 0.04 is 5 % of the surface's span, as for the grid.
  EXPECT_LT(rmse, 0.04) << text;
  EXPECT_NEAR(summary.training_rmse, rmse, 0.02);
  std::printf("subtractive: %d clusters, unseen RMSE %.4f\n", summary.clusters, rmse);
}

TEST(LearnClusters, FuzzyCMeansGivesAMamdaniSystemWithin10Percent) {
  const LearnData data = SurfaceData(400, 1);
  ClusterLearnOptions options;
  options.clusters = 9;
  std::string text, error;
  ClusterLearnSummary summary;
  ASSERT_TRUE(LearnFuzzyCMeans(data, options, &text, &summary, &error)) << error;
  EXPECT_EQ(summary.clusters, 9);
  EXPECT_GT(summary.iterations, 1);
  EXPECT_NE(text.find("defuzzifier centroid exact"), std::string::npos) << text;
  const double rmse = UnseenRmse(text);
  // 0.08 is 10 % of the surface's span: one Mamdani rule per cluster is coarser than a grid.
  EXPECT_LT(rmse, 0.08) << text;
  std::printf("fcm: %d iterations, unseen RMSE %.4f\n", summary.iterations, rmse);
  // Same seed, same file.
  std::string again;
  ASSERT_TRUE(LearnFuzzyCMeans(data, options, &again, nullptr, &error));
  EXPECT_EQ(again, text);
}

TEST(LearnClusters, RefusesWhatCannotBeClustered) {
  LearnData data = SurfaceData(5, 3);
  ClusterLearnOptions options;
  options.clusters = 6;
  std::string error;
  EXPECT_FALSE(LearnFuzzyCMeans(data, options, nullptr, nullptr, &error));
  EXPECT_EQ(error, "6 clusters are too many for 5 samples");
  options.radius = 0;
  EXPECT_FALSE(LearnSubtractiveClustering(data, options, nullptr, nullptr, &error));
  EXPECT_EQ(error, "the cluster radius is a fraction of each variable's range, in (0, 1]");
  options.radius = 0.5;
  options.clusters = 1;
  EXPECT_FALSE(LearnFuzzyCMeans(data, options, nullptr, nullptr, &error));
  EXPECT_EQ(error, "fuzzy c-means needs at least 2 clusters");
}

TEST(LearnGrid, RefusesDataItCannotPartition) {
  LearnData data;
  data.input_names = {"x"};
  data.output_name = "y";
  data.inputs = {{0.1}, {0.1}, {0.1}};
  data.targets = {0.0, 0.5, 1.0};
  std::string error;
  EXPECT_FALSE(LearnGridPartition(data, GridLearnOptions(), nullptr, nullptr, &error));
  EXPECT_EQ(error, "x takes one value only: no range to partition");
  data.inputs = {{0.1}, {0.2}, {0.3}};
  GridLearnOptions many;
  many.input_terms = 4;
  many.output_terms = 3;
  EXPECT_FALSE(LearnGridPartition(data, many, nullptr, nullptr, &error));
  EXPECT_EQ(error, "4 terms are too many for x: it takes 3 distinct values in the data");
  data.inputs = {{0.1}, {0.2}, {NAN}};
  EXPECT_FALSE(LearnGridPartition(data, GridLearnOptions(), nullptr, nullptr, &error));
  EXPECT_EQ(error, "row 3: x is not a finite number");
  data.inputs = {{0.1}, {0.2}, {0.3}};
  data.input_names = {"x y"};
  EXPECT_FALSE(LearnGridPartition(data, GridLearnOptions(), nullptr, nullptr, &error));
  EXPECT_EQ(error, "input name 'x y' is not a .rules name");
}

}  // namespace
}  // namespace terrafis::tuner
