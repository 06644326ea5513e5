// Internals of the stereo terrain assessment shared by its few .cpp files: OpenCV types may appear
// here (this header is private to src/stereo/), PCL types may not (they stay in ground_plane.cpp).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "terrafis/terrain/terrain_assessment.h"

namespace terrafis::terrain::detail {

// A plane n·p = offset in the level frame (x forward, y left, z up against gravity), unit normal
// with n.z > 0.
struct GroundPlane {
  bool ok = false;
  Eigen::Vector3d normal{0, 0, 1};
  double offset = 0;
  int inliers = 0;
  double SlopeDeg() const;
  double HeightAbove(const Eigen::Vector3d& p) const { return normal.dot(p) - offset; }
};

// RANSAC plane (PCL SACSegmentation, `max_iterations`, within `max_tilt_deg` of level) after a
// voxel-grid downsample; `points` in the level frame.
GroundPlane FitGroundPlane(const std::vector<Eigen::Vector3f>& points, double voxel_size,
                           double inlier_distance, int max_iterations, double max_tilt_deg);

// The disparity matcher with its settings applied (built once per assessor).
cv::Mat ComputeDisparityMat(const cv::Mat& left_gray, const cv::Mat& right_gray,
                            const DisparitySettings& settings);

// Rocks lying side by side at the same range touch in the image and in depth, so neither a depth
// step nor an edge (seeds are never cut) separates them, and the merged pair is wider than any
// single rock (it then fails the aspect test, or matches neither rock). Seen from the side each
// rock is a dome: the pixel count per image column falls between two of them, and the column where
// they meet lies on their outlines (a Canny edge). A component is cut at the column where that
// count drops below half the lower of the two peaks either side and at least half of the
// column's pixels are on an edge, recursively, as long as both parts keep `min_pixels`. A single
// rock's profile has one peak and a flat band of ground a level one, so neither is cut. Restats
// `stats` to the new labels and returns the new label count.
// `labels` (CV_32S) and `stats` are connectedComponentsWithStats output with `n` labels;
// `silhouettes` (CV_8U) is non-zero on the dilated Canny edges.
int SplitAtNecks(const cv::Mat& silhouettes, cv::Mat* labels, cv::Mat* stats, int n,
                 int min_pixels);

// A rock's component often carries a tail: a strip of barely resolved ground along a row joined to
// its foot (SGBM's horizontal paths smear a near rock's disparity over the ground beside it, and
// at range the strip is raised as much as the rock's lower half). The tail makes the component too
// wide for one rock, and the aspect test then drops the rock with it. In a component too wide for
// one rock (under a third as tall as wide), the columns at either end holding under a third of
// the tallest column's pixels are dropped (set to label 0): a dome's profile rises to its peak
// within a few columns, a tail stays low. A flat band of ground has no peak to keep and is left as
// it is, as are rocks that pass the aspect test. Restats `stats` for the trimmed labels and returns
// per label whether it was trimmed.
// `labels` (CV_32S) and `stats` are connectedComponentsWithStats output with `n` labels.
std::vector<std::uint8_t> TrimThinEnds(cv::Mat* labels, cv::Mat* stats, int n);

}  // namespace terrafis::terrain::detail
