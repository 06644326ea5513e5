// Monocular motion scoring and fuzzy navigation after Ravari, Taghirad and Tamjidi (2009),
// "Vision-Based Fuzzy Navigation of Mobile Robots in Grassland Environments": point features are
// tracked while the robot drives forward; fuzzy system 1 (rules/motion_scoring.rules, Table I)
// scores each feature from its upward image displacement since first sight (dv) and its vertical
// image speed (v_y); the image is split into three equal columns whose mean scores S_L, S_M, S_R
// feed fuzzy system 2 (rules/motion_steering.rules, Table II) with S_L − S_M and S_R − S_M, which
// returns the rotation per decision (negative = left).
//
// Units and normalisation (the rule files' ranges are written in them):
//   dv  = (first_y − y + pitch correction) / image height: the upward displacement since the
//         feature was first seen, as a fraction of the image height; > 0 = moved up the image,
//         i.e. the point lies above the camera's horizontal plane (the paper's sign); clamped to
//         [−1, 1] (the scoring rules clamp it further to their own range, so downward = flat).
//   v_y = |vertical image speed| in pixels per frame, smoothed per feature (exponential average).
//
// Beyond the paper, as options: discounting frames when the IMU's pitch or roll rate says the
// camera is tilting (the paper proposes a gyroscope), correcting dv by the IMU pitch change, and a
// memory of features that left the view sideways, turned with the odometry's heading change so
// that they keep voting for their side (the paper's cure for its zigzag in sparse worlds), a
// time average of the column means, a tie-break for Table II's PS/PS -> Z (an obstacle dead
// ahead), the avoiding completion of Table II's open cells, and the feature deficit (a column
// short of features is hiding something smooth).
//
// The defaults are this project's navigator, the configuration evaluated in docs/results/motion.md:
// the paper's perception and fuzzy systems plus the avoiding Table II, tie-break, 3 deg per
// decision, column smoothing, pitch correction, feature deficit and memory. The paper's navigator
// as written is the preset "paper" (PaperMotionOptions(), `--set preset=paper`).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "terrafis/terrain/controller.h"
#include "terrafis/terrain/image.h"

namespace terrafis::terrain {

// Every parameter of the navigator; each has a key (the field's name) for config files and
// `--set key=value` (see SetMotionOption / MotionOptionKeys).
struct MotionNavigatorOptions {
  // Tracking (Ravari et al. 2009, Sec. III-A: 250 features >= 30 px apart on 640x480, re-detection
  // below 125, 10 initialisation frames).
  int max_features = 250;
  double min_distance = 30;  // px between detected corners
  int redetect_below = 125;
  int init_frames = 10;  // a feature votes once tracked this many frames; no decision before
  double max_forward_backward_error = 1.0;  // px
  // Corners weaker than this fraction of the frame's strongest are not detected. Grass texture
  // gives the strongest corners; at 0.01 the smooth faces of drums and boxes got none, and an
  // obstacle without features casts no vote (its column looked as good as open ground).
  double quality_level = 0.001;
  // Feature measures.
  double speed_smoothing = 0.3;  // weight of the newest frame in the v_y average (0, 1]
  // Decision.
  int decision_interval = 2;  // frames between decisions
  // MAX_ROTATION: the steering output is scaled to it. The paper's 1 deg per decision suits its
  // 5 cm/s; at 0.3 m/s (3 cm per frame) the robot needs 3 deg to clear a drum seen 4 m ahead.
  double max_rotation_deg = 3;
  double forward_speed = 0.3;   // m/s commanded while navigating
  double frame_rate = 10;       // frames per second (turns rotation per decision into a rate)
  int min_column_features = 3;  // a column with fewer scored features gets empty_column_score
  double empty_column_score = 0.5;
  // Beyond the paper (the "paper" preset switches each off). Column smoothing: the column means
  // fed to FIS 2 are an exponential average over frames with this weight of the newest (1 = none),
  // so that one frame's noisy mean does not flip the turn.
  double column_smoothing = 0.5;
  // Tie-break for Table II's PS/PS -> Z: with an obstacle dead ahead both side columns score
  // better than the middle by about the same amount and the paper's rules keep the robot
  // straight. With tie_break, when both S_L - S_M and S_R - S_M exceed tie_break_margin and FIS 2
  // asks for less than half of MAX_ROTATION, the robot turns by MAX_ROTATION toward the better
  // side, or, when the two differ by less than tie_break_margin / 2, toward the side it turned to
  // last (right if it never turned), so that it commits to one way around the obstacle.
  bool tie_break = true;
  double tie_break_margin = 0.05;
  // Feature deficit: a near obstacle with a smooth face (a drum) gives no corners that LK can
  // follow, so its column is scored only by the ground in front of it and looks as good as open
  // grass. Features are spread over the whole frame (the paper's uniform placement), so a column
  // holding fewer tracks (those followed for at least 2 frames) than it should (see
  // deficit_history) is short by what hides the textured background; with feature_deficit the
  // missing share votes missing_feature_score: S_c = occupancy * S_c + (1 - occupancy) *
  // missing_feature_score, occupancy = the column's track share / its reference (when below 1).
  bool feature_deficit = true;
  double missing_feature_score = 0;
  // deficit_history > 0: a column is short when its share of the tracks (tracks in c / mean per
  // column) falls below its own running average of that share (an exponential average with this
  // weight of the newest frame): something smooth grows in view there. 0 = short against the mean
  // of the three columns, as above; that also read the side columns' steady shortfall (forward
  // motion pushes their features out) and the frame-to-frame noise of their counts as obstacles,
  // turned the robot into a drum it was passing in sparse worlds and flipped the turn's side.
  // deficit_middle_only: only the middle column (the one driven at) gets the deficit.
  double deficit_history = 0.05;
  bool deficit_middle_only = true;
  std::string scoring_rules;  // "" = the shipped rules/motion_scoring.rules (embedded)
  // FIS 2 when steering_rules is "": "avoid" = rules/motion_steering_avoid.rules (Table II's open
  // cells turn away from the worse side), "paper" = rules/motion_steering.rules (they turn only
  // toward a better side, so an obstacle straddling two columns is driven at); both embedded.
  std::string steering_table = "avoid";
  std::string steering_rules;  // a rule file instead of the shipped table
  // IMU (beyond the paper). Discount: a frame whose |pitch rate| or |roll rate| exceeds the limit
  // neither updates the feature speeds nor decides (the decision waits for a steady frame).
  bool imu_discount = false;
  double imu_max_rate_deg = 4;  // deg/s
  // Pitch correction: the gyro's pitch rate, integrated, gives the camera's pitch change since a
  // feature was first seen; dv and v_y are corrected by f * that change (f from hfov_deg). The
  // gyro rather than the attitude, whose noise (0.2 deg) would be 3 px per frame.
  bool pitch_correction = true;
  double hfov_deg = 45;  // horizontal field of view: focal length for bearings and pitch (no
                         // calibration needed beyond it)
  // Memory (beyond the paper): features that leave the view through the left or right edge keep
  // voting for that side's column with their last score, turned by the odometry's heading change,
  // until memory_frames have passed, they turn farther than memory_max_bearing_deg beyond the
  // edge, or the robot has driven memory_distance metres.
  bool memory = true;
  int memory_frames = 40;
  double memory_max_bearing_deg = 30;
  double memory_distance = 4;  // m
  double memory_border = 20;   // px: a track lost this close to a side edge has left the view

  bool IsValid(std::string* why) const;
};

// Ravari et al. (2009) as written: Table II as in rules/motion_steering.rules, 1 deg per decision,
// every option beyond the paper off.
MotionNavigatorOptions PaperMotionOptions();

// Sets one option from text (config files, `--set key=value`); false with a reason for an unknown
// key or a bad value (the message names the key and lists the keys when it is unknown). The key
// `preset` (`default` or `paper`) replaces every option by that preset's, so it comes first.
bool SetMotionOption(const std::string& key, const std::string& value,
                     MotionNavigatorOptions* options, std::string* error);
// Every key SetMotionOption accepts, in declaration order.
std::vector<std::string> MotionOptionKeys();
// Reads a YAML file of `key: value` pairs (a flat map; unknown keys are errors, as
// `file:line:col: error: ...`) into `options`, on top of what it holds.
bool LoadMotionOptions(const std::string& path, MotionNavigatorOptions* options,
                       std::string* error);
// The options as a flat YAML map that LoadMotionOptions reads back.
std::string MotionOptionsYaml(const MotionNavigatorOptions& options);

// What the robot's own sensors say at a frame (all optional).
struct MotionSensors {
  double time = -1;  // s; < 0 = unknown (frames are then 1 / frame_rate apart)
  bool has_imu = false;
  double pitch = 0, roll = 0;            // rad
  double pitch_rate = 0, roll_rate = 0;  // rad/s
  bool has_odometry = false;
  double x = 0, y = 0, yaw = 0;  // m, m, rad (counter-clockwise)
};

// One tracked feature as the navigator sees it.
struct MotionFeature {
  std::uint64_t id = 0;
  double x = 0, y = 0;            // current position (px); remembered ones: turned position
  double prev_x = 0, prev_y = 0;  // previous frame
  double first_x = 0, first_y = 0;
  int age = 0;       // frames tracked
  double dv = 0;     // normalised upward displacement since first sight (see the top)
  double v_y = 0;    // px/frame
  double score = 0;  // FIS 1 output in [0, 1]; NaN = not scored (too young, or no rule fired)
  int column = 0;    // 0 left, 1 middle, 2 right
  bool remembered = false;  // out of view, voting from memory
};

struct MotionStep {
  int frame = 0;              // index of the frame (0-based)
  bool initialising = false;  // fewer than init_frames frames since the start or a reset
  bool discounted = false;    // the IMU said the camera was tilting
  bool redetected = false;    // the tracker detected new corners on this frame
  bool decided = false;       // a decision was made on this frame
  int tracks = 0;             // live tracks
  int remembered = 0;         // features voting from memory
  std::array<double, 3> column_score{0, 0, 0};  // S_L, S_M, S_R (after empty_column_score)
  std::array<int, 3> column_count{0, 0, 0};     // scored features per column
  double rotation_deg = 0;  // the last decision's rotation (held between decisions)
  bool tie_broken = false;  // this decision came from the tie-break, not FIS 2
  // This frame's cost (thread CPU time) per stage.
  double tracking_seconds = 0, scoring_seconds = 0, steering_seconds = 0;
};

class MotionNavigator {
 public:
  // Reads and compiles the two rule files; null with a reason on bad options or rules.
  static std::unique_ptr<MotionNavigator> Create(const MotionNavigatorOptions& options,
                                                 std::string* error);
  ~MotionNavigator();

  // Feeds the next frame (gray or RGB, same size every call) with the sensors of that instant.
  const MotionStep& Update(const Image8& frame, const MotionSensors& sensors = {});
  void Reset();

  const MotionNavigatorOptions& options() const;
  const MotionStep& last_step() const;
  // The features of the last frame (tracked and remembered).
  const std::vector<MotionFeature>& features() const;
  // Turn rate (rad/s, > 0 = left, as DriveCommand) that performs the last decision's rotation
  // over one decision interval.
  double TurnRate() const;

 private:
  MotionNavigator();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The paper's Fig. 6 view: each feature an arrow from where it was first seen to where it is now,
// green (safe, score >= 2/3), orange (sloped) or red (unsafe, score < 1/3), grey when unscored;
// the column borders, the three column means and the rotation written on the frame. RGB out.
Image8 AnnotateMotionFrame(const Image8& frame, const MotionStep& step,
                           const std::vector<MotionFeature>& features);

// One decision as a JSON object (frame, column scores and counts, rotation, flags); with
// `features`, also each feature's position, dv, v_y, score and column.
std::string MotionStepJson(const MotionStep& step,
                           const std::vector<MotionFeature>* features = nullptr);

// Frames from a directory of images (sorted by name; `left_*.png` only when there are any, as
// `terrafis sim render` writes) or from a video file.
class FrameSource {
 public:
  static std::unique_ptr<FrameSource> Open(const std::string& path, std::string* error);
  virtual ~FrameSource() = default;
  // Next frame as RGB; false at the end or on a read error (then error() is set).
  virtual bool Next(Image8* frame) = 0;
  virtual std::string error() const = 0;
  virtual std::string CurrentName() const = 0;  // file name, or "frame N" for videos
};

// The robot's sensors per frame from the truth.jsonl of `terrafis sim render` (its IMU and
// odometry fields only; the true pose is not read). Line i describes frame i.
bool ReadMotionSensors(const std::string& truth_jsonl, std::vector<MotionSensors>* sensors,
                       std::string* error);

// The `motion` controller for closed-loop drives: the navigator on the left / mono camera,
// odometry and IMU as sensors, driving at forward_speed and turning by the decisions. `options`
// are MotionNavigatorOptions keys plus `preset` (applied first), `config` (a YAML file read next),
// and for looking into a drive `log` (a file: one JSON line per decision, with its features) and
// `frames` (an existing directory: the annotated frame of every decision, decision_NNNNN.png).
std::unique_ptr<Controller> MakeMotionController(const ControllerOptions& options,
                                                 std::string* error);

}  // namespace terrafis::terrain
