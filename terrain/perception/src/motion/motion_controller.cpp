// The `motion` controller of closed-loop drives: the navigator of Ravari et al. (2009) on the mono
// camera, with the robot's odometry and IMU as its sensors (never the simulator's truth).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>

#include "terrafis/terrain/motion_navigator.h"

namespace terrafis::terrain {
namespace {

class MotionController : public Controller {
 public:
  MotionController(std::unique_ptr<MotionNavigator> navigator, std::unique_ptr<std::ofstream> log,
                   std::string frames_dir)
      : navigator_(std::move(navigator)),
        log_(std::move(log)),
        frames_dir_(std::move(frames_dir)) {}

  std::string Name() const override { return "motion"; }

  DriveCommand Decide(const ControllerInput& input) override {
    DriveCommand command;
    if (!input.left) return command;  // nothing to see: stand still
    MotionSensors sensors;
    sensors.time = input.time;
    sensors.has_imu = true;
    sensors.pitch = input.imu.pitch;
    sensors.roll = input.imu.roll;
    sensors.pitch_rate = input.imu.pitch_rate;
    sensors.roll_rate = input.imu.roll_rate;
    sensors.has_odometry = true;
    sensors.x = input.odometry.x;
    sensors.y = input.odometry.y;
    sensors.yaw = input.odometry.yaw;
    const MotionStep& step = navigator_->Update(*input.left, sensors);
    const MotionNavigatorOptions& o = navigator_->options();
    ++frames_;
    tracks_ += step.tracks;
    remembered_ += step.remembered;
    if (step.discounted) ++discounted_;
    if (step.redetected) ++redetections_;
    if (step.decided) {
      if (!frames_dir_.empty()) {
        char name[32];
        std::snprintf(name, sizeof name, "/decision_%05d.png", input.frame);
        std::string ignored;
        WritePng(AnnotateMotionFrame(*input.left, step, navigator_->features()), frames_dir_ + name,
                 &ignored);
      }
      if (log_) {
        // The features too: the log is for finding out why a drive went where it did.
        *log_ << "{\"time\":" << input.time
              << ",\"odometry_yaw_deg\":" << input.odometry.yaw * 180.0 / std::numbers::pi
              << ",\"step\":" << MotionStepJson(step, &navigator_->features()) << "}\n";
      }
      ++decisions_;
      if (step.tie_broken) ++tie_breaks_;
      const double r = step.rotation_deg;
      abs_rotation_ += std::abs(r);
      const int sign = r > 1e-9 ? 1 : (r < -1e-9 ? -1 : 0);
      if (sign < 0) ++left_;
      if (sign > 0) ++right_;
      if (sign != 0 && last_sign_ != 0 && sign != last_sign_) ++reversals_;
      if (sign != 0) last_sign_ = sign;
    }
    // The rotation of a decision is spread over the decision interval at the frame rate the
    // controller actually sees (the drive loop's, measured from the frame times).
    double frame_dt = 1.0 / o.frame_rate;
    if (last_time_ >= 0 && input.time > last_time_) frame_dt = input.time - last_time_;
    last_time_ = input.time;
    const double interval = o.decision_interval * frame_dt;
    command.speed = o.forward_speed;
    command.turn_rate = -step.rotation_deg * std::numbers::pi / 180.0 / interval;
    return command;
  }

  std::map<std::string, double> Statistics() const override {
    const double f = frames_ > 0 ? frames_ : 1;
    const double d = decisions_ > 0 ? decisions_ : 1;
    return {{"decisions", decisions_},          {"left_decisions", left_},
            {"right_decisions", right_},        {"turn_reversals", reversals_},
            {"tie_breaks", tie_breaks_},        {"mean_abs_rotation_deg", abs_rotation_ / d},
            {"discounted_frames", discounted_}, {"redetections", redetections_},
            {"mean_tracks", tracks_ / f},       {"mean_remembered", remembered_ / f}};
  }

 private:
  std::unique_ptr<MotionNavigator> navigator_;
  std::unique_ptr<std::ofstream> log_;  // decision log (JSON lines), when asked for
  std::string frames_dir_;              // an annotated frame per decision, when asked for
  double last_time_ = -1;
  int last_sign_ = 0;
  double frames_ = 0, decisions_ = 0, left_ = 0, right_ = 0, reversals_ = 0, abs_rotation_ = 0;
  double tie_breaks_ = 0;
  double discounted_ = 0, redetections_ = 0, tracks_ = 0, remembered_ = 0;
};

}  // namespace

std::unique_ptr<Controller> MakeMotionController(const ControllerOptions& options,
                                                 std::string* error) {
  MotionNavigatorOptions o;
  // A preset replaces every option, so it goes first, then the config file, then the other keys.
  if (auto it = options.find("preset"); it != options.end()) {
    if (!SetMotionOption(it->first, it->second, &o, error)) return nullptr;
  }
  if (auto it = options.find("config"); it != options.end()) {
    if (!LoadMotionOptions(it->second, &o, error)) return nullptr;
  }
  std::unique_ptr<std::ofstream> log;
  if (auto it = options.find("log"); it != options.end()) {
    log = std::make_unique<std::ofstream>(it->second);
    if (!*log) {
      *error = "cannot write the motion decision log '" + it->second + "'";
      return nullptr;
    }
  }
  for (const auto& [key, value] : options) {
    if (key == "preset" || key == "config" || key == "log" || key == "frames") continue;
    if (!SetMotionOption(key, value, &o, error)) return nullptr;
  }
  std::unique_ptr<MotionNavigator> navigator = MotionNavigator::Create(o, error);
  if (!navigator) return nullptr;
  std::string frames_dir;
  if (auto it = options.find("frames"); it != options.end()) frames_dir = it->second;
  return std::make_unique<MotionController>(std::move(navigator), std::move(log), frames_dir);
}

}  // namespace terrafis::terrain
