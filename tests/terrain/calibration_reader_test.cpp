// The calibration reader (ReadCalibration / ParseCalibration): files written by WriteCalibration
// read back exactly, and every kind of bad field is refused with one clear error naming the file,
// before OpenCV sees anything.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "terrafis/terrain/camera.h"

namespace terrafis::terrain {
namespace {

namespace fs = std::filesystem;

class CalibrationReader : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("terrafis_calibration_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  // The error ReadCalibration gives for `text` written to cal.yaml ("" if it succeeds).
  std::string ErrorFor(const std::string& text) {
    const std::string path = Write("cal.yaml", text);
    CameraRig rig;
    std::string error;
    if (ReadCalibration(path, &rig, &error)) return "";
    const std::string prefix = path;
    EXPECT_EQ(error.rfind(prefix, 0), 0u) << error;
    return error.substr(prefix.size());
  }

  fs::path dir_;
};

// A calibration in OpenCV's own layout, as cv::FileStorage writes it.
const std::string kHeader = "%YAML:1.0\n---\n";
const std::string kSize = "image_width: 640\nimage_height: 480\n";
const std::string kMatrix =
    "camera_matrix: !!opencv-matrix\n"
    "   rows: 3\n"
    "   cols: 3\n"
    "   dt: d\n"
    "   data: [ 500., 0., 319.5, 0., 510., 239.5, 0., 0., 1. ]\n";
const std::string kDistortion =
    "distortion_coefficients: !!opencv-matrix\n"
    "   rows: 1\n"
    "   cols: 5\n"
    "   dt: d\n"
    "   data: [ 0.1, -0.05, 0.001, 0.002, 0.01 ]\n";

std::string Good() { return kHeader + kSize + kMatrix + kDistortion; }

TEST_F(CalibrationReader, ReadsWhatWriteCalibrationWrote) {
  for (double baseline : {0.0, 0.12}) {
    CameraRig written;
    written.camera = PinholeCamera::FromHorizontalFov(320, 240, 70);
    written.camera.k1 = -0.2;
    written.camera.p2 = 0.001;
    written.baseline = baseline;
    written.mount_height = 0.75;
    written.mount_forward = -0.1;
    written.tilt_deg = 15;
    const std::string path = (dir_ / "written.yaml").string();
    std::string error;
    ASSERT_TRUE(written.WriteCalibration(path, &error)) << error;
    CameraRig read;
    ASSERT_TRUE(ReadCalibration(path, &read, &error)) << error;
    EXPECT_EQ(read.camera.width, 320);
    EXPECT_EQ(read.camera.height, 240);
    EXPECT_DOUBLE_EQ(read.camera.fx, written.camera.fx);
    EXPECT_DOUBLE_EQ(read.camera.fy, written.camera.fy);
    EXPECT_DOUBLE_EQ(read.camera.cx, 159.5);
    EXPECT_DOUBLE_EQ(read.camera.cy, 119.5);
    EXPECT_DOUBLE_EQ(read.camera.k1, -0.2);
    EXPECT_DOUBLE_EQ(read.camera.p2, 0.001);
    EXPECT_DOUBLE_EQ(read.baseline, baseline);
    EXPECT_DOUBLE_EQ(read.mount_height, 0.75);
    EXPECT_DOUBLE_EQ(read.mount_forward, -0.1);
    EXPECT_DOUBLE_EQ(read.tilt_deg, 15);
    // Nothing but the calibration itself is left in the directory.
    EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
  }
}

TEST_F(CalibrationReader, ReadsAHandWrittenOpenCvFile) {
  const std::string path = Write("cal.yaml", Good() + "stereo: 1\nbaseline: 0.25\n");
  CameraRig rig;
  std::string error;
  ASSERT_TRUE(ReadCalibration(path, &rig, &error)) << error;
  EXPECT_DOUBLE_EQ(rig.camera.fx, 500);
  EXPECT_DOUBLE_EQ(rig.camera.fy, 510);
  EXPECT_DOUBLE_EQ(rig.camera.k1, 0.1);
  EXPECT_DOUBLE_EQ(rig.camera.k2, -0.05);
  EXPECT_DOUBLE_EQ(rig.camera.p1, 0.001);
  EXPECT_DOUBLE_EQ(rig.camera.p2, 0.002);
  EXPECT_DOUBLE_EQ(rig.camera.k3, 0.01);
  EXPECT_DOUBLE_EQ(rig.baseline, 0.25);
  // Defaults stay for absent mounting fields; 4 coefficients (no k3) and a column are fine too.
  EXPECT_DOUBLE_EQ(rig.mount_height, CameraRig().mount_height);
  EXPECT_EQ(ErrorFor(kHeader + kSize + kMatrix +
                     "distortion_coefficients: !!opencv-matrix\n"
                     "   rows: 4\n   cols: 1\n   dt: f\n   data: [ 0.1, 0, 0, 0 ]\n"),
            "");
}

TEST_F(CalibrationReader, FileLevelErrors) {
  CameraRig rig;
  std::string error;
  const std::string missing = (dir_ / "none.yaml").string();
  EXPECT_FALSE(ReadCalibration(missing, &rig, &error));
  EXPECT_EQ(error, missing + ": error: cannot read calibration: No such file or directory");
  EXPECT_FALSE(ReadCalibration(dir_.string(), &rig, &error));
  EXPECT_EQ(error, dir_.string() + ": error: cannot read calibration: is a directory");
  EXPECT_EQ(ErrorFor(""),
            ": error: a calibration must be a YAML mapping of names to values, got nothing");
  EXPECT_EQ(ErrorFor("- 1\n- 2\n"),
            ":1:1: error: a calibration must be a YAML mapping of names to values, got a sequence");
  EXPECT_EQ(ErrorFor(std::string("\x89PNG\r\n\x1a\n\0\0\0", 11)),
            ": error: not a text file (contains NUL bytes)");
  EXPECT_EQ(ErrorFor(std::string(2 << 20, '#')), ": error: calibration file is larger than 1 MiB");
  EXPECT_EQ(ErrorFor(kHeader + "image_width: [640\nimage_height: 480\n"),
            ":4:13: error: malformed YAML: end of sequence flow not found");
}

TEST_F(CalibrationReader, MissingAndMistypedScalars) {
  EXPECT_EQ(ErrorFor(kHeader + "image_height: 480\n" + kMatrix), ": error: missing 'image_width'");
  EXPECT_EQ(ErrorFor(kHeader + kSize), ": error: missing 'camera_matrix'");
  EXPECT_EQ(ErrorFor(kHeader + "image_width: abc\nimage_height: 480\n" + kMatrix),
            ":3:14: error: 'image_width' must be an integer, got 'abc'");
  EXPECT_EQ(ErrorFor(kHeader + "image_width: 640.5\nimage_height: 480\n" + kMatrix),
            ":3:14: error: 'image_width' must be an integer, got '640.5'");
  EXPECT_EQ(ErrorFor(kHeader + "image_width: 640\nimage_height: [480]\n" + kMatrix),
            ":4:15: error: 'image_height' must be an integer, got a sequence");
  EXPECT_EQ(ErrorFor(kHeader + "image_width: 10\nimage_height: 480\n" + kMatrix),
            ":3:14: error: 'image_width' must be within 16..4096 pixels, got 10");
  EXPECT_EQ(ErrorFor(kHeader + "image_width: 99999999999999999999\nimage_height: 480\n" + kMatrix),
            ":3:14: error: 'image_width' must be an integer, got '99999999999999999999'");
  EXPECT_EQ(ErrorFor(Good() + "baseline: .nan\n"),
            ":15:11: error: 'baseline' must be a finite number, got '.nan'");
  EXPECT_EQ(ErrorFor(Good() + "baseline: -0.1\n"),
            ":15:11: error: 'baseline' must be within 0..10 m, got -0.1");
  EXPECT_EQ(ErrorFor(Good() + "camera_height: .inf\n"),
            ":15:16: error: 'camera_height' must be a finite number, got '.inf'");
  EXPECT_EQ(ErrorFor(Good() + "camera_tilt_deg: 120\n"),
            ":15:18: error: 'camera_tilt_deg' must be within -90..90 degrees, got 120");
  EXPECT_EQ(ErrorFor(Good() + "stereo: 1\n"),
            ":15:9: error: 'stereo' is 1 but 'baseline' is missing or 0");
  EXPECT_EQ(ErrorFor(Good() + "stereo: 0\nbaseline: 0.2\n"),
            ":15:9: error: 'stereo' is 0 but 'baseline' is 0.2");
  EXPECT_EQ(ErrorFor(Good() + "stereo: 2\n"), ":15:9: error: 'stereo' must be within 0..1, got 2");
}

std::string CameraMatrix(const std::string& rows, const std::string& cols, const std::string& dt,
                         const std::string& data) {
  return "camera_matrix: !!opencv-matrix\n   rows: " + rows + "\n   cols: " + cols +
         "\n   dt: " + dt + "\n   data: " + data + "\n";
}

TEST_F(CalibrationReader, MalformedMatrices) {
  const std::string nine = "[ 500., 0., 319.5, 0., 510., 239.5, 0., 0., 1. ]";
  auto with = [&](const std::string& matrix) { return ErrorFor(kHeader + kSize + matrix); };
  EXPECT_EQ(with("camera_matrix: 5\n"),
            ":5:16: error: 'camera_matrix' must be an OpenCV matrix (a mapping with rows, cols, dt "
            "and data), got '5'");
  EXPECT_EQ(with("camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"),
            ":5:16: error: 'camera_matrix' must be an OpenCV matrix (a mapping with rows, cols, dt "
            "and data), got a mapping");
  EXPECT_EQ(with(CameraMatrix("2", "3", "d", "[ 1, 0, 0, 0, 1, 0 ]")),
            ":5:16: error: 'camera_matrix' must be 3x3, got 2x3");
  EXPECT_EQ(with(CameraMatrix("3", "3", "d", "[ 1, 0, 0 ]")),
            ":9:10: error: 'camera_matrix' data has 3 numbers, 3x3 needs 9");
  EXPECT_EQ(with(CameraMatrix("3", "3", "d", "[ .nan, 0., 319.5, 0., 510., 239.5, 0., 0., 1. ]")),
            ":9:12: error: 'camera_matrix' data[0] must be a finite number, got '.nan'");
  EXPECT_EQ(with(CameraMatrix("3", "3", "d", "[ 500., 0., 319.5, 0., x, 239.5, 0., 0., 1. ]")),
            ":9:33: error: 'camera_matrix' data[4] must be a finite number, got 'x'");
  EXPECT_EQ(with(CameraMatrix("3", "3", "d", "oops")),
            ":9:10: error: 'camera_matrix' data must be a sequence of numbers, got 'oops'");
  EXPECT_EQ(with(CameraMatrix("3", "3", "3d", nine)),
            ":8:8: error: 'camera_matrix' dt must be one of u, c, w, s, i, f, d (one channel), got "
            "'3d'");
  EXPECT_EQ(with(CameraMatrix("-3", "3", "d", nine)),
            ":6:10: error: 'camera_matrix' rows must be within 1..16, got -3");
  EXPECT_EQ(with(CameraMatrix("1000000", "1000000", "d", nine)),
            ":6:10: error: 'camera_matrix' rows must be within 1..16, got 1000000");
  EXPECT_EQ(with(CameraMatrix("3", "3", "d", "[ 500., 0.5, 319.5, 0., 510., 239.5, 0., 0., 1. ]")),
            ":5:16: error: 'camera_matrix' must have the form [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  EXPECT_EQ(with(CameraMatrix("3", "3", "d", "[ -500., 0., 319.5, 0., 510., 239.5, 0., 0., 1. ]")),
            ":5:16: error: 'camera_matrix' focal lengths must be within 1..1e+06 pixels, got fx "
            "-500, fy 510");
  EXPECT_EQ(with(CameraMatrix("3", "3", "d", "[ 500., 0., 3195, 0., 510., 239.5, 0., 0., 1. ]")),
            ":5:16: error: 'camera_matrix' principal point (3195, 239.5) lies outside the 640x480 "
            "image");
}

TEST_F(CalibrationReader, MalformedDistortionAndStereoMatrices) {
  auto with = [&](const std::string& rest) { return ErrorFor(kHeader + kSize + kMatrix + rest); };
  EXPECT_EQ(with("distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 3\n   dt: d\n"
                 "   data: [ 0, 0, 0 ]\n"),
            ":10:26: error: 'distortion_coefficients' must be 1xN or Nx1 with N = 4, 5, 8, 12 or "
            "14, got 1x3");
  EXPECT_EQ(with("distortion_coefficients: !!opencv-matrix\n   rows: 2\n   cols: 4\n   dt: d\n"
                 "   data: [ 0, 0, 0, 0, 0, 0, 0, 0 ]\n"),
            ":10:26: error: 'distortion_coefficients' must be 1xN or Nx1 with N = 4, 5, 8, 12 or "
            "14, got 2x4");
  EXPECT_EQ(
      with("distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 8\n   dt: d\n"
           "   data: [ 0, 0, 0, 0, 0, 0.3, 0, 0 ]\n"),
      ":10:26: error: 'distortion_coefficients' has a nonzero coefficient 6 (0.3): only k1 k2 "
      "p1 p2 k3 are supported, the rest must be 0");
  EXPECT_EQ(with("distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
                 "   data: [ 1e300, 0, 0, 0, 0 ]\n"),
            ":10:26: error: 'distortion_coefficients' coefficient 1 is 1e+300, outside -100..100");
  EXPECT_EQ(with("T: !!opencv-matrix\n   rows: 1\n   cols: 3\n   dt: d\n   data: [ -0.1, 0, 0 ]\n"),
            ":10:4: error: 'T' must be 3x1, got 1x3");
  EXPECT_EQ(with("Q: !!opencv-matrix\n   rows: 4\n   cols: 4\n   dt: d\n   data: [ 1 ]\n"),
            ":14:10: error: 'Q' data has 1 numbers, 4x4 needs 16");
  EXPECT_EQ(with("D1: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
                 "   data: [ .inf, 0, 0, 0, 0 ]\n"),
            ":14:12: error: 'D1' data[0] must be a finite number, got '.inf'");
}

}  // namespace
}  // namespace terrafis::terrain
