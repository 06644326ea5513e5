// The whole deployment chain in one test: tune rules/traversability.rules on the default labelled
// set (Howard et al. 2001's DOP), export the tuned model as C, compile it with gcc, and check that
// the compiled code evaluates exactly like the engine on the tuned model, not the nominal one.
#include <gtest/gtest.h>

#include <cmath>

#include "export_cases.h"
#include "terrafis/fis/export.h"
#include "terrafis/tuner/tuner.h"

namespace terrafis::fis {
namespace {

TEST(TuneExportCompileEvaluate, TunedTraversabilityRunsAsGeneratedC) {
  const std::string path = TERRAFIS_SOURCE_DIR "/rules/traversability.rules";
  const std::string text = testing::ReadText(path);
  RulesFile file = ParseRules(text, path);
  ASSERT_TRUE(file.ok()) << FormatAll(file.diagnostics());
  const Model& nominal = file.model();

  tuner::LabeledSet set;
  std::vector<Diagnostic> diagnostics;
  ASSERT_TRUE(tuner::ReadLabeledSet(TERRAFIS_SOURCE_DIR "/labeled_sets/default",
                                    tuner::ExternalInputs(nominal), &set, &diagnostics))
      << FormatAll(diagnostics);
  tuner::TunerOptions options;
  options.max_evaluations = 300;
  options.sensitivity = false;
  tuner::Summary summary = tuner::Tune(nominal, set, options);
  ASSERT_TRUE(summary.ok) << summary.error;
  ASSERT_FALSE(summary.phases.empty());
  const tuner::PhaseSummary& phase = summary.phases.back();
  EXPECT_LT(phase.final_pi, phase.initial_pi);
  int moved = 0;
  for (const auto& p : phase.parameters) moved += p.before != p.after;
  ASSERT_GT(moved, 0) << "tuning moved no parameter";

  ExportOptions export_options;
  export_options.prefix = "tuned";
  export_options.source_name = path;
  export_options.source_text = text;
  ExportResult exported = ExportSource(summary.final_model, export_options);
  ASSERT_TRUE(exported.ok) << FormatAll(exported.diagnostics);
  testing::CompiledEvaluator generated;
  std::string error;
  ASSERT_TRUE(generated.Build("gcc", false, false, testing::AnyLockPrevious(summary.final_model),
                              "tuned", exported.text, "tune_export", &error))
      << error;

  CompileResult tuned = Compile(summary.final_model);
  CompileResult start = Compile(nominal);
  ASSERT_TRUE(tuned.ok && start.ok);
  // The labelled samples themselves, then random inputs.
  std::vector<double> in;
  for (const auto& sample : set.samples)
    in.insert(in.end(), sample.features.begin(), sample.features.end());
  const std::size_t ni = tuned.program.num_inputs(), no = tuned.program.num_outputs();
  std::vector<double> random = testing::RandomInputs(tuned.program, 2000, 3);
  in.insert(in.end(), random.begin(), random.end());
  const int rows = static_cast<int>(in.size() / ni);
  std::vector<double> engine(rows * no), nominal_out(rows * no), compiled(rows * no);
  Scratch scratch(tuned.program), start_scratch(start.program);
  EvaluateBatch(tuned.program, in.data(), rows, engine.data(), scratch);
  EvaluateBatch(start.program, in.data(), rows, nominal_out.data(), start_scratch);
  generated.Eval(in.data(), compiled.data(), rows);
  int differs_from_nominal = 0;
  for (std::size_t k = 0; k < engine.size(); ++k) {
    if (std::isnan(engine[k])) {
      EXPECT_TRUE(std::isnan(compiled[k])) << "value " << k;
      continue;
    }
    EXPECT_NEAR(compiled[k], engine[k], 1e-12) << "value " << k;
    if (std::fabs(engine[k] - nominal_out[k]) > 1e-9) ++differs_from_nominal;
  }
  EXPECT_GT(differs_from_nominal, 0);
}

}  // namespace
}  // namespace terrafis::fis
