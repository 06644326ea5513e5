// Gray conversion, patch extraction and normalised cross-correlation search for the path
// follower (see follow_internal.h).
#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "follow_internal.h"

namespace terrafis::terrain::detail {

cv::Mat ToGray(const Image8& frame) {
  cv::Mat view(frame.height, frame.width, frame.channels == 3 ? CV_8UC3 : CV_8UC1,
               const_cast<std::uint8_t*>(frame.pixels.data()));
  cv::Mat gray;
  if (frame.channels == 3) {
    cv::cvtColor(view, gray, cv::COLOR_RGB2GRAY);
  } else {
    gray = view.clone();
  }
  return gray;
}

std::vector<std::uint8_t> ExtractPatch(const cv::Mat& gray, double x, double y, int size) {
  cv::Mat patch;
  cv::getRectSubPix(gray, cv::Size(size, size),
                    cv::Point2f(static_cast<float>(x), static_cast<float>(y)), patch);
  return std::vector<std::uint8_t>(patch.begin<std::uint8_t>(), patch.end<std::uint8_t>());
}

PatchMatch MatchPatch(const cv::Mat& gray, const std::vector<std::uint8_t>& patch, int size,
                      double x, double y, int search_x, int search_y, double min_score,
                      double min_margin) {
  PatchMatch out;
  const int half = size / 2;
  const int x0 = std::max(0, static_cast<int>(std::lround(x)) - search_x - half);
  const int y0 = std::max(0, static_cast<int>(std::lround(y)) - search_y - half);
  const int x1 = std::min(gray.cols, static_cast<int>(std::lround(x)) + search_x + half + 1);
  const int y1 = std::min(gray.rows, static_cast<int>(std::lround(y)) + search_y + half + 1);
  if (x1 - x0 < size || y1 - y0 < size) return out;
  const cv::Mat templ(size, size, CV_8UC1, const_cast<std::uint8_t*>(patch.data()));
  cv::Mat scores;
  cv::matchTemplate(gray(cv::Rect(x0, y0, x1 - x0, y1 - y0)), templ, scores, cv::TM_CCOEFF_NORMED);
  double best = 0;
  cv::Point at;
  cv::minMaxLoc(scores, nullptr, &best, nullptr, &at);
  if (!(best >= min_score)) return out;
  if (min_margin > 0) {
    // A repeating texture matches equally well elsewhere: the second-best peak, at least one
    // patch size away from the best, must be clearly lower.
    cv::Mat others = scores.clone();
    cv::rectangle(others, cv::Rect(at.x - size, at.y - size, 2 * size + 1, 2 * size + 1),
                  cv::Scalar(-1), cv::FILLED);
    double second = -1;
    cv::minMaxLoc(others, nullptr, &second);
    if (second > best - min_margin) return out;
  }
  // Sub-pixel peak by a parabola through the neighbours in each direction.
  auto refine = [&](int i, int j, bool horizontal) {
    const int ni = horizontal ? i : i, nj = horizontal ? j : j;
    if (horizontal ? (ni <= 0 || ni >= scores.cols - 1) : (nj <= 0 || nj >= scores.rows - 1))
      return 0.0;
    const float l = horizontal ? scores.at<float>(nj, ni - 1) : scores.at<float>(nj - 1, ni);
    const float c = scores.at<float>(nj, ni);
    const float r = horizontal ? scores.at<float>(nj, ni + 1) : scores.at<float>(nj + 1, ni);
    const double d = l - 2 * c + r;
    return d < 0 ? std::clamp(0.5 * (l - r) / d, -0.5, 0.5) : 0.0;
  };
  out.found = true;
  out.score = best;
  out.x = x0 + at.x + half + refine(at.x, at.y, true);
  out.y = y0 + at.y + half + refine(at.x, at.y, false);
  return out;
}

}  // namespace terrafis::terrain::detail
