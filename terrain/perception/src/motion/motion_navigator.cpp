// The monocular motion navigator of Ravari, Taghirad and Tamjidi (2009): per-feature motion
// measures from the shared tracker, fuzzy system 1 (feature scores), column means, fuzzy system 2
// (rotation), with the IMU discount, pitch correction and side memory described in the header.
#include "terrafis/terrain/motion_navigator.h"

#include <time.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>

#include "embedded_motion_rules.h"
#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"
#include "terrafis/terrain/feature_tracker.h"

namespace terrafis::terrain {
namespace {

// The stage costs are this thread's CPU time, so that they mean the same on a shared machine.
struct Clock {
  using time_point = double;
  static double now() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
  }
};
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = std::numbers::pi / 180.0;

double Seconds(double a, double b) { return b - a; }

// A compiled rule file with the input order the navigator feeds it.
struct CompiledRules {
  fis::Program program;
  std::unique_ptr<fis::Scratch> scratch;
  int input_a = 0, input_b = 1;  // where the navigator's two values go
  int output = 0;
  double output_min = 0, output_max = 1;
};

// path "" = the embedded text (shipped with the library, so that no rule file is needed at run
// time); otherwise the rule file at path.
bool CompileRules(const std::string& path, const char* embedded_name, const char* embedded_text,
                  const char* input_a, const char* input_b, const char* output, CompiledRules* out,
                  std::string* error) {
  const std::string name = path.empty() ? std::string(embedded_name) : path;
  fis::RulesFile file =
      path.empty() ? fis::ParseRules(embedded_text, name) : fis::ReadRulesFile(path);
  if (!file.ok()) {
    *error = fis::FormatAll(file.diagnostics());
    return false;
  }
  fis::CompileResult compiled = fis::Compile(file.model());
  if (!compiled.ok) {
    *error = fis::FormatAll(compiled.diagnostics);
    return false;
  }
  const fis::Program& p = compiled.program;
  out->input_a = p.FindInput(input_a);
  out->input_b = p.FindInput(input_b);
  out->output = p.FindOutput(output);
  if (p.num_inputs() != 2 || out->input_a < 0 || out->input_b < 0 || out->output < 0) {
    *error = name + ": error: the motion navigator needs exactly the inputs '" + input_a +
             "' and '" + input_b + "' and an output '" + output + "'";
    return false;
  }
  out->output_min = p.outputs()[out->output].min;
  out->output_max = p.outputs()[out->output].max;
  out->program = p;
  out->scratch = std::make_unique<fis::Scratch>(out->program);
  return true;
}

struct TrackState {
  double speed = 0;  // smoothed signed vertical speed (px/frame)
  bool has_speed = false;
  double first_pitch = 0;
  double last_x = 0, last_y = 0, last_score = kNaN;
  std::uint64_t seen_at = 0;  // update counter when last seen
};

struct Remembered {
  MotionFeature feature;
  double bearing = 0;   // rad, > 0 = right of the optical axis, when it was lost
  double yaw = 0;       // odometry heading when it was lost
  double x = 0, y = 0;  // odometry position when it was lost
  int frame = 0;        // frame it was lost on
};

}  // namespace

struct MotionNavigator::Impl {
  MotionNavigatorOptions options;
  std::unique_ptr<FeatureTracker> tracker;
  CompiledRules scoring, steering;
  std::unordered_map<std::uint64_t, TrackState> states;
  std::vector<Remembered> memory;
  std::vector<MotionFeature> features;
  std::vector<double> batch_in, batch_out;
  MotionStep step;
  int frames = 0;                 // since the start or the last reset
  int frames_since_decision = 0;  // since the last decision
  bool decision_pending = false;
  std::uint64_t update_counter = 0;
  double gyro_pitch = 0;  // integrated pitch rate since the start (rad)
  double last_time = -1;
  double steering_scale = 1;  // rules' rotation units -> degrees
  std::array<double, 3> smoothed_columns{0, 0, 0};
  bool has_smoothed_columns = false;
  std::array<double, 3> track_share_average{1, 1, 1};
  bool has_track_share_average = false;
  int last_turn_sign = 0;  // side of the last non-zero decision (+1 right, -1 left)

  void MakeTracker() {
    FeatureTrackerOptions t;
    t.max_features = options.max_features;
    t.min_distance = options.min_distance;
    t.redetect_below = options.redetect_below;
    t.max_forward_backward_error = options.max_forward_backward_error;
    t.quality_level = options.quality_level;
    tracker = std::make_unique<FeatureTracker>(t);
  }

  double Focal(int width) const { return 0.5 * width / std::tan(0.5 * options.hfov_deg * kDeg); }

  void Remember(const TrackState& s, std::uint64_t id, int width, const MotionSensors& sensors) {
    const double border = options.memory_border;
    if (!(s.last_x < border || s.last_x > width - 1 - border)) return;
    if (!std::isfinite(s.last_score)) return;
    Remembered r;
    r.feature.id = id;
    r.feature.x = s.last_x;
    r.feature.y = s.last_y;
    r.feature.score = s.last_score;
    r.feature.remembered = true;
    r.bearing = std::atan((s.last_x - 0.5 * (width - 1)) / Focal(width));
    r.yaw = sensors.has_odometry ? sensors.yaw : 0;
    r.x = sensors.x;
    r.y = sensors.y;
    r.frame = frames;
    memory.push_back(r);
  }

  // Turns the remembered features by the heading change since they were lost and drops expired
  // ones; the survivors are appended to `features`.
  void UpdateMemory(int width, const MotionSensors& sensors) {
    const double f = Focal(width);
    const double edge = 0.5 * options.hfov_deg * kDeg;
    const double limit = edge + options.memory_max_bearing_deg * kDeg;
    std::vector<Remembered> kept;
    for (Remembered& r : memory) {
      if (frames - r.frame > options.memory_frames) continue;
      double bearing = r.bearing;
      if (sensors.has_odometry) {
        // Turning left (yaw grows) moves what is fixed in the world to the right of the image.
        bearing += sensors.yaw - r.yaw;
        if (std::hypot(sensors.x - r.x, sensors.y - r.y) > options.memory_distance) continue;
      }
      if (std::abs(bearing) > limit) continue;
      r.feature.x = 0.5 * (width - 1) + f * std::tan(bearing);
      r.feature.prev_x = r.feature.x;
      r.feature.prev_y = r.feature.y;
      r.feature.first_x = r.feature.x;
      r.feature.first_y = r.feature.y;
      r.feature.column = r.feature.x < width / 3.0 ? 0 : (r.feature.x < 2.0 * width / 3.0 ? 1 : 2);
      features.push_back(r.feature);
      kept.push_back(r);
    }
    memory.swap(kept);
  }
};

MotionNavigator::MotionNavigator() : impl_(std::make_unique<Impl>()) {}
MotionNavigator::~MotionNavigator() = default;

std::unique_ptr<MotionNavigator> MotionNavigator::Create(const MotionNavigatorOptions& options,
                                                         std::string* error) {
  std::string why;
  if (!options.IsValid(&why)) {
    if (error) *error = "invalid motion options: " + why;
    return nullptr;
  }
  std::unique_ptr<MotionNavigator> nav(new MotionNavigator());
  Impl& m = *nav->impl_;
  m.options = options;
  std::string e;
  const bool avoid = options.steering_table == "avoid";
  if (!CompileRules(options.scoring_rules, detail::kMotionScoringRulesName,
                    detail::kMotionScoringRulesText, "dv", "v_y", "score", &m.scoring, &e) ||
      !CompileRules(
          options.steering_rules,
          avoid ? detail::kMotionSteeringAvoidRulesName : detail::kMotionSteeringRulesName,
          avoid ? detail::kMotionSteeringAvoidRulesText : detail::kMotionSteeringRulesText,
          "left_minus_middle", "right_minus_middle", "rotation", &m.steering, &e)) {
    if (error) *error = e;
    return nullptr;
  }
  const double half_range =
      std::max(std::abs(m.steering.output_min), std::abs(m.steering.output_max));
  m.steering_scale = half_range > 0 ? options.max_rotation_deg / half_range : 0;
  m.MakeTracker();
  return nav;
}

void MotionNavigator::Reset() {
  Impl& m = *impl_;
  m.tracker->Reset();
  m.states.clear();
  m.memory.clear();
  m.features.clear();
  m.step = MotionStep();
  m.frames = 0;
  m.frames_since_decision = 0;
  m.decision_pending = false;
  m.gyro_pitch = 0;
  m.last_time = -1;
  m.has_smoothed_columns = false;
  m.has_track_share_average = false;
  m.last_turn_sign = 0;
}

const MotionNavigatorOptions& MotionNavigator::options() const { return impl_->options; }
const MotionStep& MotionNavigator::last_step() const { return impl_->step; }
const std::vector<MotionFeature>& MotionNavigator::features() const { return impl_->features; }

double MotionNavigator::TurnRate() const {
  const Impl& m = *impl_;
  const double interval_s = m.options.decision_interval / m.options.frame_rate;
  return -m.step.rotation_deg * kDeg / interval_s;  // negative rotation = left = positive rate
}

const MotionStep& MotionNavigator::Update(const Image8& frame, const MotionSensors& sensors) {
  Impl& m = *impl_;
  const MotionNavigatorOptions& o = m.options;
  MotionStep& step = m.step;
  const double held_rotation = step.rotation_deg;
  step = MotionStep();
  step.frame = m.frames;
  step.rotation_deg = held_rotation;
  ++m.update_counter;

  const auto t0 = Clock::now();
  const std::vector<Track>& tracks = m.tracker->Update(frame);
  const auto t1 = Clock::now();
  step.tracking_seconds = Seconds(t0, t1);
  step.redetected = m.tracker->redetected_last_frame();
  step.tracks = static_cast<int>(tracks.size());

  const int width = frame.width, height = frame.height;
  const double f = m.Focal(width);
  step.discounted = o.imu_discount && sensors.has_imu &&
                    (std::abs(sensors.pitch_rate) > o.imu_max_rate_deg * kDeg ||
                     std::abs(sensors.roll_rate) > o.imu_max_rate_deg * kDeg);
  const bool correct_pitch = o.pitch_correction && sensors.has_imu;
  double dt = 1.0 / o.frame_rate;
  if (sensors.time >= 0 && m.last_time >= 0 && sensors.time > m.last_time)
    dt = sensors.time - m.last_time;
  const double pitch_step = correct_pitch && m.frames > 0 ? sensors.pitch_rate * dt : 0;
  m.gyro_pitch += pitch_step;
  m.last_time = sensors.time;

  // Motion measures of every live track.
  m.features.clear();
  m.batch_in.clear();
  std::vector<int> scored;  // indices into features of those fed to FIS 1
  for (const Track& t : tracks) {
    auto [it, inserted] = m.states.try_emplace(t.id);
    TrackState& s = it->second;
    if (inserted) s.first_pitch = m.gyro_pitch;
    s.seen_at = m.update_counter;
    if (t.age >= 1 && !step.discounted) {
      // A nose-up pitch moves the whole image down by about f * dpitch.
      const double dy = (t.y - t.prev_y) - f * pitch_step;
      s.speed = s.has_speed ? (1 - o.speed_smoothing) * s.speed + o.speed_smoothing * dy : dy;
      s.has_speed = true;
    }
    MotionFeature mf;
    mf.id = t.id;
    mf.x = t.x;
    mf.y = t.y;
    mf.prev_x = t.prev_x;
    mf.prev_y = t.prev_y;
    mf.first_x = t.first_x;
    mf.first_y = t.first_y;
    mf.age = t.age;
    double up_px = t.first_y - t.y;
    if (correct_pitch) up_px += f * (m.gyro_pitch - s.first_pitch);
    mf.dv = std::clamp(up_px / height, -1.0, 1.0);
    mf.v_y = s.has_speed ? std::abs(s.speed) : 0;
    mf.score = kNaN;
    mf.column = std::clamp(static_cast<int>(3.0 * t.x / width), 0, 2);
    if (t.age >= o.init_frames && s.has_speed) {
      scored.push_back(static_cast<int>(m.features.size()));
      m.batch_in.push_back(0);
      m.batch_in.push_back(0);
      double* row = &m.batch_in[m.batch_in.size() - 2];
      row[m.scoring.input_a] = mf.dv;
      row[m.scoring.input_b] = mf.v_y;
    }
    m.features.push_back(mf);
  }
  // Tracks that ended: remembered if they left through a side, forgotten otherwise.
  for (auto it = m.states.begin(); it != m.states.end();) {
    if (it->second.seen_at != m.update_counter) {
      if (o.memory) m.Remember(it->second, it->first, width, sensors);
      it = m.states.erase(it);
    } else {
      ++it;
    }
  }

  // Fuzzy system 1 over every scored feature at once.
  const auto t2 = Clock::now();
  const std::size_t rows = scored.size();
  const std::size_t outputs = m.scoring.program.num_outputs();
  m.batch_out.assign(rows * outputs, kNaN);
  if (rows > 0)
    fis::EvaluateBatch(m.scoring.program, m.batch_in.data(), rows, m.batch_out.data(),
                       *m.scoring.scratch);
  for (std::size_t i = 0; i < rows; ++i) {
    MotionFeature& mf = m.features[scored[i]];
    mf.score = m.batch_out[i * outputs + m.scoring.output];
    m.states[mf.id].last_score = mf.score;
  }
  const auto t3 = Clock::now();
  step.scoring_seconds = Seconds(t2, t3);
  for (const MotionFeature& mf : m.features) {
    TrackState& s = m.states[mf.id];
    s.last_x = mf.x;
    s.last_y = mf.y;
  }
  if (o.memory)
    m.UpdateMemory(width, sensors);
  else
    m.memory.clear();

  // Column means of the scored features (remembered ones included).
  std::array<double, 3> sum{0, 0, 0};
  for (const MotionFeature& mf : m.features) {
    if (mf.remembered) ++step.remembered;
    if (!std::isfinite(mf.score)) continue;
    sum[mf.column] += mf.score;
    ++step.column_count[mf.column];
  }
  for (int c = 0; c < 3; ++c)
    step.column_score[c] = step.column_count[c] >= o.min_column_features
                               ? sum[c] / step.column_count[c]
                               : o.empty_column_score;
  if (o.feature_deficit) {
    // Occupancy from the tracks that survived a frame, young ones included: the side columns'
    // features are younger (forward motion pushes them out of the view and new ones come in),
    // whereas on a smooth face even fresh detections are lost at once.
    std::array<int, 3> held{0, 0, 0};
    for (const MotionFeature& mf : m.features)
      if (!mf.remembered && mf.age >= 2) ++held[mf.column];
    const double mean_held = (held[0] + held[1] + held[2]) / 3.0;
    if (mean_held >= o.min_column_features) {
      std::array<double, 3> share{};
      for (int c = 0; c < 3; ++c) share[c] = held[c] / mean_held;
      std::array<double, 3> reference{1, 1, 1};
      if (o.deficit_history > 0) {
        if (!m.has_track_share_average) m.track_share_average = share;
        reference = m.track_share_average;
        for (int c = 0; c < 3; ++c)
          m.track_share_average[c] =
              (1 - o.deficit_history) * m.track_share_average[c] + o.deficit_history * share[c];
        m.has_track_share_average = true;
      }
      for (int c = o.deficit_middle_only ? 1 : 0; c < (o.deficit_middle_only ? 2 : 3); ++c) {
        if (share[c] >= reference[c] || reference[c] <= 0) continue;
        const double occupancy = share[c] / reference[c];
        step.column_score[c] =
            occupancy * step.column_score[c] + (1 - occupancy) * o.missing_feature_score;
      }
    }
  }
  // The paper feeds each frame's means; smoothing (an option) averages them over frames, and the
  // step reports what FIS 2 sees.
  if (o.column_smoothing < 1 && !step.discounted) {
    if (!m.has_smoothed_columns) m.smoothed_columns = step.column_score;
    for (int c = 0; c < 3; ++c)
      m.smoothed_columns[c] = (1 - o.column_smoothing) * m.smoothed_columns[c] +
                              o.column_smoothing * step.column_score[c];
    m.has_smoothed_columns = true;
  }
  if (o.column_smoothing < 1 && m.has_smoothed_columns) step.column_score = m.smoothed_columns;

  // Fuzzy system 2: a decision every decision_interval frames, none while initialising; a
  // decision that falls on a discounted frame waits for the next steady one.
  ++m.frames;
  step.initialising = m.frames <= o.init_frames;
  ++m.frames_since_decision;
  if (m.frames_since_decision >= o.decision_interval) m.decision_pending = true;
  if (step.initialising) m.decision_pending = false;
  const auto t4 = Clock::now();
  if (m.decision_pending && !step.discounted) {
    double in[2];
    in[m.steering.input_a] = step.column_score[0] - step.column_score[1];
    in[m.steering.input_b] = step.column_score[2] - step.column_score[1];
    std::vector<double> out(m.steering.program.num_outputs(), kNaN);
    fis::Evaluate(m.steering.program, in, out.data(), *m.steering.scratch);
    const double r = out[m.steering.output];
    step.rotation_deg = std::isfinite(r) ? r * m.steering_scale : 0;
    const double left_gain = in[m.steering.input_a], right_gain = in[m.steering.input_b];
    if (o.tie_break && left_gain > o.tie_break_margin && right_gain > o.tie_break_margin &&
        std::abs(step.rotation_deg) < 0.5 * o.max_rotation_deg) {
      int side = m.last_turn_sign != 0 ? m.last_turn_sign : 1;
      if (std::abs(left_gain - right_gain) >= 0.5 * o.tie_break_margin)
        side = right_gain > left_gain ? 1 : -1;
      step.rotation_deg = side * o.max_rotation_deg;
      step.tie_broken = true;
    }
    if (step.rotation_deg > 1e-9) m.last_turn_sign = 1;
    if (step.rotation_deg < -1e-9) m.last_turn_sign = -1;
    step.decided = true;
    m.decision_pending = false;
    m.frames_since_decision = 0;
  }
  step.steering_seconds = Seconds(t4, Clock::now());
  return step;
}

}  // namespace terrafis::terrain
