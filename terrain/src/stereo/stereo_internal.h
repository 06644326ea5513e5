// Internals of the stereo terrain assessment shared by its few .cpp files: OpenCV types may appear
// here (this header is private to src/stereo/), PCL types may not (they stay in ground_plane.cpp).
#pragma once

#include <Eigen/Core>
#include <array>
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

// RANSAC plane (PCL SACSegmentation) after a voxel-grid downsample; `points` in the level frame.
GroundPlane FitGroundPlane(const std::vector<Eigen::Vector3f>& points, double voxel_size,
                           double inlier_distance);

// The disparity matcher with its settings applied (built once per assessor).
cv::Mat ComputeDisparityMat(const cv::Mat& left_gray, const cv::Mat& right_gray,
                            const DisparitySettings& settings);

}  // namespace terrafis::terrain::detail
