// Generated C99 / C++17 code, compiled by gcc and clang at -Wall -Wextra -Werror -pedantic, against
// the engine (program.h) on 10 000 inputs per system: equal to 1e-12 in double precision and to
// 1e-5 of the output range in single precision; a sampled maxima or bisector defuzzifier may
// differ by one sample step where two samples tie within 1e-6. One test per language, precision
// and compiler, each over every system (one compiler run for all of them).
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

struct Prepared {
  ExportCase c;
  testing::LoadedCase loaded;
  CompileResult compiled;
  std::string prefix;
};

// Compares the generated code's outputs with the engine's; returns a description of the first
// mismatch, or "" when they agree.
std::string Compare(const Prepared& p, const Variant& variant, const std::vector<double>& in,
                    const std::vector<double>& expected, const std::vector<double>& actual) {
  const Program& program = p.compiled.program;
  const std::size_t no = program.num_outputs();
  const std::vector<double> steps = testing::TieSteps(p.loaded.model);
  int mismatches = 0, ties = 0;
  std::ostringstream first;
  first.precision(17);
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
        first << "row " << r << " output " << program.outputs()[k].name << ": engine " << e
              << ", generated " << a << "; inputs";
        for (std::size_t i = 0; i < program.num_inputs(); ++i)
          first << " " << in[r * program.num_inputs() + i];
      }
    }
  }
  if (mismatches > 0) return std::to_string(mismatches) + " mismatches, first " + first.str();
  // A tie within 1e-6 between two samples is rare; many would mean a real difference.
  if (ties > kRows / 100) return std::to_string(ties) + " rows differ by one sample step";
  return "";
}

class GeneratedCode : public ::testing::TestWithParam<int> {};

TEST_P(GeneratedCode, CompilesCleanAndEqualsTheEngineOnEverySystem) {
  const Variant& variant = kVariants[GetParam()];
  std::vector<Prepared> cases;
  std::vector<testing::CompiledEvaluators::Entry> entries;
  for (const ExportCase& c : AllExportCases()) {
    Prepared p;
    p.c = c;
    p.loaded = testing::LoadExportCase(c);
    ASSERT_TRUE(p.loaded.ok) << c.name << ": " << p.loaded.error;
    p.compiled = Compile(p.loaded.model);
    ASSERT_TRUE(p.compiled.ok) << c.name << ": " << FormatAll(p.compiled.diagnostics);
    // A prefix per variant: the C++ headers' tables are inline variables, whose names do not
    // carry their type, so a float and a double header of one prefix loaded into one process
    // would share one table (an ODR violation; the dynamic linker binds them as unique symbols).
    p.prefix = "gen_" + std::string(variant.name) + "_" + c.name;
    ExportOptions options;
    options.language = variant.language;
    options.single_precision = variant.single;
    options.prefix = p.prefix;
    options.source_name = c.name;
    options.source_text = p.loaded.source_text;
    options.tool_version = "test";
    ExportResult exported = ExportSource(p.loaded.model, options);
    if (variant.single && c.path.ends_with("tsukamoto.fll")) {
      // Refused, with the reason, rather than exported imprecisely (see SinglePrecisionOk).
      ASSERT_FALSE(exported.ok);
      ASSERT_EQ(exported.diagnostics.size(), 2u);
      EXPECT_EQ(exported.diagnostics[0].message,
                "output 'Sigmoids': single precision cannot reproduce the Tsukamoto inverse of "
                "sigmoid term 'b' to 1e-5 of the range (it amplifies rounding near degrees 0 and "
                "1); export it in double precision");
      EXPECT_EQ(exported.diagnostics[1].message,
                "output 'ZSShapes': single precision cannot reproduce the Tsukamoto inverse of "
                "z_shape term 'b' to 1e-5 of the range (it amplifies rounding near degrees 0 and "
                "1); export it in double precision");
      continue;
    }
    ASSERT_TRUE(exported.ok) << c.name << ": " << FormatAll(exported.diagnostics);
    entries.push_back({p.prefix, exported.text, testing::AnyLockPrevious(p.loaded.model)});
    cases.push_back(std::move(p));
  }
  testing::CompiledEvaluators generated;
  std::string error;
  ASSERT_TRUE(generated.Build(variant.compiler, variant.language == ExportLanguage::kCpp,
                              variant.single, entries, variant.name, &error))
      << error;
  for (const Prepared& p : cases) {
    SCOPED_TRACE(p.c.name);
    const Program& program = p.compiled.program;
    const bool state = testing::AnyLockPrevious(p.loaded.model);
    const std::vector<double> in = testing::RandomInputs(program, kRows, 20261213);
    const std::size_t no = program.num_outputs();
    std::vector<double> expected(kRows * no), actual(kRows * no);
    Scratch scratch(program);
    State engine_state(program);
    EvaluateBatch(program, in.data(), kRows, expected.data(), scratch,
                  state ? &engine_state : nullptr);
    auto fn = generated.Find(p.prefix);
    ASSERT_NE(fn, nullptr);
    fn(in.data(), actual.data(), kRows);
    EXPECT_EQ(Compare(p, variant, in, expected, actual), "");
  }
}

INSTANTIATE_TEST_SUITE_P(Variants, GeneratedCode, ::testing::Range(0, 8),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return std::string(kVariants[info.param].name);
                         });

}  // namespace
}  // namespace terrafis::fis

// The test runner's main, so that scratch files go with the process.
int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const int status = RUN_ALL_TESTS();
  std::error_code ignored;
  std::filesystem::remove_all(terrafis::fis::testing::ScratchDir("").parent_path(), ignored);
  return status;
}
