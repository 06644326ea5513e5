// Stereo terrain assessment (Howard, Tunstel, Edwards, Carlson 2001): a rectified or raw stereo
// pair with its calibration → disparity → 3-D points → horizon line, rocks and ground slope → the
// normalised inputs of the traversability rule base → traversability index 0..10, for the whole
// view and per sector. The same evaluator and rule file the tuner tunes and the robot runs.
//
// No OpenCV or PCL type appears here: images travel as terrain::Image8.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "terrafis/fis/program.h"
#include "terrafis/terrain/camera.h"
#include "terrafis/terrain/image.h"
#include "terrafis/terrain/rover_profile.h"

namespace terrafis::terrain {

// The view split of Howard et al. (2001): one wide view split in thirds, or one rig per sector.
enum class Sector { kLeft = 0, kFront = 1, kRight = 2 };
inline constexpr int kSectorCount = 3;

// How rocks are told small from large: the paper's pixel count, or metric size from depth.
enum class RockSizeRule { kPixelCount, kMetricSize };

// A stereo calibration as a calibration file gives it: both cameras' intrinsics and distortion and
// the right camera's pose (x_right = R x_left + T, metres). `rectified` is true when the pair
// needs no remapping (no distortion, R = I, T along -x, equal intrinsics); otherwise the assessor
// rectifies with cv::stereoRectify. `rig` carries the left camera and the mounting (height,
// tilt), which the slope needs.
struct StereoCalibration {
  CameraRig rig;
  PinholeCamera right;
  double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  double T[3] = {0, 0, 0};
  bool rectified = true;
  // The rover the rig is on, when the file has a `rover` map (rover_profile.h).
  bool has_rover = false;
  RoverProfile rover;
  // The calibration of a rectified rig (the simulator's): R = I, T = (-baseline, 0, 0).
  static StereoCalibration FromRig(const CameraRig& rig);
  bool IsValid(std::string* why) const;
};

// Reads a stereo calibration (OpenCV FileStorage YAML as CameraRig::WriteCalibration writes it, or
// any file with M1 D1 M2 D2 R T and image_width/image_height), and its optional `rover` map. The
// text is checked field by field before OpenCV computes anything with it; errors name the file and
// the field.
bool ReadStereoCalibration(const std::string& path, StereoCalibration* calibration,
                           std::string* error);

// StereoSGBM settings (OpenCV). The defaults are the project's, justified in terrain/README.md.
struct DisparitySettings {
  int min_disparity = 0;
  // Multiple of 16, or 0: from the calibration, enough for the nearest ground the rig sees (its
  // lowest image row on level ground, from the mounting height and tilt) with a tenth to spare
  // for rocks standing in front of it, so the search fits any image size, baseline and height.
  int num_disparities = 0;
  int block_size = 5;     // odd
  int p1_per_pixel = 8;   // P1 = p1_per_pixel * channels * block_size^2
  int p2_per_pixel = 32;  // P2 = p2_per_pixel * channels * block_size^2
  int disp12_max_diff = 1;
  int pre_filter_cap = 31;
  int uniqueness_ratio = 10;
  int speckle_window = 100;
  int speckle_range = 2;  // in disparity pixels (OpenCV multiplies by 16 internally)
  bool three_way = true;  // MODE_SGBM_3WAY (parallel, 8 paths' worth of smoothing for 1/2 the time)
  bool IsValid(std::string* why) const;
};

// Disparity of a rectified pair (left-referenced, x_right = x_left - d) in pixels; NaN where the
// matcher gives none. Images must have equal size; colour images are matched in grey.
bool ComputeDisparity(const Image8& left, const Image8& right, const DisparitySettings& settings,
                      std::vector<float>* disparity, std::string* error);

struct TerrainAssessmentOptions {
  DisparitySettings disparity;
  // The rover the verdict is for; empty = the calibration's `rover` map, or RoverProfile's
  // defaults when it has none. Its clearance divides small from large rocks, a fifth of its wheel
  // diameter is the smallest rock counted, and its width and rated slope normalise separation
  // and slope.
  std::optional<RoverProfile> rover;
  // Rocks.
  // Metric by default: a rock is large when it is at least the rover's clearance tall (a hazard
  // for the belly); a pixel count confounds size with range (terrain/README.md).
  RockSizeRule size_rule = RockSizeRule::kMetricSize;
  int large_rock_pixels = 400;  // kPixelCount: at least this many pixels = large
  int min_rock_pixels = 100;    // smaller blobs are not rocks (noise)
  // Ground considered (m ahead of the camera). The far end is also where the ground's disparity
  // falls to min_ground_disparity px, if that is nearer: beyond it depth is too coarse to judge
  // (options() then reports the nearer max_range).
  double min_range = 1.0, max_range = 8.0;
  double min_ground_disparity = 5;
  // Body attitude from the IMU (rad), removed from the plane fit's incline; 0 = level body.
  double body_pitch = 0, body_roll = 0;
  // Normalisations (terrain/README.md): what maps to 1.0 on the rock inputs of the rule base.
  // Each is a share of the region's seen ground covered by the rocks of one size class (a rock's
  // footprint is taken as a disc as wide as the rock).
  double small_cover_full = 0.02;  // small rocks (under the clearance)
  double large_cover_full = 0.1;   // large rocks (hazards)
  // Too little ground → unknown: fewer 3-D ground points than this (in a view or sector), or less
  // ground area than min_ground_area_m2.
  int min_ground_points = 300;
  double min_ground_area_m2 = 0.5;
  bool IsValid(std::string* why) const;

  // --- The stages' settings: the ground (plane fits, horizon, ground counted) and the rocks ----
  // The defaults are the values the pipeline was developed with (terrain/README.md).
  struct GroundSettings {
    int point_step = 2;                // px: 3-D points sampled on every this-th row and column
    double voxel = 0.05;               // m, voxel-grid leaf that thins the points of a plane fit
    double inlier_distance = 0.05;     // m, RANSAC inlier band either side of a plane
    int ransac_iterations = 200;       // RANSAC iterations per plane fit
    double max_tilt_deg = 40;          // a plane steeper than this (walls, rock faces) is no ground
    double area_cell = 0.25;           // m, edge of the level-frame cells counted as ground area
    double horizon_band = 0.3;         // m, a point this near the view plane lies on the ground...
    double horizon_band_per_m = 0.03;  // ...plus this much per metre of range (depth error)
    double horizon_max_range = 80;     // m, points farther away never lie on the ground
    int horizon_window = 12;           // rows counted below a candidate horizon row
    int horizon_need = 8;              // ground pixels in that window that put the horizon there
    int horizon_median_half = 7;       // columns either side in the horizon's median filter
  };
  struct RockDetectionSettings {
    // Local ground: median height above the view plane per cell of a level-frame grid.
    double ground_cell = 1.0;    // m, edge of a local-ground cell
    double ground_margin = 1.0;  // m beyond max_range that the grid and heights cover
    int ground_cell_points = 8;  // sampled points a cell needs for its median to count
    // Stereo targets: seeds above min_rock_height, grown over pixels a little lower.
    double grow_factor = 0.75;       // a pixel this share of min_rock_height up may join a target
    int min_seed_pixels = 3;         // seed pixels a target needs at least...
    double min_seed_share = 0.1;     // ...and at least this share of its pixels
    double height_percentile = 0.9;  // a target's height: this percentile of its pixels' heights
    double top_margin = 1.1;         // that height must reach this multiple of min_rock_height
    float depth_step = 2.0f;         // px of disparity between neighbours that separates targets
    double canny_low = 60;           // Canny's lower hysteresis threshold (the growth's edges)
    double canny_high = 150;         // Canny's upper hysteresis threshold
    double min_silhouette = 0.35;    // share of outline on an edge that makes a silhouette
    int flank_passes = 6;            // passes that grow a target over its flanks (px per pass)
    float flank_height = 0.01f;      // m above the local ground a flank pixel stands at least
    // The blind band at the left border (no true match there).
    int band_widths = 2;            // band widths from the border where depth is suspect
    int smear_reach = 3;            // band widths from the border where SGBM smears the band
    double band_silhouette = 0.15;  // share of outline on an edge a target there needs
    // The ground's appearance signature (per tile: median and spread of colour and intensity).
    int tile = 32;                   // px, edge of a signature tile
    int blur = 5;                    // px, box blur before the signature (gravel texture)
    float sample_tolerance = 0.02f;  // m from the local ground for a pixel to sample the signature
    int tile_min_samples = 40;       // samples a tile needs to have a signature of its own
    float min_chroma_spread = 0.004f;   // floor on the chromaticity spread
    float min_intensity_spread = 3.0f;  // floor on the intensity spread (grey levels)
    float unlike_ground = 3.0f;  // robust deviations from the signature that are unlike ground
    int unlike_close = 7;        // px, closing that fills rings of unlike-ground pixels
    // The appearance path: unlike-ground regions with a silhouette, beyond stereo's reach.
    double appearance_reach = 2.5;  // m, nearest range of an appearance target
    double confirm_height = 0.02;   // m, a target's height_percentile height where there is depth
    double min_fill = 0.5;          // a target's pixels per box area at least (compact)
    double max_width = 2.0;         // m, wider regions are ground patches
    double max_overlap = 0.1;       // share of a region already on a stereo target at most
    int below_horizon = 2;          // rows below the horizon a region starts
    double row_reach = 1.5;         // rows whose ground lies within this × max_range are searched
  };
  GroundSettings ground;
  RockDetectionSettings rocks;
};

struct DetectedRock {
  int pixels = 0;
  int bbox[4] = {0, 0, 0, 0};  // x_min, y_min, x_max, y_max (inclusive), left image
  double distance = 0;         // m, NaN when no depth
  double height = 0;           // above the fitted ground (m), NaN when no depth
  double width = 0;            // across the view (m), NaN when no depth
  bool large = false;
  Sector sector = Sector::kFront;
  // Which evidence found it: height above the ground from stereo, or the ground's appearance
  // signature (far rocks the matcher smooths away), confirmed by depth.
  enum class Source { kStereo, kAppearance } source = Source::kStereo;
};

// Features and the fuzzy system's verdict for one view or sector. `known` is false when the view
// shows too little ground to judge; every number is then NaN (never a guess).
struct TerrainVerdict {
  bool known = false;
  std::string unknown_reason;  // why, when not known (e.g. "0.3 m² of ground seen, need 0.5")
  // Normalised inputs of rules/traversability.rules (each 0..1; normalisations in
  // terrain/README.md).
  double small_rocks = 0, large_rocks = 0, separation = 0, slope = 0;
  double slope_deg = 0;       // incline relative to gravity
  double roughness = 0;       // Table 1 output
  double traversability = 0;  // Table 2 output, 0..10
  double ground_area_m2 = 0;  // seen ground assessed (the stereo blind band excluded)
  int small_count = 0, large_count = 0;
  double small_cover = 0, large_cover = 0;  // share of the seen ground covered, per size class
  double separation_m = 0;  // mean nearest-neighbour gap between rocks before normalisation
  int ground_points = 0;    // 3-D ground points the slope was fitted to
};

struct TerrainAssessment {
  TerrainVerdict view;                               // the whole view
  std::array<TerrainVerdict, kSectorCount> sectors;  // left, front, right
  std::vector<DetectedRock> rocks;
  double horizon_row = 0;  // image row of the horizon line at the image centre; NaN if none
  // Per image column, the row of the horizon line (the top of the visible ground); -1 where the
  // column shows no ground.
  std::vector<int> horizon;
  // Per pixel of the (rectified) left image: index into `rocks`, or -1.
  int width = 0, height = 0;
  std::vector<std::int32_t> rock_labels;
  // Stage timings (ms) for the benchmark's breakdown.
  double ms_disparity = 0, ms_rocks = 0, ms_plane = 0, ms_fuzzy = 0;
};

// Debug pictures (the paper's Fig. 1 processed image): horizon line and rocks over the left image,
// small and large in two colours (stereo-found in a thick box, appearance-found in a thin one),
// the stereo blind band hatched, the sector borders and each sector's verdict or the word
// "unknown"; the disparity and the height above the local ground as false-colour images.
struct TerrainDebugImages {
  Image8 overlay;
  Image8 disparity;
  // Height above the local ground in false colour, 0 (blue) to the rover's clearance (red) and
  // above; black where there is no depth or no local ground.
  Image8 height;
};

class TerrainAssessor {
 public:
  // `rules_path` empty = the shipped rules/traversability.rules embedded in the library.
  static std::unique_ptr<TerrainAssessor> Create(const CameraRig& rig,
                                                 const TerrainAssessmentOptions& options,
                                                 const std::string& rules_path, std::string* error);
  // As above, for a calibration that may need rectification.
  static std::unique_ptr<TerrainAssessor> Create(const StereoCalibration& calibration,
                                                 const TerrainAssessmentOptions& options,
                                                 const std::string& rules_path, std::string* error);
  ~TerrainAssessor();
  // Left and right of one rig; false with a reason (naming nothing: the caller names files) when
  // the images do not match the calibration or each other.
  bool Assess(const Image8& left, const Image8& right, TerrainAssessment* result,
              TerrainDebugImages* debug, std::string* error);
  // Body attitude for the next Assess calls (from the IMU), in rad.
  void SetBodyAttitude(double pitch, double roll);
  // The options in force: the caller's, with max_range limited by min_ground_disparity.
  const TerrainAssessmentOptions& options() const;
  // The rover profile in force (options' or the calibration's) and the disparity settings with
  // the search range resolved.
  const RoverProfile& rover() const;
  const DisparitySettings& disparity() const;
  // The compiled traversability rules the verdicts come from (for fis::Explain of a verdict's
  // inputs, by input name).
  const fis::Program& program() const;

 private:
  TerrainAssessor();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One rig per sector, as on the paper's rover (three stereo pairs for 180°): rig s (left, front,
// right) is assessed on its own and its whole-view verdict becomes sectors[s]. `view`, the
// horizon, the rock mask and the rock list (boxes in each rig's own left image, `sector` set to
// the rig's) come from the front rig, the rocks of the side rigs appended to the list. `images`
// holds left and right of rig 0, then of rig 1, then of rig 2; false with the rig's reason.
// `debug[s]`, when not null, receives rig s's debug pictures.
bool AssessRigs(const std::array<TerrainAssessor*, kSectorCount>& assessors,
                const std::array<const Image8*, 2 * kSectorCount>& images,
                TerrainAssessment* result, std::string* error,
                const std::array<TerrainDebugImages*, kSectorCount>& debug = {});

// The rule file embedded in the library (rules/traversability.rules at build time).
const char* EmbeddedTraversabilityRulesName();
const char* EmbeddedTraversabilityRulesText();

}  // namespace terrafis::terrain
