// The stereo terrain assessment of Howard, Tunstel, Edwards and Carlson (2001), Section 2: a stereo
// pair → disparity → 3-D points in a gravity-aligned frame → ground plane, horizon line, rocks on
// the ground (ground signature, edges, region growing, connected targets), small/large rock
// concentration and separation, slope → the traversability rule base (Tables 1 and 2), for the
// whole view and its left/front/right thirds.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "embedded_traversability_rules.h"
#include "stereo_internal.h"
#include "terrafis/fis/formats.h"
#include "terrafis/fis/program.h"

namespace terrafis::terrain {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Ms(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// Range of a level-frame point: its distance along the ground from below the camera. This is
// std::hypot(x, y) in float as glibc computes it for finite arguments (in double, rounded once),
// without the library call.
float RangeOf(float x, float y) {
  return static_cast<float>(std::sqrt(static_cast<double>(x) * x + static_cast<double>(y) * y));
}

TerrainVerdict UnknownVerdict(int ground_points, const std::string& reason) {
  TerrainVerdict v;
  v.known = false;
  v.unknown_reason = reason;
  v.small_rocks = v.large_rocks = v.separation = v.slope = kNaN;
  v.slope_deg = v.roughness = v.traversability = v.ground_area_m2 = v.separation_m = kNaN;
  v.small_cover = v.large_cover = kNaN;
  v.small_count = v.large_count = 0;
  v.ground_points = ground_points;
  return v;
}

cv::Mat ViewOf(const Image8& im) {
  return cv::Mat(im.height, im.width, im.channels == 3 ? CV_8UC3 : CV_8UC1,
                 const_cast<std::uint8_t*>(im.pixels.data()));
}

// The disparity search range the rig needs: the disparity of the nearest level ground it sees
// (the lowest image row, at its ends and middle; `min_range` ahead when that row looks above the
// ground), a tenth more for rocks standing in front of it, in steps of 16 (StereoSGBM's unit).
int NeededDisparities(const PinholeCamera& camera, double baseline,
                      const Eigen::Matrix3d& body_from_camera, double mount_height,
                      double min_range) {
  double nearest = std::numeric_limits<double>::infinity();  // depth along the optical axis
  const double y = camera.height - 1;
  for (const double x : {0.0, camera.cx, camera.width - 1.0}) {
    const Eigen::Vector3d ray((x - camera.cx) / camera.fx, (y - camera.cy) / camera.fy, 1);
    const double down = -(body_from_camera * ray).z();
    if (down > 1e-6) nearest = std::min(nearest, mount_height / down);
  }
  if (!std::isfinite(nearest)) nearest = std::max(0.1, min_range);
  const double d = 1.1 * camera.fx * baseline / nearest;
  return std::clamp(16 * static_cast<int>(std::ceil(d / 16)), 16, 512);
}

// Runs `rows(y0, y1)` on stripes of the rows begin..end-1 on OpenCV's thread pool (the one
// StereoSGBM runs on). Callers write only to their own rows, so results do not depend on the split.
template <class Rows>
void ForRows(int begin, int end, const Rows& rows) {
  cv::parallel_for_(
      cv::Range(begin, end), [&](const cv::Range& r) { rows(r.start, r.end); }, 8);
}

Image8 ImageFrom(const cv::Mat& rgb);

// A CV_32F image in false colour (OpenCV's jet): 0 (and below) blue, `full` and above red, black
// where the value is NaN (no match, no local ground).
Image8 FalseColour(const cv::Mat& values, float full) {
  cv::Mat scaled(values.size(), CV_8U, cv::Scalar(0)), colour;
  cv::Mat missing(values.size(), CV_8U, cv::Scalar(0));
  const float per_unit = 255.0f / full;
  for (int y = 0; y < values.rows; ++y)
    for (int x = 0; x < values.cols; ++x) {
      const float v = values.at<float>(y, x);
      if (std::isfinite(v))
        scaled.at<std::uint8_t>(y, x) =
            cv::saturate_cast<std::uint8_t>(std::max(0.0f, v) * per_unit);
      else
        missing.at<std::uint8_t>(y, x) = 1;
    }
  cv::applyColorMap(scaled, colour, cv::COLORMAP_JET);
  cv::cvtColor(colour, colour, cv::COLOR_BGR2RGB);
  colour.setTo(cv::Scalar(0, 0, 0), missing);
  return ImageFrom(colour);
}

Image8 ImageFrom(const cv::Mat& rgb) {
  Image8 im;
  im.width = rgb.cols;
  im.height = rgb.rows;
  im.channels = rgb.channels();
  const cv::Mat c = rgb.isContinuous() ? rgb : rgb.clone();
  im.pixels.assign(c.data, c.data + c.total() * c.elemSize());
  return im;
}

}  // namespace

namespace detail {

// Rows of touching rocks: see stereo_internal.h.
int SplitAtNecks(const cv::Mat& silhouettes, cv::Mat* labels, cv::Mat* stats, int n,
                 int min_pixels) {
  constexpr double kNeck = 0.5;
  constexpr int kMargin = 3;  // columns: no cut at a component's own ragged ends
  const int H = labels->rows, W = labels->cols;
  int next = n;
  struct Cut {
    int label, x_cut, new_label;
  };
  std::vector<Cut> cuts;
  // A component that was cut: its label, the new labels of its parts and its box.
  struct Part {
    int label, first_new, end_new, left, top, right, bottom;
  };
  std::vector<Part> parts;
  struct Span {
    int label, x0, x1;
  };
  std::vector<int> count, on_edge, peak_left, peak_right, sum_left;
  for (int k = 1; k < n; ++k) {
    const int left = stats->at<int>(k, cv::CC_STAT_LEFT), w = stats->at<int>(k, cv::CC_STAT_WIDTH);
    const int top = stats->at<int>(k, cv::CC_STAT_TOP), h = stats->at<int>(k, cv::CC_STAT_HEIGHT);
    // Only a component too wide for one rock (the aspect test of both paths: at least a third as
    // tall as wide) is taken for a row of rocks; cutting single rocks at their facets' shading
    // made false targets of the pieces.
    if (3 * h >= w || stats->at<int>(k, cv::CC_STAT_AREA) < 2 * min_pixels) continue;
    count.assign(w, 0);
    on_edge.assign(w, 0);
    for (int y = top; y < top + h; ++y) {
      const int* l = labels->ptr<int>(y);
      const std::uint8_t* e = silhouettes.ptr<std::uint8_t>(y);
      for (int x = left; x < left + w; ++x)
        if (l[x] == k) {
          ++count[x - left];
          on_edge[x - left] += e[x] != 0;
        }
    }
    // Owner label per column of this component after the cuts (column ranges).
    const int first_new = next;
    std::vector<Span> todo{{k, 0, w - 1}};
    while (!todo.empty()) {
      const Span sp = todo.back();
      todo.pop_back();
      int best = -1;
      double best_ratio = kNeck;
      // Per column of the span: the peak and the pixel sum from the span's start to it, and the
      // peak from it to the span's end.
      const int len = sp.x1 - sp.x0 + 1;
      peak_left.resize(len);
      peak_right.resize(len);
      sum_left.resize(len);
      for (int i = 0, peak = 0, sum = 0; i < len; ++i) {
        peak = std::max(peak, count[sp.x0 + i]);
        sum += count[sp.x0 + i];
        peak_left[i] = peak;
        sum_left[i] = sum;
      }
      for (int i = len - 1, peak = 0; i >= 0; --i) {
        peak = std::max(peak, count[sp.x0 + i]);
        peak_right[i] = peak;
      }
      for (int v = sp.x0 + kMargin; v <= sp.x1 - kMargin; ++v) {
        const int i = v - sp.x0;
        const int peak_l = peak_left[i], peak_r = peak_right[i], sum_l = sum_left[i];
        const int sum_r = sum_left[len - 1] - sum_left[i];
        if (sum_l < min_pixels || sum_r < min_pixels) continue;
        if (2 * on_edge[v] < count[v]) continue;
        const double ratio = count[v] / static_cast<double>(std::min(peak_l, peak_r));
        if (ratio < best_ratio) {
          best_ratio = ratio;
          best = v;
        }
      }
      if (best < 0) continue;
      cuts.push_back({sp.label, left + best + 1, next});
      todo.push_back({sp.label, sp.x0, best});
      todo.push_back({next, best + 1, sp.x1});
      ++next;
    }
    if (next > first_new)
      parts.push_back({k, first_new, next, left, top, left + w - 1, top + h - 1});
  }
  if (cuts.empty()) return n;
  // Apply the cuts in the order found: each moves the columns right of it to the new label (within
  // the component's box: its parts never leave it).
  std::size_t c = 0;
  for (const Part& part : parts)
    for (; c < cuts.size() && cuts[c].new_label < part.end_new; ++c)
      for (int y = part.top; y <= part.bottom; ++y) {
        int* l = labels->ptr<int>(y);
        for (int x = cuts[c].x_cut; x <= part.right; ++x)
          if (l[x] == cuts[c].label) l[x] = cuts[c].new_label;
      }
  // The stats of the labels the cuts touched, over their component's box; the others' stay.
  cv::Mat restat(next, 5, CV_32S, cv::Scalar(0));
  stats->rowRange(0, n).copyTo(restat.rowRange(0, n));
  std::vector<int> l0, t0, r0, b0, area;
  for (const Part& part : parts) {
    const int m = part.end_new - part.first_new + 1;  // the component's own label, then its parts
    l0.assign(m, W);
    t0.assign(m, H);
    r0.assign(m, -1);
    b0.assign(m, -1);
    area.assign(m, 0);
    for (int y = part.top; y <= part.bottom; ++y) {
      const int* l = labels->ptr<int>(y);
      for (int x = part.left; x <= part.right; ++x) {
        const int i = l[x] == part.label                              ? 0
                      : l[x] >= part.first_new && l[x] < part.end_new ? l[x] - part.first_new + 1
                                                                      : -1;
        if (i < 0) continue;
        l0[i] = std::min(l0[i], x);
        t0[i] = std::min(t0[i], y);
        r0[i] = std::max(r0[i], x);
        b0[i] = std::max(b0[i], y);
        ++area[i];
      }
    }
    for (int i = 0; i < m; ++i) {
      const int k = i == 0 ? part.label : part.first_new + i - 1;
      restat.at<int>(k, cv::CC_STAT_LEFT) = l0[i];
      restat.at<int>(k, cv::CC_STAT_TOP) = t0[i];
      restat.at<int>(k, cv::CC_STAT_WIDTH) = r0[i] - l0[i] + 1;
      restat.at<int>(k, cv::CC_STAT_HEIGHT) = b0[i] - t0[i] + 1;
      restat.at<int>(k, cv::CC_STAT_AREA) = area[i];
    }
  }
  *stats = restat;
  return next;
}

// Tails of barely raised ground on a rock: see stereo_internal.h.
std::vector<std::uint8_t> TrimThinEnds(cv::Mat* labels, cv::Mat* stats, int n) {
  constexpr int kThin = 3;  // a column under a third of the tallest one is tail
  std::vector<std::uint8_t> trimmed(std::max(n, 0), 0);
  std::vector<int> count;
  for (int k = 1; k < n; ++k) {
    const int left = stats->at<int>(k, cv::CC_STAT_LEFT), w = stats->at<int>(k, cv::CC_STAT_WIDTH);
    const int top = stats->at<int>(k, cv::CC_STAT_TOP), h = stats->at<int>(k, cv::CC_STAT_HEIGHT);
    if (3 * h >= w) continue;
    count.assign(w, 0);
    for (int y = top; y < top + h; ++y) {
      const int* l = labels->ptr<int>(y);
      for (int x = left; x < left + w; ++x) count[x - left] += l[x] == k;
    }
    const int peak = *std::max_element(count.begin(), count.end());
    int a = 0, b = w - 1;
    while (a < b && kThin * count[a] < peak) ++a;
    while (b > a && kThin * count[b] < peak) --b;
    if (a == 0 && b == w - 1) continue;
    int area = 0, y0 = top + h, y1 = top - 1;
    for (int y = top; y < top + h; ++y) {
      int* l = labels->ptr<int>(y);
      for (int x = left; x < left + w; ++x) {
        if (l[x] != k) continue;
        if (x < left + a || x > left + b) {
          l[x] = 0;
          continue;
        }
        ++area;
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
    }
    stats->at<int>(k, cv::CC_STAT_LEFT) = left + a;
    stats->at<int>(k, cv::CC_STAT_WIDTH) = b - a + 1;
    stats->at<int>(k, cv::CC_STAT_TOP) = y0;
    stats->at<int>(k, cv::CC_STAT_HEIGHT) = y1 - y0 + 1;
    stats->at<int>(k, cv::CC_STAT_AREA) = area;
    trimmed[k] = 1;
  }
  return trimmed;
}

}  // namespace detail

bool TerrainAssessmentOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (!disparity.IsValid(why)) return false;
  if (rover && !rover->IsValid(why)) return false;
  if (large_rock_pixels < 1 || min_rock_pixels < 1) return fail("rock pixel counts must be >= 1");
  if (!(min_range >= 0) || !(max_range > min_range) || max_range > 100)
    return fail("ranges must satisfy 0 <= min_range < max_range <= 100");
  if (!std::isfinite(body_pitch) || !std::isfinite(body_roll) || std::abs(body_pitch) > 1.5 ||
      std::abs(body_roll) > 1.5)
    return fail("body_pitch and body_roll must be finite and within ±1.5 rad");
  if (!(small_cover_full > 0) || !(large_cover_full > 0) || small_cover_full > 1 ||
      large_cover_full > 1)
    return fail("small_cover_full and large_cover_full must lie within (0, 1]");
  if (!(min_ground_disparity > 0) || min_ground_disparity > 64)
    return fail("min_ground_disparity must lie within (0, 64] px");
  if (min_ground_points < 3 || !(min_ground_area_m2 >= 0))
    return fail("min_ground_points must be >= 3 and min_ground_area_m2 >= 0");
  auto within = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
  const GroundSettings& g = ground;
  if (!within(g.point_step, 1, 16)) return fail("ground.point_step must lie within 1..16");
  if (!within(g.voxel, 1e-3, 1) || !within(g.inlier_distance, 1e-3, 1))
    return fail("ground.voxel and ground.inlier_distance must lie within 0.001..1 m");
  if (!within(g.ransac_iterations, 1, 100000))
    return fail("ground.ransac_iterations must lie within 1..100000");
  if (!(g.max_tilt_deg > 0) || g.max_tilt_deg >= 90)
    return fail("ground.max_tilt_deg must lie within 0..90 (exclusive)");
  if (!within(g.area_cell, 0.01, 10)) return fail("ground.area_cell must lie within 0.01..10 m");
  if (!within(g.horizon_band, 0, 10) || !within(g.horizon_band_per_m, 0, 1) ||
      !(g.horizon_max_range > 0))
    return fail(
        "ground.horizon_band must lie within 0..10 m, horizon_band_per_m within 0..1 and "
        "horizon_max_range > 0");
  if (g.horizon_window < 1 || !within(g.horizon_need, 1, g.horizon_window) ||
      g.horizon_median_half < 0)
    return fail(
        "ground.horizon_window must be >= 1, horizon_need within 1..horizon_window and "
        "horizon_median_half >= 0");
  const RockDetectionSettings& r = rocks;
  if (!within(r.ground_cell, 0.05, 10) || !within(r.ground_margin, 0, 10) ||
      r.ground_cell_points < 1)
    return fail(
        "rocks.ground_cell must lie within 0.05..10 m, ground_margin within 0..10 m and "
        "ground_cell_points >= 1");
  if (!(r.grow_factor > 0) || r.grow_factor > 1)
    return fail("rocks.grow_factor must lie within 0..1 (0 exclusive)");
  if (r.min_seed_pixels < 1 || !within(r.min_seed_share, 0, 1))
    return fail("rocks.min_seed_pixels must be >= 1 and min_seed_share within 0..1");
  if (!within(r.height_percentile, 0, 1) || !within(r.top_margin, 0, 10))
    return fail("rocks.height_percentile must lie within 0..1 and top_margin within 0..10");
  if (!(r.depth_step > 0)) return fail("rocks.depth_step must be > 0");
  if (!(r.canny_low >= 0) || !(r.canny_high >= r.canny_low))
    return fail("rocks.canny_low must be >= 0 and canny_high >= canny_low");
  if (!within(r.min_silhouette, 0, 1) || !within(r.band_silhouette, 0, 1))
    return fail("rocks.min_silhouette and rocks.band_silhouette must lie within 0..1");
  if (!within(r.flank_passes, 0, 100) || !(r.flank_height >= 0))
    return fail("rocks.flank_passes must lie within 0..100 and flank_height >= 0");
  if (!within(r.band_widths, 1, 10) || !within(r.smear_reach, 0, 20))
    return fail("rocks.band_widths must lie within 1..10 and smear_reach within 0..20");
  if (!within(r.tile, 4, 1024) || !within(r.blur, 1, 31) || !within(r.unlike_close, 1, 31))
    return fail("rocks.tile must lie within 4..1024, blur and unlike_close within 1..31");
  if (!(r.sample_tolerance > 0) || r.tile_min_samples < 1)
    return fail("rocks.sample_tolerance must be > 0 and tile_min_samples >= 1");
  if (!(r.min_chroma_spread > 0) || !(r.min_intensity_spread > 0) || !(r.unlike_ground > 0))
    return fail("rocks.min_chroma_spread, min_intensity_spread and unlike_ground must be > 0");
  if (!(r.appearance_reach >= 0) || !(r.confirm_height >= 0) || !within(r.min_fill, 0, 1) ||
      !(r.max_width > 0) || !within(r.max_overlap, 0, 1))
    return fail(
        "rocks.appearance_reach and confirm_height must be >= 0, min_fill and max_overlap "
        "within 0..1 and max_width > 0");
  if (r.below_horizon < 0 || !(r.row_reach > 0))
    return fail("rocks.below_horizon must be >= 0 and row_reach > 0");
  return true;
}

namespace detail {

// The local ground (Howard et al. 2001: the ground signature follows the terrain): the median
// height above the view plane per cell of a level-frame grid, which follows gentle undulation (a
// single plane would call the crest of a hill a rock).
struct LocalGround {
  double cell = 1.0;                // m
  int gx_n = 0, gy_n = 0;           // cells ahead (x) and across (y, centred on the camera)
  std::vector<float> ground;        // median height per cell
  std::vector<std::uint8_t> known;  // cell has enough points
  // The cell of a level-frame point; false outside the grid.
  bool CellOf(float px, float py, int* ix, int* iy) const {
    *ix = static_cast<int>(std::floor(px / cell));
    *iy = static_cast<int>(std::floor(py / cell)) + gx_n;
    return *ix >= 0 && *ix < gx_n && *iy >= 0 && *iy < gy_n;
  }
  // Bilinear interpolation between cell centres; NaN where no cell around is known.
  float At(float px, float py) const {
    const float gx = px / static_cast<float>(cell) - 0.5f;
    const float gy = py / static_cast<float>(cell) + gx_n - 0.5f;
    const int x0 = static_cast<int>(std::floor(gx)), y0 = static_cast<int>(std::floor(gy));
    const float fxw = gx - x0, fyw = gy - y0;
    float sum = 0, weight = 0;
    if (x0 >= 0 && x0 + 1 < gx_n && y0 >= 0 && y0 + 1 < gy_n) {
      // All four cells on the grid (nearly always): the same sums without the bounds tests.
      const std::size_t i = static_cast<std::size_t>(x0) * gy_n + y0;
      if (known[i]) {
        const float w = (1 - fxw) * (1 - fyw);
        sum += w * ground[i];
        weight += w;
      }
      if (known[i + 1]) {
        const float w = (1 - fxw) * fyw;
        sum += w * ground[i + 1];
        weight += w;
      }
      if (known[i + gy_n]) {
        const float w = fxw * (1 - fyw);
        sum += w * ground[i + gy_n];
        weight += w;
      }
      if (known[i + gy_n + 1]) {
        const float w = fxw * fyw;
        sum += w * ground[i + gy_n + 1];
        weight += w;
      }
      return weight > 1e-3f ? sum / weight : std::numeric_limits<float>::quiet_NaN();
    }
    for (int dx = 0; dx < 2; ++dx)
      for (int dy = 0; dy < 2; ++dy) {
        const int ix = x0 + dx, iy = y0 + dy;
        if (ix < 0 || ix >= gx_n || iy < 0 || iy >= gy_n) continue;
        const std::size_t i = static_cast<std::size_t>(ix) * gy_n + iy;
        if (!known[i]) continue;
        const float w = (dx ? fxw : 1 - fxw) * (dy ? fyw : 1 - fyw);
        sum += w * ground[i];
        weight += w;
      }
    return weight > 1e-3f ? sum / weight : std::numeric_limits<float>::quiet_NaN();
  }
};

// What one stage of TerrainAssessor::Impl::Run() hands to the next, in the order it is made. The
// result's own fields (horizon, rocks, rock_labels, verdicts) are written into the
// TerrainAssessment directly.
struct Intermediates {
  int W = 0, H = 0;
  // Rectified left and right in grey, and the left in colour (empty for grey input).
  cv::Mat left_gray, right_gray, left_rgb;
  cv::Mat disparity;  // CV_32F, px; NaN where no match
  // Camera rays → the level frame (x forward, y left, z up against gravity); the rectified
  // camera's intrinsics and focal length × baseline as floats.
  Eigen::Matrix3f level_from_camera = Eigen::Matrix3f::Identity();
  float fx = 0, fy = 0, cx = 0, cy = 0, fb = 0;
  cv::Mat points;          // CV_32FC3, level frame; NaN without depth
  cv::Mat range;           // CV_32F, each point's range along the ground (m); NaN without depth
  cv::Mat plane_height;    // CV_32F, each point's height above the view plane (m); NaN without
  GroundPlane view_plane;  // the whole view's ground
  LocalGround local_ground;
  // CV_32F, m above the view plane (after the local ground stage) then above the local ground
  // (after the seeds stage); NaN above the horizon, beyond range or without depth.
  cv::Mat height_above;
  std::vector<int> blind;  // per row, the width of the blind band at the left border (px)
  cv::Mat unlike_ground;   // CV_8U, 1 where the left image does not look like the local ground
  cv::Mat seeds, grow;     // CV_8U: seed pixels of targets, pixels a target may grow over
  cv::Mat silhouettes;     // CV_8U, the dilated Canny edges of the left image
  cv::Mat grow_cut;        // CV_8U, `grow` cut along edges and depth steps
  cv::Mat labels, stats;   // connected targets (CV_32S) after the cuts at necks and tails
  int n = 0;               // label count
  std::vector<std::uint8_t> trimmed;     // per label: a tail was cut off
  std::vector<Eigen::Vector2d> rock_xy;  // per rock, its foot or centre on the level ground
  // Ground points per sector, counts and areas per sector and for the whole view (last).
  std::array<std::vector<Eigen::Vector3f>, kSectorCount> sector_points;
  std::array<int, kSectorCount + 1> ground_points{0, 0, 0, 0};
  std::array<double, kSectorCount + 1> ground_area{0, 0, 0, 0};
  std::array<GroundPlane, kSectorCount> sector_planes;
};

}  // namespace detail

const char* EmbeddedTraversabilityRulesName() { return detail::kTraversabilityRulesName; }
const char* EmbeddedTraversabilityRulesText() { return detail::kTraversabilityRulesText; }

struct TerrainAssessor::Impl {
  StereoCalibration calibration;
  TerrainAssessmentOptions options;
  RoverProfile rover;          // options' profile, else the calibration's, else the default
  DisparitySettings matcher;   // options' settings with the search range resolved
  double min_rock_height = 0;  // m: the smallest rock counted (rover.SmallRockHeight())
  PinholeCamera camera;        // of the rectified left image
  double baseline = 0;
  bool remap = false;
  cv::Mat map_left[2], map_right[2];
  Eigen::Matrix3d body_from_rectified = Eigen::Matrix3d::Identity();
  fis::Program program;
  std::optional<fis::Scratch> scratch;
  int in_small = -1, in_large = -1, in_separation = -1, in_slope = -1;
  int out_roughness = -1, out_traversability = -1;

  bool Run(const Image8& left, const Image8& right, TerrainAssessment* result,
           TerrainDebugImages* debug, std::string* error);
  TerrainVerdict Judge(const detail::GroundPlane& plane, int ground_points, double area,
                       const std::vector<const DetectedRock*>& rocks,
                       const std::vector<Eigen::Vector2d>& rock_xy);

  // The stages of Run(), in the order of the data flow; each reads what the earlier ones left in
  // `d` (and in `res`) and adds its own part.
  void RectifyImages(const Image8& left, const Image8& right, detail::Intermediates* d) const;
  // The plane fit with the options' ground settings.
  detail::GroundPlane FitPlane(const std::vector<Eigen::Vector3f>& points) const {
    const TerrainAssessmentOptions::GroundSettings& g = options.ground;
    return detail::FitGroundPlane(points, g.voxel, g.inlier_distance, g.ransac_iterations,
                                  g.max_tilt_deg);
  }
  void MatchDisparity(detail::Intermediates* d) const;
  void TriangulatePoints(detail::Intermediates* d) const;
  void FitViewPlane(detail::Intermediates* d) const;
  void FindHorizon(detail::Intermediates* d, TerrainAssessment* res) const;
  void FitLocalGround(const TerrainAssessment& res, detail::Intermediates* d) const;
  void FindBlindBand(detail::Intermediates* d) const;
  void SignGroundAppearance(detail::Intermediates* d) const;
  void MarkSeeds(const TerrainAssessment& res, detail::Intermediates* d) const;
  void CutGrowth(detail::Intermediates* d) const;
  void LabelTargets(detail::Intermediates* d) const;
  void AcceptStereoTargets(detail::Intermediates* d, TerrainAssessment* res) const;
  void GrowFlanks(const detail::Intermediates& d, TerrainAssessment* res) const;
  void FindRocksByAppearance(detail::Intermediates* d, TerrainAssessment* res) const;
  void FinishRocks(TerrainAssessment* res) const;
  void GatherSectorGround(const TerrainAssessment& res, detail::Intermediates* d) const;
  void FitSectorPlanes(detail::Intermediates* d) const;
  void JudgeViews(const detail::Intermediates& d, TerrainAssessment* res);
  void DrawDebugImages(const Image8& left, const detail::Intermediates& d,
                       const TerrainAssessment& res, TerrainDebugImages* debug) const;
};

TerrainAssessor::TerrainAssessor() : impl_(std::make_unique<Impl>()) {}
TerrainAssessor::~TerrainAssessor() = default;
const TerrainAssessmentOptions& TerrainAssessor::options() const { return impl_->options; }
const RoverProfile& TerrainAssessor::rover() const { return impl_->rover; }
const DisparitySettings& TerrainAssessor::disparity() const { return impl_->matcher; }
const fis::Program& TerrainAssessor::program() const { return impl_->program; }
void TerrainAssessor::SetBodyAttitude(double pitch, double roll) {
  impl_->options.body_pitch = pitch;
  impl_->options.body_roll = roll;
}

std::unique_ptr<TerrainAssessor> TerrainAssessor::Create(const CameraRig& rig,
                                                         const TerrainAssessmentOptions& options,
                                                         const std::string& rules_path,
                                                         std::string* error) {
  if (!rig.IsStereo()) {
    if (error) *error = "the camera rig is not a stereo rig (baseline 0)";
    return nullptr;
  }
  return Create(StereoCalibration::FromRig(rig), options, rules_path, error);
}

std::unique_ptr<TerrainAssessor> TerrainAssessor::Create(const StereoCalibration& calibration,
                                                         const TerrainAssessmentOptions& options,
                                                         const std::string& rules_path,
                                                         std::string* error) {
  std::string why;
  if (!options.IsValid(&why)) {
    if (error) *error = "invalid assessment options: " + why;
    return nullptr;
  }
  if (!calibration.IsValid(&why)) {
    if (error) *error = "invalid calibration: " + why;
    return nullptr;
  }
  std::unique_ptr<TerrainAssessor> a(new TerrainAssessor());
  Impl& m = *a->impl_;
  m.calibration = calibration;
  m.options = options;
  const PinholeCamera& L = calibration.rig.camera;
  m.camera = L;
  m.baseline = calibration.rig.baseline;
  Eigen::Matrix3d rect_from_left = Eigen::Matrix3d::Identity();
  if (!calibration.rectified) {
    const PinholeCamera& R = calibration.right;
    const cv::Mat K1 = (cv::Mat_<double>(3, 3) << L.fx, 0, L.cx, 0, L.fy, L.cy, 0, 0, 1);
    const cv::Mat K2 = (cv::Mat_<double>(3, 3) << R.fx, 0, R.cx, 0, R.fy, R.cy, 0, 0, 1);
    const cv::Mat D1 = (cv::Mat_<double>(1, 5) << L.k1, L.k2, L.p1, L.p2, L.k3);
    const cv::Mat D2 = (cv::Mat_<double>(1, 5) << R.k1, R.k2, R.p1, R.p2, R.k3);
    cv::Mat Rm(3, 3, CV_64F), Tm(3, 1, CV_64F);
    for (int i = 0; i < 9; ++i) Rm.at<double>(i / 3, i % 3) = calibration.R[i];
    for (int i = 0; i < 3; ++i) Tm.at<double>(i) = calibration.T[i];
    cv::Mat R1, R2, P1, P2, Q;
    const cv::Size size(L.width, L.height);
    try {
      // alpha 0: only valid pixels in the rectified views, so that no black border reads as sky.
      cv::stereoRectify(K1, D1, K2, D2, size, Rm, Tm, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY,
                        0, size);
      cv::initUndistortRectifyMap(K1, D1, R1, P1, size, CV_16SC2, m.map_left[0], m.map_left[1]);
      cv::initUndistortRectifyMap(K2, D2, R2, P2, size, CV_16SC2, m.map_right[0], m.map_right[1]);
    } catch (const cv::Exception& e) {
      if (error) *error = std::string("cannot rectify with this calibration: ") + e.what();
      return nullptr;
    }
    m.remap = true;
    m.camera = PinholeCamera();
    m.camera.width = L.width;
    m.camera.height = L.height;
    m.camera.fx = P1.at<double>(0, 0);
    m.camera.fy = P1.at<double>(1, 1);
    m.camera.cx = P1.at<double>(0, 2);
    m.camera.cy = P1.at<double>(1, 2);
    m.baseline = -P2.at<double>(0, 3) / P2.at<double>(0, 0);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) rect_from_left(r, c) = R1.at<double>(r, c);
    if (!(m.baseline > 0)) {
      if (error) *error = "cannot rectify with this calibration: the baseline is not horizontal";
      return nullptr;
    }
  }
  m.body_from_rectified = calibration.rig.BodyFromCamera(0).linear() * rect_from_left.transpose();
  m.rover =
      options.rover ? *options.rover : (calibration.has_rover ? calibration.rover : RoverProfile());
  m.min_rock_height = m.rover.SmallRockHeight();
  // Ground is seen only as far as its depth is known to a few per cent: beyond the range where
  // its disparity falls under min_ground_disparity pixels (the matcher's sub-pixel precision, a
  // quarter pixel, is 5 % of 5 px) heights are noise, so no rock is judged and no ground counted
  // there. Long baselines and focal lengths reach farther; a lower resolution does not.
  m.options.max_range =
      std::min(options.max_range, m.camera.fx * m.baseline / options.min_ground_disparity);
  if (!(m.options.max_range > options.min_range)) {
    if (error)
      *error = "the rig resolves depth only to " + std::to_string(m.options.max_range) +
               " m (f·B / min_ground_disparity), nearer than min_range";
    return nullptr;
  }
  m.matcher = options.disparity;
  if (m.matcher.num_disparities == 0)
    m.matcher.num_disparities = NeededDisparities(m.camera, m.baseline, m.body_from_rectified,
                                                  calibration.rig.mount_height, options.min_range);

  fis::ImportResult imported =
      rules_path.empty() ? fis::ParseModel(detail::kTraversabilityRulesText,
                                           detail::kTraversabilityRulesName, fis::Format::kRules)
                         : fis::LoadModel(rules_path);
  const std::string rules_name = rules_path.empty() ? detail::kTraversabilityRulesName : rules_path;
  auto first_error = [](const std::vector<fis::Diagnostic>& ds) {
    for (const fis::Diagnostic& d : ds)
      if (d.severity == fis::Severity::kError) return d.Format();
    return std::string("unknown error");
  };
  if (!imported.ok) {
    if (error) *error = first_error(imported.diagnostics);
    return nullptr;
  }
  fis::CompileResult compiled = fis::Compile(imported.model);
  if (!compiled.ok) {
    if (error) *error = first_error(compiled.diagnostics);
    return nullptr;
  }
  m.program = compiled.program;
  m.in_small = m.program.FindInput("small_rocks");
  m.in_large = m.program.FindInput("large_rocks");
  m.in_separation = m.program.FindInput("separation");
  m.in_slope = m.program.FindInput("slope");
  m.out_roughness = m.program.FindOutput("roughness");
  m.out_traversability = m.program.FindOutput("traversability");
  for (const auto& [index, what] : {std::pair{m.in_small, "input 'small_rocks'"},
                                    {m.in_large, "input 'large_rocks'"},
                                    {m.in_separation, "input 'separation'"},
                                    {m.in_slope, "input 'slope'"},
                                    {m.out_traversability, "output 'traversability'"}}) {
    if (index < 0) {
      if (error) *error = rules_name + ": error: the traversability rules need an external " + what;
      return nullptr;
    }
  }
  m.scratch.emplace(m.program);
  return a;
}

bool TerrainAssessor::Assess(const Image8& left, const Image8& right, TerrainAssessment* result,
                             TerrainDebugImages* debug, std::string* error) {
  return impl_->Run(left, right, result, debug, error);
}

TerrainVerdict TerrainAssessor::Impl::Judge(const detail::GroundPlane& plane, int ground_points,
                                            double area,
                                            const std::vector<const DetectedRock*>& rocks,
                                            const std::vector<Eigen::Vector2d>& rock_xy) {
  char reason[160];
  if (ground_points < options.min_ground_points) {
    std::snprintf(reason, sizeof reason, "%d ground points seen, need %d", ground_points,
                  options.min_ground_points);
    return UnknownVerdict(ground_points, reason);
  }
  if (!(area >= options.min_ground_area_m2) || !(area > 0)) {
    std::snprintf(reason, sizeof reason, "%.2f m² of ground seen, need %.2f", area,
                  options.min_ground_area_m2);
    return UnknownVerdict(ground_points, reason);
  }
  if (!plane.ok) return UnknownVerdict(ground_points, "no ground plane fits the seen points");
  TerrainVerdict v;
  v.known = true;
  v.ground_points = ground_points;
  v.ground_area_m2 = area;
  // Cover per size class: each rock's footprint as a disc as wide as the rock, over the seen
  // ground. Unlike a count per m² this grades: three pebbles in a gravel sector cover almost
  // nothing, a pile of slabs much of it.
  double small_footprint = 0, large_footprint = 0;
  for (const DetectedRock* r : rocks) {
    const double w = std::isfinite(r->width) ? r->width : 0;
    (r->large ? v.large_count : v.small_count)++;
    (r->large ? large_footprint : small_footprint) += 0.25 * std::numbers::pi * w * w;
  }
  v.small_cover = std::min(1.0, small_footprint / area);
  v.large_cover = std::min(1.0, large_footprint / area);
  v.small_rocks = std::min(1.0, v.small_cover / options.small_cover_full);
  v.large_rocks = std::min(1.0, v.large_cover / options.large_cover_full);
  // Mean gap to the nearest neighbour (edge to edge on the ground); fewer than two rocks leave the
  // whole view free, which normalises to 1 (FAR).
  const double open = rover.OpenSeparation();
  if (rocks.size() >= 2) {
    double sum = 0;
    for (std::size_t i = 0; i < rocks.size(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < rocks.size(); ++j) {
        if (i == j) continue;
        const double gap = (rock_xy[i] - rock_xy[j]).norm() -
                           0.5 * (std::isfinite(rocks[i]->width) ? rocks[i]->width : 0) -
                           0.5 * (std::isfinite(rocks[j]->width) ? rocks[j]->width : 0);
        best = std::min(best, std::max(0.0, gap));
      }
      sum += best;
    }
    v.separation_m = sum / static_cast<double>(rocks.size());
  } else {
    v.separation_m = open;
  }
  v.separation = std::min(1.0, v.separation_m / open);
  v.slope_deg = plane.SlopeDeg();
  v.slope = std::min(1.0, v.slope_deg / rover.rated_slope_deg);

  std::vector<double> in(program.num_inputs(), kNaN), out(program.num_outputs(), kNaN);
  in[in_small] = v.small_rocks;
  in[in_large] = v.large_rocks;
  in[in_separation] = v.separation;
  in[in_slope] = v.slope;
  fis::Evaluate(program, in.data(), out.data(), *scratch);
  v.roughness = out_roughness >= 0 ? out[out_roughness] : kNaN;
  v.traversability = out[out_traversability];
  return v;
}

bool TerrainAssessor::Impl::Run(const Image8& left, const Image8& right, TerrainAssessment* result,
                                TerrainDebugImages* debug, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  const int W = calibration.rig.camera.width, H = calibration.rig.camera.height;
  for (const Image8* im : {&left, &right}) {
    if (im->Empty() || (im->channels != 1 && im->channels != 3) ||
        im->pixels.size() != static_cast<std::size_t>(im->width) * im->height * im->channels)
      return fail("empty image or unsupported channel count");
  }
  if (left.width != right.width || left.height != right.height)
    return fail("left and right images differ in size (" + std::to_string(left.width) + "x" +
                std::to_string(left.height) + " and " + std::to_string(right.width) + "x" +
                std::to_string(right.height) + ")");
  if (left.width != W || left.height != H)
    return fail("the images are " + std::to_string(left.width) + "x" + std::to_string(left.height) +
                " but the calibration is for " + std::to_string(W) + "x" + std::to_string(H));

  TerrainAssessment& res = *result;
  res = TerrainAssessment();
  res.width = W;
  res.height = H;
  detail::Intermediates d;
  d.W = W;
  d.H = H;
  const auto t0 = std::chrono::steady_clock::now();
  RectifyImages(left, right, &d);
  MatchDisparity(&d);
  const auto t1 = std::chrono::steady_clock::now();
  res.ms_disparity = Ms(t0, t1);

  TriangulatePoints(&d);
  FitViewPlane(&d);
  const auto t2 = std::chrono::steady_clock::now();
  res.ms_plane = Ms(t1, t2);

  FindHorizon(&d, &res);
  // Rocks: the local ground, the blind band and the ground's appearance, then region growing from
  // seeds standing above the local ground, the accepted targets' flanks, and the appearance path.
  FitLocalGround(res, &d);
  FindBlindBand(&d);
  SignGroundAppearance(&d);
  MarkSeeds(res, &d);
  CutGrowth(&d);
  LabelTargets(&d);
  AcceptStereoTargets(&d, &res);
  GrowFlanks(d, &res);
  FindRocksByAppearance(&d, &res);
  FinishRocks(&res);
  const auto t3 = std::chrono::steady_clock::now();
  res.ms_rocks = Ms(t2, t3);

  GatherSectorGround(res, &d);
  FitSectorPlanes(&d);
  const auto t4 = std::chrono::steady_clock::now();
  res.ms_plane += Ms(t3, t4);

  JudgeViews(d, &res);
  const auto t5 = std::chrono::steady_clock::now();
  res.ms_fuzzy = Ms(t4, t5);

  if (debug) DrawDebugImages(left, d, res, debug);
  return true;
}

// --- Disparity ---------------------------------------------------------------------------------
void TerrainAssessor::Impl::RectifyImages(const Image8& left, const Image8& right,
                                          detail::Intermediates* d) const {
  auto to_gray = [](const Image8& im, cv::Mat* g) {
    if (im.channels == 3)
      cv::cvtColor(ViewOf(im), *g, cv::COLOR_RGB2GRAY);
    else
      *g = ViewOf(im).clone();
  };
  to_gray(left, &d->left_gray);
  to_gray(right, &d->right_gray);
  if (remap) {
    cv::remap(d->left_gray, d->left_gray, map_left[0], map_left[1], cv::INTER_LINEAR);
    cv::remap(d->right_gray, d->right_gray, map_right[0], map_right[1], cv::INTER_LINEAR);
  }
  // The left image's colour, for the ground's appearance signature (grey images: intensity only).
  if (left.channels == 3) {
    if (remap)
      cv::remap(ViewOf(left), d->left_rgb, map_left[0], map_left[1], cv::INTER_LINEAR);
    else
      d->left_rgb = ViewOf(left);
  }
}

void TerrainAssessor::Impl::MatchDisparity(detail::Intermediates* d) const {
  d->disparity = detail::ComputeDisparityMat(d->left_gray, d->right_gray, matcher);
}

// --- 3-D points in the level frame (x forward, y left, z up against gravity) -------------------
// The camera's mounting tilt (calibration) and the body's pitch and roll (IMU) rotate camera rays
// into the gravity-aligned frame, so that the plane's incline is relative to gravity.
void TerrainAssessor::Impl::TriangulatePoints(detail::Intermediates* d) const {
  const Eigen::Matrix3d level_from_body =
      (Eigen::AngleAxisd(-options.body_pitch, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(options.body_roll, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  d->level_from_camera = (level_from_body * body_from_rectified).cast<float>();
  d->fx = static_cast<float>(camera.fx);
  d->fy = static_cast<float>(camera.fy);
  d->cx = static_cast<float>(camera.cx);
  d->cy = static_cast<float>(camera.cy);
  d->fb = static_cast<float>(camera.fx * baseline);
  const int W = d->W, H = d->H;
  const float fx = d->fx, fy = d->fy, cx = d->cx, cy = d->cy, fb = d->fb;
  const Eigen::Matrix3f& level_from_camera = d->level_from_camera;
  // Every pixel is written below (NaN without depth): no fill first.
  d->points.create(H, W, CV_32FC3);
  d->range.create(H, W, CV_32F);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  ForRows(0, H, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      const float* disparity = d->disparity.ptr<float>(y);
      cv::Vec3f* p = d->points.ptr<cv::Vec3f>(y);
      float* r = d->range.ptr<float>(y);
      for (int x = 0; x < W; ++x) {
        if (!(disparity[x] > 0.25f)) {  // NaN or at infinity
          p[x] = cv::Vec3f(nan, nan, nan);
          r[x] = nan;
          continue;
        }
        const float z = fb / disparity[x];
        const Eigen::Vector3f c((x - cx) * z / fx, (y - cy) * z / fy, z);
        const Eigen::Vector3f l = level_from_camera * c;
        p[x] = cv::Vec3f(l.x(), l.y(), l.z());
        r[x] = RangeOf(l.x(), l.y());
      }
    }
  });
}

// --- Ground plane (PCL) over the whole view -----------------------------------------------------
void TerrainAssessor::Impl::FitViewPlane(detail::Intermediates* d) const {
  const int W = d->W, H = d->H, step = options.ground.point_step;
  const float min_r = static_cast<float>(options.min_range),
              max_r = static_cast<float>(options.max_range);
  std::vector<Eigen::Vector3f> candidates;
  candidates.reserve(static_cast<std::size_t>(W) * H / (step * step));
  for (int y = 0; y < H; y += step) {
    const cv::Vec3f* p = d->points.ptr<cv::Vec3f>(y);
    const float* range = d->range.ptr<float>(y);
    for (int x = 0; x < W; x += step) {
      if (!std::isfinite(p[x][0])) continue;
      const float r = range[x];
      if (r >= min_r && r <= max_r) candidates.emplace_back(p[x][0], p[x][1], p[x][2]);
    }
  }
  d->view_plane = FitPlane(candidates);
}

// --- Horizon line: per column, the top of the run of pixels lying on the ground -----------------
// A pixel is on the ground when its point lies near the fitted plane (a band that widens with
// range, as stereo depth error grows); the horizon is where that stops (backdrop, sky, trees).
// Leaves each point's height above the view plane in d->plane_height.
void TerrainAssessor::Impl::FindHorizon(detail::Intermediates* d, TerrainAssessment* res) const {
  const int W = d->W, H = d->H;
  const TerrainAssessmentOptions::GroundSettings& g = options.ground;
  res->horizon.assign(W, -1);
  if (d->view_plane.ok) {
    cv::Mat on_ground(H, W, CV_8U, cv::Scalar(0));
    d->plane_height.create(H, W, CV_32F);  // every pixel is written below
    ForRows(0, H, [&](int y0, int y1) {
      for (int y = y0; y < y1; ++y) {
        const cv::Vec3f* p = d->points.ptr<cv::Vec3f>(y);
        const float* range = d->range.ptr<float>(y);
        float* ph = d->plane_height.ptr<float>(y);
        std::uint8_t* o = on_ground.ptr<std::uint8_t>(y);
        for (int x = 0; x < W; ++x) {
          if (!std::isfinite(p[x][0])) {
            ph[x] = std::numeric_limits<float>::quiet_NaN();
            continue;
          }
          const double h = d->view_plane.HeightAbove(Eigen::Vector3d(p[x][0], p[x][1], p[x][2]));
          ph[x] = static_cast<float>(h);
          const double r = range[x];
          if (r > g.horizon_max_range) continue;
          if (std::abs(h) < g.horizon_band + g.horizon_band_per_m * r) o[x] = 1;
        }
      }
    });
    // The topmost row whose horizon_window rows below hold at least horizon_need ground pixels
    // (a window sliding up every column at once).
    std::vector<int> raw(W, -1), count(W, 0);
    for (int y = H - 1; y >= 0; --y) {
      const std::uint8_t* o = on_ground.ptr<std::uint8_t>(y);
      const std::uint8_t* out =
          y + g.horizon_window < H ? on_ground.ptr<std::uint8_t>(y + g.horizon_window) : nullptr;
      for (int x = 0; x < W; ++x) {
        count[x] += o[x];
        if (out) count[x] -= out[x];
        if (count[x] >= g.horizon_need) raw[x] = y;
      }
    }
    // A median across neighbouring columns removes single-column spikes (a tree trunk's edge).
    const int half = g.horizon_median_half;
    std::vector<int> window;
    for (int x = 0; x < W; ++x) {
      window.clear();
      for (int k = std::max(0, x - half); k <= std::min(W - 1, x + half); ++k)
        if (raw[k] >= 0) window.push_back(raw[k]);
      if (window.size() * 2 <=
          static_cast<std::size_t>(std::min(W - 1, x + half) - std::max(0, x - half) + 1))
        continue;
      std::nth_element(window.begin(), window.begin() + window.size() / 2, window.end());
      res->horizon[x] = window[window.size() / 2];
    }
  }
  res->horizon_row = res->horizon[W / 2] >= 0 ? res->horizon[W / 2] : kNaN;
}

// --- Rocks: the local ground ---------------------------------------------------------------------
// Heights above the view plane below the horizon, and their median per cell of the local-ground
// grid (see detail::LocalGround).
void TerrainAssessor::Impl::FitLocalGround(const TerrainAssessment& res,
                                           detail::Intermediates* d) const {
  const TerrainAssessmentOptions::RockDetectionSettings& rs = options.rocks;
  const int W = d->W, H = d->H, step = options.ground.point_step;
  detail::LocalGround& grid = d->local_ground;
  grid.cell = rs.ground_cell;
  grid.gx_n = static_cast<int>(std::ceil((options.max_range + rs.ground_margin) / grid.cell));
  grid.gy_n = 2 * grid.gx_n;
  std::vector<std::vector<float>> cell_heights(static_cast<std::size_t>(grid.gx_n) * grid.gy_n);
  const float reach = static_cast<float>(options.max_range) + static_cast<float>(rs.ground_margin);
  d->height_above = cv::Mat(H, W, CV_32F, cv::Scalar(kNaN));
  if (d->view_plane.ok) {
    ForRows(0, H, [&](int y0, int y1) {
      for (int y = y0; y < y1; ++y) {
        const cv::Vec3f* p = d->points.ptr<cv::Vec3f>(y);
        const float* range = d->range.ptr<float>(y);
        const float* ph = d->plane_height.ptr<float>(y);
        float* h = d->height_above.ptr<float>(y);
        for (int x = 0; x < W; ++x) {
          if (!std::isfinite(p[x][0]) || res.horizon[x] < 0 || y < res.horizon[x]) continue;
          const float r = range[x];
          if (r > reach) continue;
          h[x] = ph[x];
        }
      }
    });
    // The sampled points' heights per cell, in row order.
    for (int y = 0; y < H; y += step) {
      const cv::Vec3f* p = d->points.ptr<cv::Vec3f>(y);
      const float* h = d->height_above.ptr<float>(y);
      for (int x = 0; x < W; x += step) {
        int ix, iy;
        if (std::isfinite(h[x]) && grid.CellOf(p[x][0], p[x][1], &ix, &iy))
          cell_heights[static_cast<std::size_t>(ix) * grid.gy_n + iy].push_back(h[x]);
      }
    }
  }
  grid.ground.assign(cell_heights.size(), 0.0f);
  grid.known.assign(cell_heights.size(), 0);
  for (std::size_t i = 0; i < cell_heights.size(); ++i) {
    std::vector<float>& v = cell_heights[i];
    if (v.size() < static_cast<std::size_t>(rs.ground_cell_points)) continue;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    grid.ground[i] = v[v.size() / 2];
    grid.known[i] = 1;
  }
  // A cell with too few points (at the edge of the view, behind a rock) takes the mean of its
  // known neighbours, two rings out; beyond that the local ground is unknown and no pixel there
  // can be called raised. Falling back to the plane instead made rising ground at the view's edge
  // a "rock" bounded by a cell's border.
  for (int ring = 0; ring < 2; ++ring) {
    std::vector<std::uint8_t> known = grid.known;
    std::vector<float> ground = grid.ground;
    for (int ix = 0; ix < grid.gx_n; ++ix)
      for (int iy = 0; iy < grid.gy_n; ++iy) {
        const std::size_t i = static_cast<std::size_t>(ix) * grid.gy_n + iy;
        if (grid.known[i]) continue;
        float sum = 0;
        int count = 0;
        for (int dx = -1; dx <= 1; ++dx)
          for (int dy = -1; dy <= 1; ++dy) {
            const int jx = ix + dx, jy = iy + dy;
            if (jx < 0 || jx >= grid.gx_n || jy < 0 || jy >= grid.gy_n) continue;
            const std::size_t j = static_cast<std::size_t>(jx) * grid.gy_n + jy;
            if (grid.known[j]) sum += grid.ground[j], ++count;
          }
        if (count > 0) {
          ground[i] = sum / static_cast<float>(count);
          known[i] = 1;
        }
      }
    grid.known.swap(known);
    grid.ground.swap(ground);
  }
}

// --- Rocks: the blind band on the left
// ------------------------------------------------------------ Where the ground's match would lie
// left of the right image (x < d), the matcher only saw the replicated padding and its depth is a
// guess. Pixels there may join a rock but never start one. The band's width per row is the ground
// plane's disparity at the row's left end (rocks stand on the ground, so they are at least that
// near) plus the matching block.
void TerrainAssessor::Impl::FindBlindBand(detail::Intermediates* d) const {
  const int H = d->H;
  d->blind.assign(H, 0);
  if (!d->view_plane.ok) return;
  const Eigen::Vector3f n = d->view_plane.normal.cast<float>();
  const float offset = static_cast<float>(d->view_plane.offset);
  for (int y = 0; y < H; ++y) {
    const Eigen::Vector3f ray =
        d->level_from_camera * Eigen::Vector3f((0 - d->cx) / d->fx, (y - d->cy) / d->fy, 1);
    const float along = n.dot(ray);
    if (along >= 0) continue;  // the row's left end looks above the ground's horizon
    const float z = offset / along;
    if (z > 0) d->blind[y] = static_cast<int>(std::ceil(d->fb / z)) + matcher.block_size;
  }
}

// --- Rocks: the ground's appearance signature
// ----------------------------------------------------- Howard et al. 2001, Section 2.1: the robust
// spread of chromaticity and intensity over pixels that the depth puts on the local ground, away
// from the blind band. A pixel more than rocks.unlike_ground robust deviations from it does not
// look like ground. Where the depth cannot be trusted (in and next to the blind band, where wrong
// disparities smear out of it) appearance decides: ground-looking pixels are not rock, and a rock
// cut by the image border grows into the band over pixels that do not look like ground.
void TerrainAssessor::Impl::SignGroundAppearance(detail::Intermediates* d) const {
  const TerrainAssessmentOptions::RockDetectionSettings& rs = options.rocks;
  const int W = d->W, H = d->H, step = options.ground.point_step;
  d->unlike_ground = cv::Mat(H, W, CV_8U, cv::Scalar(0));
  if (d->view_plane.ok) {
    // Lighting differs over the view (shadowed and lit ground), so the signature is local: tiles
    // of rocks.tile × rocks.tile pixels; a tile without enough trusted ground (the band, rocks)
    // borrows the nearest one of its row of tiles (the ground right of the band, at the same
    // range). A light blur first, so that gravel texture is not taken for rock.
    const int tile = rs.tile;
    cv::Mat smooth;
    if (d->left_rgb.empty())
      cv::blur(d->left_gray, smooth, cv::Size(rs.blur, rs.blur));
    else
      cv::blur(d->left_rgb, smooth, cv::Size(rs.blur, rs.blur));
    // Per pixel: chromaticity r and g and intensity (grey images: intensity only).
    cv::Mat features[3];
    for (cv::Mat& f : features) f.create(H, W, CV_32F);
    ForRows(0, H, [&](int y0, int y1) {
      for (int y = y0; y < y1; ++y) {
        const std::uint8_t* c = smooth.ptr<std::uint8_t>(y);
        float* f0 = features[0].ptr<float>(y);
        float* f1 = features[1].ptr<float>(y);
        float* f2 = features[2].ptr<float>(y);
        if (smooth.channels() == 1) {
          for (int x = 0; x < W; ++x) {
            f0[x] = f1[x] = 0;
            f2[x] = c[x];
          }
          continue;
        }
        for (int x = 0; x < W; ++x) {
          const std::uint8_t r = c[3 * x], g = c[3 * x + 1], b = c[3 * x + 2];
          const float sum = static_cast<float>(r) + g + b + 1.0f;
          f0[x] = r / sum;
          f1[x] = g / sum;
          f2[x] = sum / 3.0f;
        }
      }
    });
    const int tx_n = (W + tile - 1) / tile, ty_n = (H + tile - 1) / tile;
    std::vector<std::array<std::vector<float>, 3>> samples(static_cast<std::size_t>(tx_n) * ty_n);
    for (int y = 0; y < H; y += step) {
      const cv::Vec3f* p = d->points.ptr<cv::Vec3f>(y);
      const float* h = d->height_above.ptr<float>(y);
      for (int x = std::max(0, rs.band_widths * d->blind[y]); x < W; x += step) {
        if (!std::isfinite(h[x])) continue;
        if (!(std::abs(h[x] - d->local_ground.At(p[x][0], p[x][1])) <= rs.sample_tolerance))
          continue;
        auto& t = samples[static_cast<std::size_t>(y / tile) * tx_n + x / tile];
        for (int k = 0; k < 3; ++k) t[k].push_back(features[k].ptr<float>(y)[x]);
      }
    }
    // Floors on the spread: a perfectly uniform ground must not make every pixel "unlike".
    const float min_spread[3] = {rs.min_chroma_spread, rs.min_chroma_spread,
                                 rs.min_intensity_spread};
    const std::size_t min_samples = static_cast<std::size_t>(rs.tile_min_samples);
    struct Signature {
      bool ok = false;
      float centre[3], spread[3];
    };
    std::vector<Signature> tiles(samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (samples[i][2].size() < min_samples) continue;
      Signature& sig = tiles[i];
      sig.ok = true;
      for (int k = 0; k < 3; ++k) {
        std::vector<float>& v = samples[i][k];
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        sig.centre[k] = v[v.size() / 2];
        for (float& e : v) e = std::abs(e - sig.centre[k]);
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        sig.spread[k] = std::max(min_spread[k], 1.4826f * v[v.size() / 2]);
      }
    }
    std::vector<int> use(tiles.size(), -1);
    for (int ty = 0; ty < ty_n; ++ty)
      for (int tx = 0; tx < tx_n; ++tx)
        for (int s = 0; s < tx_n && use[ty * tx_n + tx] < 0; ++s)
          for (const int cand : {tx + s, tx - s})
            if (cand >= 0 && cand < tx_n && tiles[ty * tx_n + cand].ok) {
              use[ty * tx_n + tx] = ty * tx_n + cand;
              break;
            }
    const float unlike2 = rs.unlike_ground * rs.unlike_ground;
    ForRows(0, H, [&](int y0, int y1) {
      for (int y = y0; y < y1; ++y) {
        std::uint8_t* u = d->unlike_ground.ptr<std::uint8_t>(y);
        const float* f0 = features[0].ptr<float>(y);
        const float* f1 = features[1].ptr<float>(y);
        const float* f2 = features[2].ptr<float>(y);
        // Over the whole row: next to the band it bounds the growth, everywhere it proposes
        // targets for the appearance path.
        for (int tx = 0; tx < tx_n; ++tx) {
          const int t = use[(y / tile) * tx_n + tx];
          if (t < 0) continue;
          const Signature& sig = tiles[t];
          const float c0 = sig.centre[0], c1 = sig.centre[1], c2 = sig.centre[2];
          const float s0 = sig.spread[0], s1 = sig.spread[1], s2 = sig.spread[2];
          for (int x = tx * tile; x < std::min(W, (tx + 1) * tile); ++x) {
            const float z0 = (f0[x] - c0) / s0, z1 = (f1[x] - c1) / s1, z2 = (f2[x] - c2) / s2;
            float d2 = 0;
            d2 += z0 * z0;
            d2 += z1 * z1;
            d2 += z2 * z2;
            u[x] = d2 > unlike2;
          }
        }
      }
    });
  }
  // A rock's shading often matches the ground in its middle and differs along its outline and
  // shadow: closing fills such rings.
  cv::morphologyEx(
      d->unlike_ground, d->unlike_ground, cv::MORPH_CLOSE,
      cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(rs.unlike_close, rs.unlike_close)));
}

// --- Rocks: seeds standing above the local ground, and the pixels a target may grow over --------
// Turns height_above into the height above the local ground.
void TerrainAssessor::Impl::MarkSeeds(const TerrainAssessment& res,
                                      detail::Intermediates* d) const {
  const TerrainAssessmentOptions::RockDetectionSettings& rs = options.rocks;
  const int W = d->W, H = d->H;
  const float seed_height = static_cast<float>(min_rock_height);
  const float grow_height = static_cast<float>(rs.grow_factor) * seed_height;
  d->seeds = cv::Mat(H, W, CV_8U, cv::Scalar(0));
  d->grow = cv::Mat(H, W, CV_8U, cv::Scalar(0));
  ForRows(0, H, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      const cv::Vec3f* p = d->points.ptr<cv::Vec3f>(y);
      float* h = d->height_above.ptr<float>(y);
      std::uint8_t* g = d->grow.ptr<std::uint8_t>(y);
      std::uint8_t* sd = d->seeds.ptr<std::uint8_t>(y);
      for (int x = 0; x < W; ++x) {
        if (!std::isfinite(h[x])) continue;
        h[x] -= d->local_ground.At(p[x][0], p[x][1]);
        if (!std::isfinite(h[x])) continue;
        if (h[x] > grow_height) g[x] = 1;
        if (h[x] > seed_height && x >= d->blind[y]) sd[x] = 1;
      }
      // Near the band the depth is suspect: appearance overrides it.
      const int horizon_row = res.horizon[std::min(W - 1, d->blind[y])];
      const std::uint8_t* u = d->unlike_ground.ptr<std::uint8_t>(y);
      for (int x = 0; x < std::min(W, rs.band_widths * d->blind[y]); ++x) {
        if (!u[x]) {
          g[x] = sd[x] = 0;
        } else if (horizon_row >= 0 && y >= horizon_row) {
          g[x] = 1;
        }
      }
    }
  });
}

// --- Rocks: the growth cut along edges and depth steps -------------------------------------------
// Edges of the left image (Canny) bound the growth: a rock's silhouette against the ground is an
// intensity edge, and cutting along it keeps neighbouring rocks apart.
void TerrainAssessor::Impl::CutGrowth(detail::Intermediates* d) const {
  const TerrainAssessmentOptions::RockDetectionSettings& rs = options.rocks;
  const int W = d->W, H = d->H;
  cv::Mat edges;
  cv::Canny(d->left_gray, edges, rs.canny_low, rs.canny_high);
  cv::dilate(edges, edges, cv::Mat());
  d->silhouettes = edges.clone();
  // Next to the band appearance bounds the growth instead (a rock's outline is both an edge and
  // unlike the ground there).
  for (int y = 0; y < H; ++y)
    std::fill_n(edges.ptr<std::uint8_t>(y), std::min(W, rs.band_widths * d->blind[y]),
                std::uint8_t{0});
  d->grow_cut = d->grow.clone();
  d->grow_cut.setTo(0, edges & (d->seeds == 0));
  // Depth steps cut too, seeds included: a rock standing in front of another is connected to it
  // in the image but not in 3-D, and its silhouette is a jump in disparity.
  ForRows(1, H - 1, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      const float* dp = d->disparity.ptr<float>(y);
      const float* up = d->disparity.ptr<float>(y - 1);
      const float* down = d->disparity.ptr<float>(y + 1);
      std::uint8_t* g = d->grow_cut.ptr<std::uint8_t>(y);
      // In the blind band the disparity is a guess: its steps say nothing.
      for (int x = std::max(1, rs.band_widths * d->blind[y]); x < W - 1; ++x) {
        if (!g[x]) continue;
        for (const float n : {dp[x - 1], dp[x + 1], up[x], down[x]})
          if (std::abs(n - dp[x]) > rs.depth_step) {  // NaN neighbours (no match) do not cut
            g[x] = 0;
            break;
          }
      }
    }
  });
  cv::morphologyEx(d->grow_cut, d->grow_cut, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));
}

// --- Rocks: connected targets, cut at necks (rows of rocks) and tails ----------------------------
void TerrainAssessor::Impl::LabelTargets(detail::Intermediates* d) const {
  cv::Mat centroids;
  const int components =
      cv::connectedComponentsWithStats(d->grow_cut, d->labels, d->stats, centroids, 8, CV_32S);
  d->n = detail::SplitAtNecks(d->silhouettes, &d->labels, &d->stats, components,
                              options.min_rock_pixels);
  d->trimmed = detail::TrimThinEnds(&d->labels, &d->stats, d->n);
}

// --- Rocks: the stereo targets accepted as rocks -------------------------------------------------
// Fills res->rocks, d->rock_xy (each rock's centre on the level ground) and res->rock_labels.
void TerrainAssessor::Impl::AcceptStereoTargets(detail::Intermediates* d,
                                                TerrainAssessment* res) const {
  const TerrainAssessmentOptions::RockDetectionSettings& rs = options.rocks;
  const int W = d->W, H = d->H, n = d->n;
  const cv::Mat& labels = d->labels;
  const cv::Mat& stats = d->stats;
  std::vector<int> seed_count(n, 0);
  for (int y = 0; y < H; ++y) {
    const int* l = labels.ptr<int>(y);
    const std::uint8_t* s = d->seeds.ptr<std::uint8_t>(y);
    for (int x = 0; x < W; ++x) {
      if (l[x] > 0 && s[x]) ++seed_count[l[x]];
    }
  }
  // Within rocks.smear_reach band widths of the left border, SGBM's horizontal paths carry the
  // band's guessed disparities rightwards over ground whose texture is ambiguous along the rows
  // (far grass and gravel, foreshortened into horizontal streaks): raised blobs of bare ground at
  // 4.5-7 m with no outline in the image. There a target needs image evidence too, a silhouette:
  // at least rocks.band_silhouette of its outline on a Canny edge. On the five development sets'
  // final masks those blobs had 0-6 %, the rocks found there 21-68 % (a rock's outline against the
  // ground is an edge wherever it stands).
  std::vector<int> near_band(n, 0), in_band(n, 0), outline(n, 0), outline_on_edge(n, 0);
  for (int y = 1; y < H - 1; ++y) {
    const int* l = labels.ptr<int>(y);
    const int* up = labels.ptr<int>(y - 1);
    const int* down = labels.ptr<int>(y + 1);
    const std::uint8_t* e = d->silhouettes.ptr<std::uint8_t>(y);
    for (int x = 1; x < W - 1; ++x) {
      const int k = l[x];
      if (k <= 0) continue;
      if (x < rs.smear_reach * d->blind[y]) ++near_band[k];
      if (x < rs.band_widths * d->blind[y]) ++in_band[k];
      if (l[x - 1] != k || l[x + 1] != k || up[x] != k || down[x] != k) {
        ++outline[k];
        outline_on_edge[k] += e[x] != 0;
      }
    }
  }
  std::vector<int> rock_of(n, -1);
  struct Acc {
    std::vector<float> range, height;
    double sx = 0, sy = 0;
    int points = 0;
  };
  std::vector<Acc> acc(n);
  for (int y = 0; y < H; ++y) {
    const int* l = labels.ptr<int>(y);
    const cv::Vec3f* p = d->points.ptr<cv::Vec3f>(y);
    const float* range = d->range.ptr<float>(y);
    const float* h = d->height_above.ptr<float>(y);
    for (int x = 0; x < W; ++x) {
      if (l[x] <= 0 || !std::isfinite(h[x])) continue;
      Acc& a = acc[l[x]];
      a.range.push_back(range[x]);
      a.height.push_back(h[x]);
      a.sx += p[x][0];
      a.sy += p[x][1];
      ++a.points;
    }
  }
  for (int k = 1; k < n; ++k) {
    const int pixels = stats.at<int>(k, cv::CC_STAT_AREA);
    // A target needs a seed well above the ground, enough pixels, and a minimum share of seed
    // pixels (a long thin strip of barely raised ground is undulation, not a rock).
    if (pixels < options.min_rock_pixels ||
        seed_count[k] < std::max(rs.min_seed_pixels, static_cast<int>(pixels * rs.min_seed_share)))
      continue;
    if (2 * near_band[k] >= pixels && outline_on_edge[k] < rs.band_silhouette * outline[k])
      continue;
    // No target from the blind band alone: most of it must lie where the right camera saw the
    // ground too (beyond the band and the stretch its guessed disparities smear over).
    if (2 * in_band[k] >= pixels) continue;
    // A component cut free of its tail was too wide for one rock as grown: it needs the silhouette
    // the appearance path asks of a rock (the raised patches of undulating ground that trimming
    // also shapes into a dome have none).
    if (d->trimmed[k] && outline_on_edge[k] < rs.min_silhouette * outline[k]) continue;
    Acc& a = acc[k];
    if (a.points < 3) continue;
    std::nth_element(a.range.begin(), a.range.begin() + a.range.size() / 2, a.range.end());
    const double distance = a.range[a.range.size() / 2];
    if (distance < options.min_range || distance > options.max_range) continue;
    std::sort(a.height.begin(), a.height.end());
    DetectedRock rock;
    rock.pixels = pixels;
    rock.bbox[0] = stats.at<int>(k, cv::CC_STAT_LEFT);
    rock.bbox[1] = stats.at<int>(k, cv::CC_STAT_TOP);
    rock.bbox[2] = rock.bbox[0] + stats.at<int>(k, cv::CC_STAT_WIDTH) - 1;
    rock.bbox[3] = rock.bbox[1] + stats.at<int>(k, cv::CC_STAT_HEIGHT) - 1;
    rock.distance = distance;
    rock.height = a.height[static_cast<std::size_t>(rs.height_percentile * (a.height.size() - 1))];
    // The top tenth of a real rock stands clear of the seed threshold; a blob whose top barely
    // reaches it is disparity noise on the ground. The margin is small (10 %) so that rocks only
    // 5-7 cm tall, whose top is a few centimetres above the seeds, still count.
    if (rock.height < rs.top_margin * min_rock_height) continue;
    // Rocks are about as tall as they are wide in the image (height/diameter ~ 0.6 and their top is
    // in view); a blob under a third as tall as wide is a band of ground where the disparity
    // ripples (often along the foot of a rock), not a target.
    if (3 * stats.at<int>(k, cv::CC_STAT_HEIGHT) < stats.at<int>(k, cv::CC_STAT_WIDTH)) continue;
    rock.width = stats.at<int>(k, cv::CC_STAT_WIDTH) * distance / camera.fx;
    rock.large = options.size_rule == RockSizeRule::kPixelCount
                     ? pixels >= options.large_rock_pixels
                     : rock.height >= rover.HazardHeight();
    const double centre = 0.5 * (rock.bbox[0] + rock.bbox[2]);
    rock.sector = static_cast<Sector>(std::min(2, static_cast<int>(3 * centre / W)));
    rock_of[k] = static_cast<int>(res->rocks.size());
    res->rocks.push_back(rock);
    d->rock_xy.emplace_back(a.sx / a.points, a.sy / a.points);
  }
  res->rock_labels.assign(static_cast<std::size_t>(W) * H, -1);
  for (int y = 0; y < H; ++y) {
    const int* l = labels.ptr<int>(y);
    for (int x = 0; x < W; ++x)
      if (l[x] > 0) res->rock_labels[static_cast<std::size_t>(y) * W + x] = rock_of[l[x]];
  }
}

// --- Rocks: the flanks ---------------------------------------------------------------------------
// The seeds find the part of a rock standing clear of the ground; its flanks near the foot rise
// less than the threshold. Each target grows into adjacent pixels raised at least
// rocks.flank_height, a few pixels per pass, so that its mask covers the whole rock: per pass, an
// unlabelled pixel takes the label of its first labelled 4-neighbour (left, right, up, down) over
// continuous depth, all pixels judged on the labels the pass started with. A pixel that found no
// such neighbour in one pass can only find one in the next next to a pixel labelled in between, so
// after the first pass (every pixel) only the neighbours of the pixels it labelled are looked at.
void TerrainAssessor::Impl::GrowFlanks(const detail::Intermediates& d,
                                       TerrainAssessment* res) const {
  const TerrainAssessmentOptions::RockDetectionSettings& rs = options.rocks;
  const int W = d.W, H = d.H;
  if (W < 3 || H < 3) return;
  std::vector<std::int32_t>& labels = res->rock_labels;
  // The label pixel (x, y) takes in this pass, or -1.
  auto grown_label = [&](int x, int y) -> std::int32_t {
    const std::size_t i = static_cast<std::size_t>(y) * W + x;
    if (labels[i] >= 0 || !(d.height_above.ptr<float>(y)[x] > rs.flank_height)) return -1;
    // Only over continuous depth: a flank does not climb onto a rock behind (a depth step).
    const float* dp = d.disparity.ptr<float>(y);
    const float di = dp[x];
    const std::pair<std::size_t, float> neighbours[4] = {{i - 1, dp[x - 1]},
                                                         {i + 1, dp[x + 1]},
                                                         {i - W, d.disparity.ptr<float>(y - 1)[x]},
                                                         {i + W, d.disparity.ptr<float>(y + 1)[x]}};
    for (const auto& [j, dj] : neighbours)
      if (labels[j] >= 0 && !(std::abs(dj - di) > rs.depth_step)) return labels[j];
    return -1;
  };
  struct Grown {
    int x, y;
    std::int32_t label;
  };
  std::vector<Grown> grown, next;
  std::vector<std::uint8_t> queued;
  for (int pass = 0; pass < rs.flank_passes; ++pass) {
    next.clear();
    if (pass == 0) {
      for (int y = 1; y < H - 1; ++y) {
        const std::int32_t* l = labels.data() + static_cast<std::size_t>(y) * W;
        const float* h = d.height_above.ptr<float>(y);
        for (int x = 1; x < W - 1; ++x) {
          if (l[x] >= 0 || !(h[x] > rs.flank_height)) continue;  // grown_label's own first test
          if (const std::int32_t k = grown_label(x, y); k >= 0) next.push_back({x, y, k});
        }
      }
    } else {
      if (grown.empty()) break;
      queued.assign(static_cast<std::size_t>(W) * H, 0);
      for (const Grown& g : grown)
        for (const auto& [x, y] : {std::pair{g.x - 1, g.y}, std::pair{g.x + 1, g.y},
                                   std::pair{g.x, g.y - 1}, std::pair{g.x, g.y + 1}}) {
          if (x < 1 || x > W - 2 || y < 1 || y > H - 2) continue;
          std::uint8_t& q = queued[static_cast<std::size_t>(y) * W + x];
          if (q) continue;
          q = 1;
          if (const std::int32_t k = grown_label(x, y); k >= 0) next.push_back({x, y, k});
        }
    }
    for (const Grown& g : next) labels[static_cast<std::size_t>(g.y) * W + g.x] = g.label;
    grown.swap(next);
  }
}

// --- Rocks: the appearance path -----------------------------------------------------------------
// Howard et al. 2001, Section 2.1: targets are what differs from the ground signature, bounded by
// edges. Stereo height finds rocks near the rig; beyond about 3.5 m a 5-15 cm rock is a few pixels
// tall, the matcher's block smooths it into the ground and its height is within the depth noise,
// and in the blind band at the left border there is no depth at all. Both rocks still differ from
// the ground in the left image: regions unlike the local ground signature become targets when
// their outline is an intensity edge (a rock's silhouette; ground-cover patches and shadows fade
// or cut across edges), they are compact, and, where there is depth, they stand at least a little
// above the local ground (confirmation only). Their range comes from the ground plane at their
// foot, so their metric size does not depend on their own disparity.
void TerrainAssessor::Impl::FindRocksByAppearance(detail::Intermediates* d,
                                                  TerrainAssessment* res) const {
  const detail::GroundPlane& plane = d->view_plane;
  if (!plane.ok) return;
  const TerrainAssessmentOptions::RockDetectionSettings& rs = options.rocks;
  // Only targets beyond rocks.appearance_reach: nearer, close-up grass and gravel texture is too
  // varied (its patches look unlike the ground and have outlines). Between that and 3.5 m stereo
  // height resolves rocks 5 cm tall only partly: their top is within a centimetre of the seed
  // height, so the stereo path misses the lower ones, while their outline is clean and their depth
  // confirms them (of the nine 5-9 cm rocks missed at 2.3-3.6 m on the six rock sets, three are
  // found this way and one false alarm is added; the path had started at 3.5 m outside the blind
  // band).
  const double row_reach = rs.row_reach * options.max_range;  // a far rock's top, above its foot
  const int W = res->width, H = res->height;
  const cv::Mat& silhouettes = d->silhouettes;
  const Eigen::Matrix3f& level_from_camera = d->level_from_camera;
  const Eigen::Vector3f normal = plane.normal.cast<float>();
  const float offset = static_cast<float>(plane.offset);
  auto foot_of = [&](float x, float y, Eigen::Vector3f* foot) {
    const Eigen::Vector3f ray = level_from_camera * Eigen::Vector3f((x - camera.cx) / camera.fx,
                                                                    (y - camera.cy) / camera.fy, 1);
    const float along = normal.dot(ray);
    if (along >= 0) return false;  // above the ground's horizon
    const float t = offset / along;
    if (!(t > 0)) return false;
    *foot = t * ray;
    return true;
  };
  cv::Mat candidate(H, W, CV_8U, cv::Scalar(0));
  for (int y = 0; y < H; ++y) {
    Eigen::Vector3f f;
    if (!foot_of(0.5f * W, y, &f) || std::hypot(f.x(), f.y()) > row_reach) continue;
    const std::uint8_t* u = d->unlike_ground.ptr<std::uint8_t>(y);
    std::uint8_t* c = candidate.ptr<std::uint8_t>(y);
    for (int x = 0; x < W; ++x)
      c[x] = u[x] && res->horizon[x] >= 0 && y >= res->horizon[x] + rs.below_horizon;
  }
  cv::morphologyEx(candidate, candidate, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));
  cv::Mat labels, stats, centroids;
  const int components =
      cv::connectedComponentsWithStats(candidate, labels, stats, centroids, 8, CV_32S);
  const int n =
      detail::SplitAtNecks(silhouettes, &labels, &stats, components, options.min_rock_pixels);
  struct Acc {
    int pixels = 0, on_rock = 0, in_band = 0, outline = 0, outline_on_edge = 0;
    std::vector<float> height;
  };
  std::vector<Acc> acc(n);
  for (int y = 0; y < H; ++y) {
    const int* l = labels.ptr<int>(y);
    const float* h = d->height_above.ptr<float>(y);
    for (int x = 0; x < W; ++x) {
      if (l[x] <= 0) continue;
      Acc& a = acc[l[x]];
      ++a.pixels;
      if (res->rock_labels[static_cast<std::size_t>(y) * W + x] >= 0) ++a.on_rock;
      if (x < rs.band_widths * d->blind[y]) ++a.in_band;
      if (std::isfinite(h[x])) a.height.push_back(h[x]);
      if (x == 0 || x == W - 1 || y == 0 || y == H - 1 || l[x - 1] != l[x] || l[x + 1] != l[x] ||
          labels.at<int>(y - 1, x) != l[x] || labels.at<int>(y + 1, x) != l[x]) {
        ++a.outline;
        if (silhouettes.at<std::uint8_t>(y, x)) ++a.outline_on_edge;
      }
    }
  }
  std::vector<int> rock_of(n, -1);
  for (int k = 1; k < n; ++k) {
    Acc& a = acc[k];
    const int left = stats.at<int>(k, cv::CC_STAT_LEFT), top = stats.at<int>(k, cv::CC_STAT_TOP);
    const int w = stats.at<int>(k, cv::CC_STAT_WIDTH), h = stats.at<int>(k, cv::CC_STAT_HEIGHT);
    if (a.pixels < options.min_rock_pixels || a.on_rock > rs.max_overlap * a.pixels) continue;
    // As for stereo targets: a blob under a third as tall as wide is a band of ground.
    if (3 * h < w || a.pixels < rs.min_fill * w * h) continue;
    if (a.outline_on_edge < rs.min_silhouette * a.outline) continue;
    Eigen::Vector3f foot;
    if (!foot_of(left + 0.5f * w, static_cast<float>(top + h - 1), &foot)) continue;
    const double range = std::hypot(foot.x(), foot.y());
    if (range < options.min_range || range > options.max_range) continue;
    // In and next to the blind band there is no depth to confirm the target: appearance alone
    // makes no rock (gravel and shadow patches there look as unlike the ground as rocks do).
    if (2 * a.in_band >= a.pixels) continue;
    if (range < rs.appearance_reach) continue;
    const double width = w * range / camera.fx;
    if (width > rs.max_width) continue;
    if (a.height.empty()) continue;
    const std::size_t at = static_cast<std::size_t>(rs.height_percentile * (a.height.size() - 1));
    std::nth_element(a.height.begin(), a.height.begin() + at, a.height.end());
    const double stereo_height = a.height[at];
    if (!(stereo_height >= rs.confirm_height)) continue;
    DetectedRock rock;
    rock.pixels = a.pixels;
    rock.bbox[0] = left;
    rock.bbox[1] = top;
    rock.bbox[2] = left + w - 1;
    rock.bbox[3] = top + h - 1;
    rock.distance = range;
    // Metric height for small vs large: the depth's (the 90th percentile above the local ground,
    // smoothed low at range, so such a rock is seldom called large).
    rock.height = stereo_height;
    rock.source = DetectedRock::Source::kAppearance;
    rock.width = width;
    rock.sector = static_cast<Sector>(std::min(2, static_cast<int>(3 * (left + 0.5 * w) / W)));
    rock_of[k] = static_cast<int>(res->rocks.size());
    res->rocks.push_back(rock);
    d->rock_xy.emplace_back(foot.x(), foot.y());
  }
  for (int y = 0; y < H; ++y) {
    const int* l = labels.ptr<int>(y);
    for (int x = 0; x < W; ++x) {
      std::int32_t& r = res->rock_labels[static_cast<std::size_t>(y) * W + x];
      if (l[x] > 0 && rock_of[l[x]] >= 0 && r < 0) r = rock_of[l[x]];
    }
  }
}

// --- Rocks: each rock's final mask, box and size class -------------------------------------------
void TerrainAssessor::Impl::FinishRocks(TerrainAssessment* res) const {
  const int W = res->width, H = res->height;
  std::vector<int> grown(res->rocks.size(), 0);
  for (std::int32_t k : res->rock_labels)
    if (k >= 0) ++grown[k];
  for (std::size_t k = 0; k < res->rocks.size(); ++k) res->rocks[k].pixels = grown[k];
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::int32_t k = res->rock_labels[static_cast<std::size_t>(y) * W + x];
      if (k < 0) continue;
      int* b = res->rocks[k].bbox;
      b[0] = std::min(b[0], x);
      b[1] = std::min(b[1], y);
      b[2] = std::max(b[2], x);
      b[3] = std::max(b[3], y);
    }
  for (DetectedRock& rock : res->rocks)
    rock.large = options.size_rule == RockSizeRule::kPixelCount
                     ? rock.pixels >= options.large_rock_pixels
                     : rock.height >= rover.HazardHeight();
}

// --- Per-sector ground points and area ----------------------------------------------------------
// Ground points: within range, below the horizon, not on a rock.
void TerrainAssessor::Impl::GatherSectorGround(const TerrainAssessment& res,
                                               detail::Intermediates* d) const {
  const TerrainAssessmentOptions::GroundSettings& g = options.ground;
  const int W = d->W, H = d->H, step = g.point_step;
  const float min_r = static_cast<float>(options.min_range),
              max_r = static_cast<float>(options.max_range);
  const double cell = g.area_cell;
  const int area_n = static_cast<int>(std::ceil(options.max_range / cell));
  std::array<std::vector<std::uint8_t>, kSectorCount + 1> area_cells;
  for (auto& c : area_cells) c.assign(static_cast<std::size_t>(area_n) * 2 * area_n, 0);
  for (int y = 0; y < H; y += step) {
    const cv::Vec3f* p = d->points.ptr<cv::Vec3f>(y);
    const float* range = d->range.ptr<float>(y);
    for (int x = 0; x < W; x += step) {
      if (!std::isfinite(p[x][0]) || res.horizon[x] < 0 || y < res.horizon[x]) continue;
      if (res.rock_labels[static_cast<std::size_t>(y) * W + x] >= 0) continue;
      // The blind band is not seen ground: the right camera did not see it.
      if (x < d->blind[y]) continue;
      const float r = range[x];
      if (r < min_r || r > max_r) continue;
      const int s = std::min(2, 3 * x / W);
      d->sector_points[s].emplace_back(p[x][0], p[x][1], p[x][2]);
      ++d->ground_points[s];
      ++d->ground_points[kSectorCount];
      const int ix = static_cast<int>(p[x][0] / cell);
      const int iy = static_cast<int>(std::floor(p[x][1] / cell)) + area_n;
      if (ix >= 0 && ix < area_n && iy >= 0 && iy < 2 * area_n) {
        const std::size_t i = static_cast<std::size_t>(ix) * 2 * area_n + iy;
        area_cells[s][i] = 1;
        area_cells[kSectorCount][i] = 1;
      }
    }
  }
  for (int k = 0; k <= kSectorCount; ++k)
    d->ground_area[k] =
        cell * cell * std::count(area_cells[k].begin(), area_cells[k].end(), std::uint8_t{1});
}

// --- Per-sector ground planes (PCL) -------------------------------------------------------------
void TerrainAssessor::Impl::FitSectorPlanes(detail::Intermediates* d) const {
  // The three fits are independent (each PCL object has its own seeded generator).
  cv::parallel_for_(cv::Range(0, kSectorCount), [&](const cv::Range& r) {
    for (int s = r.start; s < r.end; ++s) d->sector_planes[s] = FitPlane(d->sector_points[s]);
  });
}

// --- The fuzzy verdicts of the view and its sectors ----------------------------------------------
void TerrainAssessor::Impl::JudgeViews(const detail::Intermediates& d, TerrainAssessment* res) {
  std::vector<const DetectedRock*> all_rocks;
  for (const DetectedRock& r : res->rocks) all_rocks.push_back(&r);
  res->view = Judge(d.view_plane, d.ground_points[kSectorCount], d.ground_area[kSectorCount],
                    all_rocks, d.rock_xy);
  for (int s = 0; s < kSectorCount; ++s) {
    std::vector<const DetectedRock*> in_sector;
    std::vector<Eigen::Vector2d> xy;
    for (std::size_t i = 0; i < res->rocks.size(); ++i)
      if (static_cast<int>(res->rocks[i].sector) == s) {
        in_sector.push_back(&res->rocks[i]);
        xy.push_back(d.rock_xy[i]);
      }
    res->sectors[s] =
        Judge(d.sector_planes[s], d.ground_points[s], d.ground_area[s], in_sector, xy);
  }
}

// --- Debug pictures (the paper's Fig. 1) ---------------------------------------------------------
void TerrainAssessor::Impl::DrawDebugImages(const Image8& left, const detail::Intermediates& d,
                                            const TerrainAssessment& res,
                                            TerrainDebugImages* debug) const {
  const int W = d.W, H = d.H;
  cv::Mat overlay;
  if (remap || left.channels == 1) {
    cv::cvtColor(d.left_gray, overlay, cv::COLOR_GRAY2RGB);
    if (!remap && left.channels == 3) overlay = ViewOf(left).clone();
  } else {
    overlay = ViewOf(left).clone();
  }
  if (remap && left.channels == 3) {
    cv::remap(ViewOf(left), overlay, map_left[0], map_left[1], cv::INTER_LINEAR);
  }
  const cv::Scalar small_colour(40, 220, 40), large_colour(230, 40, 40);  // RGB
  cv::Mat tint = overlay.clone();
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int k = res.rock_labels[static_cast<std::size_t>(y) * W + x];
      if (k < 0) continue;
      const cv::Scalar& c = res.rocks[k].large ? large_colour : small_colour;
      tint.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<std::uint8_t>(c[0]), static_cast<std::uint8_t>(c[1]),
                    static_cast<std::uint8_t>(c[2]));
    }
  // The blind band (no stereo: not seen ground, no target from it alone) hatched in grey.
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < std::min(W, d.blind[y]); ++x)
      if ((x + y) % 8 < 2) tint.at<cv::Vec3b>(y, x) = cv::Vec3b(160, 160, 160);
  cv::addWeighted(overlay, 0.45, tint, 0.55, 0, overlay);
  // Stereo-found rocks in a box two pixels wide, appearance-found ones in a one-pixel box.
  for (const DetectedRock& r : res.rocks)
    cv::rectangle(overlay, cv::Point(r.bbox[0], r.bbox[1]), cv::Point(r.bbox[2], r.bbox[3]),
                  r.large ? large_colour : small_colour,
                  r.source == DetectedRock::Source::kStereo ? 2 : 1);
  std::vector<cv::Point> line;
  for (int x = 0; x < W; ++x) {
    if (res.horizon[x] >= 0) {
      line.emplace_back(x, res.horizon[x]);
    } else if (!line.empty()) {
      cv::polylines(overlay, line, false, cv::Scalar(255, 230, 0), 2);
      line.clear();
    }
  }
  if (!line.empty()) cv::polylines(overlay, line, false, cv::Scalar(255, 230, 0), 2);
  for (int s = 1; s < kSectorCount; ++s)
    cv::line(overlay, cv::Point(s * W / 3, 0), cv::Point(s * W / 3, H - 1),
             cv::Scalar(255, 255, 255), 1);
  // Each sector's verdict (or "unknown") at its top, on a dark band so it reads on any image.
  const double text_scale = std::max(0.4, H / 960.0);
  const int baseline_y = static_cast<int>(22 * text_scale / 0.6);
  static const char* const kNames[] = {"left", "front", "right"};
  for (int s = 0; s < kSectorCount; ++s) {
    const TerrainVerdict& v = res.sectors[s];
    char text[64];
    if (v.known)
      std::snprintf(text, sizeof text, "%s %.1f", kNames[s], v.traversability);
    else
      std::snprintf(text, sizeof text, "%s unknown", kNames[s]);
    const cv::Point at(s * W / 3 + 6, baseline_y);
    cv::putText(overlay, text, at, cv::FONT_HERSHEY_SIMPLEX, text_scale, cv::Scalar(0, 0, 0), 3,
                cv::LINE_AA);
    cv::putText(overlay, text, at, cv::FONT_HERSHEY_SIMPLEX, text_scale, cv::Scalar(255, 255, 255),
                1, cv::LINE_AA);
  }
  debug->overlay = ImageFrom(overlay);
  debug->disparity = FalseColour(d.disparity, static_cast<float>(matcher.num_disparities));
  debug->height = FalseColour(d.height_above, static_cast<float>(rover.HazardHeight()));
}

bool AssessRigs(const std::array<TerrainAssessor*, kSectorCount>& assessors,
                const std::array<const Image8*, 2 * kSectorCount>& images,
                TerrainAssessment* result, std::string* error,
                const std::array<TerrainDebugImages*, kSectorCount>& debug) {
  static const char* const kRig[] = {"left", "front", "right"};
  std::array<TerrainAssessment, kSectorCount> per_rig;
  for (int s = 0; s < kSectorCount; ++s) {
    if (!assessors[s] || !images[2 * s] || !images[2 * s + 1]) {
      if (error) *error = std::string(kRig[s]) + " rig: no assessor or image";
      return false;
    }
    std::string why;
    if (!assessors[s]->Assess(*images[2 * s], *images[2 * s + 1], &per_rig[s], debug[s], &why)) {
      if (error) *error = std::string(kRig[s]) + " rig: " + why;
      return false;
    }
  }
  TerrainAssessment& out = *result;
  out = per_rig[1];
  for (DetectedRock& r : out.rocks) r.sector = Sector::kFront;
  for (int s : {0, 2}) {
    for (DetectedRock r : per_rig[s].rocks) {
      r.sector = static_cast<Sector>(s);
      out.rocks.push_back(r);
    }
  }
  for (int s = 0; s < kSectorCount; ++s) {
    out.sectors[s] = per_rig[s].view;
    if (s != 1) {
      out.ms_disparity += per_rig[s].ms_disparity;
      out.ms_rocks += per_rig[s].ms_rocks;
      out.ms_plane += per_rig[s].ms_plane;
      out.ms_fuzzy += per_rig[s].ms_fuzzy;
    }
  }
  return true;
}

}  // namespace terrafis::terrain
