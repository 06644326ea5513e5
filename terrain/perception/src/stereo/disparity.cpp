// Disparity by semi-global matching (OpenCV StereoSGBM, Hirschmüller 2008) with the project's
// settings; the choice of mode and parameters is explained in terrain/README.md.
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "stereo_internal.h"

namespace terrafis::terrain {

bool DisparitySettings::IsValid(std::string* why) const {
  auto fail = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (num_disparities != 0 &&
      (num_disparities < 16 || num_disparities > 512 || num_disparities % 16 != 0))
    return fail(
        "num_disparities must be 0 (from the calibration) or a multiple of 16 within "
        "16..512");
  if (block_size < 1 || block_size > 31 || block_size % 2 == 0)
    return fail("block_size must be odd within 1..31");
  if (min_disparity < -256 || min_disparity > 256)
    return fail("min_disparity must lie within -256..256");
  if (p1_per_pixel < 0 || p2_per_pixel <= p1_per_pixel)
    return fail("p2_per_pixel must exceed p1_per_pixel >= 0");
  if (pre_filter_cap < 1 || pre_filter_cap > 63)
    return fail("pre_filter_cap must lie within 1..63");
  if (uniqueness_ratio < 0 || uniqueness_ratio > 100)
    return fail("uniqueness_ratio must lie within 0..100");
  if (speckle_window < 0 || speckle_range < 0)
    return fail("speckle_window and speckle_range must be >= 0");
  return true;
}

namespace detail {

cv::Mat ComputeDisparityMat(const cv::Mat& left_gray, const cv::Mat& right_gray,
                            const DisparitySettings& s) {
  const int cn = left_gray.channels();
  const int area = s.block_size * s.block_size;
  cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(
      s.min_disparity, s.num_disparities, s.block_size, s.p1_per_pixel * cn * area,
      s.p2_per_pixel * cn * area, s.disp12_max_diff, s.pre_filter_cap, s.uniqueness_ratio,
      s.speckle_window, s.speckle_range,
      s.three_way ? cv::StereoSGBM::MODE_SGBM_3WAY : cv::StereoSGBM::MODE_SGBM);
  // StereoSGBM leaves the leftmost num_disparities columns without disparity; padding both images
  // on the left lets far ground there (small disparity) be matched, which the left sector needs.
  const int pad = s.num_disparities + std::max(0, s.min_disparity);
  cv::Mat left_padded, right_padded, padded;
  cv::copyMakeBorder(left_gray, left_padded, 0, 0, pad, 0, cv::BORDER_REPLICATE);
  cv::copyMakeBorder(right_gray, right_padded, 0, 0, pad, 0, cv::BORDER_REPLICATE);
  sgbm->compute(left_padded, right_padded, padded);
  const cv::Mat fixed = padded(cv::Rect(pad, 0, left_gray.cols, left_gray.rows));
  // Fixed point with 4 fractional bits; values below min_disparity mark "no match".
  cv::Mat disparity(fixed.size(), CV_32F);
  const float invalid = std::numeric_limits<float>::quiet_NaN();
  for (int y = 0; y < fixed.rows; ++y) {
    const short* in = fixed.ptr<short>(y);
    float* out = disparity.ptr<float>(y);
    for (int x = 0; x < fixed.cols; ++x)
      out[x] = in[x] < s.min_disparity * 16 ? invalid : static_cast<float>(in[x]) / 16.0f;
  }
  return disparity;
}

}  // namespace detail

bool ComputeDisparity(const Image8& left, const Image8& right, const DisparitySettings& settings,
                      std::vector<float>* disparity, std::string* error) {
  std::string why;
  if (!settings.IsValid(&why)) {
    if (error) *error = why;
    return false;
  }
  if (settings.num_disparities == 0) {
    if (error) *error = "num_disparities 0 takes the range from a calibration: give a number here";
    return false;
  }
  if (left.Empty() || right.Empty() || left.width != right.width || left.height != right.height ||
      (left.channels != 1 && left.channels != 3) || (right.channels != 1 && right.channels != 3)) {
    if (error) *error = "left and right images must be non-empty, of equal size, gray or RGB";
    return false;
  }
  auto gray = [](const Image8& im) {
    cv::Mat view(im.height, im.width, im.channels == 3 ? CV_8UC3 : CV_8UC1,
                 const_cast<std::uint8_t*>(im.pixels.data()));
    cv::Mat g;
    if (im.channels == 3)
      cv::cvtColor(view, g, cv::COLOR_RGB2GRAY);
    else
      g = view;
    return g;
  };
  const cv::Mat d = detail::ComputeDisparityMat(gray(left), gray(right), settings);
  disparity->assign(d.begin<float>(), d.end<float>());
  return true;
}

}  // namespace terrafis::terrain
