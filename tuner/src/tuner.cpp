// The DOP tuner (Howard et al. 2001, Section 4): NLopt over the reparametrised membership
// functions, the two phases, restarts, k-fold cross-validation and the sensitivity table.
#include "terrafis/tuner/tuner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <random>
#include <set>

#include "objective.h"

namespace terrafis::tuner {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

struct AlgorithmName {
  const char* short_name;
  nlopt::algorithm algorithm;
};
constexpr AlgorithmName kAlgorithms[] = {
    {"neldermead", nlopt::LN_NELDERMEAD},
    {"sbplx", nlopt::LN_SBPLX},
    {"bobyqa", nlopt::LN_BOBYQA},
    {"cobyla", nlopt::LN_COBYLA},
    {"praxis", nlopt::LN_PRAXIS},
    {"newuoa", nlopt::LN_NEWUOA_BOUND},
    {"direct", nlopt::GN_DIRECT},
    {"direct_l", nlopt::GN_DIRECT_L},
    {"crs2", nlopt::GN_CRS2_LM},
    {"isres", nlopt::GN_ISRES},
    {"esch", nlopt::GN_ESCH},
    // Gradient-based: the PI's exact gradient (terrafis/fis/gradient.h).
    {"lbfgs", nlopt::LD_LBFGS},
    {"slsqp", nlopt::LD_SLSQP},
    {"mma", nlopt::LD_MMA},
};

// The NLopt algorithm for a name: a short name above or an NLopt name ("LN_SBPLX", with or
// without the "NLOPT_" prefix). Algorithms that need a local optimiser or constraints are refused.
bool FindAlgorithm(const std::string& name, nlopt::algorithm* algorithm, std::string* why) {
  for (const AlgorithmName& a : kAlgorithms) {
    if (name == a.short_name) {
      *algorithm = a.algorithm;
      return true;
    }
  }
  std::string upper;
  for (char c : name) upper += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (upper.rfind("NLOPT_", 0) == 0) upper = upper.substr(6);
  const int found = nlopt_algorithm_from_string(upper.c_str());
  if (found < 0) {
    std::string known;
    for (const AlgorithmName& a : kAlgorithms)
      known += std::string(known.empty() ? "" : ", ") + a.short_name;
    if (why != nullptr) {
      *why =
          "unknown algorithm '" + name + "' (use " + known + ", or an NLopt name such as LN_SBPLX)";
    }
    return false;
  }
  const nlopt::algorithm a = static_cast<nlopt::algorithm>(found);
  if (a == nlopt::LN_AUGLAG || a == nlopt::LN_AUGLAG_EQ || a == nlopt::AUGLAG ||
      a == nlopt::AUGLAG_EQ || a == nlopt::G_MLSL || a == nlopt::G_MLSL_LDS ||
      a == nlopt::GN_MLSL || a == nlopt::GN_MLSL_LDS || a == nlopt::GN_AGS ||
      a == nlopt::LD_AUGLAG || a == nlopt::LD_AUGLAG_EQ || a == nlopt::GD_MLSL ||
      a == nlopt::GD_MLSL_LDS || a == nlopt::GD_STOGO || a == nlopt::GD_STOGO_RAND) {
    if (why != nullptr) {
      *why =
          "algorithm '" + name +
          "' needs a local optimiser or constraints the tuner does "
          "not set up; use neldermead, sbplx, bobyqa, cobyla, praxis, direct, crs2, isres, esch, "
          "lbfgs, slsqp or mma";
    }
    return false;
  }
  *algorithm = a;
  return true;
}

// Whether an NLopt algorithm reads the gradient (its name's second letter: LD_*, GD_*).
bool NeedsGradient(nlopt::algorithm algorithm) {
  const char* name = nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(algorithm));
  return name != nullptr && name[0] != '\0' && name[1] == 'D';
}

// The best point of one optimiser run and why it stopped.
struct RunResult {
  std::vector<double> best_u;
  double best_pi = std::numeric_limits<double>::infinity();
  StopReason reason = StopReason::kNone;
  std::string message;
  int evaluations = 0;
};

struct RunContext {
  detail::Objective* objective = nullptr;
  const TunerOptions* options = nullptr;
  Phase phase = Phase::kRaw;
  int restart = 0;
  int window = 0;
  std::vector<double>* pi_history = nullptr;       // null in cross-validation runs
  std::vector<double>* best_pi_history = nullptr;  // idem
  bool report_progress = false;
  // Run state.
  nlopt::opt* opt = nullptr;
  RunResult* result = nullptr;
  std::vector<double> best_history;  // this run's best PI after each evaluation
  StopReason forced = StopReason::kNone;
  Clock::time_point started;
  Clock::time_point last_progress;
  int iteration_base = 0;  // iterations of earlier runs in the same phase
};

double ObjectiveCallback(unsigned n, const double* x, double* grad, void* data) {
  RunContext& c = *static_cast<RunContext*>(data);
  const double pi =
      grad != nullptr ? c.objective->AtBoxWithGradient(x, grad) : c.objective->AtBox(x);
  RunResult& r = *c.result;
  ++r.evaluations;
  if (pi < r.best_pi || r.best_u.empty()) {
    r.best_pi = pi;
    r.best_u.assign(x, x + n);
  }
  c.best_history.push_back(r.best_pi);
  if (c.pi_history != nullptr) {
    c.pi_history->push_back(pi);
    c.best_pi_history->push_back(
        c.best_pi_history->empty() ? pi : std::min(c.best_pi_history->back(), pi));
  }
  const TunerOptions& o = *c.options;
  if (c.report_progress && o.progress) {
    const Clock::time_point now = Clock::now();
    if (std::chrono::duration<double>(now - c.last_progress).count() >=
        o.progress_interval_seconds) {
      c.last_progress = now;
      const double elapsed = std::chrono::duration<double>(now - c.started).count();
      TunerOptions::Progress p{c.phase,
                               c.restart,
                               c.iteration_base + r.evaluations,
                               pi,
                               c.best_pi_history != nullptr ? c.best_pi_history->back() : r.best_pi,
                               elapsed > 0 ? r.evaluations / elapsed : 0.0};
      o.progress(p);
    }
  }
  // Our own stopping tests; NLopt's (ftol, maxeval, maxtime) run alongside.
  if (o.stop_flag != nullptr && o.stop_flag->load(std::memory_order_relaxed)) {
    c.forced = StopReason::kInterrupted;
    c.opt->force_stop();
  } else if (static_cast<int>(c.best_history.size()) > c.window) {
    const double old = c.best_history[c.best_history.size() - 1 - c.window];
    const double now = r.best_pi;
    if (old - now <= o.ftol * old) {
      c.forced = StopReason::kPiSteady;
      c.opt->force_stop();
    }
  }
  return pi;
}

// One optimiser run from box point `start`.
RunResult RunOptimizer(RunContext& context, nlopt::algorithm algorithm,
                       const std::vector<double>& start, const std::vector<double>& steps) {
  const TunerOptions& o = *context.options;
  const unsigned n = static_cast<unsigned>(start.size());
  RunResult result;
  nlopt::opt opt(algorithm, n);
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_min_objective(ObjectiveCallback, &context);
  opt.set_ftol_rel(o.ftol);
  opt.set_stopval(0.0);  // the PI cannot go below 0: stop when it reaches it
  if (o.max_evaluations > 0) opt.set_maxeval(o.max_evaluations);
  if (o.max_seconds > 0) opt.set_maxtime(o.max_seconds);
  opt.set_initial_step(steps);
  if (algorithm == nlopt::GN_CRS2_LM || algorithm == nlopt::GN_ISRES) {
    opt.set_population(0);  // NLopt's default size
  }
  context.opt = &opt;
  context.result = &result;
  context.best_history.clear();
  context.forced = StopReason::kNone;
  context.window = o.steady_window > 0 ? o.steady_window : 10 * (static_cast<int>(n) + 1);
  std::vector<double> x = start;
  double f = 0.0;
  try {
    const nlopt::result r = opt.optimize(x, f);
    switch (r) {
      case nlopt::STOPVAL_REACHED:
        result.reason = StopReason::kPiZero;
        result.message = "PI reached 0";
        break;
      case nlopt::MAXEVAL_REACHED:
        result.reason = StopReason::kMaxEvaluations;
        result.message = "reached --maxeval (" + std::to_string(o.max_evaluations) + ")";
        break;
      case nlopt::MAXTIME_REACHED:
        result.reason = StopReason::kMaxTime;
        result.message = "reached the time limit";
        break;
      case nlopt::FTOL_REACHED:
        result.reason = StopReason::kSimplexConverged;
        result.message = "NLopt: relative PI change below ftol";
        break;
      case nlopt::XTOL_REACHED:
        result.reason = StopReason::kSimplexConverged;
        result.message = "NLopt: step below xtol";
        break;
      default:
        result.reason = StopReason::kSimplexConverged;
        result.message = "NLopt: converged";
        break;
    }
  } catch (const nlopt::forced_stop&) {
    result.reason = context.forced;
    if (context.forced == StopReason::kPiSteady) {
      result.message = "PI steady: best PI changed by less than ftol relative over the last " +
                       std::to_string(context.window) + " iterations";
    } else {
      result.message = "interrupted";
    }
  } catch (const nlopt::roundoff_limited&) {
    result.reason = StopReason::kSimplexConverged;
    result.message = "NLopt: limited by roundoff";
  } catch (const std::exception& e) {
    result.reason = StopReason::kFailure;
    result.message = std::string("NLopt failed: ") + e.what();
  }
  if (result.best_u.empty()) {  // no evaluation happened (e.g. a failure before the first)
    result.best_u = start;
    result.best_pi = context.objective->AtBox(start.data());
  }
  context.opt = nullptr;
  context.result = nullptr;
  return result;
}

// The first run and the restarts, from box point `start`; returns the best.
RunResult Optimize(RunContext& context, nlopt::algorithm algorithm,
                   const std::vector<double>& start, std::vector<double>* restart_pi,
                   int* restarts_run) {
  const TunerOptions& o = *context.options;
  std::mt19937_64 generator(o.seed);
  nlopt::srand(o.seed);  // for the stochastic algorithms (crs2, isres, esch, praxis)
  context.restart = 0;
  context.iteration_base = 0;
  const std::size_t n = start.size();
  RunResult best = RunOptimizer(context, algorithm, start, std::vector<double>(n, o.initial_step));
  int evaluations = best.evaluations;
  if (restart_pi != nullptr) restart_pi->push_back(best.best_pi);
  int runs = 0;
  for (int r = 1; r <= o.restarts; ++r) {
    if (best.reason == StopReason::kInterrupted || best.reason == StopReason::kPiZero ||
        best.reason == StopReason::kFailure) {
      break;
    }
    // A fresh simplex around the best point (a collapsed or badly shaped simplex is what stalls
    // Nelder-Mead), its edges drawn between half and one and a half times the initial step.
    std::uniform_real_distribution<double> scale(0.5, 1.5);
    std::vector<double> steps(n);
    for (double& step : steps) step = o.initial_step * scale(generator);
    context.restart = r;
    context.iteration_base = evaluations;
    RunResult next = RunOptimizer(context, algorithm, best.best_u, steps);
    evaluations += next.evaluations;
    ++runs;
    if (restart_pi != nullptr) restart_pi->push_back(std::min(best.best_pi, next.best_pi));
    const StopReason reason = next.reason;
    const std::string message = next.message;
    if (next.best_pi < best.best_pi) best = std::move(next);
    // The reported reason is the last run's: that is why the search ended.
    best.reason = reason;
    best.message = message;
  }
  best.evaluations = evaluations;
  if (restarts_run != nullptr) *restarts_run = runs;
  return best;
}

fis::Variable& VariableOf(fis::Model* model, const TunedTerm& t) {
  fis::System& system = model->systems[t.system];
  return t.output ? system.outputs[t.variable] : system.inputs[t.variable];
}
const fis::Variable& VariableOf(const fis::Model& model, const TunedTerm& t) {
  const fis::System& system = model.systems[t.system];
  return t.output ? system.outputs[t.variable] : system.inputs[t.variable];
}

// Rounds the tuned parameters to `resolution` of their range, in decimal, so the written file
// reads well; rounding is monotone and the result is clamped, so the order and range still hold.
void RoundTuned(const ParameterSpace& space, double resolution, fis::Model* model) {
  if (resolution <= 0.0) return;
  for (const auto& c : space.coordinates()) {
    const TunedTerm& t = space.terms()[c.term];
    fis::Term& term = VariableOf(model, t).terms[t.term];
    const bool coefficient = !t.coefficient_min.empty();
    const double step =
        (coefficient ? t.coefficient_max[c.parameter] - t.coefficient_min[c.parameter]
                     : t.max - t.min) *
        resolution;
    const double decimals = std::ceil(-std::log10(step));
    const double scale = std::pow(10.0, decimals);
    double& p = term.params[c.parameter];
    const double rounded = std::round(p * scale) / scale;
    if (std::isfinite(rounded)) p = rounded;
  }
  // Restore the guarantees the rounding could touch.
  for (const TunedTerm& t : space.terms()) {
    fis::Term& term = VariableOf(model, t).terms[t.term];
    if (!t.coefficient_min.empty()) {
      for (std::size_t i = 0; i < term.params.size(); ++i) {
        term.params[i] = std::clamp(term.params[i], t.coefficient_min[i], t.coefficient_max[i]);
      }
    } else if (t.type == fis::TermType::kGaussian || t.type == fis::TermType::kBell) {
      term.params[0] = std::clamp(term.params[0], t.min, t.max);
      term.params[1] = std::clamp(term.params[1], t.spread_min, t.spread_max);
    } else {
      double lo = t.min;
      for (double& p : term.params) {
        p = std::clamp(p, lo, t.max);
        lo = p;
      }
    }
  }
}

// dPI/dp for every free parameter, by central differences in model units (one-sided where a
// neighbour parameter or the range bound is closer than the step).
std::vector<Sensitivity> ComputeSensitivity(const ParameterSpace& space, const fis::Model& model,
                                            detail::Objective& objective) {
  std::vector<Sensitivity> rows;
  fis::Model probe = model;
  std::vector<std::pair<std::string, double>> per_variable;
  for (std::size_t i = 0; i < space.coordinates().size(); ++i) {
    const auto& c = space.coordinates()[i];
    const TunedTerm& t = space.terms()[c.term];
    const fis::Term& term = VariableOf(model, t).terms[t.term];
    double lo, hi, h = 1e-3 * (t.max - t.min);
    if (!t.coefficient_min.empty()) {
      lo = t.coefficient_min[c.parameter];
      hi = t.coefficient_max[c.parameter];
      h = 1e-3 * (hi - lo);
    } else if (t.type == fis::TermType::kGaussian || t.type == fis::TermType::kBell) {
      lo = c.parameter == 0 ? t.min : t.spread_min;
      hi = c.parameter == 0 ? t.max : t.spread_max;
    } else {
      lo = c.parameter > 0 ? term.params[c.parameter - 1] : t.min;
      hi = c.parameter + 1 < static_cast<int>(term.params.size()) ? term.params[c.parameter + 1]
                                                                  : t.max;
    }
    const double p = term.params[c.parameter];
    const double up = std::min(p + h, hi), down = std::max(p - h, lo);
    double derivative = 0.0;
    if (up > down) {
      fis::Term& moved = VariableOf(&probe, t).terms[t.term];
      moved.params[c.parameter] = up;
      const double pi_up = objective.AtModel(probe);
      moved.params[c.parameter] = down;
      const double pi_down = objective.AtModel(probe);
      moved.params[c.parameter] = p;
      derivative = (pi_up - pi_down) / (up - down);
    }
    rows.push_back({space.CoordinateName(i), false, derivative, 0.0});
    const std::string variable = t.name.substr(0, t.name.rfind('.'));
    auto it = std::find_if(per_variable.begin(), per_variable.end(),
                           [&](const auto& v) { return v.first == variable; });
    if (it == per_variable.end()) {
      per_variable.emplace_back(variable, std::abs(derivative));
    } else {
      it->second += std::abs(derivative);
    }
  }
  for (const auto& [name, total] : per_variable) rows.push_back({name, true, total, 0.0});
  return rows;
}

std::string DefaultOutput(const fis::Model& model) {
  for (auto s = model.systems.rbegin(); s != model.systems.rend(); ++s) {
    if (!s->outputs.empty()) return s->outputs.back().name;
  }
  return "";
}

bool HasLabel(const Sample& sample, Phase phase) {
  return !std::isnan(phase == Phase::kRaw ? sample.label_raw : sample.label_processed);
}

// A deterministic shuffle (std::shuffle's distribution is implementation-defined).
std::vector<int> Shuffled(std::vector<int> items, std::uint64_t seed) {
  std::mt19937_64 generator(seed);
  for (std::size_t i = items.size(); i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(generator() % i);
    std::swap(items[i - 1], items[j]);
  }
  return items;
}

// The samples without a label for the phase (those not in `labelled`) ranked by how much the
// fold systems disagree on them (the standard deviation of their ratings; a sample that fewer
// than two fold systems rate counts as the largest spread, 10), then by their distance to the
// nearest labelled sample in the inputs' ranges.
std::vector<Suggestion> Suggest(const LabeledSet& set, const std::vector<int>& labelled,
                                const std::vector<fis::Model>& fold_models, const fis::Model& tuned,
                                const std::string& output, int count) {
  std::vector<bool> has_label(set.samples.size(), false);
  for (int r : labelled) has_label[r] = true;
  std::vector<int> unlabelled;
  for (std::size_t i = 0; i < set.samples.size(); ++i) {
    if (!has_label[i]) unlabelled.push_back(static_cast<int>(i));
  }
  if (unlabelled.empty()) return {};
  // The systems' ratings (0..10) of those samples, as the tuner rates the labelled ones.
  detail::Objective rate;
  std::string error;
  if (!rate.Init(tuned, nullptr, set, unlabelled, true, output, 0.0, &error)) return {};
  std::vector<std::vector<double>> fold_ratings(fold_models.size());
  for (std::size_t f = 0; f < fold_models.size(); ++f)
    rate.AtModel(fold_models[f], &fold_ratings[f]);
  std::vector<double> tuned_ratings;
  rate.AtModel(tuned, &tuned_ratings);
  // Feature scales: the model's input ranges by name (1 for a column it does not read).
  std::vector<double> scale(set.feature_names.size(), 1.0);
  for (const fis::System& system : tuned.systems) {
    for (const fis::Variable& v : system.inputs) {
      const int c = set.FindFeature(v.name);
      if (c >= 0 && v.max > v.min) scale[c] = v.max - v.min;
    }
  }
  std::vector<Suggestion> all;
  for (std::size_t k = 0; k < unlabelled.size(); ++k) {
    const Sample& sample = set.samples[unlabelled[k]];
    Suggestion s;
    s.id = sample.id;
    s.rating = tuned_ratings[k];
    std::vector<double> r;
    for (const auto& ratings : fold_ratings) {
      if (std::isfinite(ratings[k])) r.push_back(ratings[k]);
    }
    if (r.size() < 2) {
      s.spread = kLabelMax - kLabelMin;
    } else {
      double mean = 0.0, sq = 0.0;
      for (double x : r) mean += x;
      mean /= static_cast<double>(r.size());
      for (double x : r) sq += (x - mean) * (x - mean);
      s.spread = std::sqrt(sq / static_cast<double>(r.size() - 1));
    }
    s.distance = std::numeric_limits<double>::infinity();
    for (int l : labelled) {
      double d2 = 0.0;
      for (std::size_t c = 0; c < scale.size(); ++c) {
        const double d = (sample.features[c] - set.samples[l].features[c]) / scale[c];
        d2 += d * d;
      }
      s.distance = std::min(s.distance, std::sqrt(d2));
    }
    all.push_back(s);
  }
  std::stable_sort(all.begin(), all.end(), [](const Suggestion& a, const Suggestion& b) {
    if (a.spread != b.spread) return a.spread > b.spread;
    return a.distance > b.distance;
  });
  if (static_cast<int>(all.size()) > count) all.resize(static_cast<std::size_t>(count));
  return all;
}

// The system of box point `u`, its parameters rounded (RoundTuned) unless rounding raises the PI
// on `objective`'s samples: a sample that an optimised term only just reaches (its degree a hair
// above the firing threshold) can lose it to a rounding, and its NaN penalty with it. Then the
// parameters keep full precision.
fis::Model TunedModel(const ParameterSpace& space, const fis::Model& start, const double* u,
                      double resolution, detail::Objective& objective) {
  fis::Model exact = start;
  space.Apply(u, &exact);
  if (resolution <= 0.0) return exact;
  fis::Model rounded = exact;
  RoundTuned(space, resolution, &rounded);
  const double pi_exact = objective.AtModel(exact);
  const double pi_rounded = objective.AtModel(rounded);
  return pi_rounded <= pi_exact + 1e-9 * (1.0 + pi_exact) ? rounded : exact;
}

struct PhaseInputs {
  const fis::Model* start = nullptr;
  const LabeledSet* set = nullptr;
  const ParameterSpace* space = nullptr;
  const TunerOptions* options = nullptr;
  nlopt::algorithm algorithm = nlopt::LN_NELDERMEAD;
  std::string output;
};

bool RunPhase(const PhaseInputs& in, Phase phase, PhaseSummary* out, bool* interrupted,
              std::string* error) {
  const TunerOptions& o = *in.options;
  const Clock::time_point started = Clock::now();
  out->phase = phase;
  out->label_column = phase == Phase::kRaw ? "label_raw" : "label_processed";
  out->start_model = *in.start;
  std::vector<int> rows;
  for (std::size_t i = 0; i < in.set->samples.size(); ++i) {
    if (HasLabel(in.set->samples[i], phase)) {
      rows.push_back(static_cast<int>(i));
    } else {
      out->unlabelled.push_back(in.set->samples[i].id);
    }
  }
  out->samples = static_cast<int>(rows.size());
  if (rows.empty()) {
    *error = "no sample of the set has a " + out->label_column + " rating";
    return false;
  }
  if (o.folds > 1 && o.folds > static_cast<int>(rows.size())) {
    *error = "--folds " + std::to_string(o.folds) + " needs at least as many samples with a " +
             out->label_column + " rating; the set has " + std::to_string(rows.size());
    return false;
  }
  detail::Objective objective;
  if (!objective.Init(*in.start, in.space, *in.set, rows, phase == Phase::kRaw, in.output,
                      o.nan_penalty, error)) {
    return false;
  }
  if (NeedsGradient(in.algorithm) && !objective.EnableGradient(error)) {
    *error = "--algorithm " + o.algorithm +
             " needs the PI's gradient, which this system has not: " + *error +
             " (use a derivative-free algorithm such as neldermead)";
    return false;
  }
  std::vector<double> fc_before, fc_after;
  out->initial_pi = objective.AtModel(*in.start, &fc_before);
  const std::vector<double> u0 = in.space->ToBox(*in.start);
  objective.SetPrior(o.prior_weight, u0);
  if (o.sensitivity) out->sensitivity = ComputeSensitivity(*in.space, *in.start, objective);

  RunContext context;
  context.objective = &objective;
  context.options = &o;
  context.phase = phase;
  context.pi_history = &out->pi_history;
  context.best_pi_history = &out->best_pi_history;
  context.report_progress = true;
  context.started = Clock::now();
  context.last_progress = context.started;
  RunResult best = Optimize(context, in.algorithm, u0, &out->restart_pi, &out->restarts_run);
  out->iterations = static_cast<int>(out->pi_history.size());
  out->stop_reason = best.reason;
  out->stop_message = best.message;
  if (best.reason == StopReason::kInterrupted) *interrupted = true;

  fis::Model tuned =
      TunedModel(*in.space, *in.start, best.best_u.data(), o.output_resolution, objective);
  out->final_pi = objective.AtModel(tuned, &fc_after);
  if (!(out->final_pi <= out->initial_pi)) {
    // Nothing better than the start was found (or rounding undid a tiny gain): keep the start.
    tuned = *in.start;
    out->final_pi = out->initial_pi;
    fc_after = fc_before;
  }
  out->tuned_model = tuned;
  out->relative_improvement_percent =
      out->initial_pi > 0 ? 100.0 * (out->initial_pi - out->final_pi) / out->initial_pi : 0.0;

  const std::vector<double>& labels = objective.labels();
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const Sample& sample = in.set->samples[rows[r]];
    out->per_sample.push_back({sample.id, labels[r], fc_before[r], fc_after[r]});
    if (std::isnan(fc_before[r])) out->nan_samples_before.push_back(sample.id);
    if (std::isnan(fc_after[r])) out->nan_samples_after.push_back(sample.id);
  }
  for (std::size_t i = 0; i < in.space->coordinates().size(); ++i) {
    const auto& c = in.space->coordinates()[i];
    const TunedTerm& t = in.space->terms()[c.term];
    out->parameters.push_back({in.space->CoordinateName(i),
                               VariableOf(*in.start, t).terms[t.term].params[c.parameter],
                               VariableOf(tuned, t).terms[t.term].params[c.parameter]});
  }
  if (o.sensitivity && !*interrupted) {
    std::vector<Sensitivity> at_optimum = ComputeSensitivity(*in.space, tuned, objective);
    for (std::size_t i = 0; i < at_optimum.size(); ++i) {
      out->sensitivity[i].at_optimum = at_optimum[i].at_start;
    }
  }

  // k-fold cross-validation: each fold tuned from the phase's start on the other folds.
  if (o.folds > 1 && !*interrupted) {
    std::vector<int> order(rows.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    order = Shuffled(order, o.seed);
    double held_sum = 0.0, train_sum = 0.0;
    std::vector<fis::Model> fold_models;
    for (int f = 0; f < o.folds && !*interrupted; ++f) {
      std::vector<bool> held(rows.size(), false);
      for (std::size_t k = f; k < order.size(); k += o.folds) held[order[k]] = true;
      std::vector<int> training_rows;
      for (std::size_t r = 0; r < rows.size(); ++r) {
        if (!held[r]) training_rows.push_back(rows[r]);
      }
      detail::Objective training;
      if (!training.Init(*in.start, in.space, *in.set, training_rows, phase == Phase::kRaw,
                         in.output, o.nan_penalty, error) ||
          (NeedsGradient(in.algorithm) && !training.EnableGradient(error))) {
        return false;
      }
      training.SetPrior(o.prior_weight, u0);
      RunContext fold_context;
      fold_context.objective = &training;
      fold_context.options = &o;
      fold_context.phase = phase;
      RunResult fold_best = Optimize(fold_context, in.algorithm, u0, nullptr, nullptr);
      if (fold_best.reason == StopReason::kInterrupted) *interrupted = true;
      fis::Model fold_model =
          TunedModel(*in.space, *in.start, fold_best.best_u.data(), o.output_resolution, training);
      FoldResult result;
      result.samples = static_cast<int>(std::count(held.begin(), held.end(), true));
      result.training_pi = training.AtModel(fold_model);
      std::vector<double> fc;
      objective.AtModel(fold_model, &fc);
      result.held_out_pi = objective.PartialPi(fc, held);
      result.held_out_pi_nominal = objective.PartialPi(fc_before, held);
      out->evaluations += static_cast<int>(training.evaluations());
      fold_models.push_back(std::move(fold_model));
      held_sum += result.held_out_pi;
      train_sum += result.training_pi;
      out->folds.push_back(result);
    }
    if (!out->folds.empty()) {
      out->mean_held_out_pi = held_sum / static_cast<double>(out->folds.size());
      out->mean_training_pi = train_sum / static_cast<double>(out->folds.size());
      double held_nominal = 0.0;
      int held_samples = 0, training_samples = 0;
      for (const FoldResult& f : out->folds) {
        held_nominal += f.held_out_pi_nominal;
        held_samples += f.samples;
        training_samples += out->samples - f.samples;
      }
      out->held_out_pi_per_sample = held_sum / std::max(1, held_samples);
      out->held_out_pi_per_sample_nominal = held_nominal / std::max(1, held_samples);
      out->training_pi_per_sample = train_sum / std::max(1, training_samples);
    }
    if (o.suggest > 0 && !*interrupted) {
      out->suggestions = Suggest(*in.set, rows, fold_models, tuned, in.output, o.suggest);
    }
  }
  out->evaluations += static_cast<int>(objective.evaluations());
  out->seconds = SecondsSince(started);
  return true;
}

}  // namespace

const char* ToString(Phase phase) {
  switch (phase) {
    case Phase::kRaw:
      return "raw";
    case Phase::kProcessed:
      return "processed";
    case Phase::kBoth:
      return "both";
  }
  return "?";
}

bool ParsePhase(const std::string& text, Phase* phase) {
  for (Phase p : {Phase::kRaw, Phase::kProcessed, Phase::kBoth}) {
    if (text == ToString(p)) {
      *phase = p;
      return true;
    }
  }
  return false;
}

const char* ToString(StopReason reason) {
  switch (reason) {
    case StopReason::kNone:
      return "not run";
    case StopReason::kPiSteady:
      return "PI steady";
    case StopReason::kSimplexConverged:
      return "converged";
    case StopReason::kMaxEvaluations:
      return "maxeval";
    case StopReason::kMaxTime:
      return "time limit";
    case StopReason::kPiZero:
      return "PI zero";
    case StopReason::kInterrupted:
      return "interrupted";
    case StopReason::kFailure:
      return "failure";
  }
  return "?";
}

bool TunerOptions::IsValid(std::string* why) const {
  auto fail = [&](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  nlopt::algorithm a;
  if (!FindAlgorithm(algorithm, &a, why)) return false;
  if (!(ftol >= 0.0) || !std::isfinite(ftol)) return fail("ftol must be a finite number >= 0");
  if (steady_window < 0) return fail("steady_window must be >= 0");
  if (max_evaluations < 0) return fail("max_evaluations must be >= 0 (0 = no limit)");
  if (max_evaluations == 0 && ftol == 0.0 && max_seconds <= 0.0) {
    return fail("no stopping criterion: set ftol > 0, max_evaluations > 0 or max_seconds > 0");
  }
  if (!(max_seconds >= 0.0)) return fail("max_seconds must be >= 0 (0 = no limit)");
  if (!(initial_step > 0.0 && initial_step <= 1.0)) {
    return fail("initial_step must be in (0, 1] (a fraction of each box coordinate)");
  }
  if (restarts < 0) return fail("restarts must be >= 0");
  if (folds < 0 || folds == 1) return fail("folds must be 0 (none) or at least 2");
  if (!(prior_weight >= 0.0) || !std::isfinite(prior_weight)) {
    return fail("prior_weight must be a finite number >= 0");
  }
  if (suggest < 0) return fail("suggest must be >= 0");
  if (suggest > 0 && folds < 2) {
    return fail(
        "suggest needs cross-validation (folds >= 2): the suggestions are where the "
        "fold systems disagree");
  }
  if (!(nan_penalty >= 0.0) || !std::isfinite(nan_penalty)) {
    return fail("nan_penalty must be a finite number >= 0");
  }
  if (!(output_resolution >= 0.0 && output_resolution < 0.1)) {
    return fail("output_resolution must be in [0, 0.1)");
  }
  if (!(progress_interval_seconds >= 0.0)) return fail("progress_interval_seconds must be >= 0");
  return true;
}

std::vector<std::string> ExternalInputs(const fis::Model& model) {
  std::vector<std::string> inputs;
  std::set<std::string> produced;
  for (const fis::System& system : model.systems) {
    for (const fis::Variable& v : system.inputs) {
      if (produced.count(v.name) == 0 &&
          std::find(inputs.begin(), inputs.end(), v.name) == inputs.end()) {
        inputs.push_back(v.name);
      }
    }
    for (const fis::Variable& v : system.outputs) produced.insert(v.name);
  }
  return inputs;
}

double PerformanceIndex(const fis::Model& model, const LabeledSet& set, Phase phase,
                        const TunerOptions& options, std::string* error) {
  std::string message;
  std::vector<int> rows;
  for (std::size_t i = 0; i < set.samples.size(); ++i) {
    if (HasLabel(set.samples[i], phase)) rows.push_back(static_cast<int>(i));
  }
  detail::Objective objective;
  const std::string output = options.output.empty() ? DefaultOutput(model) : options.output;
  if (!objective.Init(model, nullptr, set, rows, phase == Phase::kRaw, output, options.nan_penalty,
                      &message)) {
    if (error != nullptr) *error = message;
    return kNaN;
  }
  return objective.AtModel(model);
}

PriorWeightChoice ChoosePriorWeight(const fis::Model& nominal, const LabeledSet& set,
                                    TunerOptions options, const std::vector<double>& candidates) {
  PriorWeightChoice choice;
  if (candidates.empty()) {
    choice.error = "no candidate prior weight";
    return choice;
  }
  if (options.folds < 2) options.folds = 5;
  if (options.phase == Phase::kBoth) options.phase = Phase::kRaw;
  options.sensitivity = false;
  options.suggest = 0;
  double best = std::numeric_limits<double>::infinity();
  for (double weight : candidates) {
    options.prior_weight = weight;
    const Summary summary = Tune(nominal, set, options);
    if (!summary.ok) {
      choice.error = summary.error;
      return choice;
    }
    if (summary.interrupted) {
      choice.error = "interrupted";
      return choice;
    }
    const PhaseSummary& p = summary.phases[0];
    PriorWeightChoice::Row row;
    row.weight = weight;
    row.mean_held_out_pi = p.held_out_pi_per_sample;
    row.mean_training_pi = p.training_pi_per_sample;
    choice.rows.push_back(row);
    if (row.mean_held_out_pi < best || (row.mean_held_out_pi == best && weight < choice.weight)) {
      best = row.mean_held_out_pi;
      choice.weight = weight;
    }
  }
  choice.ok = true;
  return choice;
}

bool PerformanceIndexGradient(const fis::Model& model, const LabeledSet& set, Phase phase,
                              const TunerOptions& options, const std::vector<double>& box_point,
                              double* pi, std::vector<double>* gradient, std::string* error) {
  ParameterSpaceOptions space_options;
  space_options.patterns = options.params;
  space_options.pin_open_sides = options.pin_open_sides;
  ParameterSpace space;
  if (!ParameterSpace::Build(model, space_options, &space, error)) return false;
  std::vector<double> u = box_point.empty() ? space.ToBox(model) : box_point;
  if (u.size() != space.dimension()) {
    *error = "the box point has " + std::to_string(u.size()) + " coordinates, the space " +
             std::to_string(space.dimension());
    return false;
  }
  std::vector<int> rows;
  for (std::size_t i = 0; i < set.samples.size(); ++i) {
    if (HasLabel(set.samples[i], phase)) rows.push_back(static_cast<int>(i));
  }
  detail::Objective objective;
  const std::string output = options.output.empty() ? DefaultOutput(model) : options.output;
  if (!objective.Init(model, &space, set, rows, phase == Phase::kRaw, output, options.nan_penalty,
                      error) ||
      !objective.EnableGradient(error)) {
    return false;
  }
  gradient->assign(space.dimension(), 0.0);
  *pi = objective.AtBoxWithGradient(u.data(), gradient->data());
  return true;
}

Summary Tune(const fis::Model& nominal, const LabeledSet& set, const TunerOptions& options) {
  Summary summary;
  std::string why;
  if (!options.IsValid(&why)) {
    summary.error = why;
    return summary;
  }
  nlopt::algorithm algorithm = nlopt::LN_NELDERMEAD;
  FindAlgorithm(options.algorithm, &algorithm, nullptr);
  summary.algorithm = nlopt_algorithm_name(static_cast<nlopt_algorithm>(algorithm));
  ParameterSpaceOptions space_options;
  space_options.patterns = options.params;
  space_options.pin_open_sides = options.pin_open_sides;
  ParameterSpace space;
  if (!ParameterSpace::Build(nominal, space_options, &space, &why)) {
    summary.error = why;
    return summary;
  }
  for (std::size_t i = 0; i < space.dimension(); ++i) {
    summary.tuned_parameter_names.push_back(space.CoordinateName(i));
  }
  std::vector<std::string> adjusted;
  space.ToBox(nominal, &adjusted);
  for (const std::string& name : adjusted) {
    summary.warnings.push_back("term '" + name +
                               "': parameters out of order or outside the range; tuning moves "
                               "them to the nearest valid ones");
  }
  summary.output_name = options.output.empty() ? DefaultOutput(nominal) : options.output;
  summary.prior_weight = options.prior_weight;

  PhaseInputs in;
  in.set = &set;
  in.space = &space;
  in.options = &options;
  in.algorithm = algorithm;
  in.output = summary.output_name;
  std::vector<Phase> phases;
  if (options.phase == Phase::kBoth) {
    phases = {Phase::kRaw, Phase::kProcessed};
  } else {
    phases = {options.phase};
  }
  const fis::Model* start = &nominal;
  for (std::size_t i = 0; i < phases.size(); ++i) {
    PhaseSummary phase;
    in.start = start;
    phase.started_from_previous_phase = start != &nominal;
    if (!RunPhase(in, phases[i], &phase, &summary.interrupted, &why)) {
      summary.error = why;
      summary.phases.clear();
      return summary;
    }
    summary.phases.push_back(std::move(phase));
    if (summary.interrupted) break;
    if (options.continue_phases) start = &summary.phases.back().tuned_model;
  }
  summary.final_model = summary.phases.back().tuned_model;

  // Observability (Howard et al. 2001, Section 4.1): the two ratings against each other and
  // against the nominal system, on the samples rated both ways.
  {
    LabeledSet both;
    both.feature_names = set.feature_names;
    for (const Sample& s : set.samples) {
      if (HasLabel(s, Phase::kRaw) && HasLabel(s, Phase::kProcessed)) both.samples.push_back(s);
    }
    Observability& ob = summary.observability;
    ob.samples = static_cast<int>(both.samples.size());
    if (ob.samples > 0) {
      double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, pi = 0, abs_sum = 0;
      for (const Sample& s : both.samples) {
        const double x = s.label_raw, y = s.label_processed;
        sx += x;
        sy += y;
        sxx += x * x;
        syy += y * y;
        sxy += x * y;
        pi += (x - y) * (x - y);
        abs_sum += std::abs(x - y);
      }
      const double n = ob.samples;
      ob.raw_vs_processed_pi = pi;
      ob.raw_vs_processed_mean_abs = abs_sum / n;
      const double vx = sxx - sx * sx / n, vy = syy - sy * sy / n;
      ob.raw_vs_processed_correlation =
          vx > 0 && vy > 0 ? (sxy - sx * sy / n) / std::sqrt(vx * vy) : kNaN;
      TunerOptions plain = options;
      plain.output = summary.output_name;
      ob.nominal_vs_raw_pi = PerformanceIndex(nominal, both, Phase::kRaw, plain);
      ob.nominal_vs_processed_pi = PerformanceIndex(nominal, both, Phase::kProcessed, plain);
    }
  }
  if (!summary.phases.empty()) {
    // The output's range, for reports and plots.
    for (const fis::System& s : nominal.systems) {
      const int o = s.FindOutput(summary.output_name);
      if (o >= 0) {
        summary.output_min = s.outputs[o].min;
        summary.output_max = s.outputs[o].max;
      }
    }
  }
  summary.ok = true;
  return summary;
}

}  // namespace terrafis::tuner
