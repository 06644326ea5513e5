// The ground-plane fit of the stereo slope (Howard et al. 2001, Section 2.2): the 3-D ground
// points are thinned on a voxel grid (PCL VoxelGrid), then a plane is found by RANSAC (PCL
// SACSegmentation) and refitted to its inliers by least squares. The only file that sees PCL.
#include <pcl/ModelCoefficients.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <cmath>
#include <numbers>

#include "stereo_internal.h"

namespace terrafis::terrain::detail {

double GroundPlane::SlopeDeg() const {
  return std::acos(std::clamp(normal.z(), -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

GroundPlane FitGroundPlane(const std::vector<Eigen::Vector3f>& points, double voxel_size,
                           double inlier_distance, int max_iterations, double max_tilt_deg) {
  GroundPlane plane;
  if (points.size() < 3) return plane;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(points.size());
  for (const Eigen::Vector3f& p : points) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  pcl::PointCloud<pcl::PointXYZ>::Ptr thinned(new pcl::PointCloud<pcl::PointXYZ>);
  // Near ground is sampled far more densely than far ground (pixels per square metre fall with
  // range squared); the voxel grid evens that out, so that the fit weighs the whole view.
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  grid.setLeafSize(voxel_size, voxel_size, voxel_size);
  grid.filter(*thinned);
  if (thinned->size() < 10) return plane;

  pcl::SACSegmentation<pcl::PointXYZ> sac;
  sac.setOptimizeCoefficients(true);
  // A plane within max_tilt_deg of level: walls, tree trunks and rock faces are not ground.
  sac.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  sac.setAxis(Eigen::Vector3f(0, 0, 1));
  sac.setEpsAngle(max_tilt_deg * std::numbers::pi / 180.0);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setMaxIterations(max_iterations);
  sac.setDistanceThreshold(inlier_distance);
  sac.setInputCloud(thinned);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coefficients;
  sac.segment(inliers, coefficients);
  if (coefficients.values.size() != 4 || inliers.indices.size() < 10) return plane;
  Eigen::Vector3d n(coefficients.values[0], coefficients.values[1], coefficients.values[2]);
  double d = coefficients.values[3];
  const double norm = n.norm();
  if (!(norm > 0)) return plane;
  n /= norm;
  d /= norm;
  if (n.z() < 0) {
    n = -n;
    d = -d;
  }
  plane.ok = true;
  plane.normal = n;
  plane.offset = -d;  // PCL: n·p + d = 0
  plane.inliers = static_cast<int>(inliers.indices.size());
  return plane;
}

}  // namespace terrafis::terrain::detail
