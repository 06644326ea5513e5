// Image helpers shared by the teacher and the replay controller (OpenCV stays in this folder).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <opencv2/core.hpp>
#include <vector>

#include "terrafis/terrain/image.h"

namespace terrafis::terrain::detail {

inline double WrapAngle(double a) {
  while (a > std::numbers::pi) a -= 2 * std::numbers::pi;
  while (a < -std::numbers::pi) a += 2 * std::numbers::pi;
  return a;
}

// 8-bit gray copy of an RGB or gray frame.
cv::Mat ToGray(const Image8& frame);

// size×size gray patch centred on (x, y), sub-pixel, borders replicated.
std::vector<std::uint8_t> ExtractPatch(const cv::Mat& gray, double x, double y, int size);

struct PatchMatch {
  bool found = false;
  double x = 0, y = 0, score = 0;
};

// Best normalised cross-correlation (invariant to α·J + β brightness changes) of `patch` within
// ±search_x, ±search_y of (x, y); with min_margin > 0, not found when another peak at least one
// patch size away scores within min_margin of the best (an ambiguous, repeating texture).
PatchMatch MatchPatch(const cv::Mat& gray, const std::vector<std::uint8_t>& patch, int size,
                      double x, double y, int search_x, int search_y, double min_score,
                      double min_margin = 0);

}  // namespace terrafis::terrain::detail
