// The project's disparity settings on a real pair: the Middlebury 2014 "motorcycle" pair that
// Debian's python3-skimage ships (741x500, left-referenced ground truth, x_R = x_L - d; camera
// f = 994.978 px, baseline 193.001 mm, doffs 31.086 px). The bad-pixel rate (|Δd| > 2 px over the
// pixels with known ground truth; a pixel the matcher leaves without disparity counts as bad) of
// the project's StereoSGBM settings must be no worse than that of OpenCV's stereo_match.cpp sample
// defaults run here with OpenCV directly.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "terrafis/terrain/image.h"
#include "terrafis/terrain/terrain_assessment.h"

namespace terrafis::terrain {
namespace {

namespace fs = std::filesystem;
const fs::path kSkimageData = "/usr/lib/python3/dist-packages/skimage/data";

bool ReadTruth(int* width, int* height, std::vector<float>* truth) {
  const fs::path raw = fs::path(TERRAFIS_BINARY_DIR) / "motorcycle_disp.raw";
  const std::string command = std::string(TERRAFIS_PYTHON3) + " '" + TERRAFIS_SOURCE_DIR +
                              "/tests/stereo/npz_to_raw.py' '" +
                              (kSkimageData / "motorcycle_disp.npz").string() + "' '" +
                              raw.string() + "'";
  if (std::system(command.c_str()) != 0) return false;
  std::ifstream in(raw, std::ios::binary);
  std::int32_t wh[2] = {0, 0};
  in.read(reinterpret_cast<char*>(wh), sizeof(wh));
  if (!in || wh[0] <= 0 || wh[1] <= 0) return false;
  *width = wh[0];
  *height = wh[1];
  truth->resize(static_cast<std::size_t>(wh[0]) * wh[1]);
  in.read(reinterpret_cast<char*>(truth->data()),
          static_cast<std::streamsize>(truth->size() * sizeof(float)));
  return static_cast<bool>(in);
}

double BadPixelRate(const std::vector<float>& estimate, const std::vector<float>& truth,
                    int* known) {
  int bad = 0;
  *known = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (!std::isfinite(truth[i])) continue;
    ++*known;
    if (!std::isfinite(estimate[i]) || std::abs(estimate[i] - truth[i]) > 2.0f) ++bad;
  }
  return *known > 0 ? static_cast<double>(bad) / *known : 1.0;
}

// OpenCV 4.6 samples/cpp/stereo_match.cpp with no options: STEREO_SGBM (MODE_SGBM), images as
// stored (colour, 3 channels), block 3, P1 = 8·cn·3², P2 = 32·cn·3², numDisparities =
// ((width/8) + 15) & -16, preFilterCap 63, uniquenessRatio 10, speckleWindowSize 100,
// speckleRange 32, disp12MaxDiff 1.
std::vector<float> SampleDefaults(const cv::Mat& left, const cv::Mat& right) {
  const int cn = left.channels(), block = 3;
  const int num = ((left.cols / 8) + 15) & -16;
  cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(0, num, block);
  sgbm->setPreFilterCap(63);
  sgbm->setP1(8 * cn * block * block);
  sgbm->setP2(32 * cn * block * block);
  sgbm->setUniquenessRatio(10);
  sgbm->setSpeckleWindowSize(100);
  sgbm->setSpeckleRange(32);
  sgbm->setDisp12MaxDiff(1);
  sgbm->setMode(cv::StereoSGBM::MODE_SGBM);
  cv::Mat fixed;
  sgbm->compute(left, right, fixed);
  std::vector<float> out(fixed.total());
  for (int y = 0; y < fixed.rows; ++y)
    for (int x = 0; x < fixed.cols; ++x) {
      const short v = fixed.at<short>(y, x);
      out[static_cast<std::size_t>(y) * fixed.cols + x] =
          v < 0 ? std::numeric_limits<float>::quiet_NaN() : v / 16.0f;
    }
  return out;
}

TEST(Middlebury, ProjectSettingsNoWorseThanOpenCvSampleDefaultsOnMotorcycle) {
  int width = 0, height = 0;
  std::vector<float> truth;
  ASSERT_TRUE(ReadTruth(&width, &height, &truth));
  ASSERT_EQ(width, 741);
  ASSERT_EQ(height, 500);

  Image8 left, right;
  std::string error;
  ASSERT_TRUE(ReadImage((kSkimageData / "motorcycle_left.png").string(), 3, &left, &error))
      << error;
  ASSERT_TRUE(ReadImage((kSkimageData / "motorcycle_right.png").string(), 3, &right, &error))
      << error;
  ASSERT_EQ(left.width, width);
  std::vector<float> ours;
  // The project's settings with the pair's search range (no calibration to take it from): 128
  // covers the motorcycle's disparities.
  DisparitySettings settings;
  settings.num_disparities = 128;
  ASSERT_TRUE(ComputeDisparity(left, right, settings, &ours, &error)) << error;

  const cv::Mat l = cv::imread((kSkimageData / "motorcycle_left.png").string(), cv::IMREAD_COLOR);
  const cv::Mat r = cv::imread((kSkimageData / "motorcycle_right.png").string(), cv::IMREAD_COLOR);
  const std::vector<float> sample = SampleDefaults(l, r);

  int known = 0;
  const double ours_rate = BadPixelRate(ours, truth, &known);
  const double sample_rate = BadPixelRate(sample, truth, &known);
  std::printf(
      "motorcycle: %d pixels with known disparity; bad pixels (|Δd| > 2 px): project %.2f %%,"
      " OpenCV sample defaults %.2f %%\n",
      known, 100 * ours_rate, 100 * sample_rate);
  EXPECT_GT(known, width * height / 2);
  EXPECT_LE(ours_rate, sample_rate);
}

}  // namespace
}  // namespace terrafis::terrain
