// The `follow` controller (Chen & Birchfield 2009): the replay PathFollower behind the Controller
// interface, configured by key=value settings.
#include <cmath>
#include <cstdlib>

#include "terrafis/terrain/path_follower.h"

namespace terrafis::terrain {

namespace {

class FollowController : public Controller {
 public:
  FollowController(const TaughtPath& path, const FollowerOptions& options)
      : follower_(path, options) {}
  std::string Name() const override { return "follow"; }
  DriveCommand Decide(const ControllerInput& input) override {
    if (!input.left) return {};
    return follower_.Update(*input.left, input.odometry).command;
  }
  std::map<std::string, double> Statistics() const override { return follower_.Statistics(); }

 private:
  PathFollower follower_;
};

bool ParseNumber(const std::string& key, const std::string& text, double* value,
                 std::string* error) {
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(*value)) {
    if (error) *error = "follow: --set " + key + "=" + text + ": not a number";
    return false;
  }
  return true;
}

}  // namespace

std::unique_ptr<Controller> MakeFollowController(const ControllerOptions& options,
                                                 std::string* error) {
  FollowerOptions fo;
  std::string taught;
  for (const auto& [key, value] : options) {
    double v = 0;
    if (key == "taught") {
      taught = value;
      continue;
    }
    if (!ParseNumber(key, value, &v, error)) return nullptr;
    if (key == "gamma") {
      fo.gamma = v;
    } else if (key == "eta") {
      fo.eta = v;
    } else if (key == "turn_gain") {
      fo.turn_gain = v;
    } else if (key == "speed") {
      fo.speed = v;
    } else if (key == "parallax_weight") {
      fo.parallax_weight = v;
    } else if (key == "roll") {
      fo.roll_compensation = v != 0;
    } else if (key == "roll_rows") {
      fo.roll_from_rows = v != 0;
    } else {
      if (error)
        *error =
            "follow: unknown setting '" + key +
            "' (known: taught, gamma, eta, turn_gain, speed, parallax_weight, roll, roll_rows)";
      return nullptr;
    }
  }
  if (taught.empty()) {
    if (error) *error = "follow: needs --set taught=PATH.tfpath";
    return nullptr;
  }
  std::string why;
  if (!fo.IsValid(&why)) {
    if (error) *error = "follow: " + why;
    return nullptr;
  }
  TaughtPath path;
  if (!LoadTaughtPath(taught, &path, error)) return nullptr;
  return std::make_unique<FollowController>(path, fo);
}

}  // namespace terrafis::terrain
