// The cut of a row of touching rocks (detail::SplitAtNecks): two domes side by side whose contact
// column lies on their outlines are cut there; a single dome, a flat band of ground and a pair
// whose contact shows no edge are not. The trim of a rock's tail (detail::TrimThinEnds): a low
// strip joined to a dome's foot is dropped; a dome alone, a flat band and a pair of domes are kept.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "../../terrain/perception/src/stereo/stereo_internal.h"

namespace terrafis::terrain {
namespace {

struct Regions {
  cv::Mat labels, stats;
  int n = 0;
};

// Labels `mask` into components and cuts them; `edges` are the silhouettes.
Regions Cut(const cv::Mat& mask, const cv::Mat& edges) {
  Regions r;
  cv::Mat centroids;
  r.n = cv::connectedComponentsWithStats(mask, r.labels, r.stats, centroids, 8, CV_32S);
  r.n = detail::SplitAtNecks(edges, &r.labels, &r.stats, r.n, 100);
  return r;
}

// Two rocks seen from the side, as half discs standing on row 100, touching at x = 100.
void DrawPair(cv::Mat* mask, cv::Mat* edges) {
  *mask = cv::Mat(120, 200, CV_8U, cv::Scalar(0));
  *edges = cv::Mat(120, 200, CV_8U, cv::Scalar(0));
  for (const int cx : {75, 125}) {
    cv::ellipse(*mask, cv::Point(cx, 100), cv::Size(25, 25), 0, 180, 360, cv::Scalar(1), -1);
    cv::ellipse(*edges, cv::Point(cx, 100), cv::Size(25, 25), 0, 180, 360, cv::Scalar(255), 3);
  }
}

TEST(RockRegions, TwoTouchingDomesAreCutWhereTheirOutlinesMeet) {
  cv::Mat mask, edges;
  DrawPair(&mask, &edges);
  const Regions r = Cut(mask, edges);
  ASSERT_EQ(r.n, 3);  // background and two rocks
  int lefts[2], rights[2];
  for (int k = 1; k < 3; ++k) {
    lefts[k - 1] = r.stats.at<int>(k, cv::CC_STAT_LEFT);
    rights[k - 1] = lefts[k - 1] + r.stats.at<int>(k, cv::CC_STAT_WIDTH) - 1;
    EXPECT_GT(r.stats.at<int>(k, cv::CC_STAT_AREA), 800);
  }
  // One part per dome, the cut within a few columns of where they touch.
  EXPECT_EQ(std::min(lefts[0], lefts[1]), 50);
  EXPECT_EQ(std::max(rights[0], rights[1]), 150);
  EXPECT_NEAR(std::min(rights[0], rights[1]), 100, 3);
  // The stats agree with the labels.
  int area = 0;
  for (int y = 0; y < r.labels.rows; ++y)
    for (int x = 0; x < r.labels.cols; ++x) area += r.labels.at<int>(y, x) == 1;
  EXPECT_EQ(area, r.stats.at<int>(1, cv::CC_STAT_AREA));
}

TEST(RockRegions, NoCutWithoutAnEdgeAtTheContact) {
  cv::Mat mask, edges;
  DrawPair(&mask, &edges);
  edges.setTo(0);
  EXPECT_EQ(Cut(mask, edges).n, 2);
}

TEST(RockRegions, AFlatBandOfGroundIsNotCut) {
  cv::Mat mask(120, 200, CV_8U, cv::Scalar(0));
  cv::rectangle(mask, cv::Rect(20, 60, 160, 10), cv::Scalar(1), -1);
  cv::Mat edges(120, 200, CV_8U, cv::Scalar(255));  // edges everywhere: still one level profile
  EXPECT_EQ(Cut(mask, edges).n, 2);
}

TEST(RockRegions, ASingleRockIsNotCut) {
  cv::Mat mask(120, 200, CV_8U, cv::Scalar(0)), edges(120, 200, CV_8U, cv::Scalar(255));
  cv::ellipse(mask, cv::Point(100, 100), cv::Size(60, 15), 0, 180, 360, cv::Scalar(1), -1);
  EXPECT_EQ(Cut(mask, edges).n, 2);
}

struct Trimmed {
  cv::Mat labels, stats;
  int n = 0;
  std::vector<std::uint8_t> trimmed;
};

Trimmed Trim(const cv::Mat& mask) {
  Trimmed t;
  cv::Mat centroids;
  t.n = cv::connectedComponentsWithStats(mask, t.labels, t.stats, centroids, 8, CV_32S);
  t.trimmed = detail::TrimThinEnds(&t.labels, &t.stats, t.n);
  return t;
}

// A dome 50 px wide and 26 rows tall (rows 75..100) standing on row 100 at x = 100..150, with a
// strip 4 rows tall along its foot from x = 20: 130 px wide, so the component fails the aspect test
// as grown.
cv::Mat DomeWithTail() {
  cv::Mat mask(120, 200, CV_8U, cv::Scalar(0));
  cv::ellipse(mask, cv::Point(125, 100), cv::Size(25, 25), 0, 180, 360, cv::Scalar(1), -1);
  cv::rectangle(mask, cv::Rect(20, 96, 90, 4), cv::Scalar(1), -1);
  return mask;
}

TEST(RockRegions, ATailAlongARocksFootIsTrimmed) {
  const Trimmed t = Trim(DomeWithTail());
  ASSERT_EQ(t.n, 2);
  EXPECT_TRUE(t.trimmed[1]);
  const int left = t.stats.at<int>(1, cv::CC_STAT_LEFT), w = t.stats.at<int>(1, cv::CC_STAT_WIDTH);
  const int h = t.stats.at<int>(1, cv::CC_STAT_HEIGHT);
  // The dome's columns of at least a third of its peak (26 rows) remain: x within a few pixels of
  // 100..150, the tail left of it gone, and the part now passes the aspect test.
  EXPECT_NEAR(left, 102, 3);
  EXPECT_NEAR(left + w - 1, 148, 3);
  EXPECT_EQ(h, 26);
  EXPECT_GE(3 * h, w);
  // Labels and stats agree; the tail's pixels are background now.
  int area = 0;
  for (int y = 0; y < t.labels.rows; ++y)
    for (int x = 0; x < t.labels.cols; ++x) {
      const int l = t.labels.at<int>(y, x);
      area += l == 1;
      if (l == 1) {
        EXPECT_TRUE(x >= left && x < left + w);
      }
    }
  EXPECT_EQ(area, t.stats.at<int>(1, cv::CC_STAT_AREA));
  EXPECT_EQ(t.labels.at<int>(98, 40), 0);
}

TEST(RockRegions, ARockThatPassesTheAspectTestIsNotTrimmed) {
  cv::Mat mask(120, 200, CV_8U, cv::Scalar(0));
  cv::ellipse(mask, cv::Point(100, 100), cv::Size(25, 25), 0, 180, 360, cv::Scalar(1), -1);
  const cv::Mat before = mask.clone();
  const Trimmed t = Trim(mask);
  ASSERT_EQ(t.n, 2);
  EXPECT_FALSE(t.trimmed[1]);
  EXPECT_EQ(t.stats.at<int>(1, cv::CC_STAT_AREA), cv::countNonZero(before));
}

TEST(RockRegions, AFlatBandAndAPairOfDomesAreNotTrimmed) {
  cv::Mat band(120, 200, CV_8U, cv::Scalar(0));
  cv::rectangle(band, cv::Rect(20, 60, 160, 10), cv::Scalar(1), -1);
  Trimmed t = Trim(band);
  ASSERT_EQ(t.n, 2);
  EXPECT_FALSE(t.trimmed[1]);
  EXPECT_EQ(t.stats.at<int>(1, cv::CC_STAT_WIDTH), 160);
  cv::Mat pair, edges;
  DrawPair(&pair, &edges);
  t = Trim(pair);
  ASSERT_EQ(t.n, 2);
  // Both domes reach the peak: only their tapering outer ends are cut (a few columns each).
  EXPECT_NEAR(t.stats.at<int>(1, cv::CC_STAT_LEFT), 50, 3);
  EXPECT_NEAR(t.stats.at<int>(1, cv::CC_STAT_WIDTH), 100, 6);
}

}  // namespace
}  // namespace terrafis::terrain
