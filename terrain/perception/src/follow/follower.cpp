// The replay phase of Chen & Birchfield (2009): the funnel-lane vote of every tracked feature
// against the milestone image (section 2.2), blended with the heading the segment's odometry fit
// asks for (eq. 1, η = 0.5), after removing image roll by RANSAC over random feature pairs
// (section 5); the next milestone is taken when δ(t) and δ⁻(t) of eq. 4, median-filtered, both
// drop by more than τ in one step. Correspondence at a segment start and after a detour is by
// normalised cross-correlation of the taught patches, which ignores affine brightness changes.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <random>

#include "follow_internal.h"
#include "terrafis/terrain/path_follower.h"

namespace terrafis::terrain {

bool FollowerOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(gamma > 0)) return fail("gamma must be positive");
  if (!(eta >= 0 && eta <= 1)) return fail("eta must be in [0, 1]");
  if (!(turn_gain > 0) || !(max_turn_rate > 0))
    return fail("turn_gain and max_turn_rate must be positive");
  if (!(heading_lookahead >= 0) || !(heading_lookahead_time >= 0) || !(speed >= 0))
    return fail("heading_lookahead, heading_lookahead_time and speed must not be negative");
  if (!(distance_sigma_fraction > 0)) return fail("distance_sigma_fraction must be positive");
  if (!(tau > 0)) return fail("tau must be positive");
  if (filter_window < 1 || filter_window > 99) return fail("filter_window must be in [1, 99]");
  if (!(heading_sigma_floor > 0)) return fail("heading_sigma_floor must be positive");
  if (!(min_switch_fraction >= 0 && min_switch_fraction <= 1))
    return fail("min_switch_fraction must be in [0, 1]");
  if (!(max_overrun_fraction > 0) || max_overrun_frames < 0)
    return fail("max_overrun_fraction must be positive, max_overrun_frames not negative");
  if (ransac_pairs < 1 || !(ransac_inlier_angle > 0) || !(ransac_inlier_px > 0))
    return fail("ransac_pairs, ransac_inlier_angle and ransac_inlier_px must be positive");
  if (search_x < 1 || search_y < 1) return fail("search_x and search_y must be at least 1");
  if (!(min_match_score > -1 && min_match_score < 1))
    return fail("min_match_score must be in (-1, 1)");
  if (!(min_match_margin >= 0 && min_match_margin < 1))
    return fail("min_match_margin must be in [0, 1)");
  if (!(parallax_weight >= 0)) return fail("parallax_weight must not be negative");
  if (lk_window < 3 || lk_window % 2 == 0 || lk_levels < 0 || lk_levels > 8)
    return fail("lk_window must be odd and >= 3, lk_levels in [0, 8]");
  if (!(max_forward_backward_error > 0)) return fail("max_forward_backward_error must be positive");
  return true;
}

namespace detail {

double FunnelHeading(double u_current, double u_destination, double gamma) {
  const double f = (u_current - u_destination) / std::numbers::sqrt2;
  if (u_current > 0 && u_current > u_destination) return gamma * std::min(u_current, f);
  if (u_current < 0 && u_current < u_destination) return gamma * std::max(u_current, f);
  return 0;
}

double EstimateRoll(const std::vector<std::array<double, 2>>& current,
                    const std::vector<std::array<double, 2>>& reference, int pairs,
                    double inlier_angle, std::uint64_t seed) {
  const int n = static_cast<int>(std::min(current.size(), reference.size()));
  if (n < 2) return 0;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<double> hypotheses;
  hypotheses.reserve(pairs);
  // Short baselines give noisy angles; skip pairs closer than this in either image.
  constexpr double kMinSeparation = 20;
  for (int k = 0, tries = 0; k < pairs && tries < 4 * pairs; ++tries) {
    const int i = pick(rng), j = pick(rng);
    if (i == j) continue;
    const double cx = current[j][0] - current[i][0], cy = current[j][1] - current[i][1];
    const double rx = reference[j][0] - reference[i][0], ry = reference[j][1] - reference[i][1];
    if (std::hypot(cx, cy) < kMinSeparation || std::hypot(rx, ry) < kMinSeparation) continue;
    hypotheses.push_back(WrapAngle(std::atan2(cy, cx) - std::atan2(ry, rx)));
    ++k;
  }
  if (hypotheses.empty()) return 0;
  std::size_t best_count = 0;
  double best = 0;
  for (double h : hypotheses) {
    double sum = 0;
    std::size_t count = 0;
    for (double g : hypotheses) {
      if (std::abs(WrapAngle(g - h)) < inlier_angle) {
        sum += g;
        ++count;
      }
    }
    if (count > best_count) {
      best_count = count;
      best = sum / count;  // refined on the consensus set
    }
  }
  // Without a clear consensus the pairs disagree (mismatches, parallax): assume no roll.
  if (3 * best_count < hypotheses.size()) return 0;
  return best;
}

double EstimateRollFromRows(const std::vector<std::array<double, 2>>& current,
                            const std::vector<std::array<double, 2>>& reference, double centre_x,
                            int pairs, double inlier_px, std::uint64_t seed) {
  const int n = static_cast<int>(std::min(current.size(), reference.size()));
  if (n < 2) return 0;
  // Roll about the image centre moves a feature down by sin(roll) × its x from the centre; pitch
  // and a bump move every feature alike. So dv = c + sin(roll)·x, a line fitted to the features.
  std::vector<double> x(n), dv(n);
  for (int k = 0; k < n; ++k) {
    x[k] = reference[k][0] - centre_x;
    dv[k] = current[k][1] - reference[k][1];
  }
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  // Features closer than this across the image give a noisy slope.
  constexpr double kMinSeparation = 40;
  int best_count = 0;
  std::vector<char> best_inliers, inliers(n);
  for (int k = 0, tries = 0; k < pairs && tries < 4 * pairs; ++tries) {
    const int i = pick(rng), j = pick(rng);
    if (std::abs(x[j] - x[i]) < kMinSeparation) continue;
    ++k;
    const double slope = (dv[j] - dv[i]) / (x[j] - x[i]);
    const double offset = dv[i] - slope * x[i];
    int count = 0;
    for (int q = 0; q < n; ++q) {
      inliers[q] = std::abs(dv[q] - offset - slope * x[q]) < inlier_px;
      count += inliers[q];
    }
    if (count > best_count) {
      best_count = count;
      best_inliers = inliers;
    }
  }
  // Without a third of the features on one line they disagree (mismatches): assume no roll.
  if (best_count < 4 || 3 * best_count < n) return 0;
  // Refined by least squares on the consensus set.
  double m = 0, mean_x = 0, mean_dv = 0;
  for (int q = 0; q < n; ++q) {
    if (!best_inliers[q]) continue;
    m += 1;
    mean_x += x[q];
    mean_dv += dv[q];
  }
  mean_x /= m;
  mean_dv /= m;
  double sxy = 0, sxx = 0;
  for (int q = 0; q < n; ++q) {
    if (!best_inliers[q]) continue;
    sxy += (x[q] - mean_x) * (dv[q] - mean_dv);
    sxx += (x[q] - mean_x) * (x[q] - mean_x);
  }
  if (!(sxx > 0)) return 0;
  return std::asin(std::clamp(sxy / sxx, -1.0, 1.0));
}

}  // namespace detail

namespace {

struct Active {
  int index = 0;  // into the segment's taught features
  double x = 0, y = 0;
};

// Running median: the non-linear low-pass filter applied to δ and δ⁻ (rejects single-frame spikes
// from lost or mismatched features without delaying a real drop by more than half the window).
class MedianFilter {
 public:
  explicit MedianFilter(int window) : window_(window) {}
  double Push(double v) {
    values_.push_back(v);
    if (static_cast<int>(values_.size()) > window_) values_.erase(values_.begin());
    std::vector<double> sorted = values_;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    return sorted[sorted.size() / 2];
  }
  void Clear() { values_.clear(); }

 private:
  int window_;
  std::vector<double> values_;
};

}  // namespace

// Roll is only estimated from enough features, and never beyond what bumps cause.
constexpr std::size_t kMinRollFeatures = 8;
constexpr double kMaxRoll = 0.2;  // rad (11°)

struct PathFollower::Impl {
  TaughtPath path;
  FollowerOptions o;
  int segment = 0;
  bool finished = false;
  bool need_start = true;
  std::vector<Active> active;
  cv::Mat previous;
  Pose last_odometry;
  double distance = 0, heading = 0;
  double last_step = 0;  // distance driven between the last two frames (m)
  double sigma_f = -1;
  MedianFilter filter, filter_previous;
  double last_delta = -1, last_delta_previous = -1;
  std::uint64_t frame = 0;
  double mean_speed = 0;
  // Per segment and feature: the weight of its funnel vote (FollowerOptions::parallax_weight).
  std::vector<std::vector<double>> weights;
  // statistics
  int switches = 0, forced = 0, steps = 0, final_by_length = 0;
  double feature_sum = 0, roll_sum = 0;

  Impl(const TaughtPath& p, const FollowerOptions& options)
      : path(p), o(options), filter(options.filter_window), filter_previous(options.filter_window) {
    double length = 0, time = 0;
    for (const auto& s : path.segments) {
      length += s.length;
      if (s.speed > 0) time += s.length / s.speed;
    }
    mean_speed = time > 0 ? length / time : 0.3;
    finished = path.segments.empty();
    for (const auto& seg : path.segments) weights.push_back(VoteWeights(seg, o.parallax_weight));
  }

  // A feature's image motion over the taught segment, less the segment's median motion (a turn
  // moves every feature alike), per metre driven: the parallax of a near feature. A lateral offset
  // moves a feature in the image in proportion to its inverse depth, the same factor, so near
  // features are the ones that tell where the robot is across the path; distant ones mostly tell
  // its heading and pull it parallel to the path.
  static std::vector<double> VoteWeights(const TaughtSegment& seg, double k) {
    const std::size_t n = seg.features.size();
    std::vector<double> w(n, 1.0);
    if (k <= 0 || n == 0 || !(seg.length > 0)) return w;
    std::vector<double> dx, dy;
    for (const auto& f : seg.features) {
      dx.push_back(f.milestone_x - f.first_x);
      dy.push_back(f.milestone_y - f.first_y);
    }
    auto median = [](std::vector<double> v) {
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      return v[v.size() / 2];
    };
    const double mx = median(dx), my = median(dy);
    for (std::size_t i = 0; i < n; ++i)
      w[i] = 1 + k * std::hypot(dx[i] - mx, dy[i] - my) / seg.length;
    return w;
  }

  void StartSegment(const cv::Mat& gray, const Pose& odometry) {
    active.clear();
    const auto& seg = path.segments[segment];
    for (int i = 0; i < static_cast<int>(seg.features.size()); ++i) {
      const auto& f = seg.features[i];
      const auto m =
          detail::MatchPatch(gray, f.first_patch, path.patch_size, f.first_x, f.first_y, o.search_x,
                             o.search_y, o.min_match_score, o.min_match_margin);
      if (m.found) active.push_back({i, m.x, m.y});
    }
    last_odometry = odometry;
    distance = heading = 0;
    sigma_f = -1;
    filter.Clear();
    filter_previous.Clear();
    last_delta = last_delta_previous = -1;
    need_start = false;
  }

  void Track(const cv::Mat& gray) {
    if (active.empty() || previous.empty()) return;
    std::vector<cv::Point2f> a, b, back;
    for (const auto& f : active) a.emplace_back(static_cast<float>(f.x), static_cast<float>(f.y));
    std::vector<uchar> status, status_back;
    std::vector<float> err;
    const cv::Size window(o.lk_window, o.lk_window);
    cv::calcOpticalFlowPyrLK(previous, gray, a, b, status, err, window, o.lk_levels);
    cv::calcOpticalFlowPyrLK(gray, previous, b, back, status_back, err, window, o.lk_levels);
    std::vector<Active> kept;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (!status[i] || !status_back[i]) continue;
      if (std::hypot(back[i].x - a[i].x, back[i].y - a[i].y) > o.max_forward_backward_error)
        continue;
      if (b[i].x < 0 || b[i].y < 0 || b[i].x > gray.cols - 1 || b[i].y > gray.rows - 1) continue;
      kept.push_back({active[i].index, b[i].x, b[i].y});
    }
    active = std::move(kept);
  }

  // The taught heading (relative to the current segment's start) at a distance into the current
  // segment; past its end, the following segments' heading changes and fits are chained on.
  double TaughtHeadingAhead(double position) const {
    const int n = static_cast<int>(path.segments.size());
    double target = 0;
    int j = segment;
    while (j < n && position > path.segments[j].length) {
      target += path.segments[j].heading_change;
      position -= path.segments[j].length;
      ++j;
    }
    if (j >= n) return target;
    const auto& s = path.segments[j];
    return target + s.HeadingAt(position) - (j == segment ? 0 : s.HeadingAt(0));
  }

  double Delta(double eps_f, double eps_d, double eps_h, double sigma_d, double sigma_h) const {
    const double sf = std::max(sigma_f, 1.0);
    return std::exp(-eps_f * eps_f / (2 * sf * sf)) *
           std::exp(-eps_d * eps_d / (2 * sigma_d * sigma_d)) *
           std::exp(-eps_h * eps_h / (2 * sigma_h * sigma_h));
  }

  FollowStep Step(const cv::Mat& gray, const Pose& odometry) {
    FollowStep out;
    ++frame;
    if (finished) {
      out.finished = true;
      out.segment = static_cast<int>(path.segments.size());
      return out;
    }
    if (need_start) {
      StartSegment(gray, odometry);
    } else {
      last_step = std::hypot(odometry.x - last_odometry.x, odometry.y - last_odometry.y);
      distance += last_step;
      heading += detail::WrapAngle(odometry.yaw - last_odometry.yaw);
      last_odometry = odometry;
      Track(gray);
    }
    previous = gray;
    const auto& seg = path.segments[segment];
    const double cx = (path.image_width - 1) / 2.0, cy = (path.image_height - 1) / 2.0;
    const double s = seg.length > 0 ? std::clamp(distance / seg.length, 0.0, 1.0) : 1.0;

    // Roll: the current coordinates against where the taught images put them at this point of the
    // segment (first → milestone, interpolated by the distance travelled).
    double roll = 0;
    if (o.roll_compensation && active.size() >= kMinRollFeatures) {
      std::vector<std::array<double, 2>> cur, ref;
      for (const auto& a : active) {
        const auto& f = seg.features[a.index];
        cur.push_back({a.x, a.y});
        ref.push_back(
            {(1 - s) * f.first_x + s * f.milestone_x, (1 - s) * f.first_y + s * f.milestone_y});
      }
      roll = o.roll_from_rows
                 ? detail::EstimateRollFromRows(cur, ref, cx, o.ransac_pairs, o.ransac_inlier_px,
                                                frame)
                 : detail::EstimateRoll(cur, ref, o.ransac_pairs, o.ransac_inlier_angle, frame);
      // A larger estimate comes from a consensus of mismatches, not from the terrain.
      if (std::abs(roll) > kMaxRoll) roll = 0;
    }
    const double c = std::cos(-roll), sn = std::sin(-roll);
    double vote = 0, weight_sum = 0, err_milestone = 0, err_before = 0;
    const auto& w = weights[segment];
    for (const auto& a : active) {
      const auto& f = seg.features[a.index];
      // Undo the roll about the image centre; only x is used from here on.
      const double u = c * (a.x - cx) - sn * (a.y - cy);
      const double u_d = f.milestone_x - cx, u_b = f.before_x - cx;
      vote += w[a.index] * detail::FunnelHeading(u, u_d, o.gamma);
      weight_sum += w[a.index];
      err_milestone += (u - u_d) * (u - u_d);
      err_before += (u - u_b) * (u - u_b);
    }
    const int n = static_cast<int>(active.size());
    const double theta_visual = n > 0 ? vote / weight_sum : 0;
    // θ_o: turn towards the taught relative heading a little ahead (> 0 = right, as θ_d).
    const double speed = o.speed > 0 ? o.speed : (seg.speed > 0.02 ? seg.speed : mean_speed);
    const double ahead = std::max(o.heading_lookahead, speed * o.heading_lookahead_time);
    const double theta_odometry = heading - TaughtHeadingAhead(distance + ahead);
    const double theta =
        n > 0 ? o.eta * theta_visual + (1 - o.eta) * theta_odometry : theta_odometry;
    out.command.turn_rate = std::clamp(-o.turn_gain * theta, -o.max_turn_rate, o.max_turn_rate);
    out.command.speed = speed;

    // Eq. 4 against the milestone (δ) and against the teaching image just before it (δ⁻). The
    // paper's rationale is that both rise towards the end of the segment and fall after it; δ⁻
    // against this segment's first image would only fall. σ_f is the milestone MSE at the start
    // of the segment, σ_d a fraction of the taught length (see FollowerOptions).
    const double mse_milestone = n > 0 ? err_milestone / n : 0;
    const double mse_before = n > 0 ? err_before / n : 0;
    if (sigma_f < 0) sigma_f = n > 0 ? mse_milestone : 1;
    const double sigma_d = std::max(o.distance_sigma_fraction * seg.length, 0.05);
    const double sigma_h = std::max(o.heading_sigma_floor, seg.max_heading_variation);
    const double delta = filter.Push(Delta(n > 0 ? mse_milestone : 0, distance - seg.length,
                                           heading - seg.heading_change, sigma_d, sigma_h));
    const double delta_previous =
        filter_previous.Push(Delta(mse_before, distance - seg.before_distance,
                                   heading - seg.before_heading, sigma_d, sigma_h));
    const bool dropped = last_delta >= 0 && last_delta - delta > o.tau &&
                         last_delta_previous - delta_previous > o.tau;
    last_delta = delta;
    last_delta_previous = delta_previous;

    out.segment = segment;
    out.features = n;
    out.theta_visual = theta_visual;
    out.theta_odometry = theta_odometry;
    out.theta_desired = theta;
    out.roll = roll;
    out.delta = delta;
    out.delta_previous = delta_previous;
    out.distance = distance;
    ++steps;
    feature_sum += n;
    roll_sum += std::abs(roll);

    const bool overrun = distance > seg.length + std::max(o.max_overrun_fraction * seg.length,
                                                          o.max_overrun_frames * last_step);
    // The final milestone has no next segment to absorb a late transition, and eq. 4 can only
    // see the end once δ has fallen for a frame or two, i.e. after it has been passed. So the
    // replay also stops at the frame nearest to the taught length by odometry: when the next
    // frame would overshoot it by more than this one falls short.
    const bool last = segment + 1 == static_cast<int>(path.segments.size());
    const bool at_end = last && o.stop_at_final_length && distance + 0.5 * last_step >= seg.length;
    const bool by_eq4 = dropped && distance >= o.min_switch_fraction * seg.length;
    if (by_eq4 || overrun || at_end) {
      out.switched = true;
      out.forced = !by_eq4 && !at_end;
      ++switches;
      forced += out.forced;
      final_by_length += at_end && !by_eq4;
      ++segment;
      if (segment >= static_cast<int>(path.segments.size())) {
        finished = true;
        out.finished = true;
        out.command = {};
      } else {
        // Odometry is kept local to the segment; what was driven past the taught length carries
        // over into the next one.
        const double carried = std::max(0.0, distance - seg.length);
        StartSegment(gray, odometry);
        distance = carried;
      }
    }
    return out;
  }

  int Relocalize(const cv::Mat& gray) {
    int best = -1;
    double best_mse = 0;
    constexpr int kProbe = 15;  // features probed per segment (spread over its list)
    for (int k = 0; k < static_cast<int>(path.segments.size()); ++k) {
      const auto& seg = path.segments[k];
      const int total = static_cast<int>(seg.features.size());
      if (total == 0) continue;
      const int step = std::max(1, total / kProbe);
      int probed = 0, matched = 0;
      double sum = 0;
      for (int i = 0; i < total; i += step) {
        const auto& f = seg.features[i];
        ++probed;
        const auto m = detail::MatchPatch(gray, f.milestone_patch, path.patch_size, f.milestone_x,
                                          f.milestone_y, o.search_x, o.search_y, o.min_match_score,
                                          o.min_match_margin);
        if (!m.found) continue;
        ++matched;
        sum += (m.x - f.milestone_x) * (m.x - f.milestone_x);
      }
      if (matched < std::max(4, probed / 3)) continue;
      const double mse = sum / matched;
      if (best < 0 || mse < best_mse) {
        best = k;
        best_mse = mse;
      }
    }
    if (best >= 0) {
      segment = best;
      finished = false;
      need_start = true;
    }
    return best;
  }
};

PathFollower::PathFollower(const TaughtPath& path, const FollowerOptions& options)
    : impl_(std::make_unique<Impl>(path, options)) {}
PathFollower::~PathFollower() = default;
PathFollower::PathFollower(PathFollower&&) noexcept = default;
PathFollower& PathFollower::operator=(PathFollower&&) noexcept = default;

FollowStep PathFollower::Update(const Image8& frame, const Pose& odometry) {
  return impl_->Step(detail::ToGray(frame), odometry);
}

int PathFollower::Relocalize(const Image8& frame) {
  return impl_->Relocalize(detail::ToGray(frame));
}

void PathFollower::ResumeAt(int segment) {
  auto& m = *impl_;
  if (segment < 0 || segment >= static_cast<int>(m.path.segments.size())) return;
  m.segment = segment;
  m.finished = false;
  m.need_start = true;
}

int PathFollower::segment() const { return impl_->segment; }
bool PathFollower::finished() const { return impl_->finished; }

std::map<std::string, double> PathFollower::Statistics() const {
  const auto& m = *impl_;
  return {{"milestone_transitions", m.switches - m.forced - m.final_by_length},
          {"final_stop_by_length", m.final_by_length},
          {"forced_transitions", m.forced},
          {"mean_features", m.steps ? m.feature_sum / m.steps : 0},
          {"mean_abs_roll_deg", m.steps ? m.roll_sum / m.steps * 180 / std::numbers::pi : 0},
          {"segments", static_cast<double>(m.path.segments.size())}};
}

}  // namespace terrafis::terrain
