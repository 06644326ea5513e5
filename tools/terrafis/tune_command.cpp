// `terrafis tune SYSTEM.rules SET --out tuned.rules`: Howard et al. (2001)'s Design Optimization
// Procedure (terrafis::tuner) from the command line. Moves the membership functions the file marks
// `tune` (or those --params names) so the system's output mimics the expert ratings of a labelled
// set, writes the tuned file with the original's comments and layout (atomically), and optionally
// the JSON report and the plots (PI history, before/after membership functions). SET may be a
// features CSV or a set of stereo pairs: their features are then extracted by the stereo terrain
// assessment and cached by content hash in the set's folder (tune_set.h).
#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "command.h"
#include "model_file.h"
#include "plot/plot.h"
#include "terrafis/fis/rules.h"
#include "terrafis/tuner/labeled_set.h"
#include "terrafis/tuner/output.h"
#include "terrafis/tuner/tuner.h"
#include "tune_set.h"

namespace terrafis::cli {
namespace {

std::atomic<bool> g_interrupted{false};

void OnSigint(int) { g_interrupted.store(true); }

// Installs the SIGINT handler for the lifetime of a run and restores the previous one after.
class SigintGuard {
 public:
  SigintGuard() {
    struct sigaction action {};
    action.sa_handler = OnSigint;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_);
  }
  ~SigintGuard() { sigaction(SIGINT, &previous_, nullptr); }

 private:
  struct sigaction previous_ {};
};

const fis::Variable* FindVariable(const fis::Model& model, const std::string& system,
                                  const std::string& variable) {
  const int s = model.FindSystem(system);
  if (s < 0) return nullptr;
  const fis::System& sys = model.systems[s];
  if (int i = sys.FindInput(variable); i >= 0) return &sys.inputs[i];
  if (int o = sys.FindOutput(variable); o >= 0) return &sys.outputs[o];
  return nullptr;
}

class TuneCommand : public Command {
 public:
  void Setup(CLI::App& app) override {
    app.description(
        "Tune the membership functions of SYSTEM (a .rules file) so that its output mimics the "
        "expert ratings of the labelled set SET (a folder with manifest.csv, or the CSV file): "
        "the Design Optimization Procedure of Howard et al. (2001), PI = sum (FC - HC)^2, with "
        "an NLopt derivative-free search (Nelder-Mead by default). Without --params, the terms "
        "the file marks `tune` move. Ctrl-C stops and writes the best system so far. A set whose "
        "manifest has stereo pairs (left, right) and no feature columns is a set of images: the "
        "features are extracted from the pairs (calibration.yaml of the set) and cached by "
        "content hash in SET/features.cache.json.");
    app.add_option("SYSTEM", rules_, "the fuzzy system (.rules)")->required();
    app.add_option("SET", set_, "labelled set: a folder holding manifest.csv, or the CSV")
        ->required();
    app.add_flag("--extract", set_options_.extract,
                 "extract the features from the stereo pairs even when the manifest has feature "
                 "columns (they are then ignored)");
    app.add_option("--calib", set_options_.calibration,
                   "calibration of the stereo pairs (default: SET/calibration.yaml)");
    app.add_option("--cache", set_options_.cache_path,
                   "feature cache file (default: SET/features.cache.json)");
    app.add_flag("--no-cache{false}", set_options_.use_cache,
                 "extract every pair; neither read nor write the feature cache");
    app.add_option("--phase", phase_,
                   "raw (phase 1: label_raw), processed (phase 2: label_processed) or both")
        ->check(CLI::IsMember({"raw", "processed", "both"}));
    app.add_option("--params", options_.params,
                   "terms to move, as globs: 'roughness.*', 'slope.FLAT', "
                   "'system.variable.term' (repeatable; default: the file's `tune` marks)");
    app.add_option("--algorithm", options_.algorithm,
                   "derivative-free: neldermead, sbplx, bobyqa, cobyla, praxis, newuoa, direct, "
                   "direct_l, crs2, isres, esch; on the PI's exact gradient: lbfgs, slsqp, mma; "
                   "or an NLopt name (LN_…, GN_…, LD_…)");
    app.add_option("--maxeval", options_.max_evaluations, "PI evaluations per run (0 = no limit)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--ftol", options_.ftol,
                   "stop when the best PI changes by less than this, relatively, over a window "
                   "of iterations")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--window", options_.steady_window,
                   "iterations of the PI-steady test (0 = 10 x (parameters + 1))")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--max-time", options_.max_seconds, "seconds per run (0 = no limit)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--seed", options_.seed, "seed of the restarts, folds and stochastic searches");
    app.add_option("--folds", options_.folds, "k-fold cross-validation (0 = none)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--prior-weight", prior_weights_,
                   "regularise toward the start: minimise PI + W |u - u0|^2 (u the box point); "
                   "several (0,1,10): choose the one with the lowest held-out PI by "
                   "cross-validation (--folds, default 5)")
        ->delimiter(',')
        ->check(CLI::NonNegativeNumber);
    app.add_option("--suggest", options_.suggest,
                   "list the N unlabelled samples to label next (where the fold systems disagree "
                   "most; --folds default 5) and write them to --suggest-out")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--suggest-out", suggest_out_,
                   "with --suggest: the CSV of suggestions (default: suggested.csv beside the "
                   "set's manifest, which `terrafis label --order suggested` reads)");
    app.add_option("--restarts", options_.restarts, "fresh searches from the best point")
        ->check(CLI::NonNegativeNumber);
    app.add_flag("--continue", options_.continue_phases,
                 "with --phase both: start phase 2 from phase 1's result (default: the nominal)");
    app.add_option("--output", options_.output,
                   "the output compared with the ratings (default: the file's last output)");
    app.add_flag("--move-open-sides", move_open_sides_,
                 "also move shoulder sides that stand on the range bounds (pinned by default)");
    app.add_option("--nan-penalty", options_.nan_penalty,
                   "squared error counted for a sample whose output is NaN (no rule fired)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("-o,--out", out_, "the tuned .rules file (written atomically)")->required();
    app.add_option("--raw-out", raw_out_,
                   "with --phase both: also write phase 1's tuned .rules file here (--out holds "
                   "phase 2's)");
    app.add_option("--report", report_, "write the JSON report here");
    app.add_option("--plots", plots_, "write PI-history and membership plots into this folder");
    app.add_option("--plot-format", plot_format_, "png or svg")
        ->check(CLI::IsMember({"png", "svg"}));
    app.add_flag("-v,--verbose", verbose_, "print the full report (per sample, parameters, …)");
    app.add_flag("-q,--quiet", quiet_, "no progress line");
    app.add_flag("--progress", force_progress_,
                 "print the progress line even when standard error is not a terminal (one line "
                 "per update)");
  }

  int Run() override {
    tuner::ParsePhase(phase_, &options_.phase);
    options_.pin_open_sides = !move_open_sides_;
    if (options_.suggest > 0 && options_.folds == 0) options_.folds = 5;
    if (!suggest_out_.empty() && options_.suggest == 0) {
      throw UsageError("--suggest-out needs --suggest N");
    }
    if (prior_weights_.size() == 1) options_.prior_weight = prior_weights_[0];
    std::string why;
    if (!options_.IsValid(&why)) throw UsageError(why);
    if (options_.continue_phases && options_.phase != tuner::Phase::kBoth) {
      throw UsageError("--continue needs --phase both");
    }
    if (!raw_out_.empty() && options_.phase != tuner::Phase::kBoth) {
      throw UsageError("--raw-out needs --phase both");
    }

    const fis::RulesFile file = fis::ReadRulesFile(rules_);
    if (!file.ok()) {
      PrintDiagnostics(file.diagnostics(), /*errors_only=*/true, stderr);
      return kExitBadInput;
    }
    const bool terminal = isatty(STDERR_FILENO);
    const bool progress = !quiet_ && (terminal || force_progress_);
    tuner::LabeledSet set;
    TuneSetInfo set_info;
    set_options_.progress = progress;
    set_options_.terminal = terminal;
    if (!LoadTuneSet(set_, file.model(), set_options_, &set, &set_info)) return kExitBadInput;

    if (progress) {
      options_.progress = [terminal](const tuner::TunerOptions::Progress& p) {
        const std::string line = fmt::format(
            "{}{}  iteration {:6}  PI {:<11.6g} best {:<11.6g} {:7.1f}k evals/s",
            tuner::ToString(p.phase), p.restart > 0 ? fmt::format(" (restart {})", p.restart) : "",
            p.iteration, p.pi, p.best_pi, p.evaluations_per_second / 1000.0);
        // On a terminal the line is redrawn in place; elsewhere each update is its own line.
        std::fprintf(stderr, terminal ? "\r%s\033[K" : "%s\n", line.c_str());
        std::fflush(stderr);
      };
    }
    g_interrupted.store(false);
    options_.stop_flag = &g_interrupted;
    tuner::Summary summary;
    {
      SigintGuard guard;
      if (prior_weights_.size() > 1) {
        const tuner::PriorWeightChoice choice =
            tuner::ChoosePriorWeight(file.model(), set, options_, prior_weights_);
        if (progress && terminal) std::fprintf(stderr, "\r\033[K");
        if (!choice.ok) {
          std::fprintf(stderr, "%s: error: %s\n", rules_.c_str(), choice.error.c_str());
          return g_interrupted.load() ? 130 : kExitBadInput;
        }
        std::fputs(choice.Report().c_str(), stdout);
        options_.prior_weight = choice.weight;
      }
      summary = tuner::Tune(file.model(), set, options_);
    }
    if (progress && terminal) std::fprintf(stderr, "\r\033[K");
    if (!summary.ok) {
      std::fprintf(stderr, "%s: error: %s\n", rules_.c_str(), summary.error.c_str());
      return kExitBadInput;
    }
    for (const std::string& w : summary.warnings) {
      std::fprintf(stderr, "%s: warning: %s\n", rules_.c_str(), w.c_str());
    }

    std::string error;
    if (!tuner::WriteFileAtomically(out_, tuner::TunedRulesText(file, summary.final_model),
                                    &error)) {
      std::fprintf(stderr, "terrafis tune: error: %s\n", error.c_str());
      return kExitBadInput;
    }
    if (!raw_out_.empty() && !summary.phases.empty() &&
        !tuner::WriteFileAtomically(
            raw_out_, tuner::TunedRulesText(file, summary.phases.front().tuned_model), &error)) {
      std::fprintf(stderr, "terrafis tune: error: %s\n", error.c_str());
      return kExitBadInput;
    }
    if (!report_.empty() && !tuner::WriteFileAtomically(report_, summary.JsonReport(), &error)) {
      std::fprintf(stderr, "terrafis tune: error: %s\n", error.c_str());
      return kExitBadInput;
    }
    if (!plots_.empty() && !WritePlots(summary)) return kExitBadInput;

    const std::string text =
        DescribeTuneSet(set_info) + (verbose_ ? summary.FullReport() : summary.BriefReport());
    std::fwrite(text.data(), 1, text.size(), stdout);
    if (options_.suggest > 0 && !WriteSuggestions(summary, verbose_)) return kExitBadInput;
    if (!raw_out_.empty()) std::printf("wrote %s (phase raw)\n", raw_out_.c_str());
    std::printf("wrote %s\n", out_.c_str());
    // 130 tells a script that the run was interrupted (the file holds the best so far).
    return summary.interrupted ? 130 : kExitOk;
  }

 private:
  // PI history per phase, and each tuned variable's membership functions before (dashed) and
  // after (solid) each phase.
  // The last phase's suggestions: printed (unless the full report has them) and written as CSV.
  bool WriteSuggestions(const tuner::Summary& summary, bool printed) {
    const tuner::PhaseSummary& phase = summary.phases.back();
    if (!printed) {
      std::printf(
          "to label next (phase %s; fold systems' spread, distance to the nearest labelled "
          "sample, tuned rating):\n",
          tuner::ToString(phase.phase));
      for (const tuner::Suggestion& s : phase.suggestions) {
        std::printf("  %-16s %6.3f %6.3f %6.2f\n", s.id.c_str(), s.spread, s.distance, s.rating);
      }
      if (phase.suggestions.empty()) std::printf("  none: every sample has a rating\n");
    }
    std::string path = suggest_out_;
    if (path.empty()) {
      std::filesystem::path set(set_);
      path = (std::filesystem::is_directory(set) ? set : set.parent_path()) / "suggested.csv";
    }
    std::string text = "id,spread,distance,rating\n";
    for (const tuner::Suggestion& s : phase.suggestions) {
      text += fmt::format("{},{:.4f},{:.4f},{:.3f}\n", s.id, s.spread, s.distance, s.rating);
    }
    std::string error;
    if (!tuner::WriteFileAtomically(path, text, &error)) {
      std::fprintf(stderr, "terrafis tune: error: %s\n", error.c_str());
      return false;
    }
    std::printf("wrote %s\n", path.c_str());
    return true;
  }

  bool WritePlots(const tuner::Summary& summary) {
    std::error_code ec;
    std::filesystem::create_directories(plots_, ec);
    if (ec || !std::filesystem::is_directory(plots_)) {
      std::fprintf(stderr, "%s: error: cannot create directory: %s\n", plots_.c_str(),
                   ec ? ec.message().c_str() : "not a directory");
      return false;
    }
    const std::filesystem::path dir(plots_);
    bool ok = true;
    auto report = [&](bool written, const std::filesystem::path& path, const std::string& error) {
      if (written) {
        std::printf("wrote %s\n", path.string().c_str());
      } else {
        std::fprintf(stderr, "%s: error: %s\n", path.string().c_str(), error.c_str());
        ok = false;
      }
    };
    for (const tuner::PhaseSummary& phase : summary.phases) {
      const std::string name = tuner::ToString(phase.phase);
      plot::Series pi{"PI", {}, {}, {}, false, 1.0, false};
      plot::Series best{"best PI", {}, {}, {}, false, 2.0, false};
      bool positive = true;
      for (std::size_t i = 0; i < phase.pi_history.size(); ++i) {
        pi.x.push_back(static_cast<double>(i + 1));
        pi.y.push_back(phase.pi_history[i]);
        best.x.push_back(static_cast<double>(i + 1));
        best.y.push_back(phase.best_pi_history[i]);
        positive &= phase.pi_history[i] > 0;
      }
      plot::ChartOptions chart;
      chart.title = fmt::format("PI history, phase {} ({})", name, phase.label_column);
      chart.x_label = "iteration";
      chart.y_label = "PI = sum (FC - HC)^2";
      chart.log_y = positive;
      std::string error;
      const std::filesystem::path history = dir / ("pi_history_" + name + "." + plot_format_);
      report(plot::PlotLines({pi, best}, chart, history.string(), &error), history, error);
      if (!phase.folds.empty()) {
        const std::filesystem::path folds = dir / ("folds_" + name + "." + plot_format_);
        report(PlotFolds(phase, folds.string(), &error), folds, error);
      }

      std::vector<std::pair<std::string, std::string>> variables;  // (system, variable)
      for (const tuner::ParameterResult& p : phase.parameters) {
        // Names are variable.term.param (inputs) or system.variable.term.param (outputs).
        std::vector<std::string> parts;
        std::size_t start = 0;
        for (std::size_t dot; (dot = p.name.find('.', start)) != std::string::npos;
             start = dot + 1) {
          parts.push_back(p.name.substr(start, dot - start));
        }
        parts.push_back(p.name.substr(start));
        if (parts.size() == 3) {
          for (const fis::System& s : phase.start_model.systems) {
            if (s.FindInput(parts[0]) >= 0) variables.emplace_back(s.name, parts[0]);
          }
        } else if (parts.size() == 4) {
          variables.emplace_back(parts[0], parts[1]);
        }
      }
      std::sort(variables.begin(), variables.end());
      variables.erase(std::unique(variables.begin(), variables.end()), variables.end());
      for (const auto& [system, variable] : variables) {
        const fis::Variable* before = FindVariable(phase.start_model, system, variable);
        const fis::Variable* after = FindVariable(phase.tuned_model, system, variable);
        if (before == nullptr || after == nullptr) continue;
        plot::ChartOptions mf;
        mf.title = fmt::format("{}: {} before (dashed) and after (solid) phase {}", system,
                               variable, name);
        mf.x_label = variable;
        mf.y_label = "membership";
        const std::filesystem::path path =
            dir / fmt::format("mf_{}_{}_{}.{}", name, system, variable, plot_format_);
        report(plot::PlotMembershipComparison(*before, *after, mf, path.string(), &error), path,
               error);
      }
    }
    return ok;
  }

  // Per fold, the PI per sample on its training part and on the held-out fold, for the tuned and
  // the nominal system: how far the training PI flatters the tuned file.
  bool PlotFolds(const tuner::PhaseSummary& phase, const std::string& path, std::string* error) {
    plot::Series training{"training (tuned)", {}, {}, {}, false, 2.0, true};
    plot::Series held{"held out (tuned)", {}, {}, {}, false, 2.0, true};
    plot::Series nominal{"held out (nominal)", {}, {}, {}, true, 2.0, true};
    for (std::size_t f = 0; f < phase.folds.size(); ++f) {
      const tuner::FoldResult& r = phase.folds[f];
      const double x = static_cast<double>(f + 1);
      const int rest = phase.samples - r.samples;
      training.x.push_back(x);
      training.y.push_back(rest > 0 ? r.training_pi / rest : 0.0);
      held.x.push_back(x);
      held.y.push_back(r.samples > 0 ? r.held_out_pi / r.samples : 0.0);
      nominal.x.push_back(x);
      nominal.y.push_back(r.samples > 0 ? r.held_out_pi_nominal / r.samples : 0.0);
    }
    plot::ChartOptions chart;
    chart.title = fmt::format(
        "{}-fold cross-validation, phase {}: held-out {:.3g}, training {:.3g} per sample",
        phase.folds.size(), tuner::ToString(phase.phase), phase.held_out_pi_per_sample,
        phase.training_pi_per_sample);
    chart.x_label = "fold";
    chart.y_label = "PI per sample";
    chart.y_min = 0.0;
    return plot::PlotLines({training, held, nominal}, chart, path, error);
  }

  std::vector<double> prior_weights_;
  std::string suggest_out_;
  std::string rules_, set_, out_, report_, plots_;
  std::string phase_ = "raw";
  std::string raw_out_;
  std::string plot_format_ = "png";
  bool move_open_sides_ = false;
  bool verbose_ = false;
  bool quiet_ = false;
  bool force_progress_ = false;
  tuner::TunerOptions options_;
  TuneSetOptions set_options_;
};

}  // namespace

TERRAFIS_REGISTER_COMMAND(TuneCommand, "tune",
                          "tune membership functions against an expert-labelled set (DOP)")

}  // namespace terrafis::cli
