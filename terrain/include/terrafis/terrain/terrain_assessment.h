// Stereo terrain assessment (Howard, Tunstel, Edwards, Carlson 2001): a rectified or raw stereo
// pair with its calibration → disparity → 3-D points → horizon line, rocks and ground slope → the
// normalised inputs of the traversability rule base → traversability index 0..10, for the whole
// view and per sector. The same evaluator and rule file the tuner tunes and the robot runs.
//
// No OpenCV or PCL type appears here: images travel as terrain::Image8.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "terrafis/terrain/camera.h"
#include "terrafis/terrain/image.h"

namespace terrafis::terrain {

// The view split of Howard et al. (2001): one wide view split in thirds, or one rig per sector.
enum class Sector { kLeft = 0, kFront = 1, kRight = 2 };
inline constexpr int kSectorCount = 3;

// How rocks are told small from large: the paper's pixel count, or metric size from depth.
enum class RockSizeRule { kPixelCount, kMetricSize };

struct TerrainAssessmentOptions {
  // Disparity (OpenCV StereoSGBM); the defaults are justified in terrain/README.md.
  int num_disparities = 128;  // multiple of 16
  int block_size = 5;         // odd
  // Rocks.
  RockSizeRule size_rule = RockSizeRule::kPixelCount;
  int large_rock_pixels = 400;      // kPixelCount: at least this many pixels = large
  double large_rock_height = 0.15;  // kMetricSize: at least this tall above the ground (m) = large
  int min_rock_pixels = 30;         // smaller blobs are not rocks (noise)
  // Ground considered (m ahead of the camera).
  double min_range = 1.0, max_range = 8.0;
  // Body attitude from the IMU (rad), removed from the plane fit's incline; 0 = level body.
  double body_pitch = 0, body_roll = 0;
  bool IsValid(std::string* why) const;
};

struct DetectedRock {
  int pixels = 0;
  int bbox[4] = {0, 0, 0, 0};  // x_min, y_min, x_max, y_max (inclusive), left image
  double distance = 0;         // m, NaN when no depth
  double height = 0;           // above the fitted ground (m), NaN when no depth
  bool large = false;
  Sector sector = Sector::kFront;
};

// Features and the fuzzy system's verdict for one view or sector. `known` is false when the view
// shows too little ground to judge; every number is then NaN (never a guess).
struct TerrainVerdict {
  bool known = false;
  // Normalised inputs of rules/traversability.rules (each 0..1; normalisations in
  // terrain/README.md).
  double small_rocks = 0, large_rocks = 0, separation = 0, slope = 0;
  double slope_deg = 0;       // incline relative to gravity
  double roughness = 0;       // Table 1 output
  double traversability = 0;  // Table 2 output, 0..10
  double ground_area_m2 = 0;  // visible ground assessed
  int small_count = 0, large_count = 0;
};

struct TerrainAssessment {
  TerrainVerdict view;                               // the whole view
  std::array<TerrainVerdict, kSectorCount> sectors;  // left, front, right
  std::vector<DetectedRock> rocks;
  double horizon_row = 0;  // image row of the horizon line at the image centre; NaN if none
  // Stage timings (ms) for the benchmark's breakdown.
  double ms_disparity = 0, ms_rocks = 0, ms_plane = 0, ms_fuzzy = 0;
};

// Debug pictures (the paper's Fig. 1 processed image): horizon line and rocks over the left image,
// small and large in two colours, and the disparity as a false-colour image.
struct TerrainDebugImages {
  Image8 overlay;
  Image8 disparity;
};

class TerrainAssessor {
 public:
  // `rules_path` empty = the shipped rules/traversability.rules embedded in the library.
  static std::unique_ptr<TerrainAssessor> Create(const CameraRig& rig,
                                                 const TerrainAssessmentOptions& options,
                                                 const std::string& rules_path, std::string* error);
  ~TerrainAssessor();
  // Left and right of one rig; false with a reason (naming nothing: the caller names files) when
  // the images do not match the calibration or each other.
  bool Assess(const Image8& left, const Image8& right, TerrainAssessment* result,
              TerrainDebugImages* debug, std::string* error);

 private:
  TerrainAssessor();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace terrafis::terrain
