// The accuracy of the tuned traversability index on unseen scenes, small version for every run
// (the full one over 32 scenes is tests/tunedata/report/, ctest label `report`).
#include "accuracy.h"

#include <gtest/gtest.h>

namespace terrafis::tunedata_test {
namespace {

TEST(TunedAccuracy, RanksUnseenScenesLikeTheirLabels) {
  const AccuracyResult r = MeasureAccuracy("accuracy_small", 12, 700000);
  EXPECT_EQ(r.scenes, 12);
  EXPECT_GE(r.known, 10);
  EXPECT_GE(r.spearman_processed, 0.8);
}

}  // namespace
}  // namespace terrafis::tunedata_test
