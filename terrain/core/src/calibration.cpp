// Reading camera calibration files (OpenCV FileStorage YAML, as CameraRig::WriteCalibration writes
// them). The file is parsed with yaml-cpp and every field is checked here, so OpenCV's FileStorage
// parser, which crashes or silently misreads on malformed input, never sees it; a bad file gets one
// clear error naming the file, and the line and column where yaml-cpp knows them.
#include <yaml-cpp/yaml.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "terrafis/terrain/camera.h"

namespace terrafis::terrain {
namespace {

// Far above any real calibration (a few kB); bounds what a wrong path can make us read.
constexpr std::size_t kMaxCalibrationBytes = std::size_t{1} << 20;

std::string Number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// What a node holds, for "got …" in messages.
std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar: {
      std::string text = node.Scalar();
      if (text.size() > 40) text = text.substr(0, 40) + "...";
      return "'" + text + "'";
    }
    case YAML::NodeType::Sequence:
      return "a sequence";
    case YAML::NodeType::Map:
      return "a mapping";
    default:
      return "nothing";
  }
}

struct Matrix {
  int rows = 0, cols = 0;
  std::vector<double> data;  // row-major
  double At(int r, int c) const { return data[static_cast<std::size_t>(r) * cols + c]; }
};

class CalibrationReader {
 public:
  explicit CalibrationReader(std::string name) : name_(std::move(name)) {}
  const std::string& error() const { return error_; }

  bool Read(const YAML::Node& root, CameraRig* rig) {
    if (!root.IsMap())
      return FailAt(
          root, "a calibration must be a YAML mapping of names to values, got " + Describe(root));
    CameraRig r;
    long long width = 0, height = 0;
    if (!Integer(root, "image_width", true, 16, 4096, " pixels", &width) ||
        !Integer(root, "image_height", true, 16, 4096, " pixels", &height))
      return false;
    r.camera.width = static_cast<int>(width);
    r.camera.height = static_cast<int>(height);

    Matrix k;
    if (!MatrixField(root, "camera_matrix", true, &k) || !Intrinsics(root, k, &r.camera))
      return false;
    Matrix d;
    if (!MatrixField(root, "distortion_coefficients", false, &d)) return false;
    std::array<double, 5> coefficients{};
    if (!Distortion(root, "distortion_coefficients", d, &coefficients)) return false;
    r.camera.k1 = coefficients[0];
    r.camera.k2 = coefficients[1];
    r.camera.p1 = coefficients[2];
    r.camera.p2 = coefficients[3];
    r.camera.k3 = coefficients[4];

    if (!Real(root, "baseline", 0, 10, " m", &r.baseline) ||
        !Real(root, "camera_height", -100, 100, " m", &r.mount_height) ||
        !Real(root, "camera_forward", -100, 100, " m", &r.mount_forward) ||
        !Real(root, "camera_tilt_deg", -90, 90, " degrees", &r.tilt_deg))
      return false;
    long long stereo = -1;
    if (!Integer(root, "stereo", false, 0, 1, "", &stereo)) return false;
    if (stereo == 1 && !(r.baseline > 0))
      return FailAt(root["stereo"], "'stereo' is 1 but 'baseline' is missing or 0");
    if (stereo == 0 && r.baseline > 0)
      return FailAt(root["stereo"], "'stereo' is 0 but 'baseline' is " + Number(r.baseline));

    // The stereo and mounting matrices are not used here, but a file that has them malformed is
    // damaged: refuse it rather than let another reader trip over it.
    struct Shape {
      const char* key;
      int rows, cols;
    };
    for (const Shape& shape :
         {Shape{"M1", 3, 3}, Shape{"M2", 3, 3}, Shape{"R", 3, 3}, Shape{"T", 3, 1},
          Shape{"R1", 3, 3}, Shape{"R2", 3, 3}, Shape{"P1", 3, 4}, Shape{"P2", 3, 4},
          Shape{"Q", 4, 4}, Shape{"body_from_camera", 4, 4}}) {
      Matrix m;
      if (!MatrixField(root, shape.key, false, &m)) return false;
      if (m.rows != 0 && (m.rows != shape.rows || m.cols != shape.cols))
        return FailAt(root[shape.key], "'" + std::string(shape.key) + "' must be " +
                                           std::to_string(shape.rows) + "x" +
                                           std::to_string(shape.cols) + ", got " +
                                           std::to_string(m.rows) + "x" + std::to_string(m.cols));
    }
    for (const char* key : {"D1", "D2"}) {
      Matrix m;
      if (!MatrixField(root, key, false, &m) || !Distortion(root, key, m, &coefficients))
        return false;
    }
    std::string why;
    if (!r.camera.IsValid(&why)) return FailAt(root, why);
    *rig = r;
    return true;
  }

  bool FailAt(const YAML::Node& node, const std::string& message) {
    return FailAt(node.IsDefined() ? node.Mark() : YAML::Mark::null_mark(), message);
  }
  bool FailAt(const YAML::Mark& mark, const std::string& message) {
    error_ = name_;
    if (!mark.is_null() && mark.line >= 0)
      error_ += ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
    error_ += ": error: " + message;
    return false;
  }

 private:
  bool Missing(const char* key) {
    return FailAt(YAML::Mark::null_mark(), "missing '" + std::string(key) + "'");
  }

  // `label` names the field in messages when it is not a top-level key (a matrix's rows).
  bool Integer(const YAML::Node& root, const char* key, bool required, long long min, long long max,
               const char* unit, long long* out, std::string label = {}) {
    if (label.empty()) label = "'" + std::string(key) + "'";
    const YAML::Node node = root[key];
    if (!node.IsDefined()) return required ? Missing(key) : true;
    long long v = 0;
    if (!node.IsScalar() || !YAML::convert<long long>::decode(node, v))
      return FailAt(node, label + " must be an integer, got " + Describe(node));
    if (v < min || v > max)
      return FailAt(node, label + " must be within " + std::to_string(min) + ".." +
                              std::to_string(max) + unit + ", got " + std::to_string(v));
    *out = v;
    return true;
  }

  // Optional finite number within [min, max]; *out keeps its default when the key is absent.
  bool Real(const YAML::Node& root, const char* key, double min, double max, const char* unit,
            double* out) {
    const YAML::Node node = root[key];
    if (!node.IsDefined()) return true;
    double v = 0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, v) || !std::isfinite(v))
      return FailAt(node,
                    "'" + std::string(key) + "' must be a finite number, got " + Describe(node));
    if (v < min || v > max)
      return FailAt(node, "'" + std::string(key) + "' must be within " + Number(min) + ".." +
                              Number(max) + unit + ", got " + Number(v));
    *out = v;
    return true;
  }

  // An OpenCV matrix: a mapping with rows, cols, dt (one channel) and exactly rows*cols finite
  // numbers in data. Leaves *m empty (rows = 0) when the key is absent and not required.
  bool MatrixField(const YAML::Node& root, const char* key, bool required, Matrix* m) {
    const YAML::Node node = root[key];
    if (!node.IsDefined()) return required ? Missing(key) : true;
    const std::string what = "'" + std::string(key) + "'";
    if (!node.IsMap() || !node["rows"].IsDefined() || !node["cols"].IsDefined() ||
        !node["dt"].IsDefined() || !node["data"].IsDefined())
      return FailAt(node, what +
                              " must be an OpenCV matrix (a mapping with rows, cols, dt and "
                              "data), got " +
                              Describe(node));
    long long rows = 0, cols = 0;
    if (!Integer(node, "rows", true, 1, 16, "", &rows, what + " rows") ||
        !Integer(node, "cols", true, 1, 16, "", &cols, what + " cols"))
      return false;
    const YAML::Node dt = node["dt"];
    static const std::string kDepths = "ucwsifd";
    if (!dt.IsScalar() || dt.Scalar().size() != 1 ||
        kDepths.find(dt.Scalar()[0]) == std::string::npos)
      return FailAt(
          dt, what + " dt must be one of u, c, w, s, i, f, d (one channel), got " + Describe(dt));
    const YAML::Node data = node["data"];
    const std::size_t expected = static_cast<std::size_t>(rows * cols);
    if (!data.IsSequence())
      return FailAt(data, what + " data must be a sequence of numbers, got " + Describe(data));
    if (data.size() != expected)
      return FailAt(data, what + " data has " + std::to_string(data.size()) + " numbers, " +
                              std::to_string(rows) + "x" + std::to_string(cols) + " needs " +
                              std::to_string(expected));
    m->rows = static_cast<int>(rows);
    m->cols = static_cast<int>(cols);
    m->data.clear();
    for (std::size_t i = 0; i < expected; ++i) {
      const YAML::Node element = data[i];
      double v = 0;
      if (!element.IsScalar() || !YAML::convert<double>::decode(element, v) || !std::isfinite(v))
        return FailAt(element, what + " data[" + std::to_string(i) +
                                   "] must be a finite number, got " + Describe(element));
      m->data.push_back(v);
    }
    return true;
  }

  bool Intrinsics(const YAML::Node& root, const Matrix& k, PinholeCamera* camera) {
    const YAML::Node node = root["camera_matrix"];
    if (k.rows != 3 || k.cols != 3)
      return FailAt(node, "'camera_matrix' must be 3x3, got " + std::to_string(k.rows) + "x" +
                              std::to_string(k.cols));
    if (k.At(0, 1) != 0 || k.At(1, 0) != 0 || k.At(2, 0) != 0 || k.At(2, 1) != 0 || k.At(2, 2) != 1)
      return FailAt(node, "'camera_matrix' must have the form [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
    camera->fx = k.At(0, 0);
    camera->fy = k.At(1, 1);
    camera->cx = k.At(0, 2);
    camera->cy = k.At(1, 2);
    if (!(camera->fx >= 1 && camera->fx <= 1e6 && camera->fy >= 1 && camera->fy <= 1e6))
      return FailAt(node, "'camera_matrix' focal lengths must be within 1..1e+06 pixels, got fx " +
                              Number(camera->fx) + ", fy " + Number(camera->fy));
    if (!(camera->cx >= 0 && camera->cx <= camera->width && camera->cy >= 0 &&
          camera->cy <= camera->height))
      return FailAt(node, "'camera_matrix' principal point (" + Number(camera->cx) + ", " +
                              Number(camera->cy) + ") lies outside the " +
                              std::to_string(camera->width) + "x" + std::to_string(camera->height) +
                              " image");
    return true;
  }

  // OpenCV's 4, 5, 8, 12 or 14 coefficients as a row or a column; only k1 k2 p1 p2 k3 are
  // modelled, so the rational and thin-prism terms must be 0. An absent matrix means none.
  bool Distortion(const YAML::Node& root, const char* key, const Matrix& d,
                  std::array<double, 5>* out) {
    out->fill(0);
    if (d.rows == 0) return true;
    const YAML::Node node = root[key];
    const std::string what = "'" + std::string(key) + "'";
    const std::size_t n = d.data.size();
    if ((d.rows != 1 && d.cols != 1) || (n != 4 && n != 5 && n != 8 && n != 12 && n != 14))
      return FailAt(node, what + " must be 1xN or Nx1 with N = 4, 5, 8, 12 or 14, got " +
                              std::to_string(d.rows) + "x" + std::to_string(d.cols));
    for (std::size_t i = 0; i < n; ++i) {
      if (i >= 5 && d.data[i] != 0)
        return FailAt(node, what + " has a nonzero coefficient " + std::to_string(i + 1) + " (" +
                                Number(d.data[i]) +
                                "): only k1 k2 p1 p2 k3 are supported, the rest must be 0");
      if (std::abs(d.data[i]) > 100)
        return FailAt(node, what + " coefficient " + std::to_string(i + 1) + " is " +
                                Number(d.data[i]) + ", outside -100..100");
      if (i < 5) (*out)[i] = d.data[i];
    }
    return true;
  }

  std::string name_;
  std::string error_;
};

}  // namespace

bool ParseCalibration(const std::string& text, const std::string& name, CameraRig* rig,
                      std::string* error) {
  CalibrationReader reader(name);
  auto fail = [&](bool) {
    if (error) *error = reader.error();
    return false;
  };
  if (text.size() > kMaxCalibrationBytes)
    return fail(reader.FailAt(YAML::Mark::null_mark(), "calibration file is larger than 1 MiB"));
  // OpenCV writes "%YAML:1.0", a directive YAML itself spells "%YAML 1.0"; blank it out in place
  // so that line numbers stay right.
  std::string yaml = text;
  if (yaml.rfind("%YAML:", 0) == 0) {
    const std::size_t end = yaml.find('\n');
    yaml.replace(0, end == std::string::npos ? yaml.size() : end, "");
  }
  if (yaml.find('\0') != std::string::npos)
    return fail(reader.FailAt(YAML::Mark::null_mark(), "not a text file (contains NUL bytes)"));
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    return fail(reader.FailAt(e.mark, "malformed YAML: " + e.msg));
  }
  try {
    if (!reader.Read(root, rig)) return fail(false);
  } catch (const YAML::Exception& e) {
    return fail(reader.FailAt(e.mark, "malformed calibration: " + e.msg));
  }
  return true;
}

bool ReadCalibration(const std::string& path, CameraRig* rig, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = path + ": error: cannot read calibration: " + why;
    return false;
  };
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return fail("is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(std::strerror(errno));
  std::string text;
  char buffer[65536];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxCalibrationBytes) break;  // ParseCalibration says why
  }
  if (in.bad()) return fail("read error");
  return ParseCalibration(text, path, rig, error);
}

}  // namespace terrafis::terrain
