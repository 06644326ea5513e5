// The tuner's reports: a brief line per phase, the full text report and the JSON report.
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "terrafis/tuner/tuner.h"

namespace terrafis::tuner {
namespace {

std::string Printf(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string Printf(const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof buffer, format, args);
  va_end(args);
  return buffer;
}

// JSON has no NaN: a NaN rating (no rule fired) is written as null.
nlohmann::json Number(double value) {
  if (std::isnan(value)) return nullptr;
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return value;
}

std::string PhaseLine(const PhaseSummary& p) {
  return Printf(
      "phase %s: PI %.6g -> %.6g (%.1f %% better) on %d samples, %d iterations, %.3f s, %s",
      ToString(p.phase), p.initial_pi, p.final_pi, p.relative_improvement_percent, p.samples,
      p.iterations, p.seconds, p.stop_message.c_str());
}

std::string FoldsLine(const PhaseSummary& p) {
  return Printf(
      "  %zu-fold cross-validation, PI per sample: held-out %.4g (nominal system %.4g), "
      "training %.4g\n",
      p.folds.size(), p.held_out_pi_per_sample, p.held_out_pi_per_sample_nominal,
      p.training_pi_per_sample);
}

}  // namespace

std::string Summary::BriefReport() const {
  if (!ok) return "tuning did not run: " + error + "\n";
  std::string out;
  for (const PhaseSummary& p : phases) {
    out += PhaseLine(p) + "\n";
    if (!p.folds.empty()) out += FoldsLine(p);
  }
  if (interrupted) out += "interrupted: the best system so far was kept\n";
  return out;
}

std::string Summary::FullReport() const {
  if (!ok) return BriefReport();
  std::string out = "Tuning " + output_name + " with NLopt " + algorithm + ", " +
                    std::to_string(tuned_parameter_names.size()) + " parameters\n";
  for (const std::string& w : warnings) out += "warning: " + w + "\n";
  for (const PhaseSummary& p : phases) {
    out += '\n';
    out += PhaseLine(p);
    out += '\n';
    if (p.started_from_previous_phase) out += "  (started from the previous phase's result)\n";
    out += Printf("  %d PI evaluations in all; restarts: %d\n", p.evaluations, p.restarts_run);
    if (!p.unlabelled.empty()) {
      out += "  skipped (no " + p.label_column + "):";
      for (const std::string& id : p.unlabelled) out += " " + id;
      out += "\n";
    }
    for (const auto& [name, ids] :
         {std::pair{"before", &p.nan_samples_before}, std::pair{"after", &p.nan_samples_after}}) {
      if (ids->empty()) continue;
      out += std::string("  no rule fired ") + name + " (penalised):";
      for (const std::string& id : *ids) out += " " + id;
      out += "\n";
    }
    out += "  sample            HC   FC before    FC after\n";
    for (const SampleResult& s : p.per_sample) {
      out += Printf("  %-12s %7.3f %11.4f %11.4f\n", s.id.c_str(), s.hc, s.fc_before, s.fc_after);
    }
    out += "  parameter                      before       after\n";
    for (const ParameterResult& r : p.parameters) {
      out += Printf("  %-26s %10.6g  %10.6g\n", r.name.c_str(), r.before, r.after);
    }
    if (!p.sensitivity.empty()) {
      out += "  sensitivity dPI/dp (per unit of the variable)   at start   at optimum\n";
      for (const Sensitivity& s : p.sensitivity) {
        out += Printf("  %-26s%-20s %10.4g   %10.4g\n", s.name.c_str(),
                      s.variable ? " (sum of |dPI/dp|)" : "", s.at_start, s.at_optimum);
      }
    }
    if (!p.folds.empty()) {
      out += Printf(
          "  %zu-fold cross-validation:  fold  samples  training PI  held-out PI  "
          "held-out PI (nominal)\n",
          p.folds.size());
      for (std::size_t f = 0; f < p.folds.size(); ++f) {
        const FoldResult& r = p.folds[f];
        out += Printf("  %30zu  %7d  %11.5g  %11.5g  %11.5g\n", f + 1, r.samples, r.training_pi,
                      r.held_out_pi, r.held_out_pi_nominal);
      }
      out += Printf("  mean training PI %.5g, mean held-out PI %.5g\n", p.mean_training_pi,
                    p.mean_held_out_pi);
      out += FoldsLine(p);
    }
    if (!p.suggestions.empty()) {
      out +=
          "  to label next (fold systems' spread, distance to the nearest labelled sample, "
          "tuned rating):\n";
      for (const Suggestion& s : p.suggestions) {
        out +=
            Printf("    %-16s %6.3f %6.3f %6.2f\n", s.id.c_str(), s.spread, s.distance, s.rating);
      }
    }
  }
  const Observability& ob = observability;
  if (ob.samples > 0) {
    out += Printf(
        "\nObservability (%d samples rated both ways): raw vs processed ratings PI %.4g, mean "
        "|difference| %.3g, r = %.3g; nominal system vs raw PI %.4g, vs processed PI %.4g\n",
        ob.samples, ob.raw_vs_processed_pi, ob.raw_vs_processed_mean_abs,
        ob.raw_vs_processed_correlation, ob.nominal_vs_raw_pi, ob.nominal_vs_processed_pi);
  }
  if (interrupted) out += "interrupted: the best system so far was kept\n";
  return out;
}

std::string Summary::JsonReport() const {
  nlohmann::json j;
  j["ok"] = ok;
  if (!ok) {
    j["error"] = error;
    return j.dump(2) + "\n";
  }
  j["algorithm"] = algorithm;
  j["prior_weight"] = prior_weight;
  j["output"] = output_name;
  j["output_range"] = {output_min, output_max};
  j["interrupted"] = interrupted;
  j["warnings"] = warnings;
  j["tuned_parameters"] = tuned_parameter_names;
  j["phases"] = nlohmann::json::array();
  for (const PhaseSummary& p : phases) {
    nlohmann::json jp;
    jp["phase"] = ToString(p.phase);
    jp["label_column"] = p.label_column;
    jp["started_from_previous_phase"] = p.started_from_previous_phase;
    jp["samples"] = p.samples;
    jp["unlabelled"] = p.unlabelled;
    jp["initial_pi"] = Number(p.initial_pi);
    jp["final_pi"] = Number(p.final_pi);
    jp["relative_improvement_percent"] = Number(p.relative_improvement_percent);
    jp["iterations"] = p.iterations;
    jp["evaluations"] = p.evaluations;
    jp["seconds"] = p.seconds;
    jp["stop_reason"] = ToString(p.stop_reason);
    jp["stop_message"] = p.stop_message;
    jp["restarts"] = p.restarts_run;
    nlohmann::json restart_pi = nlohmann::json::array();
    for (double v : p.restart_pi) restart_pi.push_back(Number(v));
    jp["best_pi_after_each_run"] = restart_pi;
    nlohmann::json history = nlohmann::json::array(), best = nlohmann::json::array();
    for (double v : p.pi_history) history.push_back(Number(v));
    for (double v : p.best_pi_history) best.push_back(Number(v));
    jp["pi_history"] = history;
    jp["best_pi_history"] = best;
    jp["nan_penalised_before"] = p.nan_samples_before;
    jp["nan_penalised_after"] = p.nan_samples_after;
    nlohmann::json samples = nlohmann::json::array();
    for (const SampleResult& s : p.per_sample) {
      samples.push_back({{"id", s.id},
                         {"hc", Number(s.hc)},
                         {"fc_before", Number(s.fc_before)},
                         {"fc_after", Number(s.fc_after)}});
    }
    jp["per_sample"] = samples;
    nlohmann::json parameters = nlohmann::json::array();
    for (const ParameterResult& r : p.parameters) {
      parameters.push_back({{"name", r.name}, {"before", r.before}, {"after", r.after}});
    }
    jp["parameters"] = parameters;
    nlohmann::json sensitivity = nlohmann::json::array();
    for (const Sensitivity& s : p.sensitivity) {
      sensitivity.push_back({{"name", s.name},
                             {"kind", s.variable ? "variable" : "parameter"},
                             {"dpi_per_unit_at_start", Number(s.at_start)},
                             {"dpi_per_unit_at_optimum", Number(s.at_optimum)}});
    }
    jp["sensitivity"] = sensitivity;
    if (!p.folds.empty()) {
      nlohmann::json folds = nlohmann::json::array();
      for (const FoldResult& r : p.folds) {
        folds.push_back({{"samples", r.samples},
                         {"training_pi", Number(r.training_pi)},
                         {"held_out_pi", Number(r.held_out_pi)},
                         {"held_out_pi_nominal", Number(r.held_out_pi_nominal)}});
      }
      jp["cross_validation"] = {
          {"folds", folds},
          {"mean_training_pi", Number(p.mean_training_pi)},
          {"mean_held_out_pi", Number(p.mean_held_out_pi)},
          {"held_out_pi_per_sample", Number(p.held_out_pi_per_sample)},
          {"held_out_pi_per_sample_nominal", Number(p.held_out_pi_per_sample_nominal)},
          {"training_pi_per_sample", Number(p.training_pi_per_sample)}};
    }
    if (!p.suggestions.empty()) {
      nlohmann::json suggestions = nlohmann::json::array();
      for (const Suggestion& s : p.suggestions) {
        suggestions.push_back({{"id", s.id},
                               {"spread", Number(s.spread)},
                               {"distance", Number(s.distance)},
                               {"rating", Number(s.rating)}});
      }
      jp["suggestions"] = suggestions;
    }
    j["phases"].push_back(jp);
  }
  const Observability& ob = observability;
  j["observability"] = {{"samples", ob.samples},
                        {"raw_vs_processed_pi", Number(ob.raw_vs_processed_pi)},
                        {"raw_vs_processed_mean_abs", Number(ob.raw_vs_processed_mean_abs)},
                        {"raw_vs_processed_correlation", Number(ob.raw_vs_processed_correlation)},
                        {"nominal_vs_raw_pi", Number(ob.nominal_vs_raw_pi)},
                        {"nominal_vs_processed_pi", Number(ob.nominal_vs_processed_pi)}};
  return j.dump(2) + "\n";
}

std::string PriorWeightChoice::Report() const {
  if (!ok) return "the prior weight was not chosen: " + error + "\n";
  std::string out =
      "prior weight by cross-validation (PI per sample):\n    weight  training  held-out\n";
  for (const Row& r : rows) {
    out += Printf("  %8.4g  %8.4g  %8.4g%s\n", r.weight, r.mean_training_pi, r.mean_held_out_pi,
                  r.weight == weight ? "  <- chosen" : "");
  }
  return out;
}

}  // namespace terrafis::tuner
