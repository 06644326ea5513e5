// Point features tracked through a frame sequence: Shi–Tomasi corners (OpenCV goodFeaturesToTrack)
// followed by pyramidal Lucas–Kanade (calcOpticalFlowPyrLK) with a forward–backward check. The one
// tracker behind both monocular navigators: motion scoring (Ravari, Taghirad, Tamjidi 2009) and
// teach-and-replay (Chen & Birchfield 2009). Each track keeps where it was first seen, so callers
// can form displacements since first sight.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "terrafis/terrain/image.h"

namespace terrafis::terrain {

struct FeatureTrackerOptions {
  int max_features = 250;
  double min_distance = 30;     // px between detected corners
  double quality_level = 0.01;  // of the strongest corner's response
  int block_size = 7;           // Shi–Tomasi window
  int window = 21;              // LK window (px, odd)
  int pyramid_levels = 3;
  double max_forward_backward_error = 1.0;  // px; tracks failing the round trip are dropped
  int redetect_below = 125;  // top up with new corners when fewer tracks remain; 0 = never
  // Normalise each frame's brightness locally (zero mean, unit variance over a window of twice
  // the LK window) before tracking, standing in for the affine brightness model α·J + β that
  // OpenCV's LK lacks.
  bool normalize_brightness = false;
  bool IsValid(std::string* why) const;
};

struct Track {
  std::uint64_t id = 0;             // unique over the tracker's life
  double x = 0, y = 0;              // current position (px)
  double prev_x = 0, prev_y = 0;    // position in the previous frame
  double first_x = 0, first_y = 0;  // where it was first seen
  int first_frame = 0;              // frame index of first sight
  int age = 0;                      // frames tracked since first sight (0 on the detection frame)
};

class FeatureTracker {
 public:
  explicit FeatureTracker(const FeatureTrackerOptions& options);
  ~FeatureTracker();
  FeatureTracker(FeatureTracker&&) noexcept;
  FeatureTracker& operator=(FeatureTracker&&) noexcept;

  // Feeds the next frame (gray or RGB, same size every call); returns the live tracks.
  const std::vector<Track>& Update(const Image8& frame);
  // Drops every track; the next Update detects afresh.
  void Reset();
  // Detects corners in the current frame now (replacing the tracks), e.g. at a segment start.
  void Redetect();
  const std::vector<Track>& tracks() const;
  int frame_index() const;             // frames fed so far
  bool redetected_last_frame() const;  // the last Update detected new corners

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace terrafis::terrain
