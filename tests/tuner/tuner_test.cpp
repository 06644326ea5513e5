// The DOP tuner end to end: recovery of a known system, determinism, phases, NaN penalty,
// cross-validation, sensitivity and the JSON report.
#include "terrafis/tuner/tuner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "terrafis/fis/program.h"
#include "test_models.h"

namespace terrafis::tuner {
namespace {

using testing::Grid;
using testing::LabelWith;
using testing::TableTwo;

// Moves every free tuned parameter by +-5 % of its variable's range (random signs), then
// restores the order; pinned sides (on the range bounds) stay.
fis::Model Perturbed(const fis::Model& model, std::uint64_t seed) {
  fis::Model out = model;
  std::mt19937_64 generator(seed);
  for (fis::Variable& v : out.systems[0].inputs) {
    const double range = v.max - v.min;
    for (fis::Term& t : v.terms) {
      for (std::size_t i = 0; i < t.params.size(); ++i) {
        const bool pinned_left = t.params[i] == v.min && t.params[i == 0 ? 1 : i - 1] == v.min;
        const bool pinned_right =
            t.params[i] == v.max && t.params[i + 1 < t.params.size() ? i + 1 : i - 1] == v.max;
        if (pinned_left || pinned_right) continue;
        const double sign = (generator() & 1) ? 1.0 : -1.0;
        t.params[i] = std::clamp(t.params[i] + sign * 0.05 * range, v.min, v.max);
      }
      std::sort(t.params.begin(), t.params.end());
    }
  }
  return out;
}

TEST(Tuner, RecoversAKnownSystemFromAPerturbedStart) {
  const fis::Model truth = TableTwo();
  LabeledSet set = Grid(6);
  LabelWith(truth, &set);
  const fis::Model start = Perturbed(truth, 7);
  TunerOptions options;
  options.phase = Phase::kRaw;
  options.ftol = 1e-12;
  options.max_evaluations = 20000;
  options.restarts = 4;
  options.sensitivity = false;
  const Summary summary = Tune(start, set, options);
  ASSERT_TRUE(summary.ok) << summary.error;
  const PhaseSummary& p = summary.phases[0];
  EXPECT_GT(p.initial_pi, 1.0);  // the perturbation matters
  EXPECT_LE(p.final_pi, 0.01 * p.initial_pi) << summary.FullReport();
  EXPECT_LE(p.final_pi / p.samples, 1e-4) << summary.FullReport();
  EXPECT_GE(p.relative_improvement_percent, 99.0);
}

TEST(Tuner, FixedSeedGivesIdenticalResults) {
  const fis::Model truth = TableTwo();
  LabeledSet set = Grid(4);
  LabelWith(truth, &set);
  const fis::Model start = Perturbed(truth, 3);
  for (const char* algorithm : {"neldermead", "crs2"}) {
    TunerOptions options;
    options.algorithm = algorithm;
    options.max_evaluations = 600;
    options.restarts = 2;
    options.seed = 99;
    const Summary a = Tune(start, set, options);
    const Summary b = Tune(start, set, options);
    ASSERT_TRUE(a.ok && b.ok) << a.error;
    EXPECT_EQ(a.phases[0].pi_history, b.phases[0].pi_history) << algorithm;
    ASSERT_EQ(a.phases[0].parameters.size(), b.phases[0].parameters.size());
    for (std::size_t i = 0; i < a.phases[0].parameters.size(); ++i) {
      EXPECT_EQ(a.phases[0].parameters[i].after, b.phases[0].parameters[i].after) << algorithm;
    }
    EXPECT_EQ(a.phases[0].final_pi, b.phases[0].final_pi);
  }
}

TEST(Tuner, EveryTunedFileHoldsValidTerms) {
  // Whatever the optimiser does (here a global search that samples the whole box), the result
  // has ordered terms inside their ranges.
  const fis::Model truth = TableTwo();
  LabeledSet set = Grid(4);
  LabelWith(truth, &set);
  for (const char* algorithm : {"neldermead", "direct", "isres", "cobyla"}) {
    TunerOptions options;
    options.algorithm = algorithm;
    options.max_evaluations = 300;
    options.pin_open_sides = false;
    const Summary s = Tune(Perturbed(truth, 11), set, options);
    ASSERT_TRUE(s.ok) << s.error;
    for (const fis::Variable& v : s.final_model.systems[0].inputs) {
      for (const fis::Term& t : v.terms) {
        std::string why;
        EXPECT_TRUE(IsValidTerm(t, v.min, v.max, &why))
            << algorithm << " " << t.name << ": " << why;
      }
    }
  }
}

TEST(Tuner, PhasesStartFromTheNominalUnlessContinued) {
  const fis::Model truth = TableTwo();
  LabeledSet set = Grid(4);
  LabelWith(truth, &set);
  for (Sample& s : set.samples) s.label_raw = std::min(10.0, s.label_raw + 1.0);  // a biased rater
  const fis::Model start = Perturbed(truth, 5);
  TunerOptions options;
  options.phase = Phase::kBoth;
  options.max_evaluations = 400;
  const Summary separate = Tune(start, set, options);
  ASSERT_TRUE(separate.ok) << separate.error;
  ASSERT_EQ(separate.phases.size(), 2u);
  EXPECT_EQ(separate.phases[0].label_column, "label_raw");
  EXPECT_EQ(separate.phases[1].label_column, "label_processed");
  // Each phase's initial PI is the nominal system's PI against its own labels.
  EXPECT_EQ(separate.phases[0].initial_pi, PerformanceIndex(start, set, Phase::kRaw, options));
  EXPECT_EQ(separate.phases[1].initial_pi,
            PerformanceIndex(start, set, Phase::kProcessed, options));
  EXPECT_FALSE(separate.phases[1].started_from_previous_phase);

  options.continue_phases = true;
  const Summary chained = Tune(start, set, options);
  ASSERT_TRUE(chained.ok);
  EXPECT_TRUE(chained.phases[1].started_from_previous_phase);
  EXPECT_EQ(chained.phases[1].initial_pi,
            PerformanceIndex(chained.phases[0].tuned_model, set, Phase::kProcessed, options));
  // The observability check compares the two ratings: the raw ones are 1 higher (or capped).
  EXPECT_EQ(chained.observability.samples, 16);
  EXPECT_GT(chained.observability.raw_vs_processed_pi, 0.0);
}

TEST(Tuner, PiIsTheSumOfSquaredErrorsAndNanOutputsArePenalised) {
  fis::Model model = TableTwo();
  LabeledSet set = Grid(3);
  for (Sample& s : set.samples) s.label_raw = s.label_processed = 5.0;
  // A gap: ROUGH narrowed so that roughness 0.5 (the middle row of the grid) fires no rule when
  // SMOOTH and ROCKY do not reach it either; the output's default is NaN.
  fis::Variable& roughness = model.systems[0].inputs[0];
  roughness.terms[0].params = {0, 0, 0.1, 0.2};
  roughness.terms[1].params = {0.6, 0.6, 0.6, 0.6};
  roughness.terms[2].params = {0.8, 0.9, 1, 1};
  TunerOptions options;
  options.nan_penalty = 100.0;
  fis::CompileResult compiled = fis::Compile(model);
  ASSERT_TRUE(compiled.ok);
  fis::Scratch scratch(compiled.program);
  double expected = 0.0;
  int nan_count = 0;
  for (const Sample& s : set.samples) {
    double in[2] = {s.features[0], s.features[1]}, out = 0.0;
    fis::Evaluate(compiled.program, in, &out, scratch);
    if (std::isnan(out)) {
      expected += 100.0;
      ++nan_count;
    } else {
      expected += (out - 5.0) * (out - 5.0);
    }
  }
  ASSERT_EQ(nan_count, 3);  // roughness 0.5 with each of the three slopes
  EXPECT_DOUBLE_EQ(PerformanceIndex(model, set, Phase::kRaw, options), expected);

  options.params = {"slope.*"};  // roughness cannot move: the NaN samples stay
  options.max_evaluations = 50;
  const Summary s = Tune(model, set, options);
  ASSERT_TRUE(s.ok) << s.error;
  EXPECT_EQ(s.phases[0].nan_samples_before, (std::vector<std::string>{"g1_0", "g1_1", "g1_2"}));
  EXPECT_EQ(s.phases[0].nan_samples_after, (std::vector<std::string>{"g1_0", "g1_1", "g1_2"}));
}

TEST(Tuner, CrossValidationReportsEachFold) {
  const fis::Model truth = TableTwo();
  LabeledSet set = Grid(4);
  LabelWith(truth, &set);
  TunerOptions options;
  options.folds = 4;
  options.max_evaluations = 200;
  const Summary s = Tune(Perturbed(truth, 2), set, options);
  ASSERT_TRUE(s.ok) << s.error;
  const PhaseSummary& p = s.phases[0];
  ASSERT_EQ(p.folds.size(), 4u);
  int held = 0;
  double sum = 0.0;
  for (const FoldResult& f : p.folds) {
    held += f.samples;
    sum += f.held_out_pi;
    EXPECT_GE(f.held_out_pi, 0.0);
  }
  EXPECT_EQ(held, 16);  // every sample is held out exactly once
  EXPECT_DOUBLE_EQ(p.mean_held_out_pi, sum / 4.0);

  options.folds = 17;
  const Summary too_many = Tune(truth, set, options);
  EXPECT_FALSE(too_many.ok);
  EXPECT_EQ(too_many.error,
            "--folds 17 needs at least as many samples with a label_raw rating; the set has 16");
}

TEST(Tuner, SensitivityIsTheCentralDifferenceOfThePi) {
  const fis::Model truth = TableTwo();
  LabeledSet set = Grid(5);
  LabelWith(truth, &set);
  const fis::Model start = Perturbed(truth, 9);
  TunerOptions options;
  options.params = {"slope.SLOPED"};
  options.max_evaluations = 100;
  const Summary s = Tune(start, set, options);
  ASSERT_TRUE(s.ok) << s.error;
  const PhaseSummary& p = s.phases[0];
  ASSERT_EQ(p.sensitivity.size(), 5u);  // 4 parameters and the variable's total
  EXPECT_EQ(p.sensitivity[1].name, "slope.SLOPED.b");
  // Recompute dPI/db at the start by hand.
  const double h = 1e-3;
  fis::Model up = start, down = start;
  up.systems[0].inputs[1].terms[1].params[1] += h;
  down.systems[0].inputs[1].terms[1].params[1] -= h;
  const double derivative = (PerformanceIndex(up, set, Phase::kRaw, options) -
                             PerformanceIndex(down, set, Phase::kRaw, options)) /
                            (2 * h);
  EXPECT_NEAR(p.sensitivity[1].at_start, derivative, 1e-9 * (1 + std::abs(derivative)));
  EXPECT_TRUE(p.sensitivity[4].variable);
  EXPECT_EQ(p.sensitivity[4].name, "slope");
  double total = 0;
  for (int i = 0; i < 4; ++i) total += std::abs(p.sensitivity[i].at_start);
  EXPECT_DOUBLE_EQ(p.sensitivity[4].at_start, total);
}

TEST(Tuner, StopReasons) {
  const fis::Model truth = TableTwo();
  LabeledSet set = Grid(4);
  LabelWith(truth, &set);
  TunerOptions options;
  options.max_evaluations = 25;
  options.ftol = 0;
  Summary s = Tune(Perturbed(truth, 1), set, options);
  ASSERT_TRUE(s.ok);
  EXPECT_EQ(s.phases[0].stop_reason, StopReason::kMaxEvaluations);
  EXPECT_EQ(s.phases[0].iterations, 25);
  EXPECT_EQ(s.phases[0].stop_message, "reached --maxeval (25)");

  options.max_evaluations = 100000;
  options.ftol = 1e-3;
  options.steady_window = 30;
  s = Tune(Perturbed(truth, 1), set, options);
  ASSERT_TRUE(s.ok);
  EXPECT_TRUE(s.phases[0].stop_reason == StopReason::kPiSteady ||
              s.phases[0].stop_reason == StopReason::kSimplexConverged)
      << s.phases[0].stop_message;

  std::atomic<bool> stop{true};
  options.stop_flag = &stop;
  s = Tune(Perturbed(truth, 1), set, options);
  ASSERT_TRUE(s.ok);
  EXPECT_TRUE(s.interrupted);
  EXPECT_EQ(s.phases[0].stop_reason, StopReason::kInterrupted);
  EXPECT_EQ(s.phases[0].iterations, 1);  // the flag is seen after the first evaluation
}

TEST(Tuner, InvalidOptionsAndSetUpErrors) {
  TunerOptions options;
  std::string why;
  EXPECT_TRUE(options.IsValid(&why));
  options.algorithm = "LD_LBFGS";
  EXPECT_TRUE(options.IsValid(&why));
  options.algorithm = "LD_AUGLAG";
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_EQ(why,
            "algorithm 'LD_AUGLAG' needs a local optimiser or constraints the tuner does not set "
            "up; use neldermead, sbplx, bobyqa, cobyla, praxis, direct, crs2, isres, esch, lbfgs, "
            "slsqp or mma");
  options.algorithm = "simplex";
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_EQ(why,
            "unknown algorithm 'simplex' (use neldermead, sbplx, bobyqa, cobyla, praxis, newuoa, "
            "direct, direct_l, crs2, isres, esch, lbfgs, slsqp, mma, or an NLopt name such as "
            "LN_SBPLX)");
  options.algorithm = "LN_SBPLX";
  EXPECT_TRUE(options.IsValid(&why));
  options.folds = 1;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_EQ(why, "folds must be 0 (none) or at least 2");

  LabeledSet set = Grid(2);
  set.feature_names = {"roughness", "slop"};
  const Summary s = Tune(TableTwo(), set, TunerOptions{});
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.error, "the labelled set has no column for input 'slope'");
}

TEST(Tuner, JsonReportHoldsTheResults) {
  const fis::Model truth = TableTwo();
  LabeledSet set = Grid(3);
  LabelWith(truth, &set);
  TunerOptions options;
  options.max_evaluations = 60;
  const Summary s = Tune(Perturbed(truth, 4), set, options);
  ASSERT_TRUE(s.ok);
  const nlohmann::json j = nlohmann::json::parse(s.JsonReport());
  const nlohmann::json& p = j["phases"][0];
  EXPECT_EQ(p["initial_pi"].get<double>(), s.phases[0].initial_pi);
  EXPECT_EQ(p["final_pi"].get<double>(), s.phases[0].final_pi);
  EXPECT_EQ(p["iterations"].get<int>(), s.phases[0].iterations);
  EXPECT_EQ(p["stop_reason"].get<std::string>(), "maxeval");
  EXPECT_EQ(p["per_sample"].size(), 9u);
  EXPECT_EQ(p["per_sample"][0]["hc"].get<double>(), set.samples[0].label_raw);
  EXPECT_EQ(p["parameters"].size(), s.tuned_parameter_names.size());
  EXPECT_EQ(p["pi_history"].size(), static_cast<std::size_t>(s.phases[0].iterations));
}

}  // namespace
}  // namespace terrafis::tuner
