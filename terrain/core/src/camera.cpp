// Pinhole camera model, rig mounting and writing calibration files (OpenCV FileStorage YAML; the
// reader is in calibration.cpp).
#include "terrafis/terrain/camera.h"

#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>

#include "terrafis/terrain/atomic_file.h"

namespace terrafis::terrain {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}

PinholeCamera PinholeCamera::FromHorizontalFov(int width, int height, double hfov_deg) {
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 0.5 * width / std::tan(0.5 * hfov_deg * kDeg);
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  return c;
}

double PinholeCamera::HorizontalFovDeg() const { return 2 * std::atan(0.5 * width / fx) / kDeg; }
double PinholeCamera::VerticalFovDeg() const { return 2 * std::atan(0.5 * height / fy) / kDeg; }

Eigen::Vector2d PinholeCamera::Distort(const Eigen::Vector2d& n) const {
  const double x = n.x(), y = n.y(), r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

Eigen::Vector2d PinholeCamera::Undistort(const Eigen::Vector2d& d) const {
  if (!HasDistortion()) return d;
  Eigen::Vector2d n = d;
  for (int k = 0; k < 20; ++k) {
    const double x = n.x(), y = n.y(), r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double tx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                 ty = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    n = {(d.x() - tx) / radial, (d.y() - ty) / radial};
  }
  return n;
}

Eigen::Vector3d PinholeCamera::PixelRay(double u, double v) const {
  const Eigen::Vector2d n = Undistort({(u - cx) / fx, (v - cy) / fy});
  return {n.x(), n.y(), 1.0};
}

bool PinholeCamera::Project(const Eigen::Vector3d& p, Eigen::Vector2d* pixel) const {
  if (p.z() <= 1e-9) return false;
  const Eigen::Vector2d d = Distort({p.x() / p.z(), p.y() / p.z()});
  *pixel = {fx * d.x() + cx, fy * d.y() + cy};
  return true;
}

bool PinholeCamera::IsValid(std::string* why) const {
  if (width < 16 || height < 16 || width > 4096 || height > 4096) {
    if (why) *why = "image size must be within 16..4096 pixels";
    return false;
  }
  if (!(fx > 0) || !(fy > 0) || !std::isfinite(cx) || !std::isfinite(cy)) {
    if (why) *why = "focal lengths must be > 0 and the principal point finite";
    return false;
  }
  return true;
}

Eigen::Isometry3d CameraRig::BodyFromCamera(int index) const {
  const double t = tilt_deg * kDeg;
  // Columns: camera x (right), y (down), z (forward) expressed in the body frame, pitched down by
  // t.
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, -1, 0);
  R.col(2) = Eigen::Vector3d(std::cos(t), 0, -std::sin(t));
  R.col(1) = R.col(2).cross(R.col(0));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  const double lateral = IsStereo() ? (index == 0 ? 0.5 * baseline : -0.5 * baseline) : 0.0;
  T.translation() = Eigen::Vector3d(mount_forward, lateral, mount_height);
  if (yaw_deg != 0) {
    // The rig turns as a whole about the vertical through the robot's centre.
    const Eigen::Isometry3d turn(Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()));
    T = turn * T;
  }
  return T;
}

bool CameraRig::WriteCalibration(const std::string& path, std::string* error) const {
  // Built in memory and written by the atomic writer: FileStorage's own file output would leave a
  // half-written file on a full disk without saying so.
  std::string text;
  try {
    cv::FileStorage fs(
        ".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    const cv::Mat K =
        (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
    const cv::Mat D =
        (cv::Mat_<double>(1, 5) << camera.k1, camera.k2, camera.p1, camera.p2, camera.k3);
    fs << "image_width" << camera.width << "image_height" << camera.height;
    fs << "camera_matrix" << K << "distortion_coefficients" << D;
    fs << "stereo" << (IsStereo() ? 1 : 0);
    if (IsStereo()) {
      // Rectified horizontal pair: x_right = R x_left + T with R = I, T = (-baseline, 0, 0).
      const cv::Mat R = cv::Mat::eye(3, 3, CV_64F);
      const cv::Mat T = (cv::Mat_<double>(3, 1) << -baseline, 0, 0);
      cv::Mat P1 = cv::Mat::zeros(3, 4, CV_64F), P2;
      K.copyTo(P1(cv::Rect(0, 0, 3, 3)));
      P2 = P1.clone();
      P2.at<double>(0, 3) = -camera.fx * baseline;
      const cv::Mat Q = (cv::Mat_<double>(4, 4) << 1, 0, 0, -camera.cx, 0, 1, 0, -camera.cy, 0, 0,
                         0, camera.fx, 0, 0, 1.0 / baseline, 0);
      fs << "M1" << K << "D1" << D << "M2" << K << "D2" << D << "R" << R << "T" << T;
      fs << "R1" << R << "R2" << R << "P1" << P1 << "P2" << P2 << "Q" << Q << "baseline"
         << baseline;
    }
    fs << "camera_height" << mount_height << "camera_forward" << mount_forward << "camera_tilt_deg"
       << tilt_deg;
    const Eigen::Matrix4d B = BodyFromCamera(0).matrix();
    cv::Mat Bm(4, 4, CV_64F);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) Bm.at<double>(r, c) = B(r, c);
    fs << "body_from_camera" << Bm;
    if (!name.empty() || yaw_deg != 0) fs << "rig_name" << name << "rig_yaw_deg" << yaw_deg;
    text = fs.releaseAndGetString();
  } catch (const cv::Exception& e) {
    if (error) *error = path + ": cannot write: " + e.what();
    return false;
  }
  return WriteFileAtomically(path, text, error);
}

}  // namespace terrafis::terrain
