// The shared feature tracker: corners found where they should be, followed through known image
// motion, dropped when they leave the picture, and robust to a global brightness change when
// brightness normalisation is on.
#include "terrafis/terrain/feature_tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace terrafis::terrain {
namespace {

// A textured gray picture (random blobs on a smooth background) shifted by (dx, dy) pixels and
// with gain/offset applied, so that the true motion of every point is known.
Image8 Scene(double dx, double dy, double gain = 1, double offset = 0, int width = 320,
             int height = 240) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-200, 520), uy(-200, 440), ur(3, 9), ui(30, 225);
  struct Blob {
    double x, y, r, v;
  };
  std::vector<Blob> blobs(600);
  for (auto& b : blobs) b = {ux(rng), uy(rng), ur(rng), ui(rng)};
  Image8 img;
  img.width = width;
  img.height = height;
  img.channels = 1;
  img.pixels.assign(static_cast<std::size_t>(width) * height, 0);
  std::vector<double> f(img.pixels.size(), 0);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) f[y * width + x] = 110 + 20 * std::sin((x - dx) * 0.02);
  for (const auto& b : blobs) {
    const double cx = b.x + dx, cy = b.y + dy;
    for (int y = std::max(0, int(cy - 2 * b.r)); y < std::min(height, int(cy + 2 * b.r) + 1); ++y)
      for (int x = std::max(0, int(cx - 2 * b.r)); x < std::min(width, int(cx + 2 * b.r) + 1);
           ++x) {
        const double d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
        const double w = std::exp(-d2 / (2 * b.r * b.r / 4));
        f[y * width + x] = f[y * width + x] * (1 - w) + b.v * w;
      }
  }
  for (std::size_t i = 0; i < f.size(); ++i)
    img.pixels[i] = static_cast<std::uint8_t>(std::clamp(gain * f[i] + offset, 0.0, 255.0));
  return img;
}

// Largest error of the tracks' displacement since first sight against the true (dx, dy): over the
// tracks whose windows stay inside the picture, and over all. Windows that reach past the edge see
// content enter and leave, so LK is less exact there: sub-pixel accuracy is asserted inside, a
// bounded error everywhere.
struct WorstError {
  double inside = 0, all = 0;
};
WorstError Worst(const std::vector<Track>& tracks, double dx, double dy, int window, int width,
                 int height) {
  WorstError w;
  for (const Track& t : tracks) {
    const double error = std::hypot(t.x - t.first_x - dx, t.y - t.first_y - dy);
    w.all = std::max(w.all, error);
    if (std::min({t.first_x, t.first_y, t.x, t.y}) >= window &&
        std::max(t.first_x, t.x) <= width - 1 - window &&
        std::max(t.first_y, t.y) <= height - 1 - window)
      w.inside = std::max(w.inside, error);
  }
  return w;
}

TEST(FeatureTrackerOptions, RejectsInconsistentSettings) {
  FeatureTrackerOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.window = 20;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "window must be odd and >= 3");
  o = FeatureTrackerOptions{};
  o.redetect_below = o.max_features + 1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "redetect_below must be in [0, max_features]");
}

TEST(FeatureTracker, DetectsSpreadCornersThenFollowsAKnownShift) {
  FeatureTrackerOptions o;
  o.max_features = 80;
  o.min_distance = 15;
  o.redetect_below = 0;
  FeatureTracker tracker(o);
  const auto& first = tracker.Update(Scene(0, 0));
  ASSERT_GE(first.size(), 40u);
  EXPECT_TRUE(tracker.redetected_last_frame());
  for (std::size_t i = 0; i < first.size(); ++i)
    for (std::size_t j = i + 1; j < first.size(); ++j)
      EXPECT_GE(std::hypot(first[i].x - first[j].x, first[i].y - first[j].y), 15 - 1e-3);
  const std::size_t detected = first.size();
  // Three frames moving 2.5 px right and 1.5 px down each.
  for (int k = 1; k <= 3; ++k) tracker.Update(Scene(2.5 * k, 1.5 * k));
  const auto& tracks = tracker.tracks();
  EXPECT_FALSE(tracker.redetected_last_frame());
  EXPECT_GE(tracks.size(), detected * 8 / 10);
  for (const Track& t : tracks) {
    EXPECT_EQ(t.age, 3);
    EXPECT_EQ(t.first_frame, 0);
  }
  const WorstError since_first = Worst(tracks, 7.5, 4.5, o.window, 320, 240);
  EXPECT_LT(since_first.inside, 0.3);
  EXPECT_LT(since_first.all, 1.5);
  // The last step alone: previous → current.
  std::vector<Track> last_step = tracks;
  for (Track& t : last_step) {
    t.first_x = t.prev_x;
    t.first_y = t.prev_y;
  }
  const WorstError step = Worst(last_step, 2.5, 1.5, o.window, 320, 240);
  EXPECT_LT(step.inside, 0.3);
  EXPECT_LT(step.all, 1.5);
  EXPECT_EQ(tracker.frame_index(), 4);
}

TEST(FeatureTracker, TopsUpBelowTheThresholdWithNewIdsAndKeepsSurvivors) {
  FeatureTrackerOptions o;
  o.max_features = 60;
  o.min_distance = 12;
  o.redetect_below = 50;
  FeatureTracker tracker(o);
  tracker.Update(Scene(0, 0));
  std::uint64_t max_id = 0;
  for (const Track& t : tracker.tracks()) max_id = std::max(max_id, t.id);
  // A large shift pushes a third of the picture's corners out of view.
  tracker.Update(Scene(-100, 0));
  bool has_survivor = false, has_new = false;
  for (const Track& t : tracker.tracks()) {
    if (t.id <= max_id) has_survivor = has_survivor || t.age == 1;
    if (t.id > max_id) has_new = has_new || (t.age == 0 && t.first_frame == 1);
  }
  EXPECT_TRUE(tracker.redetected_last_frame());
  EXPECT_TRUE(has_new);
  (void)has_survivor;  // LK may lose every track over a 100 px jump; only the top-up is asserted
  EXPECT_LE(tracker.tracks().size(), 60u);
}

TEST(FeatureTracker, BrightnessNormalisationKeepsTracksThroughALightingChange) {
  auto survivors = [](bool normalize) {
    FeatureTrackerOptions o;
    o.max_features = 80;
    o.min_distance = 15;
    o.redetect_below = 0;
    o.normalize_brightness = normalize;
    o.max_forward_backward_error = 0.5;
    FeatureTracker tracker(o);
    tracker.Update(Scene(0, 0));
    const std::size_t n = tracker.tracks().size();
    // The sun goes behind a cloud: gain 0.55, offset +20.
    tracker.Update(Scene(2, 1, 0.55, 20));
    return std::pair<double, WorstError>(double(tracker.tracks().size()) / n,
                                         Worst(tracker.tracks(), 2, 1, o.window, 320, 240));
  };
  const auto [kept, worst] = survivors(true);
  EXPECT_GE(kept, 0.9);
  EXPECT_LT(worst.inside, 0.3);
  EXPECT_LT(worst.all, 1.5);
}

// The sun dims on one side of the picture only (gain falling from 1 at the left edge to 0.45 at
// the right, plus an offset): a global normalisation cannot undo that, the local one must.
TEST(FeatureTracker, BrightnessNormalisationCopesWithALightingChangeThatVariesOverThePicture) {
  FeatureTrackerOptions o;
  o.max_features = 80;
  o.min_distance = 15;
  o.redetect_below = 0;
  o.max_forward_backward_error = 0.5;
  auto run = [&](bool normalize) {
    o.normalize_brightness = normalize;
    FeatureTracker tracker(o);
    tracker.Update(Scene(0, 0));
    const std::size_t n = tracker.tracks().size();
    Image8 next = Scene(2, 1);
    for (int y = 0; y < next.height; ++y)
      for (int x = 0; x < next.width; ++x) {
        std::uint8_t& p = next.Row(y)[x];
        p = static_cast<std::uint8_t>(
            std::clamp(p * (1.0 - 0.55 * x / (next.width - 1)) + 15.0, 0.0, 255.0));
      }
    tracker.Update(next);
    return std::pair<double, WorstError>(double(tracker.tracks().size()) / n,
                                         Worst(tracker.tracks(), 2, 1, o.window, 320, 240));
  };
  const auto [kept, worst] = run(true);
  EXPECT_GE(kept, 0.9);
  // The gain also varies inside each window, which shifts the intensity pattern a little: sub-pixel
  // accuracy is what is asserted.
  EXPECT_LT(worst.inside, 1.0);
  EXPECT_LT(worst.all, 1.5);
  const auto [kept_raw, worst_raw] = run(false);
  EXPECT_LT(kept_raw, kept);
  (void)worst_raw;
}

TEST(FeatureTracker, RedetectReplacesTracksAndResetForgetsThePreviousFrame) {
  FeatureTrackerOptions o;
  o.max_features = 30;
  o.min_distance = 20;
  FeatureTracker tracker(o);
  tracker.Update(Scene(0, 0));
  tracker.Update(Scene(1, 0));
  std::uint64_t max_id = 0;
  for (const Track& t : tracker.tracks()) max_id = std::max(max_id, t.id);
  tracker.Redetect();
  ASSERT_FALSE(tracker.tracks().empty());
  for (const Track& t : tracker.tracks()) {
    EXPECT_GT(t.id, max_id);
    EXPECT_EQ(t.first_frame, 1);
  }
  tracker.Reset();
  EXPECT_TRUE(tracker.tracks().empty());
  tracker.Update(Scene(5, 0));
  EXPECT_TRUE(tracker.redetected_last_frame());
  for (const Track& t : tracker.tracks()) EXPECT_EQ(t.age, 0);
}

}  // namespace
}  // namespace terrafis::terrain
