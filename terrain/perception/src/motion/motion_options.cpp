// The motion navigator's options: validity, one table of keys shared by config files (flat YAML)
// and `--set key=value`, so that every parameter can be set from the command line or a file.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <variant>

#include "terrafis/terrain/motion_navigator.h"

namespace terrafis::terrain {
namespace {

using Options = MotionNavigatorOptions;
using Field =
    std::variant<int Options::*, double Options::*, bool Options::*, std::string Options::*>;

struct Key {
  const char* name;
  Field field;
};

const std::vector<Key>& Keys() {
  static const std::vector<Key> keys = {
      {"max_features", &Options::max_features},
      {"min_distance", &Options::min_distance},
      {"redetect_below", &Options::redetect_below},
      {"init_frames", &Options::init_frames},
      {"max_forward_backward_error", &Options::max_forward_backward_error},
      {"quality_level", &Options::quality_level},
      {"speed_smoothing", &Options::speed_smoothing},
      {"decision_interval", &Options::decision_interval},
      {"max_rotation_deg", &Options::max_rotation_deg},
      {"forward_speed", &Options::forward_speed},
      {"frame_rate", &Options::frame_rate},
      {"min_column_features", &Options::min_column_features},
      {"empty_column_score", &Options::empty_column_score},
      {"column_smoothing", &Options::column_smoothing},
      {"tie_break", &Options::tie_break},
      {"tie_break_margin", &Options::tie_break_margin},
      {"feature_deficit", &Options::feature_deficit},
      {"missing_feature_score", &Options::missing_feature_score},
      {"deficit_history", &Options::deficit_history},
      {"deficit_middle_only", &Options::deficit_middle_only},
      {"scoring_rules", &Options::scoring_rules},
      {"steering_table", &Options::steering_table},
      {"steering_rules", &Options::steering_rules},
      {"imu_discount", &Options::imu_discount},
      {"imu_max_rate_deg", &Options::imu_max_rate_deg},
      {"pitch_correction", &Options::pitch_correction},
      {"hfov_deg", &Options::hfov_deg},
      {"memory", &Options::memory},
      {"memory_frames", &Options::memory_frames},
      {"memory_max_bearing_deg", &Options::memory_max_bearing_deg},
      {"memory_distance", &Options::memory_distance},
      {"memory_border", &Options::memory_border},
  };
  return keys;
}

bool ParseInt(const std::string& text, int* value) {
  std::size_t used = 0;
  try {
    const long v = std::stol(text, &used);
    if (used != text.size() || v < -1000000000L || v > 1000000000L) return false;
    *value = static_cast<int>(v);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

bool ParseDouble(const std::string& text, double* value) {
  std::size_t used = 0;
  try {
    const double v = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(v)) return false;
    *value = v;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

bool ParseBool(const std::string& text, bool* value) {
  if (text == "true" || text == "1" || text == "on" || text == "yes") {
    *value = true;
    return true;
  }
  if (text == "false" || text == "0" || text == "off" || text == "no") {
    *value = false;
    return true;
  }
  return false;
}

std::string FormatDouble(double v) {
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

std::string JoinedKeys() {
  std::string all;
  for (const Key& k : Keys()) {
    if (!all.empty()) all += ", ";
    all += k.name;
  }
  return all + ", preset";
}

}  // namespace

bool MotionNavigatorOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (max_features < 1) return fail("max_features must be at least 1");
  if (!(min_distance >= 1)) return fail("min_distance must be at least 1 px");
  if (redetect_below < 0 || redetect_below > max_features)
    return fail("redetect_below must be in [0, max_features]");
  if (init_frames < 1) return fail("init_frames must be at least 1");
  if (!(max_forward_backward_error > 0)) return fail("max_forward_backward_error must be > 0");
  if (!(quality_level > 0 && quality_level < 1)) return fail("quality_level must be in (0, 1)");
  if (!(speed_smoothing > 0 && speed_smoothing <= 1))
    return fail("speed_smoothing must be in (0, 1]");
  if (decision_interval < 1) return fail("decision_interval must be at least 1 frame");
  if (!(max_rotation_deg > 0 && max_rotation_deg <= 45))
    return fail("max_rotation_deg must be in (0, 45]");
  if (!(forward_speed >= 0 && forward_speed <= 10)) return fail("forward_speed must be in [0, 10]");
  if (!(frame_rate > 0 && frame_rate <= 1000)) return fail("frame_rate must be in (0, 1000]");
  if (min_column_features < 1) return fail("min_column_features must be at least 1");
  if (!(empty_column_score >= 0 && empty_column_score <= 1))
    return fail("empty_column_score must be in [0, 1]");
  if (!(column_smoothing > 0 && column_smoothing <= 1))
    return fail("column_smoothing must be in (0, 1]");
  if (!(tie_break_margin >= 0 && tie_break_margin <= 1))
    return fail("tie_break_margin must be in [0, 1]");
  if (!(missing_feature_score >= 0 && missing_feature_score <= 1))
    return fail("missing_feature_score must be in [0, 1]");
  if (steering_table != "avoid" && steering_table != "paper")
    return fail("steering_table must be avoid or paper");
  if (!(imu_max_rate_deg > 0)) return fail("imu_max_rate_deg must be > 0");
  if (!(hfov_deg > 1 && hfov_deg < 179)) return fail("hfov_deg must be in (1, 179)");
  if (memory_frames < 1) return fail("memory_frames must be at least 1");
  if (!(memory_max_bearing_deg > 0 && memory_max_bearing_deg < 90))
    return fail("memory_max_bearing_deg must be in (0, 90)");
  if (!(memory_distance > 0)) return fail("memory_distance must be > 0");
  if (!(memory_border >= 0)) return fail("memory_border must be >= 0");
  if (!(deficit_history >= 0 && deficit_history <= 1))
    return fail("deficit_history must be in [0, 1]");
  return true;
}

std::vector<std::string> MotionOptionKeys() {
  std::vector<std::string> names;
  for (const Key& k : Keys()) names.emplace_back(k.name);
  return names;
}

MotionNavigatorOptions PaperMotionOptions() {
  MotionNavigatorOptions o;
  o.max_rotation_deg = 1;
  o.column_smoothing = 1;
  o.tie_break = false;
  o.feature_deficit = false;
  o.steering_table = "paper";
  o.pitch_correction = false;
  o.imu_discount = false;
  o.memory = false;
  return o;
}

bool SetMotionOption(const std::string& key, const std::string& value,
                     MotionNavigatorOptions* options, std::string* error) {
  if (key == "preset") {
    if (value == "default") {
      *options = MotionNavigatorOptions();
    } else if (value == "paper") {
      *options = PaperMotionOptions();
    } else {
      if (error) *error = "motion option preset: '" + value + "' is not default or paper";
      return false;
    }
    return true;
  }
  for (const Key& k : Keys()) {
    if (key != k.name) continue;
    bool ok = std::visit(
        [&](auto member) {
          using T = std::remove_reference_t<decltype(options->*member)>;
          if constexpr (std::is_same_v<T, int>) {
            return ParseInt(value, &(options->*member));
          } else if constexpr (std::is_same_v<T, double>) {
            return ParseDouble(value, &(options->*member));
          } else if constexpr (std::is_same_v<T, bool>) {
            return ParseBool(value, &(options->*member));
          } else {
            options->*member = value;
            return true;
          }
        },
        k.field);
    if (!ok && error) {
      const char* kind = std::visit(
          [&](auto member) -> const char* {
            using T = std::remove_reference_t<decltype(options->*member)>;
            if constexpr (std::is_same_v<T, int>) return "an integer";
            if constexpr (std::is_same_v<T, double>) return "a finite number";
            if constexpr (std::is_same_v<T, bool>) return "true or false";
            return "text";
          },
          k.field);
      *error = "motion option " + key + ": '" + value + "' is not " + kind;
    }
    return ok;
  }
  if (error) *error = "unknown motion option '" + key + "' (options: " + JoinedKeys() + ")";
  return false;
}

bool LoadMotionOptions(const std::string& path, MotionNavigatorOptions* options,
                       std::string* error) {
  std::ifstream in(path);
  if (!in) {
    if (error) *error = path + ": error: cannot open motion options file";
    return false;
  }
  std::stringstream text;
  text << in.rdbuf();
  auto located = [&](const YAML::Mark& mark, const std::string& message) {
    if (error)
      *error = path + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1) +
               ": error: " + message;
    return false;
  };
  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    return located(e.mark, e.msg);
  }
  if (root.IsNull()) return true;  // an empty file changes nothing
  if (!root.IsMap()) return located(root.Mark(), "expected a map of option: value");
  MotionNavigatorOptions updated = *options;
  for (const auto& entry : root) {
    const std::string key = entry.first.as<std::string>("");
    if (!entry.second.IsScalar()) return located(entry.second.Mark(), key + ": expected a value");
    std::string why;
    if (!SetMotionOption(key, entry.second.Scalar(), &updated, &why))
      return located(entry.first.Mark(), why);
  }
  std::string why;
  if (!updated.IsValid(&why)) return located(root.Mark(), why);
  *options = updated;
  return true;
}

std::string MotionOptionsYaml(const MotionNavigatorOptions& options) {
  std::string out;
  for (const Key& k : Keys()) {
    out += k.name;
    out += ": ";
    out += std::visit(
        [&](auto member) -> std::string {
          const auto& v = options.*member;
          using T = std::remove_cvref_t<decltype(v)>;
          if constexpr (std::is_same_v<T, int>) return std::to_string(v);
          if constexpr (std::is_same_v<T, double>) return FormatDouble(v);
          if constexpr (std::is_same_v<T, bool>) return v ? "true" : "false";
          if constexpr (std::is_same_v<T, std::string>) return v.empty() ? "\"\"" : "\"" + v + "\"";
        },
        k.field);
    out += "\n";
  }
  return out;
}

}  // namespace terrafis::terrain
