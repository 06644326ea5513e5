// Gradient tuning: the PI's exact gradient through the box map (parameter_space.h) against
// central differences of the PI itself, at points where a term's coordinates are out of order
// (the map sorts them), and the gradient algorithms against Nelder–Mead on one problem, side by
// side.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"
#include "terrafis/tuner/parameter_space.h"
#include "terrafis/tuner/tuner.h"
#include "test_models.h"

namespace terrafis::tuner {
namespace {

using testing::Grid;
using testing::LabelWith;
using testing::TableTwo;

// The PI at box point u, as the tuner measures it.
double PiAt(const fis::Model& model, const ParameterSpace& space, const LabeledSet& set,
            const std::vector<double>& u) {
  fis::Model probe = model;
  space.Apply(u.data(), &probe);
  return PerformanceIndex(probe, set, Phase::kRaw, TunerOptions{});
}

TEST(GradientTuning, PiGradientMatchesCentralDifferencesThroughTheBox) {
  const fis::Model model = TableTwo();
  LabeledSet set = Grid(7);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> label(0.0, 10.0);
  for (Sample& s : set.samples) s.label_raw = label(rng);
  ParameterSpace space;
  std::string why;
  ASSERT_TRUE(ParameterSpace::Build(model, {}, &space, &why)) << why;
  std::uniform_real_distribution<double> unit(0.02, 0.98);
  int checked = 0;
  for (int trial = 0; trial < 8; ++trial) {
    // Random box points: a term's coordinates come in any order, which the map sorts.
    std::vector<double> u(space.dimension());
    for (double& x : u) x = unit(rng);
    double pi = 0.0;
    std::vector<double> gradient;
    ASSERT_TRUE(
        PerformanceIndexGradient(model, set, Phase::kRaw, TunerOptions{}, u, &pi, &gradient, &why))
        << why;
    EXPECT_NEAR(pi, PiAt(model, space, set, u), 1e-9 * pi);
    for (std::size_t i = 0; i < u.size(); ++i) {
      double fd[2];
      const double steps[2] = {1e-6, 4e-6};
      for (int k = 0; k < 2; ++k) {
        std::vector<double> up = u, down = u;
        up[i] += steps[k];
        down[i] -= steps[k];
        fd[k] = (PiAt(model, space, set, up) - PiAt(model, space, set, down)) / (2 * steps[k]);
      }
      const double scale = std::max(1.0, std::abs(fd[0]));
      if (std::abs(fd[0] - fd[1]) > 1e-6 * scale) continue;  // straddles a kink
      ++checked;
      EXPECT_NEAR(gradient[i], fd[0], 1e-6 * scale) << space.CoordinateName(i);
    }
  }
  EXPECT_GT(checked, 8 * static_cast<int>(space.dimension()) * 9 / 10);
}

// The tuner's recovery problem: Table 2 labelled by itself, started from a perturbed copy.
fis::Model Perturbed(const fis::Model& model) {
  fis::Model out = model;
  fis::Variable& slope = out.systems[0].inputs[1];
  slope.terms[0].params = {0, 0, 0.25, 0.4};
  slope.terms[1].params = {0.2, 0.3, 0.5, 0.7};
  fis::Variable& roughness = out.systems[0].inputs[0];
  roughness.terms[1].params = {0.3, 0.4, 0.6, 0.8};
  return out;
}

TEST(GradientTuning, LbfgsReachesNelderMeadsPiInAFractionOfItsEvaluations) {
  const fis::Model truth = TableTwo();
  LabeledSet set = Grid(8);
  LabelWith(truth, &set);
  TunerOptions options;
  options.sensitivity = false;
  options.ftol = 1e-10;
  options.output_resolution = 0;
  const Summary simplex = Tune(Perturbed(truth), set, options);
  ASSERT_TRUE(simplex.ok) << simplex.error;
  options.algorithm = "lbfgs";
  const Summary lbfgs = Tune(Perturbed(truth), set, options);
  ASSERT_TRUE(lbfgs.ok) << lbfgs.error;
  const PhaseSummary& s = simplex.phases[0];
  const PhaseSummary& g = lbfgs.phases[0];
  EXPECT_GT(s.initial_pi, 1.0);
  EXPECT_LE(g.final_pi, s.final_pi) << lbfgs.FullReport();
  // The first iteration at which the gradient run's best PI is at most Nelder–Mead's final PI.
  int reached = -1;
  for (std::size_t i = 0; i < g.best_pi_history.size(); ++i) {
    if (g.best_pi_history[i] <= s.final_pi) {
      reached = static_cast<int>(i) + 1;
      break;
    }
  }
  ASSERT_GT(reached, 0);
  EXPECT_LE(reached * 10, s.iterations) << reached << " against " << s.iterations;
}

TEST(GradientTuning, EveryGradientAlgorithmLowersThePi) {
  const fis::Model truth = TableTwo();
  LabeledSet set = Grid(6);
  LabelWith(truth, &set);
  for (const char* algorithm : {"lbfgs", "slsqp", "mma", "LD_TNEWTON"}) {
    SCOPED_TRACE(algorithm);
    TunerOptions options;
    options.sensitivity = false;
    options.algorithm = algorithm;
    options.max_evaluations = 300;
    const Summary summary = Tune(Perturbed(truth), set, options);
    ASSERT_TRUE(summary.ok) << summary.error;
    // Each stops where its own test says (MMA's conservative steps can settle early on a
    // piecewise-smooth PI); each must move the PI down and not fail.
    EXPECT_LT(summary.phases[0].final_pi, summary.phases[0].initial_pi) << summary.BriefReport();
    EXPECT_NE(summary.phases[0].stop_reason, StopReason::kFailure) << summary.BriefReport();
  }
}

// A Takagi–Sugeno system whose consequents (constants, a linear term's coefficients and
// intercept) are tuned: the gradient through their intervals, and L-BFGS recovering them.
const char* kTakagiSugeno = R"(system s {
  type tsk
  and prod
  defuzzifier weighted_average
  input a [0, 1] {
    term LOW  left_shoulder 0 1
    term HIGH right_shoulder 0 1
  }
  input b [0, 2] {
    term LOW  left_shoulder 0 2
    term HIGH right_shoulder 0 2
  }
  output y [0, 10] {
    term FLAT constant 2
    term RISE linear 3 1 1
    term TOP  constant 8
  }
  rules {
    if a is LOW and b is LOW then y is FLAT
    if a is HIGH and b is LOW then y is RISE
    if b is HIGH then y is TOP
  }
}
)";

TEST(GradientTuning, TakagiSugenoConsequentsAreTunedOnTheirExactGradient) {
  const fis::RulesFile file = fis::ParseRules(kTakagiSugeno, "tsk.rules");
  ASSERT_TRUE(file.ok()) << fis::FormatAll(file.diagnostics());
  fis::Model truth = file.model();
  truth.systems[0].outputs[0].terms[0].params = {3.5};
  truth.systems[0].outputs[0].terms[1].params = {5, -0.5, 0.25};
  truth.systems[0].outputs[0].terms[2].params = {7};
  LabeledSet set;
  set.feature_names = {"a", "b"};
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      Sample sample;
      sample.id = "g";
      sample.id += std::to_string(i * 6 + j);
      sample.features = {i / 5.0, 2.0 * j / 5.0};
      set.samples.push_back(sample);
    }
  }
  LabelWith(truth, &set);
  TunerOptions options;
  options.params = {"s.y.*"};
  options.sensitivity = false;
  options.output_resolution = 0;
  ParameterSpace space;
  std::string why;
  ASSERT_TRUE(ParameterSpace::Build(file.model(), {options.params, true}, &space, &why)) << why;
  ASSERT_EQ(space.dimension(), 5u);
  EXPECT_EQ(space.CoordinateName(1), "s.y.RISE.c1");
  EXPECT_EQ(space.CoordinateName(3), "s.y.RISE.k");
  // The gradient through the consequents' intervals against central differences of the PI.
  const std::vector<double> u = {0.3, 0.6, 0.45, 0.7, 0.2};
  double pi = 0.0;
  std::vector<double> gradient;
  ASSERT_TRUE(
      PerformanceIndexGradient(file.model(), set, Phase::kRaw, options, u, &pi, &gradient, &why))
      << why;
  for (std::size_t i = 0; i < u.size(); ++i) {
    std::vector<double> up = u, down = u;
    up[i] += 1e-6;
    down[i] -= 1e-6;
    const double fd =
        (PiAt(file.model(), space, set, up) - PiAt(file.model(), space, set, down)) / 2e-6;
    EXPECT_NEAR(gradient[i], fd, 1e-6 * std::max(1.0, std::abs(fd))) << space.CoordinateName(i);
  }
  options.algorithm = "lbfgs";
  const Summary summary = Tune(file.model(), set, options);
  ASSERT_TRUE(summary.ok) << summary.error;
  EXPECT_GT(summary.phases[0].initial_pi, 10.0);
  EXPECT_LT(summary.phases[0].final_pi, 1e-6) << summary.FullReport();
  const std::vector<double>& rise = summary.final_model.systems[0].outputs[0].terms[1].params;
  EXPECT_NEAR(rise[0], 5.0, 1e-3);
  EXPECT_NEAR(rise[1], -0.5, 1e-3);
  EXPECT_NEAR(rise[2], 0.25, 1e-3);
}

TEST(GradientTuning, ASystemWithoutDerivativesIsRefusedByName) {
  fis::Model model = TableTwo();
  fis::Term& steep = model.systems[0].inputs[1].terms[2];
  steep.type = fis::TermType::kRectangle;
  steep.params = {0.6, 1.0};
  LabeledSet set = Grid(3);
  LabelWith(TableTwo(), &set);
  TunerOptions options;
  options.algorithm = "lbfgs";
  const Summary summary = Tune(model, set, options);
  EXPECT_FALSE(summary.ok);
  EXPECT_EQ(summary.error,
            "--algorithm lbfgs needs the PI's gradient, which this system has not: term "
            "'traversability.slope.STEEP' is a rectangle, a step, which has no derivative (use "
            "a derivative-free algorithm such as neldermead)");
  options.algorithm = "neldermead";
  EXPECT_TRUE(Tune(model, set, options).ok);
}

}  // namespace
}  // namespace terrafis::tuner
