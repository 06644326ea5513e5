// Generated C99 / C++17 code, compiled by gcc and clang at -Wall -Wextra -Werror -pedantic, against
// the engine (program.h) on 10 000 inputs per system: equal to 1e-12 in double precision and to
// 1e-5 of the output range in single precision; a sampled maxima or bisector defuzzifier may
// differ by one sample step where two samples tie within 1e-6.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "export_cases.h"
#include "terrafis/fis/export.h"

namespace terrafis::fis {
namespace {

using testing::AllExportCases;
using testing::ExportCase;

struct Variant {
  const char* name;
  ExportLanguage language;
  bool single;
  const char* compiler;
};
constexpr Variant kVariants[] = {
    {"c_double_gcc", ExportLanguage::kC, false, "gcc"},
    {"c_double_clang", ExportLanguage::kC, false, "clang-14"},
    {"c_float_gcc", ExportLanguage::kC, true, "gcc"},
    {"c_float_clang", ExportLanguage::kC, true, "clang-14"},
    {"cpp_double_gxx", ExportLanguage::kCpp, false, "g++"},
    {"cpp_double_clangxx", ExportLanguage::kCpp, false, "clang++-14"},
    {"cpp_float_gxx", ExportLanguage::kCpp, true, "g++"},
    {"cpp_float_clangxx", ExportLanguage::kCpp, true, "clang++-14"},
};

constexpr int kRows = 10000;

class GeneratedCode : public ::testing::TestWithParam<std::tuple<ExportCase, int>> {};

TEST_P(GeneratedCode, CompilesCleanAndEqualsTheEngine) {
  const ExportCase& c = std::get<0>(GetParam());
  const Variant& variant = kVariants[std::get<1>(GetParam())];
  testing::LoadedCase loaded = testing::LoadExportCase(c);
  ASSERT_TRUE(loaded.ok) << loaded.error;
  CompileResult compiled = Compile(loaded.model);
  ASSERT_TRUE(compiled.ok) << FormatAll(compiled.diagnostics);
  const Program& program = compiled.program;

  ExportOptions options;
  options.language = variant.language;
  options.single_precision = variant.single;
  options.prefix = "gen";
  options.source_name = c.name;
  options.source_text = loaded.source_text;
  options.tool_version = "test";
  ExportResult exported = ExportSource(loaded.model, options);
  ASSERT_TRUE(exported.ok) << FormatAll(exported.diagnostics);

  const bool state = testing::AnyLockPrevious(loaded.model);
  testing::CompiledEvaluator generated;
  std::string error;
  ASSERT_TRUE(generated.Build(variant.compiler, variant.language == ExportLanguage::kCpp,
                              variant.single, state, "gen", exported.text,
                              c.name + "_" + variant.name, &error))
      << error;

  const std::vector<double> in = testing::RandomInputs(program, kRows, 20261213);
  const std::size_t no = program.num_outputs();
  std::vector<double> expected(kRows * no), actual(kRows * no);
  Scratch scratch(program);
  State engine_state(program);
  EvaluateBatch(program, in.data(), kRows, expected.data(), scratch, state ? &engine_state : nullptr);
  generated.Eval(in.data(), actual.data(), kRows);

  const std::vector<double> steps = testing::TieSteps(loaded.model);
  ASSERT_EQ(steps.size(), no);
  int mismatches = 0, ties = 0;
  std::ostringstream first;
  for (int r = 0; r < kRows; ++r) {
    for (std::size_t k = 0; k < no; ++k) {
      const double e = expected[r * no + k], a = actual[r * no + k];
      const double range = program.outputs()[k].max - program.outputs()[k].min;
      const double tolerance = variant.single ? 1e-5 * range : 1e-12;
      if (std::isnan(e) && std::isnan(a)) continue;
      const double diff = std::fabs(e - a);
      if (diff <= tolerance) continue;
      if (steps[k] > 0 && diff <= steps[k] * (1 + 1e-9) + tolerance) {
        ++ties;
        continue;
      }
      if (mismatches++ == 0) {
        first.precision(17);
        first << "row " << r << " output " << program.outputs()[k].name << ": engine " << e
              << ", generated " << a << "; inputs";
        for (std::size_t i = 0; i < program.num_inputs(); ++i)
          first << " " << in[r * program.num_inputs() + i];
      }
    }
  }
  EXPECT_EQ(mismatches, 0) << first.str();
  // A tie within 1e-6 between two samples is rare; many would mean a real difference.
  EXPECT_LE(ties, kRows / 100) << ties << " rows differ by one sample step";
}

std::string CaseName(const ::testing::TestParamInfo<std::tuple<ExportCase, int>>& info) {
  return std::get<0>(info.param).name + "_" + kVariants[std::get<1>(info.param)].name;
}

INSTANTIATE_TEST_SUITE_P(Systems, GeneratedCode,
                         ::testing::Combine(::testing::ValuesIn(AllExportCases()),
                                            ::testing::Range(0, 8)),
                         CaseName);

}  // namespace
}  // namespace terrafis::fis

// libfuzzylite (the reference reader of the .fll examples) exports a `main` of its own command-line
// tool; defining ours keeps the test runner's.
int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
