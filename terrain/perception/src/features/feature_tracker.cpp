// Shi–Tomasi corners tracked by pyramidal Lucas–Kanade with a forward–backward check: the shared
// tracker of the motion-scoring (Ravari et al. 2009) and teach-and-replay (Chen & Birchfield 2009)
// navigators.
#include "terrafis/terrain/feature_tracker.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace terrafis::terrain {

bool FeatureTrackerOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* message) {
    if (why) *why = message;
    return false;
  };
  if (max_features < 1) return fail("max_features must be >= 1");
  if (!(min_distance >= 0)) return fail("min_distance must be >= 0");
  if (!(quality_level > 0 && quality_level < 1)) return fail("quality_level must be in (0, 1)");
  if (block_size < 3) return fail("block_size must be >= 3");
  if (window < 3 || window % 2 == 0) return fail("window must be odd and >= 3");
  if (pyramid_levels < 0 || pyramid_levels > 8) return fail("pyramid_levels must be in [0, 8]");
  if (!(max_forward_backward_error > 0)) return fail("max_forward_backward_error must be > 0");
  if (redetect_below < 0 || redetect_below > max_features)
    return fail("redetect_below must be in [0, max_features]");
  return true;
}

struct FeatureTracker::Impl {
  FeatureTrackerOptions options;
  cv::Mat previous;  // 8-bit gray (brightness-normalised when asked)
  std::vector<cv::Mat> previous_pyramid;
  std::vector<Track> tracks;
  std::uint64_t next_id = 1;
  int frame = 0;  // frames fed
  bool redetected = false;
  bool want_redetect = false;

  cv::Mat Gray(const Image8& image) const {
    const cv::Mat wrapped(image.height, image.width, image.channels == 3 ? CV_8UC3 : CV_8UC1,
                          const_cast<std::uint8_t*>(image.pixels.data()));
    cv::Mat gray;
    if (image.channels == 3) {
      cv::cvtColor(wrapped, gray, cv::COLOR_RGB2GRAY);
    } else {
      gray = wrapped.clone();
    }
    if (options.normalize_brightness) {
      // Local zero mean and unit variance over a window larger than LK's: a brightness change
      // that is affine within the window (α·J + β, with α and β varying slowly over the picture:
      // the sun dimming on lit ground while the sky stays, haze) leaves the result unchanged.
      // The floor on the deviation keeps flat regions (sky) from amplifying noise.
      const int side = 2 * options.window + 1;
      cv::Mat f, mean, mean_sq;
      gray.convertTo(f, CV_32F);
      cv::boxFilter(f, mean, CV_32F, cv::Size(side, side));
      cv::boxFilter(f.mul(f), mean_sq, CV_32F, cv::Size(side, side));
      cv::Mat deviation = mean_sq - mean.mul(mean);
      deviation = cv::max(deviation, 0.0f) + 1.0f;
      cv::sqrt(deviation, deviation);
      cv::Mat normalized = (f - mean) / deviation;
      normalized.convertTo(gray, CV_8U, 32.0, 128.0);
    }
    return gray;
  }

  // Adds corners away from the live tracks until `max_features` are tracked.
  void Detect(const cv::Mat& gray, int frame_of_gray) {
    const int wanted = options.max_features - static_cast<int>(tracks.size());
    if (wanted <= 0) return;
    cv::Mat mask(gray.size(), CV_8UC1, cv::Scalar(255));
    for (const Track& t : tracks) {
      cv::circle(mask, cv::Point(cvRound(t.x), cvRound(t.y)),
                 static_cast<int>(options.min_distance), cv::Scalar(0), cv::FILLED);
    }
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(gray, corners, wanted, options.quality_level, options.min_distance,
                            mask, options.block_size);
    for (const cv::Point2f& c : corners) {
      terrafis::terrain::Track t;
      t.id = next_id++;
      t.x = t.prev_x = t.first_x = c.x;
      t.y = t.prev_y = t.first_y = c.y;
      t.first_frame = frame_of_gray;
      t.age = 0;
      tracks.push_back(t);
    }
    redetected = true;
  }

  void Follow(const cv::Mat& gray, const std::vector<cv::Mat>& pyramid) {
    if (tracks.empty() || previous.empty()) return;
    const cv::Size window(options.window, options.window);
    std::vector<cv::Point2f> from, to, back;
    from.reserve(tracks.size());
    for (const auto& t : tracks)
      from.emplace_back(static_cast<float>(t.x), static_cast<float>(t.y));
    std::vector<unsigned char> ok_forward, ok_backward;
    std::vector<float> err;
    const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
    cv::calcOpticalFlowPyrLK(previous_pyramid, pyramid, from, to, ok_forward, err, window,
                             options.pyramid_levels, criteria);
    back = from;  // initial guess for the return trip
    cv::calcOpticalFlowPyrLK(pyramid, previous_pyramid, to, back, ok_backward, err, window,
                             options.pyramid_levels, criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
    const double max_error2 =
        options.max_forward_backward_error * options.max_forward_backward_error;
    std::vector<terrafis::terrain::Track> kept;
    kept.reserve(tracks.size());
    for (std::size_t i = 0; i < tracks.size(); ++i) {
      if (!ok_forward[i] || !ok_backward[i]) continue;
      const double dx = back[i].x - from[i].x, dy = back[i].y - from[i].y;
      if (dx * dx + dy * dy > max_error2) continue;
      if (to[i].x < 0 || to[i].y < 0 || to[i].x > gray.cols - 1 || to[i].y > gray.rows - 1)
        continue;
      terrafis::terrain::Track t = tracks[i];
      t.prev_x = t.x;
      t.prev_y = t.y;
      t.x = to[i].x;
      t.y = to[i].y;
      ++t.age;
      kept.push_back(t);
    }
    tracks = std::move(kept);
  }
};

FeatureTracker::FeatureTracker(const FeatureTrackerOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
}
FeatureTracker::~FeatureTracker() = default;
FeatureTracker::FeatureTracker(FeatureTracker&&) noexcept = default;
FeatureTracker& FeatureTracker::operator=(FeatureTracker&&) noexcept = default;

const std::vector<Track>& FeatureTracker::Update(const Image8& frame) {
  Impl& m = *impl_;
  m.redetected = false;
  const cv::Mat gray = m.Gray(frame);
  if (!m.previous.empty() && m.previous.size() != gray.size()) {
    // A new image size cannot be tracked into: start over.
    m.tracks.clear();
    m.previous.release();
  }
  std::vector<cv::Mat> pyramid;
  cv::buildOpticalFlowPyramid(gray, pyramid, cv::Size(m.options.window, m.options.window),
                              m.options.pyramid_levels);
  m.Follow(gray, pyramid);
  const bool too_few =
      m.options.redetect_below > 0 && static_cast<int>(m.tracks.size()) < m.options.redetect_below;
  if (m.previous.empty() || m.want_redetect || too_few) {
    if (m.want_redetect) m.tracks.clear();
    m.Detect(gray, m.frame);
    m.want_redetect = false;
  }
  m.previous_pyramid = std::move(pyramid);
  m.previous = gray;
  ++m.frame;
  return m.tracks;
}

void FeatureTracker::Reset() {
  impl_->tracks.clear();
  impl_->previous.release();
  impl_->previous_pyramid.clear();
  impl_->want_redetect = false;
}

void FeatureTracker::Redetect() {
  Impl& m = *impl_;
  if (m.previous.empty()) {
    m.want_redetect = true;
    return;
  }
  m.tracks.clear();
  m.Detect(m.previous, m.frame - 1);
}

const std::vector<Track>& FeatureTracker::tracks() const { return impl_->tracks; }
int FeatureTracker::frame_index() const { return impl_->frame; }
bool FeatureTracker::redetected_last_frame() const { return impl_->redetected; }

}  // namespace terrafis::terrain
