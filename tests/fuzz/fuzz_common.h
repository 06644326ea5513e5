// The bodies of the libFuzzer targets, shared with the regression test (fuzz_regression_test.cpp)
// so that every input that once crashed is replayed through exactly the code that fuzzes it: a
// reader, then for every model it accepts the compiler, the evaluator (in range, beyond the range,
// NaN, ±Inf) and the writers of every format.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "terrafis/fis/formats.h"
#include "terrafis/fis/model.h"
#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"
#include "terrafis/tuner/labeled_set.h"

namespace terrafis::fuzz {

// Sample counts above this make one evaluation take long enough to look like a hang to libFuzzer;
// they are legal, so such models are compiled but not evaluated.
inline constexpr int kMaxEvaluatedResolution = 20000;

inline bool CheapToEvaluate(const fis::Model& model) {
  for (const auto& system : model.systems)
    for (const auto& output : system.outputs)
      if (output.defuzzifier.resolution > kMaxEvaluatedResolution) return false;
  return true;
}

// Compiles and evaluates at each input's min, midpoint and max, beyond the range, and at NaN/±Inf.
inline void ExerciseModel(const fis::Model& model) {
  fis::CompileResult compiled = fis::Compile(model);
  if (compiled.ok && CheapToEvaluate(model)) {
    const fis::Program& program = compiled.program;
    fis::Scratch scratch(program);
    fis::State state(program);
    std::vector<double> inputs(program.num_inputs()), outputs(program.num_outputs());
    const double kInf = std::numeric_limits<double>::infinity();
    for (int row = 0; row < 7; ++row) {
      for (std::size_t i = 0; i < inputs.size(); ++i) {
        const auto& info = program.inputs()[i];
        const double values[] = {info.min,     (info.min + info.max) / 2,
                                 info.max,     info.max + (info.max - info.min),
                                 std::nan(""), kInf,
                                 -kInf};
        inputs[i] = values[row];
      }
      fis::Evaluate(program, inputs.data(), outputs.data(), scratch, &state);
    }
  }
  for (fis::Format format :
       {fis::Format::kRules, fis::Format::kFll, fis::Format::kFis, fis::Format::kFcl}) {
    fis::WriteOptions options;
    options.exact_resolution = 100;
    (void)fis::WriteModel(model, format, options);
  }
}

inline std::string_view AsText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// The .rules parser and checker, the canonical printer and the number rewriter.
inline void FuzzRules(const std::uint8_t* data, std::size_t size) {
  fis::RulesFile file = fis::ParseRules(AsText(data, size), "fuzz.rules");
  for (const auto& diagnostic : file.diagnostics()) (void)diagnostic.Format();
  if (!file.ok()) return;
  (void)file.Format();
  (void)file.RewriteNumbers(file.model());
  ExerciseModel(file.model());
}

// One of the interchange readers (FLL, FIS, FCL) through the format registry.
inline void FuzzFormat(const std::uint8_t* data, std::size_t size, fis::Format format) {
  fis::ImportResult result =
      fis::ParseModel(AsText(data, size), std::string("fuzz.") + fis::ToString(format), format);
  for (const auto& diagnostic : result.diagnostics) (void)diagnostic.Format();
  if (result.ok) ExerciseModel(result.model);
}

// The labelled-set manifest reader, with the default set's inputs declared and with every
// non-reserved column taken as a feature.
inline void FuzzManifest(const std::uint8_t* data, std::size_t size) {
  const std::string text(AsText(data, size));
  for (const std::vector<std::string>& inputs :
       {std::vector<std::string>{},
        std::vector<std::string>{"small_rocks", "large_rocks", "separation", "slope"}}) {
    tuner::LabeledSet set;
    std::vector<fis::Diagnostic> diagnostics;
    (void)tuner::ParseLabeledSet(text, "fuzz/manifest.csv", "", inputs, &set, &diagnostics);
    for (const auto& diagnostic : diagnostics) (void)diagnostic.Format();
    for (const auto& sample : set.samples) (void)set.FindFeature(sample.id);
  }
}

}  // namespace terrafis::fuzz
