// What a user needs to trust a tuned file from few labels: the k-fold held-out PI in the reports,
// the regularisation toward the start (`prior_weight`) and its choice by cross-validation, and the
// samples suggested for labelling next.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"
#include "terrafis/tuner/parameter_space.h"
#include "terrafis/tuner/tuner.h"
#include "test_models.h"

namespace terrafis::tuner {
namespace {

using testing::Grid;
using testing::TableTwo;

// Table 2's ratings with noise of `noise` points (fixed seed), as a person's would be.
void LabelNoisily(const fis::Model& truth, double noise, LabeledSet* set) {
  fis::CompileResult compiled = fis::Compile(truth);
  ASSERT_TRUE(compiled.ok);
  fis::Scratch scratch(compiled.program);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> error(0.0, noise);
  for (Sample& s : set->samples) {
    double out = 0.0;
    fis::Evaluate(compiled.program, s.features.data(), &out, scratch);
    s.label_raw = s.label_processed = std::clamp(out + error(rng), 0.0, 10.0);
  }
}

fis::Model Start() {
  fis::Model model = TableTwo();
  model.systems[0].inputs[1].terms[1].params = {0.2, 0.3, 0.5, 0.7};
  return model;
}

TEST(Generalisation, TheBriefReportGivesTheHeldOutPiPerSample) {
  LabeledSet set = Grid(4);
  LabelNoisily(TableTwo(), 0.5, &set);
  TunerOptions options;
  options.folds = 4;
  options.sensitivity = false;
  options.max_evaluations = 2000;
  const Summary summary = Tune(Start(), set, options);
  ASSERT_TRUE(summary.ok) << summary.error;
  const PhaseSummary& p = summary.phases[0];
  ASSERT_EQ(p.folds.size(), 4u);
  double held = 0.0, nominal = 0.0, training = 0.0;
  int training_samples = 0;
  for (const FoldResult& f : p.folds) {
    held += f.held_out_pi;
    nominal += f.held_out_pi_nominal;
    training += f.training_pi;
    training_samples += p.samples - f.samples;
  }
  char line[256];
  std::snprintf(line, sizeof line,
                "  4-fold cross-validation, PI per sample: held-out %.4g (nominal system %.4g), "
                "training %.4g\n",
                held / p.samples, nominal / p.samples, training / training_samples);
  EXPECT_NE(summary.BriefReport().find(line), std::string::npos) << summary.BriefReport();
  EXPECT_NE(summary.FullReport().find(line), std::string::npos);
  // Held out, the tuned system does worse per sample than on the data it was tuned on.
  EXPECT_GT(held / p.samples, training / training_samples);
}

// Distance of the tuned file's box point from the start's.
double Moved(const fis::Model& start, const fis::Model& tuned) {
  ParameterSpace space;
  std::string why;
  EXPECT_TRUE(ParameterSpace::Build(start, {}, &space, &why)) << why;
  const std::vector<double> a = space.ToBox(start), b = space.ToBox(tuned);
  double d2 = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d2 += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(d2);
}

// Tuning never leaves a fold's training part worse than the start did, rounding included: on the
// shipped set one fold's optimum reached a sample by a degree of 2e-5, which the rounding of the
// written parameters took away (a NaN penalty of 100); such parameters keep full precision.
TEST(Generalisation, NoFoldEndsWorseOnItsTrainingPartThanTheStart) {
  const fis::RulesFile file =
      fis::ReadRulesFile(std::string(TERRAFIS_SOURCE_DIR) + "/rules/traversability.rules");
  ASSERT_TRUE(file.ok());
  LabeledSet set;
  std::vector<fis::Diagnostic> diagnostics;
  ASSERT_TRUE(ReadLabeledSet(std::string(TERRAFIS_SOURCE_DIR) + "/labeled_sets/default",
                             ExternalInputs(file.model()), &set, &diagnostics));
  TunerOptions options;
  options.folds = 5;
  options.sensitivity = false;
  const Summary summary = Tune(file.model(), set, options);
  ASSERT_TRUE(summary.ok) << summary.error;
  const PhaseSummary& p = summary.phases[0];
  ASSERT_EQ(p.folds.size(), 5u);
  for (const FoldResult& f : p.folds) {
    // The start's PI on the fold's training part: all samples but the held-out ones.
    const double start_training = p.initial_pi - f.held_out_pi_nominal;
    EXPECT_LE(f.training_pi, start_training + 1e-9) << summary.FullReport();
  }
}

TEST(Generalisation, ThePriorWeightHoldsTheParametersNearTheStart) {
  LabeledSet set = Grid(4);
  LabelNoisily(TableTwo(), 1.0, &set);
  TunerOptions options;
  options.sensitivity = false;
  options.output_resolution = 0;
  std::vector<double> moved, pi;
  for (double weight : {0.0, 10.0, 1000.0}) {
    options.prior_weight = weight;
    const Summary summary = Tune(Start(), set, options);
    ASSERT_TRUE(summary.ok) << summary.error;
    moved.push_back(Moved(Start(), summary.final_model));
    // The reported PI is the plain sum of squared errors of the written file.
    pi.push_back(summary.phases[0].final_pi);
    EXPECT_DOUBLE_EQ(pi.back(),
                     PerformanceIndex(summary.final_model, set, Phase::kRaw, TunerOptions{}));
  }
  EXPECT_GT(moved[0], moved[1]);
  EXPECT_GT(moved[1], moved[2]);
  EXPECT_LT(moved[2], 0.1 * moved[0]) << moved[0] << " " << moved[1] << " " << moved[2];
  EXPECT_LE(pi[0], pi[1]);
  EXPECT_LE(pi[1], pi[2]);
}

TEST(Generalisation, ThePriorWeightIsChosenByTheHeldOutPi) {
  LabeledSet set = Grid(4);
  LabelNoisily(TableTwo(), 1.5, &set);
  TunerOptions options;
  options.folds = 4;
  options.max_evaluations = 2000;
  const std::vector<double> candidates = {0.0, 1.0, 100.0};
  const PriorWeightChoice choice = ChoosePriorWeight(Start(), set, options, candidates);
  ASSERT_TRUE(choice.ok) << choice.error;
  ASSERT_EQ(choice.rows.size(), 3u);
  double best = INFINITY;
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(choice.rows[i].weight, candidates[i]);
    // Each row is the cross-validation a tuning with that weight reports.
    options.prior_weight = candidates[i];
    options.sensitivity = false;
    const Summary summary = Tune(Start(), set, options);
    ASSERT_TRUE(summary.ok);
    double held = 0.0;
    for (const FoldResult& f : summary.phases[0].folds) held += f.held_out_pi;
    EXPECT_DOUBLE_EQ(choice.rows[i].mean_held_out_pi, held / summary.phases[0].samples);
    best = std::min(best, choice.rows[i].mean_held_out_pi);
  }
  for (const auto& row : choice.rows) {
    if (row.weight == choice.weight) {
      EXPECT_EQ(row.mean_held_out_pi, best);
    }
  }
  EXPECT_NE(choice.Report().find("<- chosen"), std::string::npos) << choice.Report();
  EXPECT_FALSE(ChoosePriorWeight(Start(), set, options, {}).ok);
}

TEST(Generalisation, SuggestsUnlabelledSamplesWhereTheFoldsDisagree) {
  LabeledSet set = Grid(5);
  LabelNoisily(TableTwo(), 0.5, &set);
  // Ten samples lose their rating; one of them lies far from every labelled sample.
  std::set<std::string> unlabelled;
  for (int i = 0; i < 10; ++i) {
    Sample& s = set.samples[static_cast<std::size_t>(i * 2)];
    s.label_raw = NAN;
    unlabelled.insert(s.id);
  }
  Sample far;
  far.id = "far";
  far.features = {0.99, 0.99};
  far.label_raw = far.label_processed = NAN;
  set.samples.push_back(far);
  unlabelled.insert("far");
  TunerOptions options;
  options.folds = 3;
  options.suggest = 4;
  options.sensitivity = false;
  options.max_evaluations = 2000;
  const Summary summary = Tune(Start(), set, options);
  ASSERT_TRUE(summary.ok) << summary.error;
  const std::vector<Suggestion>& s = summary.phases[0].suggestions;
  ASSERT_EQ(s.size(), 4u);
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(unlabelled.count(s[i].id), 1u) << s[i].id;
    EXPECT_GE(s[i].spread, 0.0);
    if (i > 0) {
      EXPECT_TRUE(s[i - 1].spread > s[i].spread ||
                  (s[i - 1].spread == s[i].spread && s[i - 1].distance >= s[i].distance));
    }
    // The distance is to the nearest labelled sample, in the inputs' ranges (both 0..1 here).
    const Sample& sample = *std::find_if(set.samples.begin(), set.samples.end(),
                                         [&](const Sample& x) { return x.id == s[i].id; });
    double nearest = INFINITY;
    for (const Sample& other : set.samples) {
      if (std::isnan(other.label_raw)) continue;
      nearest = std::min(nearest, std::hypot(sample.features[0] - other.features[0],
                                             sample.features[1] - other.features[1]));
    }
    EXPECT_DOUBLE_EQ(s[i].distance, nearest);
  }
  options.folds = 0;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_EQ(why,
            "suggest needs cross-validation (folds >= 2): the suggestions are where the fold "
            "systems disagree");
}

}  // namespace
}  // namespace terrafis::tuner
