// The cut of a row of touching rocks (detail::SplitAtNecks): two domes side by side whose contact
// column lies on their outlines are cut there; a single dome, a flat band of ground and a pair
// whose contact shows no edge are not.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "../../terrain/src/stereo/stereo_internal.h"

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

}  // namespace
}  // namespace terrafis::terrain
