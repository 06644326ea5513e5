// The evaluation protocol of Chen & Birchfield (2009), section 6, in the simulator: per path ten
// replays from the taught start with fresh odometry noise (accuracy = RMS distance of the final
// positions to the taught end, repeatability = their standard deviation), the lateral error along
// the path, replays from lateral offsets (does the error halve within 20 m?) and rough-terrain
// replays with and without roll compensation. Behind `terrafis follow evaluate`.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "terrafis/sim/path_follow_sim.h"
#include "terrafis/terrain/atomic_file.h"

namespace terrafis::terrain {

namespace fs = std::filesystem;

bool EvaluationOptions::IsValid(std::string* why) const {
  if (replays < 1) {
    if (why) *why = "replays must be at least 1";
    return false;
  }
  if (!(std::abs(added_roll) < 0.5)) {
    if (why) *why = "added_roll must be below 0.5 rad";
    return false;
  }
  return follower.IsValid(why);
}

namespace {

struct Taught {
  Scenario scenario;
  TeachRun run;
};

struct Summary {
  double accuracy = 0, repeatability = 0, max_final_error = 0;
  double lateral_rms = 0, lateral_max = 0;
  int finished = 0, replays = 0, collisions = 0;
  double transitions = 0, forced = 0, final_by_length = 0, mean_roll_deg = 0;
};

std::string F2(double v) {
  if (std::isnan(v)) return "—";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

Summary Summarise(const Taught& t, const std::vector<ReplayRun>& runs) {
  Summary s;
  const Pose& end = t.run.truth.back();
  double mx = 0, my = 0, sq = 0, lat_sq = 0;
  int lat_n = 0;
  for (const auto& r : runs) {
    mx += r.final_pose.x;
    my += r.final_pose.y;
    const double e = std::hypot(r.final_pose.x - end.x, r.final_pose.y - end.y);
    sq += e * e;
    s.max_final_error = std::max(s.max_final_error, e);
    s.finished += r.finished;
    s.collisions += r.collisions;
    s.transitions +=
        r.statistics.count("milestone_transitions") ? r.statistics.at("milestone_transitions") : 0;
    s.forced +=
        r.statistics.count("forced_transitions") ? r.statistics.at("forced_transitions") : 0;
    s.final_by_length +=
        r.statistics.count("final_stop_by_length") ? r.statistics.at("final_stop_by_length") : 0;
    s.mean_roll_deg +=
        r.statistics.count("mean_abs_roll_deg") ? r.statistics.at("mean_abs_roll_deg") : 0;
    for (const auto& p : r.truth) {
      double lateral = 0;
      LateralError(t.run.truth, p.x, p.y, &lateral, nullptr);
      lat_sq += lateral * lateral;
      ++lat_n;
      s.lateral_max = std::max(s.lateral_max, std::abs(lateral));
    }
  }
  const double n = static_cast<double>(runs.size());
  s.replays = static_cast<int>(runs.size());
  mx /= n;
  my /= n;
  double var = 0;
  for (const auto& r : runs)
    var += std::pow(r.final_pose.x - mx, 2) + std::pow(r.final_pose.y - my, 2);
  s.accuracy = std::sqrt(sq / n);
  s.repeatability = std::sqrt(var / n);
  s.lateral_rms = lat_n ? std::sqrt(lat_sq / lat_n) : 0;
  s.transitions /= n;
  s.forced /= n;
  s.final_by_length /= n;
  s.mean_roll_deg /= n;
  return s;
}

nlohmann::json SummaryJson(const Summary& s) {
  return {{"accuracy_m", s.accuracy},
          {"repeatability_m", s.repeatability},
          {"max_final_error_m", s.max_final_error},
          {"lateral_rms_m", s.lateral_rms},
          {"lateral_max_m", s.lateral_max},
          {"finished", s.finished},
          {"replays", s.replays},
          {"collisions", s.collisions},
          {"milestone_transitions", s.transitions},
          {"forced_transitions", s.forced},
          {"final_stop_by_length", s.final_by_length},
          {"mean_abs_roll_deg", s.mean_roll_deg}};
}

// Per-frame record of one replay (the decisions next to the true pose), for reading a replay
// back: where it left the path and what the funnel lane and eq. 4 did there.
bool WriteSteps(const Taught& t, const ReplayRun& r, const std::string& file, std::string* error) {
  std::ostringstream csv;
  csv << "frame,x,y,yaw_deg,along,lateral,segment,features,turn_rate_deg,theta_visual_deg,"
         "theta_odometry_deg,roll_deg,true_roll_deg,delta,delta_previous,distance,switched,"
         "forced\n";
  constexpr double kDeg = 180 / std::numbers::pi;
  for (std::size_t i = 0; i < r.steps.size() && i < r.truth.size(); ++i) {
    const auto& p = r.truth[i];
    const auto& s = r.steps[i];
    double lateral = 0, along = 0;
    LateralError(t.run.truth, p.x, p.y, &lateral, &along);
    char row[400];
    std::snprintf(
        row, sizeof row,
        "%zu,%.3f,%.3f,%.2f,%.3f,%.3f,%d,%d,%.3f,%.3f,%.3f,%.3f,%.3f,%.4f,%.4f,%.3f,%d,%d\n", i,
        p.x, p.y, p.yaw * kDeg, along, lateral, s.segment, s.features, s.command.turn_rate * kDeg,
        s.theta_visual * kDeg, s.theta_odometry * kDeg, s.roll * kDeg, p.roll * kDeg, s.delta,
        s.delta_previous, s.distance, s.switched ? 1 : 0, s.forced ? 1 : 0);
    csv << row;
  }
  return WriteFileAtomically(file, csv.str(), error);
}

bool Replays(const Taught& t, const FollowerOptions& follower, int count, std::uint64_t first_seed,
             bool roll, const std::string& steps_dir, std::vector<ReplayRun>* runs,
             std::string* error, double added_roll = 0) {
  for (int i = 0; i < count; ++i) {
    ReplayRunOptions o;
    o.added_roll = added_roll;
    o.follower = follower;
    o.noise_seed = first_seed + i;
    o.follower.roll_compensation = roll;
    ReplayRun r;
    if (!ReplayInSimulator(t.scenario, t.run.path, t.run.truth, o, &r, error)) return false;
    if (!steps_dir.empty() &&
        !WriteSteps(t, r,
                    (fs::path(steps_dir) /
                     (t.scenario.name + (added_roll != 0 ? "_addedroll" : "") +
                      (roll ? "" : "_noroll") + "_" + std::to_string(o.noise_seed) + ".csv"))
                        .string(),
                    error))
      return false;
    runs->push_back(std::move(r));
  }
  return true;
}

}  // namespace

bool RunFollowEvaluation(const EvaluationOptions& options, std::string* report,
                         std::string* error) {
  std::string why;
  if (!options.IsValid(&why)) {
    if (error) *error = why;
    return false;
  }
  std::vector<std::string> names = options.scenarios;
  if (names.empty()) names = {"follow_indoor", "follow_paved", "follow_rough"};
  if (names.size() == 1 && names[0] == "none") names.clear();  // only the offset / roll studies
  // With an output directory, every replay's per-frame record and every taught path go there too.
  std::string steps_dir;
  if (!options.out_dir.empty()) {
    steps_dir = (fs::path(options.out_dir) / "steps").string();
    std::error_code ec;
    fs::create_directories(steps_dir, ec);
    if (ec) {
      if (error) *error = steps_dir + ": cannot create directory: " + ec.message();
      return false;
    }
  }
  std::map<std::string, Taught> taught;
  auto teach = [&](const std::string& name) -> const Taught* {
    auto it = taught.find(name);
    if (it != taught.end()) return &it->second;
    Taught t;
    if (!LoadScenario(ResolveScenarioPath(name), &t.scenario, error)) return nullptr;
    TeachRunOptions teach_options;
    teach_options.max_turn_rate_deg = options.teach_turn_rate_deg;
    if (!TeachInSimulator(t.scenario, teach_options, &t.run, error)) return nullptr;
    if (!steps_dir.empty() &&
        !SaveTaughtPath(t.run.path, (fs::path(steps_dir) / (name + ".tfpath")).string(), error))
      return nullptr;
    return &taught.emplace(name, std::move(t)).first->second;
  };
  // Paper, Table 1 ("Combination (this work)"): accuracy / repeatability in metres.
  const std::map<std::string, std::pair<double, double>> paper = {{"follow_indoor", {0.14, 0.08}},
                                                                  {"follow_paved", {0.60, 0.55}},
                                                                  {"follow_rough", {1.47, 0.66}}};

  nlohmann::json json;
  std::ostringstream md;
  md << "### Accuracy and repeatability (" << options.replays
     << " replays per path from the taught start, odometry noise per replay)\n\n";
  md << "| path | length (m) | segments | accuracy (m) | repeatability (m) | max final error (m) | "
        "lateral RMS / max (m) | finished | transitions eq. 4 / forced / end by length | paper "
        "acc. / "
        "rep. (m) |\n";
  md << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  std::map<std::string, std::vector<ReplayRun>> with_roll;
  for (const auto& name : names) {
    const Taught* t = teach(name);
    if (!t) return false;
    auto& runs = with_roll[name];
    if (!Replays(*t, options.follower, options.replays, 1001, true, steps_dir, &runs, error))
      return false;
    const Summary s = Summarise(*t, runs);
    const auto p = paper.count(name) ? paper.at(name) : std::pair<double, double>{NAN, NAN};
    md << "| " << name << " | " << F2(t->run.path.Length()) << " | " << t->run.path.segments.size()
       << " | " << F2(s.accuracy) << " | " << F2(s.repeatability) << " | " << F2(s.max_final_error)
       << " | " << F2(s.lateral_rms) << " / " << F2(s.lateral_max) << " | " << s.finished << "/"
       << s.replays << " | " << F2(s.transitions) << " / " << F2(s.forced) << " / "
       << F2(s.final_by_length) << " | "
       << (std::isnan(p.first) ? "—" : F2(p.first) + " / " + F2(p.second)) << " |\n";
    json["paths"][name] = SummaryJson(s);
    json["paths"][name]["length_m"] = t->run.path.Length();
    json["paths"][name]["segments"] = t->run.path.segments.size();
  }

  // Lateral offsets: start beside the taught start, aimed at the taught path 50 m ahead (the
  // background distance) so that the views overlap.
  if (!options.offsets.empty()) {
    const Taught* t = teach(options.offset_scenario);
    if (!t) return false;
    md << "\n### Lateral start offsets (" << options.offset_scenario
       << ", facing the point 50 m straight ahead of the taught start)\n\n";
    md << "| offset (m) | lateral error after 10 / 20 / 30 m (m) | halved after (m) | final error "
          "(m) | finished |\n| --- | --- | --- | --- | --- |\n";
    int index = 0;
    for (double offset : options.offsets) {
      ReplayRunOptions o;
      o.follower = options.follower;
      o.noise_seed = options.offset_seed + index++;
      o.lateral_offset = offset;
      o.heading_offset = std::nan("");
      ReplayRun r;
      if (!ReplayInSimulator(t->scenario, t->run.path, t->run.truth, o, &r, error)) return false;
      if (!steps_dir.empty() &&
          !WriteSteps(*t, r,
                      (fs::path(steps_dir) / (t->scenario.name + "_offset_" + F2(offset) + ".csv"))
                          .string(),
                      error))
        return false;
      double at[3] = {NAN, NAN, NAN}, halved = NAN;
      const double marks[3] = {10, 20, 30};
      nlohmann::json series = nlohmann::json::array();
      for (const auto& p : r.truth) {
        double lateral = 0, along = 0;
        LateralError(t->run.truth, p.x, p.y, &lateral, &along);
        series.push_back({along, lateral});
        for (int k = 0; k < 3; ++k)
          if (std::isnan(at[k]) && along >= marks[k]) at[k] = lateral;
        if (offset > 0 && std::isnan(halved) && std::abs(lateral) <= offset / 2) halved = along;
      }
      const Pose& end = t->run.truth.back();
      const double final_error = std::hypot(r.final_pose.x - end.x, r.final_pose.y - end.y);
      md << "| " << F2(offset) << " | " << F2(at[0]) << " / " << F2(at[1]) << " / " << F2(at[2])
         << " | " << (offset > 0 ? (std::isnan(halved) ? "never" : F2(halved)) : "—") << " | "
         << F2(final_error) << " | " << (r.finished ? "yes" : "no") << " |\n";
      json["offsets"].push_back({{"offset_m", offset},
                                 {"halved_after_m", std::isnan(halved) ? nlohmann::json(nullptr)
                                                                       : nlohmann::json(halved)},
                                 {"final_error_m", final_error},
                                 {"finished", r.finished},
                                 {"lateral_vs_along", series}});
    }
  }

  // Roll compensation on rough terrain.
  if (!options.rough_scenario.empty()) {
    const Taught* t = teach(options.rough_scenario);
    if (!t) return false;
    auto& on = with_roll[options.rough_scenario];
    if (on.empty() &&
        !Replays(*t, options.follower, options.replays, 1001, true, steps_dir, &on, error))
      return false;
    std::vector<ReplayRun> off;
    if (!Replays(*t, options.follower, options.replays, 1001, false, steps_dir, &off, error))
      return false;
    const Summary a = Summarise(*t, on), b = Summarise(*t, off);
    md << "\n### Roll compensation (" << options.rough_scenario << ", same noise seeds)\n\n";
    md << "| roll removal | accuracy (m) | repeatability (m) | lateral RMS / max (m) | mean |roll| "
          "removed (deg) |\n| --- | --- | --- | --- | --- |\n";
    md << "| RANSAC over pairs | " << F2(a.accuracy) << " | " << F2(a.repeatability) << " | "
       << F2(a.lateral_rms) << " / " << F2(a.lateral_max) << " | " << F2(a.mean_roll_deg) << " |\n";
    md << "| none | " << F2(b.accuracy) << " | " << F2(b.repeatability) << " | "
       << F2(b.lateral_rms) << " / " << F2(b.lateral_max) << " | — |\n";
    json["roll"]["with"] = SummaryJson(a);
    json["roll"]["without"] = SummaryJson(b);
    if (options.added_roll != 0) {
      // The same replays with the camera rolled on top of the terrain's (see ReplayRunOptions).
      std::vector<ReplayRun> added_on, added_off;
      if (!Replays(*t, options.follower, options.replays, 1001, true, steps_dir, &added_on, error,
                   options.added_roll) ||
          !Replays(*t, options.follower, options.replays, 1001, false, steps_dir, &added_off, error,
                   options.added_roll))
        return false;
      const Summary c = Summarise(*t, added_on), d = Summarise(*t, added_off);
      const std::string label =
          "camera rolled ±" + F2(options.added_roll * 180 / std::numbers::pi) + "° more, ";
      md << "| " << label << "RANSAC over pairs | " << F2(c.accuracy) << " | "
         << F2(c.repeatability) << " | " << F2(c.lateral_rms) << " / " << F2(c.lateral_max) << " | "
         << F2(c.mean_roll_deg) << " |\n";
      md << "| " << label << "none | " << F2(d.accuracy) << " | " << F2(d.repeatability) << " | "
         << F2(d.lateral_rms) << " / " << F2(d.lateral_max) << " | — |\n";
      json["roll"]["added_roll_deg"] = options.added_roll * 180 / std::numbers::pi;
      json["roll"]["added_with"] = SummaryJson(c);
      json["roll"]["added_without"] = SummaryJson(d);
    }
  }

  *report = md.str();
  if (!options.out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(options.out_dir, ec);
    if (!WriteFileAtomically((fs::path(options.out_dir) / "report.md").string(), *report, error) ||
        !WriteFileAtomically((fs::path(options.out_dir) / "report.json").string(),
                             json.dump(1) + "\n", error))
      return false;
  }
  return true;
}

}  // namespace terrafis::terrain
