// The controllers `terrafis sim drive --controller NAME` knows: baselines here, navigators from
// their own folders. An explicit table, because self-registering objects are dropped when a static
// library is linked.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "terrafis/sim/drive.h"
#include "terrafis/terrain/motion_navigator.h"
#include "terrafis/terrain/path_follower.h"

namespace terrafis::terrain {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

// Reads a numeric option; false with "NAME: ..." when it is not a number.
bool NumberOption(const ControllerOptions& options, const std::string& key, double* value,
                  std::string* error) {
  auto it = options.find(key);
  if (it == options.end()) return true;
  try {
    std::size_t used = 0;
    const double v = std::stod(it->second, &used);
    if (used != it->second.size() || !std::isfinite(v)) throw std::invalid_argument(key);
    *value = v;
    return true;
  } catch (const std::exception&) {
    if (error) *error = "option '" + key + "': not a number: '" + it->second + "'";
    return false;
  }
}

bool OnlyKnownOptions(const ControllerOptions& options, const std::vector<std::string>& known,
                      const std::string& controller, std::string* error) {
  for (const auto& [key, value] : options) {
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      if (error) *error = "controller '" + controller + "' has no option '" + key + "'";
      return false;
    }
  }
  return true;
}

// The baseline of the evaluations: drives straight ahead at a constant speed, blind.
class StraightController : public Controller {
 public:
  explicit StraightController(double speed) : speed_(speed) {}
  std::string Name() const override { return "straight"; }
  DriveCommand Decide(const ControllerInput& input) override {
    const double speed = speed_ > 0 ? speed_ : input.mission->cruise_speed;
    return DriveCommand{speed, 0};
  }

 private:
  double speed_;
};

// Pure pursuit along the scenario's route on odometry: the scripted driver of teaching runs.
class RouteController : public Controller {
 public:
  explicit RouteController(double speed) : speed_(speed) {}
  std::string Name() const override { return "route"; }
  DriveCommand Decide(const ControllerInput& input) override {
    const Mission& m = *input.mission;
    const double speed = speed_ > 0 ? speed_ : m.cruise_speed;
    return FollowRoute(input.odometry, m.route, speed, m.max_turn_rate_deg * kDeg, &next_);
  }

 private:
  double speed_;
  std::size_t next_ = 0;
};

using Factory = std::unique_ptr<Controller> (*)(const ControllerOptions&, std::string*);

// The baselines take one option, `speed` (m/s; default: the scenario's drive speed).
template <class BaselineController>
std::unique_ptr<Controller> MakeBaseline(const ControllerOptions& options, std::string* error) {
  double speed = 0;
  const std::string name = BaselineController(0).Name();
  if (!OnlyKnownOptions(options, {"speed"}, name, error) ||
      !NumberOption(options, "speed", &speed, error))
    return nullptr;
  return std::make_unique<BaselineController>(speed);
}

struct Entry {
  const char* name;
  Factory make;
};

// One line per controller.
const Entry kControllers[] = {
    {"straight", MakeBaseline<StraightController>},
    {"route", MakeBaseline<RouteController>},
    {"motion", MakeMotionController},
    {"follow", MakeFollowController},
};

}  // namespace

std::unique_ptr<Controller> MakeController(const std::string& name,
                                           const ControllerOptions& options, std::string* error) {
  for (const Entry& e : kControllers) {
    if (name == e.name) return e.make(options, error);
  }
  if (error) {
    std::string known;
    for (const Entry& e : kControllers) known += (known.empty() ? "" : ", ") + std::string(e.name);
    *error = "unknown controller '" + name + "' (known: " + known + ")";
  }
  return nullptr;
}

std::vector<std::string> ControllerNames() {
  std::vector<std::string> names;
  for (const Entry& e : kControllers) names.push_back(e.name);
  return names;
}

}  // namespace terrafis::terrain
