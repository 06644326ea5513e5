// The Design Optimization Procedure (DOP) of Howard, Tunstel, Edwards & Carlson (2001): tune the
// membership functions of a fuzzy system so that its output (the fuzzy classification, FC) mimics
// an expert's ratings (the human classification, HC) of a labelled set, by minimising
//
//   PI = sum over samples of (FC - HC)^2
//
// with a derivative-free NLopt optimiser (Nelder-Mead, LN_NELDERMEAD, by default, the paper's
// simplex method) over the reparametrised box of parameter_space.h. FC is the tuned output mapped
// linearly from its range onto the experts' 0..10 scale (the identity for a 0..10 output).
//
// Usage, in the style of Ceres' Solve(options, problem, &summary):
//
//   terrafis::tuner::TunerOptions options;
//   options.phase = terrafis::tuner::Phase::kBoth;
//   terrafis::tuner::Summary summary = terrafis::tuner::Tune(model, set, options);
//   if (!summary.ok) { … summary.error … }
//   std::puts(summary.BriefReport().c_str());
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "terrafis/fis/model.h"
#include "terrafis/tuner/labeled_set.h"
#include "terrafis/tuner/parameter_space.h"

namespace terrafis::tuner {

// Which of the expert's ratings the PI compares against (the paper's two phases).
enum class Phase {
  kRaw,        // phase 1: ratings of the raw images (label_raw)
  kProcessed,  // phase 2: ratings of the processed images (label_processed)
  kBoth,       // phase 1 then phase 2
};
const char* ToString(Phase phase);
bool ParsePhase(const std::string& text, Phase* phase);

enum class StopReason {
  kNone,      // not run
  kPiSteady,  // best PI changed by less than ftol (relative) over `steady_window` iterations
  kSimplexConverged,  // NLopt's own ftol/xtol test (e.g. the simplex collapsed)
  kMaxEvaluations,
  kMaxTime,
  kPiZero,       // PI reached 0: the system reproduces every label exactly
  kInterrupted,  // the stop flag was raised (Ctrl-C)
  kFailure,      // NLopt reported a failure (message in PhaseSummary::stop_message)
};
const char* ToString(StopReason reason);

struct TunerOptions {
  Phase phase = Phase::kRaw;
  // --continue: phase 2 starts from phase 1's result instead of the nominal system.
  bool continue_phases = false;

  // What moves (parameter_space.h): patterns, or the file's tuning marks when empty.
  std::vector<std::string> params;
  bool pin_open_sides = true;
  // The output compared with the labels; empty = the last output of the file's last system.
  std::string output;

  // An NLopt algorithm. Derivative-free: neldermead (default), sbplx, bobyqa, cobyla, praxis,
  // newuoa, direct, direct_l, crs2, isres, esch. With the PI's exact gradient
  // (terrafis/fis/gradient.h; the tuned system must have derivatives, or Tune() says what has
  // none): lbfgs, slsqp, mma. Or any NLopt name such as "LN_SBPLX" or "LD_TNEWTON".
  std::string algorithm = "neldermead";
  // Stopping: PI steady (relative change of the best PI below `ftol` over `steady_window`
  // iterations; 0 = 10 * (dimension + 1)), NLopt's own relative ftol on the same value, or
  // `max_evaluations` (per phase and restart), or `max_seconds` (0 = no limit).
  double ftol = 1e-6;
  int steady_window = 0;
  int max_evaluations = 20000;
  double max_seconds = 0.0;
  // Initial simplex step, as a fraction of each box coordinate (the box is [0, 1]).
  double initial_step = 0.05;
  // Restarts after convergence: each starts a fresh search from the best point so far, with
  // initial steps drawn between 0.5 and 1.5 times `initial_step` per coordinate by a generator
  // seeded with `seed` (which also seeds NLopt's stochastic algorithms).
  int restarts = 0;
  std::uint64_t seed = 1;

  // k-fold cross-validation (0 or 1 = none): the set is shuffled with `seed`, split into `folds`
  // parts, and each part's PI is measured on a system tuned (from the nominal) on the others.
  int folds = 0;

  // Regularisation toward the start: the optimiser minimises PI + prior_weight * |u - u0|^2, u the
  // box point (parameter_space.h: each coordinate a fraction of its variable's range), u0 the
  // phase's start. The reported PIs stay the plain sums of squared errors. Choose it by
  // cross-validation: ChoosePriorWeight() below (`terrafis tune --prior-weight 0,1,10 --folds 5`).
  double prior_weight = 0.0;

  // With `folds` >= 2: the `suggest` samples without a label for the phase whose labels would help
  // most, listed in PhaseSummary::suggestions (0 = none).
  int suggest = 0;

  // A sample whose output is NaN (no rule fired and the output's default is NaN, or a NaN
  // feature) counts as this squared error: by default the largest error the 0..10 scale allows,
  // (10 - 0)^2, so that the optimiser is never rewarded for switching every rule off.
  double nan_penalty = 100.0;

  // Tuned parameters are rounded to this fraction of their variable's range (then clamped to
  // keep the order), so that the written file reads well; the final PI is measured on the
  // rounded system. Full precision is kept when rounding would raise the PI (a sample that a
  // term only just reaches can lose it to the rounding). 0 keeps full precision.
  double output_resolution = 1e-6;

  // Compute the sensitivity table (a few evaluations per tuned parameter, twice).
  bool sensitivity = true;

  // Raised (e.g. by a SIGINT handler) to stop cleanly: the best point so far is kept.
  const std::atomic<bool>* stop_flag = nullptr;

  // Called about every `progress_interval_seconds` while a phase runs.
  struct Progress {
    Phase phase;
    int restart;
    int iteration;
    double pi;
    double best_pi;
    double evaluations_per_second;
  };
  std::function<void(const Progress&)> progress;
  double progress_interval_seconds = 0.1;

  bool IsValid(std::string* why) const;
};

struct SampleResult {
  std::string id;
  double hc = 0.0;         // the expert's rating for this phase
  double fc_before = 0.0;  // the nominal (start) system's rating on 0..10; NaN when no rule fired
  double fc_after = 0.0;   // the tuned system's rating
};

struct ParameterResult {
  std::string name;  // "roughness.SMOOTH.c"
  double before = 0.0, after = 0.0;
};

// dPI per unit move of each tuned parameter, in model units (so a move across the whole range of
// a 0..1 variable is one unit), by central differences; `at_start` on the start system,
// `at_optimum` on the tuned one.
struct Sensitivity {
  std::string name;       // a parameter ("slope.FLAT.c") or a variable total ("slope")
  bool variable = false;  // true for the per-variable rows: the sum of |dPI/dp| over its parameters
  double at_start = 0.0;
  double at_optimum = 0.0;
};

struct FoldResult {
  int samples = 0;                   // held-out samples
  double training_pi = 0.0;          // on the fold's training part, after tuning
  double held_out_pi = 0.0;          // on the held-out part, with the system tuned on the rest
  double held_out_pi_nominal = 0.0;  // on the held-out part, with the nominal system
};

// An unlabelled sample worth labelling next: the fold systems (each tuned without one fold)
// disagree on it, or it lies far from every labelled sample.
struct Suggestion {
  std::string id;
  double spread = 0.0;    // standard deviation of the fold systems' ratings (0..10 scale)
  double distance = 0.0;  // to the nearest labelled sample, in the inputs' ranges (Euclidean)
  double rating = 0.0;    // the tuned system's rating
};

struct PhaseSummary {
  Phase phase = Phase::kRaw;  // kRaw or kProcessed
  std::string label_column;
  bool started_from_previous_phase = false;
  int samples = 0;                      // samples with a label for this phase
  std::vector<std::string> unlabelled;  // ids skipped: no label for this phase
  double initial_pi = 0.0;
  double final_pi = 0.0;
  double relative_improvement_percent = 0.0;  // 100 (initial - final) / initial
  int iterations = 0;   // PI evaluations by the optimiser (the history's length)
  int evaluations = 0;  // every PI evaluation of the phase, with sensitivity and CV
  double seconds = 0.0;
  StopReason stop_reason = StopReason::kNone;
  std::string stop_message;
  int restarts_run = 0;
  std::vector<double> restart_pi;       // best PI after the first run and each restart
  std::vector<double> pi_history;       // PI of each iteration
  std::vector<double> best_pi_history;  // best PI so far at each iteration
  std::vector<SampleResult> per_sample;
  std::vector<std::string> nan_samples_before;  // ids whose output was NaN (penalised)
  std::vector<std::string> nan_samples_after;
  std::vector<ParameterResult> parameters;
  std::vector<Sensitivity> sensitivity;
  std::vector<FoldResult> folds;
  double mean_held_out_pi = 0.0;
  double mean_training_pi = 0.0;
  // Pooled over the folds, per sample: the held-out squared errors of every sample (each held out
  // once) over the samples, for the tuned and the nominal system, and the training PIs over the
  // training samples.
  double held_out_pi_per_sample = 0.0;
  double held_out_pi_per_sample_nominal = 0.0;
  double training_pi_per_sample = 0.0;
  // Most useful first: by spread, then by distance (TunerOptions::suggest).
  std::vector<Suggestion> suggestions;
  fis::Model start_model;  // the system the phase started from
  fis::Model tuned_model;  // the phase's result (rounded as written)
};

// The paper's observability check: how the expert's two ratings agree with each other and with
// the fuzzy system, on samples that have both ratings.
struct Observability {
  int samples = 0;
  double raw_vs_processed_pi = 0.0;  // sum of (raw - processed)^2
  double raw_vs_processed_mean_abs = 0.0;
  double raw_vs_processed_correlation = 0.0;  // Pearson r (NaN when undefined)
  double nominal_vs_raw_pi = 0.0;
  double nominal_vs_processed_pi = 0.0;
};

struct Summary {
  bool ok = false;
  std::string error;                  // why the run could not start (ok == false)
  std::vector<std::string> warnings;  // e.g. nominal terms moved to the nearest valid ones
  bool interrupted = false;
  std::string algorithm;
  std::vector<std::string> tuned_parameter_names;
  std::string output_name;
  double output_min = 0.0, output_max = 10.0;
  double prior_weight = 0.0;  // TunerOptions::prior_weight of the run
  std::vector<PhaseSummary> phases;
  Observability observability;
  fis::Model final_model;  // the last phase's result: what `--out` gets

  // One line per phase: "phase raw: PI 12.3 -> 10.4 (-15.4 %), 812 iterations, PI steady".
  std::string BriefReport() const;
  // Everything: per-sample ratings, parameters, sensitivity, folds, observability.
  std::string FullReport() const;
  // The JSON report (nlohmann-json): initial and final PI, improvement, iterations, evaluations,
  // time, stop reason, per-sample FC and HC before and after, parameters before and after, …
  std::string JsonReport() const;
};

// Runs the DOP on `nominal` against `set`. Never throws on bad input: `ok == false` and `error`.
Summary Tune(const fis::Model& nominal, const LabeledSet& set, const TunerOptions& options);

// The PI of `model` on `set` for `phase` (kRaw or kProcessed), as the tuner measures it.
// Returns NaN and sets `error` when the model cannot be compiled or the set lacks an input.
double PerformanceIndex(const fis::Model& model, const LabeledSet& set, Phase phase,
                        const TunerOptions& options, std::string* error = nullptr);

// The PI of `model` on `set` for `phase` at box point `box_point` of the space `options` selects
// (options.params, options.pin_open_sides; empty `box_point`: the model's own point) and its exact
// gradient with respect to the box coordinates (ParameterSpace::coordinates() order), what the
// gradient algorithms read. Returns false and sets `error` when the space, the set or the
// derivatives are not available.
bool PerformanceIndexGradient(const fis::Model& model, const LabeledSet& set, Phase phase,
                              const TunerOptions& options, const std::vector<double>& box_point,
                              double* pi, std::vector<double>* gradient, std::string* error);

// Cross-validation of the regularisation (TunerOptions::prior_weight): each candidate weight is
// tuned `options.folds` times (5 when fewer than 2), each time without one fold, on the first phase
// of `options.phase`; the weight with the lowest mean held-out PI per sample wins (the smallest
// weight on a tie).
struct PriorWeightChoice {
  bool ok = false;
  std::string error;
  double weight = 0.0;
  struct Row {
    double weight = 0.0;
    double mean_training_pi = 0.0;  // per training sample, pooled over the folds
    double mean_held_out_pi = 0.0;  // per sample, pooled over the folds (each held out once)
  };
  std::vector<Row> rows;  // one per candidate, in the given order
  std::string Report() const;
};
PriorWeightChoice ChoosePriorWeight(const fis::Model& nominal, const LabeledSet& set,
                                    TunerOptions options, const std::vector<double>& candidates);

// The names of a model's external inputs (what a manifest's feature columns must be).
std::vector<std::string> ExternalInputs(const fis::Model& model);

}  // namespace terrafis::tuner
