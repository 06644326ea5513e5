// Camera models: pinhole with optional OpenCV-style radial/tangential distortion,
// mono or stereo rigs mounted on the robot, and their calibration in OpenCV FileStorage YAML.
//
// Frames: world x east, y north, z up; robot body x forward, y left, z up (origin on the ground
// under the centre of the wheel axle); camera as in OpenCV: x right, y down, z along the optical
// axis. Pixel coordinates follow OpenCV: the centre of the top-left pixel is (0, 0).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace terrafis::terrain {

struct PinholeCamera {
  int width = 640, height = 480;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;

  // Square pixels, principal point at the image centre, focal length from the horizontal FOV.
  static PinholeCamera FromHorizontalFov(int width, int height, double hfov_deg);
  bool HasDistortion() const { return k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0 || k3 != 0; }
  double HorizontalFovDeg() const;
  double VerticalFovDeg() const;
  // Applies the distortion model to normalised coordinates (x/z, y/z).
  Eigen::Vector2d Distort(const Eigen::Vector2d& normalized) const;
  // Inverse of Distort by fixed-point iteration (as OpenCV's undistortPoints does).
  Eigen::Vector2d Undistort(const Eigen::Vector2d& distorted) const;
  // Ray (z = 1) through a pixel, distortion removed.
  Eigen::Vector3d PixelRay(double u, double v) const;
  // Projects a point in this camera's frame; false when it is behind the camera.
  bool Project(const Eigen::Vector3d& p_camera, Eigen::Vector2d* pixel) const;
  bool IsValid(std::string* why) const;
};

// A mono camera or a rectified horizontal stereo pair on the robot.
struct CameraRig {
  PinholeCamera camera;  // both cameras of a stereo pair share intrinsics
  double baseline = 0;   // 0 = mono
  double mount_height = 0.6, mount_forward = 0.2, tilt_deg = 10;
  // Turn of the whole rig about the body's vertical axis (left positive), for rigs that look into
  // a side sector; `name` labels its files ("front", "left", ...; empty for a single rig).
  double yaw_deg = 0;
  std::string name;

  bool IsStereo() const { return baseline > 0; }
  // Pose of camera `index` (0 = left / mono, 1 = right) in the body frame: maps camera → body.
  Eigen::Isometry3d BodyFromCamera(int index) const;
  // Writes the calibration (OpenCV FileStorage YAML): camera_matrix, distortion_coefficients,
  // image_width/height; for stereo also M1 D1 M2 D2 R T R1 R2 P1 P2 Q (x_right = R x_left + T);
  // mounting: camera_height, camera_forward, camera_tilt_deg, body_from_camera (4x4).
  bool WriteCalibration(const std::string& path, std::string* error) const;
};

// Reads the intrinsics and mounting of a calibration written by WriteCalibration (or any OpenCV
// FileStorage YAML camera file with camera_matrix / distortion_coefficients / image_width /
// image_height). Every field is checked (types, matrix sizes, finite and plausible values); on a
// bad file returns false with *error = "PATH[:LINE:COL]: error: MESSAGE".
bool ReadCalibration(const std::string& path, CameraRig* rig, std::string* error);
// As ReadCalibration, from the file's text already in memory; `name` names it in errors.
bool ParseCalibration(const std::string& text, const std::string& name, CameraRig* rig,
                      std::string* error);

}  // namespace terrafis::terrain
