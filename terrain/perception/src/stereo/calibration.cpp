// Stereo calibration files for the terrain assessment: every field the pipeline uses is read and
// checked (presence, shape, finite values, a proper rotation, a positive baseline) before any
// OpenCV computation sees it, so that a bad file gives one clear message naming the file and field.
#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <sstream>

#include "stereo_internal.h"

namespace terrafis::terrain {

namespace {

bool AllFinite(const cv::Mat& m) {
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c)
      if (!std::isfinite(m.at<double>(r, c))) return false;
  return true;
}

// Reads a matrix field; `rows`/`cols` < 0 accept any size. Empty `why` = absent and optional.
enum class Field { kMissing, kOk, kBad };
Field ReadMatrix(const cv::FileStorage& fs, const char* key, int rows, int cols, cv::Mat* out,
                 std::string* why) {
  const cv::FileNode node = fs[key];
  if (node.empty()) return Field::kMissing;
  if (!node.isMap()) {
    *why = std::string("'") + key + "' is not a matrix";
    return Field::kBad;
  }
  cv::Mat m;
  node >> m;
  if (m.empty() || m.channels() != 1) {
    *why = std::string("'") + key + "' is not a matrix";
    return Field::kBad;
  }
  m.convertTo(m, CV_64F);
  if ((rows >= 0 && m.rows != rows) || (cols >= 0 && m.cols != cols)) {
    *why = std::string("'") + key + "' must be " + std::to_string(rows) + "x" +
           std::to_string(cols) + ", not " + std::to_string(m.rows) + "x" + std::to_string(m.cols);
    return Field::kBad;
  }
  if (!AllFinite(m)) {
    *why = std::string("'") + key + "' has a value that is not a finite number";
    return Field::kBad;
  }
  *out = m;
  return Field::kOk;
}

bool ReadNumber(const cv::FileStorage& fs, const char* key, double* out, std::string* why) {
  const cv::FileNode node = fs[key];
  if (node.empty()) return false;
  if (!node.isReal() && !node.isInt()) {
    *why = std::string("'") + key + "' is not a number";
    return false;
  }
  *out = static_cast<double>(node);
  if (!std::isfinite(*out)) {
    *why = std::string("'") + key + "' is not a finite number";
    return false;
  }
  return true;
}

bool IntrinsicsFrom(const cv::Mat& K, const cv::Mat& D, const char* key, int width, int height,
                    PinholeCamera* camera, std::string* why) {
  if (K.at<double>(2, 0) != 0 || K.at<double>(2, 1) != 0 || K.at<double>(2, 2) != 1 ||
      K.at<double>(1, 0) != 0) {
    *why = std::string("'") + key + "' is not a camera matrix (last row must be 0 0 1)";
    return false;
  }
  camera->width = width;
  camera->height = height;
  camera->fx = K.at<double>(0, 0);
  camera->fy = K.at<double>(1, 1);
  camera->cx = K.at<double>(0, 2);
  camera->cy = K.at<double>(1, 2);
  if (!(camera->fx > 0) || !(camera->fy > 0)) {
    *why = std::string("'") + key + "' has a focal length that is not positive";
    return false;
  }
  const double* d = D.empty() ? nullptr : D.ptr<double>();
  const int n = D.empty() ? 0 : static_cast<int>(D.total());
  camera->k1 = n > 0 ? d[0] : 0;
  camera->k2 = n > 1 ? d[1] : 0;
  camera->p1 = n > 2 ? d[2] : 0;
  camera->p2 = n > 3 ? d[3] : 0;
  camera->k3 = n > 4 ? d[4] : 0;
  return true;
}

// The `rover` map: every field required, each a positive number in a plausible range.
bool ReadRoverNode(const cv::FileNode& node, RoverProfile* rover, std::string* why) {
  if (!node.isMap()) {
    *why = "'rover' is not a map (clearance, wheel_diameter, width, rated_slope_deg)";
    return false;
  }
  struct FieldSpec {
    const char* key;
    double* value;
    double max;
    const char* unit;
  };
  const FieldSpec fields[] = {{"clearance", &rover->clearance, 5, " m"},
                              {"wheel_diameter", &rover->wheel_diameter, 5, " m"},
                              {"width", &rover->width, 10, " m"},
                              {"rated_slope_deg", &rover->rated_slope_deg, 90, " degrees"}};
  for (const FieldSpec& f : fields) {
    const cv::FileNode v = node[f.key];
    if (v.empty()) {
      *why = std::string("'rover' lacks '") + f.key + "'";
      return false;
    }
    if (!v.isReal() && !v.isInt()) {
      *why = std::string("'rover.") + f.key + "' is not a number";
      return false;
    }
    *f.value = static_cast<double>(v);
    if (!std::isfinite(*f.value) || !(*f.value > 0) || *f.value > f.max) {
      *why = std::string("'rover.") + f.key + "' must lie within (0, " +
             std::to_string(int(f.max)) + "]" + f.unit;
      return false;
    }
  }
  return rover->IsValid(why);
}

// The file's text after the checks every FileStorage file gets here: readable, not empty, text,
// and YAML, XML or JSON by its first bytes (anything else is refused rather than left to OpenCV's
// parser's internal messages).
bool ReadStorageText(const std::string& path, const char* what, std::string* text,
                     std::string* why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *why = std::string("cannot read ") + what;
    return false;
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  *text = buffer.str();
  if (text->empty()) {
    *why = std::string(what) + " file is empty";
    return false;
  }
  if (text->find('\0') != std::string::npos) {
    *why = std::string("malformed ") + what + ": not a text file";
    return false;
  }
  const std::size_t first = text->find_first_not_of(" \t\r\n");
  const bool yaml = text->rfind("%YAML", 0) == 0, xml = text->rfind("<?xml", 0) == 0,
             json = first != std::string::npos && (*text)[first] == '{';
  if (!yaml && !xml && !json) {
    *why = std::string("malformed ") + what +
           ": expected OpenCV FileStorage YAML (starting with %YAML)";
    return false;
  }
  return true;
}

}  // namespace

bool RoverProfile::IsValid(std::string* why) const {
  auto fail = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  for (const double v : {clearance, wheel_diameter, width, rated_slope_deg})
    if (!std::isfinite(v) || !(v > 0)) return fail("rover profile values must be finite and > 0");
  if (rated_slope_deg >= 90) return fail("rover rated_slope_deg must be < 90");
  return true;
}

bool ReadRoverProfile(const std::string& path, RoverProfile* rover, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = path + ": " + why;
    return false;
  };
  std::string text, why;
  if (!ReadStorageText(path, "rover profile", &text, &why)) return fail(why);
  try {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (!fs.isOpened()) return fail("malformed rover profile: cannot parse");
    if (fs["rover"].empty())
      return fail(
          "no 'rover' map (clearance, wheel_diameter, width, "
          "rated_slope_deg)");
    RoverProfile r;
    if (!ReadRoverNode(fs["rover"], &r, &why)) return fail(why);
    *rover = r;
  } catch (const cv::Exception&) {
    return fail("malformed rover profile: cannot parse");
  }
  return true;
}

StereoCalibration StereoCalibration::FromRig(const CameraRig& rig) {
  StereoCalibration c;
  c.rig = rig;
  c.right = rig.camera;
  c.T[0] = -rig.baseline;
  c.rectified = !rig.camera.HasDistortion();
  return c;
}

bool StereoCalibration::IsValid(std::string* why) const {
  std::string reason;
  if (!rig.camera.IsValid(&reason) || !right.IsValid(&reason)) {
    if (why) *why = reason;
    return false;
  }
  if (right.width != rig.camera.width || right.height != rig.camera.height) {
    if (why) *why = "left and right cameras have different image sizes";
    return false;
  }
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> r(R);
  if (!r.allFinite() || (r * r.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 ||
      std::abs(r.determinant() - 1) > 1e-3) {
    if (why) *why = "R is not a rotation matrix";
    return false;
  }
  const Eigen::Vector3d t(T[0], T[1], T[2]);
  if (!t.allFinite() || !(t.norm() > 1e-6)) {
    if (why) *why = "the baseline (T) must be a non-zero vector";
    return false;
  }
  if (!(t.x() < 0) || std::abs(t.x()) < 0.5 * t.norm()) {
    if (why) *why = "the right camera must lie to the right of the left one (T.x < 0)";
    return false;
  }
  return true;
}

bool ReadStereoCalibration(const std::string& path, StereoCalibration* calibration,
                           std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = path + ": " + why;
    return false;
  };
  std::string text, read_why;
  if (!ReadStorageText(path, "calibration", &text, &read_why)) return fail(read_why);

  StereoCalibration c;
  try {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (!fs.isOpened()) return fail("malformed calibration: cannot parse");
    std::string why;
    double w = 0, h = 0;
    if (!ReadNumber(fs, "image_width", &w, &why))
      return fail(why.empty() ? "calibration lacks 'image_width'" : why);
    if (!ReadNumber(fs, "image_height", &h, &why))
      return fail(why.empty() ? "calibration lacks 'image_height'" : why);
    if (w != std::floor(w) || h != std::floor(h) || w < 16 || h < 16 || w > 4096 || h > 4096)
      return fail("image_width and image_height must be whole numbers within 16..4096");
    const int width = static_cast<int>(w), height = static_cast<int>(h);

    cv::Mat M1, D1, M2, D2, Rm, Tm;
    auto need = [&](const char* key, const char* alt, int rows, int cols, cv::Mat* m,
                    const char* what) -> bool {
      Field f = ReadMatrix(fs, key, rows, cols, m, &why);
      if (f == Field::kMissing && alt) f = ReadMatrix(fs, alt, rows, cols, m, &why);
      if (f == Field::kOk) return true;
      if (f == Field::kMissing) why = std::string("calibration lacks '") + key + "' (" + what + ")";
      return false;
    };
    auto optional_distortion = [&](const char* key, const char* alt, cv::Mat* m) -> bool {
      Field f = ReadMatrix(fs, key, -1, -1, m, &why);
      if (f == Field::kMissing && alt) f = ReadMatrix(fs, alt, -1, -1, m, &why);
      if (f == Field::kBad) return false;
      if (f == Field::kOk) {
        const int n = static_cast<int>(m->total());
        if ((m->rows != 1 && m->cols != 1) || (n != 4 && n != 5 && n != 8)) {
          why = std::string("'") + key + "' must hold 4, 5 or 8 coefficients";
          return false;
        }
        if (n == 8 && (m->at<double>(5) != 0 || m->at<double>(6) != 0 || m->at<double>(7) != 0)) {
          why = std::string("'") + key + "': the rational model (k4..k6) is not supported";
          return false;
        }
      }
      return true;
    };
    if (!need("M1", "camera_matrix", 3, 3, &M1, "left camera matrix, 3x3")) return fail(why);
    if (!optional_distortion("D1", "distortion_coefficients", &D1)) return fail(why);
    if (!IntrinsicsFrom(M1, D1, "M1", width, height, &c.rig.camera, &why)) return fail(why);

    const bool has_extrinsics = !fs["R"].empty() || !fs["T"].empty() || !fs["M2"].empty();
    if (has_extrinsics) {
      if (!need("M2", nullptr, 3, 3, &M2, "right camera matrix, 3x3")) return fail(why);
      if (!optional_distortion("D2", nullptr, &D2)) return fail(why);
      if (!IntrinsicsFrom(M2, D2, "M2", width, height, &c.right, &why)) return fail(why);
      if (!need("R", nullptr, 3, 3, &Rm, "rotation left to right, 3x3")) return fail(why);
      if (!need("T", nullptr, -1, -1, &Tm, "translation left to right, 3x1, metres"))
        return fail(why);
      if (Tm.total() != 3) return fail("'T' must hold 3 values");
      for (int i = 0; i < 9; ++i) c.R[i] = Rm.at<double>(i / 3, i % 3);
      for (int i = 0; i < 3; ++i) c.T[i] = Tm.at<double>(i);
    } else {
      double baseline = 0;
      if (!ReadNumber(fs, "baseline", &baseline, &why))
        return fail(why.empty() ? "calibration lacks 'baseline' (or M2, D2, R, T): not a stereo "
                                  "calibration"
                                : why);
      if (!(baseline > 0)) return fail("'baseline' must be > 0");
      c.right = c.rig.camera;
      c.T[0] = -baseline;
    }
    double tilt = 0, camera_height = 0;
    if (!ReadNumber(fs, "camera_tilt_deg", &tilt, &why))
      return fail(why.empty() ? "calibration lacks 'camera_tilt_deg' (the mounting tilt the slope "
                                "is measured against)"
                              : why);
    if (!ReadNumber(fs, "camera_height", &camera_height, &why))
      return fail(why.empty() ? "calibration lacks 'camera_height' (metres above the ground)"
                              : why);
    if (std::abs(tilt) >= 90) return fail("'camera_tilt_deg' must lie within -90..90");
    if (!(camera_height > 0)) return fail("'camera_height' must be > 0");
    double forward = 0;
    if (ReadNumber(fs, "camera_forward", &forward, &why)) c.rig.mount_forward = forward;
    if (!why.empty()) return fail(why);
    c.rig.tilt_deg = tilt;
    c.rig.mount_height = camera_height;
    if (!fs["rover"].empty()) {
      if (!ReadRoverNode(fs["rover"], &c.rover, &why)) return fail(why);
      c.has_rover = true;
    }
  } catch (const cv::Exception&) {
    return fail("malformed calibration: cannot parse");
  }
  const Eigen::Vector3d t(c.T[0], c.T[1], c.T[2]);
  c.rig.baseline = t.norm();
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> r(c.R);
  const PinholeCamera& L = c.rig.camera;
  const PinholeCamera& Rc = c.right;
  c.rectified = !L.HasDistortion() && !Rc.HasDistortion() && L.fx == Rc.fx && L.fy == Rc.fy &&
                L.cx == Rc.cx && L.cy == Rc.cy && (r - Eigen::Matrix3d::Identity()).norm() < 1e-9 &&
                std::abs(t.y()) < 1e-9 && std::abs(t.z()) < 1e-9;
  std::string why;
  if (!c.IsValid(&why)) return fail(why);
  *calibration = c;
  return true;
}

}  // namespace terrafis::terrain
