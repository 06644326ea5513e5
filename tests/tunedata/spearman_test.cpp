// Spearman's rank correlation against hand computations (the accuracy measure of the tuned
// traversability index).
#include <gtest/gtest.h>

#include <cmath>

#include "terrafis/tuner/statistics.h"

namespace terrafis::tuner {
namespace {

TEST(FractionalRanks, TiesShareTheirMeanRank) {
  // Sorted: 1 (rank 1), 2 2 (ranks 2, 3 -> 2.5), 5 (rank 4).
  EXPECT_EQ(FractionalRanks({5, 2, 1, 2}), (std::vector<double>{4, 2.5, 1, 2.5}));
}

TEST(Spearman, HandComputedWithoutTies) {
  // Ranks x: 1 2 3 4 5, y: 2 1 4 3 5; d² = 1 1 1 1 0 -> rho = 1 - 6·4/(5·24) = 0.8.
  EXPECT_NEAR(SpearmanCorrelation({1, 2, 3, 4, 5}, {20, 10, 40, 30, 50}), 0.8, 1e-12);
  EXPECT_NEAR(SpearmanCorrelation({1, 2, 3}, {9, 4, 1}), -1.0, 1e-12);
  // Monotone but not linear: still 1.
  EXPECT_NEAR(SpearmanCorrelation({1, 2, 3, 4}, {1, 10, 100, 1000}), 1.0, 1e-12);
}

TEST(Spearman, HandComputedWithTies) {
  // x ranks 1 2.5 2.5 4, y ranks 1 2 3 4: deviations from 2.5: x -1.5 0 0 1.5, y -1.5 -.5 .5 1.5;
  // sum xy = 4.5, sum xx = 4.5, sum yy = 5 -> rho = 4.5 / sqrt(22.5).
  EXPECT_NEAR(SpearmanCorrelation({1, 2, 2, 3}, {1, 2, 3, 4}), 4.5 / std::sqrt(22.5), 1e-12);
}

TEST(Spearman, NaNPairsAreLeftOutAndNoSpreadIsUndefined) {
  EXPECT_NEAR(SpearmanCorrelation({1, NAN, 2, 3}, {1, 5, 2, 3}), 1.0, 1e-12);
  EXPECT_TRUE(std::isnan(SpearmanCorrelation({1, 1, 1}, {1, 2, 3})));
  EXPECT_TRUE(std::isnan(SpearmanCorrelation({1}, {1})));
}

}  // namespace
}  // namespace terrafis::tuner
