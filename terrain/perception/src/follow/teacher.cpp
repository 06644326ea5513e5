// The teaching phase of Chen & Birchfield (2009), section 5: features detected in a segment's
// first image are tracked with the shared KLT tracker; a new segment starts when fewer than half
// of them survive. Each survivor keeps its coordinates and patch in the first and the milestone
// (last) image; each segment keeps its odometry length, heading change and a cubic fit of its
// heading against distance.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include "follow_internal.h"
#include "terrafis/terrain/path_follower.h"

namespace terrafis::terrain {

FeatureTrackerOptions TeachOptions::DefaultTracker() {
  FeatureTrackerOptions t;
  t.max_features = 60;  // "a maximum of 60 features were detected and tracked" (section 6)
  t.min_distance = 20;  // px at 320×240: spreads the features over the whole view
  t.max_forward_backward_error = 2.0;
  t.window = 15;
  t.redetect_below = 0;  // a segment's features are only detected at its start
  t.normalize_brightness = true;
  return t;
}

bool TeachOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!tracker.IsValid(why)) return false;
  if (tracker.redetect_below != 0)
    return fail("tracker.redetect_below must be 0: a segment keeps the features of its start");
  if (!(survive_fraction > 0 && survive_fraction < 1))
    return fail("survive_fraction must be in (0, 1)");
  if (min_segment_features < 1) return fail("min_segment_features must be at least 1");
  if (patch_size < 3 || patch_size > 63 || patch_size % 2 == 0)
    return fail("patch_size must be odd, in [3, 63]");
  return true;
}

namespace {

struct OpenFeature {
  double x = 0, y = 0;
  std::vector<std::uint8_t> patch;
};

// Least-squares cubic h(s) through the samples (s ∈ [0, 1]); fewer samples get a lower degree.
std::array<double, 4> FitHeading(const std::vector<std::pair<double, double>>& samples) {
  std::array<double, 4> c{0, 0, 0, 0};
  const int n = static_cast<int>(samples.size());
  if (n == 0) return c;
  const int degree = std::min(3, n - 1);
  Eigen::MatrixXd A(n, degree + 1);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    double p = 1;
    for (int k = 0; k <= degree; ++k, p *= samples[i].first) A(i, k) = p;
    b(i) = samples[i].second;
  }
  const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
  for (int k = 0; k <= degree; ++k) c[k] = x(k);
  return c;
}

}  // namespace

struct PathTeacher::Impl {
  TeachOptions options;
  FeatureTracker tracker;
  TaughtPath path;
  bool open = false;
  std::unordered_map<std::uint64_t, OpenFeature> features;  // by track id, from the first image
  std::size_t initial_count = 0;
  Pose start_odometry, last_odometry;
  double start_time = 0, last_time = 0, distance = 0, heading = 0;
  std::vector<std::pair<double, double>> samples;  // (distance, relative yaw)
  // The previous frame: x of every track, distance and relative yaw (the image before the
  // milestone when this frame closes the segment).
  struct Snapshot {
    std::unordered_map<std::uint64_t, double> x;
    double distance = 0, heading = 0;
  };
  Snapshot previous, latest;  // the frame before the last one added, and the last one
  cv::Mat gray;               // current frame
  int frames = 0;

  explicit Impl(const TeachOptions& o) : options(o), tracker(o.tracker) {
    path.patch_size = o.patch_size;
  }

  void Open(double time, const Pose& odometry) {
    tracker.Redetect();
    features.clear();
    for (const auto& t : tracker.tracks())
      features[t.id] = {t.x, t.y, detail::ExtractPatch(gray, t.x, t.y, options.patch_size)};
    initial_count = features.size();
    start_odometry = last_odometry = odometry;
    start_time = last_time = time;
    distance = heading = 0;
    samples.assign(1, {0.0, 0.0});
    open = true;
  }

  void Close(const Snapshot& before) {
    TaughtSegment s;
    s.length = distance;
    s.heading_change = heading;
    double lo = 0, hi = 0;
    std::vector<std::pair<double, double>> normalised;
    for (const auto& [d, h] : samples) {
      lo = std::min(lo, h);
      hi = std::max(hi, h);
      normalised.emplace_back(distance > 0 ? d / distance : 0.0, h);
    }
    s.max_heading_variation = hi - lo;
    s.speed = last_time > start_time ? distance / (last_time - start_time) : 0;
    s.heading_poly = FitHeading(normalised);
    s.before_distance = before.distance;
    s.before_heading = before.heading;
    for (const auto& t : tracker.tracks()) {
      const auto it = features.find(t.id);
      if (it == features.end()) continue;
      TaughtFeature f;
      f.first_x = it->second.x;
      f.first_y = it->second.y;
      f.milestone_x = t.x;
      f.milestone_y = t.y;
      const auto b = before.x.find(t.id);
      f.before_x = b != before.x.end() ? b->second : t.x;
      f.first_patch = it->second.patch;
      f.milestone_patch = detail::ExtractPatch(gray, t.x, t.y, options.patch_size);
      s.features.push_back(std::move(f));
    }
    path.segments.push_back(std::move(s));
    open = false;
  }

  void Remember() {
    previous = std::move(latest);
    latest = Snapshot();
    for (const auto& t : tracker.tracks()) latest.x[t.id] = t.x;
    latest.distance = distance;
    latest.heading = heading;
  }

  std::size_t Survivors() const {
    std::size_t n = 0;
    for (const auto& t : tracker.tracks()) n += features.count(t.id);
    return n;
  }
};

PathTeacher::PathTeacher(const TeachOptions& options) : impl_(std::make_unique<Impl>(options)) {}
PathTeacher::~PathTeacher() = default;
PathTeacher::PathTeacher(PathTeacher&&) noexcept = default;
PathTeacher& PathTeacher::operator=(PathTeacher&&) noexcept = default;

bool PathTeacher::AddFrame(const Image8& frame, const Pose& odometry, double time,
                           std::string* error) {
  auto& m = *impl_;
  if (frame.Empty() || frame.width <= 0 || frame.height <= 0) {
    if (error) *error = "empty frame";
    return false;
  }
  if (m.frames > 0 && (frame.width != m.path.image_width || frame.height != m.path.image_height)) {
    if (error)
      *error = "frame " + std::to_string(m.frames) + " is " + std::to_string(frame.width) + "x" +
               std::to_string(frame.height) + ", the first was " +
               std::to_string(m.path.image_width) + "x" + std::to_string(m.path.image_height);
    return false;
  }
  m.path.image_width = frame.width;
  m.path.image_height = frame.height;
  m.gray = detail::ToGray(frame);
  m.tracker.Update(frame);
  ++m.frames;
  if (!m.open) {
    m.Open(time, odometry);
    m.Remember();
    return true;
  }
  m.distance += std::hypot(odometry.x - m.last_odometry.x, odometry.y - m.last_odometry.y);
  m.heading += detail::WrapAngle(odometry.yaw - m.last_odometry.yaw);
  m.last_odometry = odometry;
  m.last_time = time;
  m.samples.emplace_back(m.distance, m.heading);
  const std::size_t alive = m.Survivors();
  if (static_cast<double>(alive) < m.options.survive_fraction * m.initial_count ||
      static_cast<int>(alive) < m.options.min_segment_features) {
    m.Close(m.latest);       // not yet updated: the frame before this one
    m.Open(time, odometry);  // the milestone image is also the next segment's first image
  }
  m.Remember();
  return true;
}

TaughtPath PathTeacher::Finish() {
  auto& m = *impl_;
  if (m.open && m.samples.size() > 1) m.Close(m.previous);  // the last frame is the milestone
  m.open = false;
  return m.path;
}

int PathTeacher::segments_so_far() const { return static_cast<int>(impl_->path.segments.size()); }

}  // namespace terrafis::terrain
