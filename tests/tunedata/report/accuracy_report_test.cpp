// The accuracy claim of issue 7 in full: after tuning on the shipped set, the whole-view
// traversability ranks ≥ 30 unseen simulator scenes like their ground-truth labels, Spearman
// ≥ 0.8. Long (renders and assesses 32 scenes): ctest label `report`.
#include <gtest/gtest.h>

#include "../accuracy.h"

namespace terrafis::tunedata_test {
namespace {

TEST(TunedAccuracyReport, SpearmanOverThirtyTwoUnseenScenes) {
  const AccuracyResult r = MeasureAccuracy("accuracy_report", 32, 900000);
  EXPECT_EQ(r.scenes, 32);
  EXPECT_GE(r.known, 30);  // the correlation is over at least 30 scenes
  EXPECT_GE(r.spearman_processed, 0.8);
}

}  // namespace
}  // namespace terrafis::tunedata_test
