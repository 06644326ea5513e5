// Teach-and-replay path following with the funnel lane (Chen & Birchfield 2009): a taught path
// (segments of tracked features with their first and milestone image coordinates, plus the
// segment's odometry), the teacher that builds it from frames + odometry, the replay controller
// that turns each new frame into a drive command, and the `.tfpath` file format
// (terrain/README.md, "Taught paths"). No camera calibration is used anywhere: pixel coordinates
// are measured from the image centre and converted to angles by one gain.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "terrafis/terrain/controller.h"
#include "terrafis/terrain/feature_tracker.h"
#include "terrafis/terrain/image.h"
#include "terrafis/terrain/robot_state.h"

namespace terrafis::terrain {

// One feature that survived a whole taught segment. Coordinates are pixels in the full image
// (origin top-left); the funnel lane uses x relative to the image centre.
struct TaughtFeature {
  double first_x = 0, first_y = 0;          // in the segment's first image
  double milestone_x = 0, milestone_y = 0;  // in the segment's last (milestone) image
  double before_x = 0;  // in the teaching image just before the milestone (δ⁻ of eq. 4)
  // Gray-level patches (patch_size², row-major) around the feature in the first and milestone
  // image: the first one establishes correspondence at the start of a replayed segment, the
  // milestone one finds the segment again after a detour.
  std::vector<std::uint8_t> first_patch, milestone_patch;
};

struct TaughtSegment {
  double length = 0;          // odometry distance over the segment (m)
  double heading_change = 0;  // odometry yaw at the milestone minus at the start (rad, CCW > 0)
  double max_heading_variation = 0;  // max − min of the relative yaw within the segment (rad)
  double speed = 0;                  // mean teaching speed (m/s), replayed as is
  // Distance (m) and relative yaw (rad) of the teaching image just before the milestone: the
  // reference of δ⁻ in eq. 4.
  double before_distance = 0, before_heading = 0;
  // Relative yaw h(s) = c0 + c1·s + c2·s² + c3·s³ with s = distance / length ∈ [0, 1]: the
  // third-order fit to the segment's odometry behind θ_o.
  std::array<double, 4> heading_poly{0, 0, 0, 0};
  std::vector<TaughtFeature> features;
  double HeadingAt(double distance) const;  // the polynomial at a distance into the segment
};

struct TaughtPath {
  static constexpr int kFormatVersion = 2;
  int image_width = 0, image_height = 0;
  int patch_size = 11;
  std::vector<TaughtSegment> segments;
  double Length() const;
};

// The `.tfpath` text format. Save writes a temporary file and renames it; Load reports
// `file:line: error: message` for any malformed line.
std::string FormatTaughtPath(const TaughtPath& path);
bool ParseTaughtPath(const std::string& text, const std::string& source, TaughtPath* path,
                     std::string* error);
bool SaveTaughtPath(const TaughtPath& path, const std::string& file, std::string* error);
bool LoadTaughtPath(const std::string& file, TaughtPath* path, std::string* error);

struct TeachOptions {
  FeatureTrackerOptions tracker = DefaultTracker();
  double survive_fraction = 0.5;  // a new segment starts when fewer of its features survive
  int min_segment_features = 6;   // ... or when fewer than this many survive
  int patch_size = 11;            // odd
  bool IsValid(std::string* why) const;
  // 60 features at most (as the paper), brightness normalised, no top-up within a segment.
  static FeatureTrackerOptions DefaultTracker();
};

// The teaching phase: feed every frame with its odometry, then Finish().
class PathTeacher {
 public:
  explicit PathTeacher(const TeachOptions& options);
  ~PathTeacher();
  PathTeacher(PathTeacher&&) noexcept;
  PathTeacher& operator=(PathTeacher&&) noexcept;

  // False (with a reason) when the frame size changes or the frame is empty.
  bool AddFrame(const Image8& frame, const Pose& odometry, double time, std::string* error);
  // Closes the last segment at the last frame and returns the path (empty if < 2 frames).
  TaughtPath Finish();
  int segments_so_far() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct FollowerOptions {
  // θ_d(i) = γ·(pixel expression), θ_d > 0 means "turn right" (image convention). A gain, not a
  // calibration: larger than the field of view per pixel, so that the votes of distant features
  // can pull the robot across from a lateral offset against the odometry term (why this value:
  // terrain/README.md, "Replay").
  double gamma = 0.01;  // rad per pixel
  double eta = 0.5;     // weight of the visual term against the odometry term (eq. 1)
  // θ_visual is the weighted mean of the votes, each weighted 1 + parallax_weight × the
  // feature's image motion over the taught segment per metre driven (px/m, less the segment's
  // median motion, which is the turn): its parallax, which grows with inverse depth as the shift
  // a lateral offset causes does. Distant features tell the heading only; 0 is the paper's plain
  // mean. Correspondence does not depend on it.
  double parallax_weight = 4;
  // Turn-rate command (rad/s, CCW > 0 as DriveCommand): ω = −turn_gain · θ_d, clamped to
  // ±max_turn_rate. The sign flips because θ_d > 0 (turn right) is clockwise.
  double turn_gain = 1.0;       // 1/s
  double max_turn_rate = 0.35;  // rad/s (20°/s)
  // θ_o samples the taught heading this far ahead (m): the larger of heading_lookahead and the
  // distance driven in heading_lookahead_time. Past the segment's end it continues into the next
  // segments' fits. With η = 0.5 and turn_gain = 1/s, 2 s ahead makes the odometry term alone
  // turn at the taught rate in a steady bend (a shorter look-ahead lags behind the bend).
  double heading_lookahead = 0.5;       // m
  double heading_lookahead_time = 2.0;  // s
  double speed = 0;                     // m/s; 0 = each segment's teaching speed
  double tau = 0.05;                    // milestone transition threshold
  int filter_window = 3;                // running median (the non-linear low-pass filter)
  double heading_sigma_floor = 0.05;    // rad: σ_h for straight segments
  // σ_d = distance_sigma_fraction × the taught segment length (the paper: 1).
  double distance_sigma_fraction = 0.3;
  double min_switch_fraction = 0.5;  // no transition before this share of the length
  // Fallback when eq. 4 does not fire: a forced transition this far past the taught length, at
  // least max_overrun_frames frames' worth of driving (eq. 4 needs the peak plus two frames of
  // the median-filtered signals, which is most of a short segment at 5 frames/s).
  double max_overrun_fraction = 0.3;
  int max_overrun_frames = 3;
  // On the last segment, also stop at the frame nearest to its taught length (odometry), since
  // eq. 4 only fires a frame or two after the milestone has been passed and no later segment
  // makes up for it there.
  bool stop_at_final_length = true;
  bool roll_compensation = true;  // RANSAC roll removal over feature pairs
  int ransac_pairs = 80;          // random pairs drawn
  // Which displacement the pairs' hypotheses are read from. Pair angles (false, the default):
  // each pair's change of direction, scored by the pairs within ransac_inlier_angle. Rows (true):
  // the line through a pair's vertical shifts against x, dv = c + sin(roll)·x, scored by the
  // features within ransac_inlier_px of it; distant features' vertical shifts agree where their
  // horizontal shifts (a yaw behind the taught one, near ground passing by) do not. Off by
  // default (the trade-off measured: docs/results/teach-and-replay.md, roll compensation).
  bool roll_from_rows = false;
  double ransac_inlier_px = 1.0;      // px: features on a row hypothesis
  double ransac_inlier_angle = 0.01;  // rad: pairs agreeing with a pair-angle hypothesis
  // Correspondence at a segment start: normalised cross-correlation within ±search_x, ±search_y
  // of the taught spot. A window wide enough for the nearer features seen from a lateral offset
  // needs the ambiguity test against repeating ground texture: a match whose second-best peak
  // (one patch size or more away) scores within min_match_margin of the best is dropped. Both
  // stay off by default (why: docs/results/teach-and-replay.md, lateral start offsets).
  int search_x = 40, search_y = 30;         // px
  double min_match_score = 0.7;             // normalised cross-correlation to accept a match
  double min_match_margin = 0;              // best minus second-best peak; 0 = no ambiguity test
  int lk_window = 15, lk_levels = 3;        // frame-to-frame tracking
  double max_forward_backward_error = 1.0;  // px
  bool IsValid(std::string* why) const;
};

// What one replay step decided (also the rows of `terrafis follow replay`).
struct FollowStep {
  DriveCommand command;
  int segment = 0;
  bool finished = false;  // past the last milestone
  bool switched = false;  // moved to the next milestone this step
  bool forced = false;    // ... by the overrun guard rather than eq. 4
  int features = 0;       // tracked features of the segment
  double theta_visual = 0, theta_odometry = 0, theta_desired = 0;  // rad, > 0 = right
  double roll = 0;                                                 // rad removed from the image
  double delta = 0, delta_previous = 0;                            // filtered δ(t), δ⁻(t)
  double distance = 0;                                             // into the segment (m)
};

// The replay phase. Update() once per frame with the robot's odometry.
class PathFollower {
 public:
  PathFollower(const TaughtPath& path, const FollowerOptions& options);
  ~PathFollower();
  PathFollower(PathFollower&&) noexcept;
  PathFollower& operator=(PathFollower&&) noexcept;

  FollowStep Update(const Image8& frame, const Pose& odometry);
  // After a detour: the segment whose milestone features match the frame with the least mean
  // squared x error (-1 when none matches well enough); the next Update resumes there.
  int Relocalize(const Image8& frame);
  void ResumeAt(int segment);
  int segment() const;
  bool finished() const;
  // Transitions by eq. 4, by the overrun guard and the final stop by length, mean features,
  // mean |roll|.
  std::map<std::string, double> Statistics() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Recorded drives for `terrafis follow teach|replay`: one odometry record per frame.
struct OdometryRecord {
  double time = 0;  // s
  Pose odometry;    // x, y (m), yaw (rad)
};
// Reads `truth.jsonl` as written by `terrafis sim render` (the "time" and "odometry" of each line)
// or a CSV with a header naming `x`, `y`, `yaw_deg` and optionally `time` (the `odometry.csv` of
// `terrafis sim teach --frames`). Errors are `file:line: error: message`.
bool LoadOdometry(const std::string& file, std::vector<OdometryRecord>* records,
                  std::string* error);
// The frames of a recording directory in name order: `left_*.png` when there are any (the layout
// of `terrafis sim render`), otherwise every .png / .jpg.
bool ListFrameFiles(const std::string& dir, std::vector<std::string>* files, std::string* error);

namespace detail {
// The funnel-lane vote of one feature (Chen & Birchfield 2009, section 2.2), u relative to the
// image centre, in pixels times γ.
double FunnelHeading(double u_current, double u_destination, double gamma);
// Roll (rad) of the current coordinates against the reference, by RANSAC over random pairs: from
// the change of each pair's direction (EstimateRoll), or from the vertical shifts alone, a line
// dv = c + sin(roll)·(x − centre_x) through a pair scored by the features near it
// (EstimateRollFromRows). 0 without a consensus.
double EstimateRoll(const std::vector<std::array<double, 2>>& current,
                    const std::vector<std::array<double, 2>>& reference, int pairs,
                    double inlier_angle, std::uint64_t seed);
double EstimateRollFromRows(const std::vector<std::array<double, 2>>& current,
                            const std::vector<std::array<double, 2>>& reference, double centre_x,
                            int pairs, double inlier_px, std::uint64_t seed);
}  // namespace detail

// The `follow` controller: PathFollower on the left / mono camera with odometry, for closed-loop
// drives (`terrafis sim drive --controller follow --set taught=FILE`) and the robot's own loop.
// `options`: `taught` (the .tfpath file, required) and the FollowerOptions keys gamma, eta,
// turn_gain, speed, parallax_weight, roll (0|1) and roll_rows (0|1).
std::unique_ptr<Controller> MakeFollowController(const ControllerOptions& options,
                                                 std::string* error);

}  // namespace terrafis::terrain
