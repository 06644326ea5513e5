// Speed of the .rules front end: parsing, checking and compiling a 100 000-rule file (the
// language's target for huge generated rule bases: < 1 s for all three), the parse + check and
// compile parts on their own, formatting it, and checking the shipped traversability file.
#include <benchmark/benchmark.h>

#include <string>

#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"

namespace {

// Two inputs of ten triangles and 100 000 rules (1000 repetitions of the 10 x 10 grid of
// conditions, so duplicate detection is exercised too).
std::string HundredThousandRules() {
  std::string text = "system s {\n  allow gap\n  input a [0, 10] {\n";
  for (int i = 0; i < 10; ++i) {
    text += "    term A" + std::to_string(i) + " triangle " + std::to_string(i - 1) + " " +
            std::to_string(i) + " " + std::to_string(i + 1) + "\n";
  }
  text += "  }\n  input b [0, 10] {\n";
  for (int i = 0; i < 10; ++i) {
    text += "    term B" + std::to_string(i) + " triangle " + std::to_string(i - 1) + " " +
            std::to_string(i) + " " + std::to_string(i + 1) + "\n";
  }
  text += "  }\n  output y [0, 1] { term Y triangle 0 0.5 1 }\n  rules {\n";
  for (int k = 0; k < 1000; ++k) {
    for (int i = 0; i < 10; ++i) {
      for (int j = 0; j < 10; ++j) {
        text += "    if a is A" + std::to_string(i) + " and b is B" + std::to_string(j) +
                " then y is Y\n";
      }
    }
  }
  return text + "  }\n}\n";
}

// The figure the < 1 s target is about: text in, evaluable program out.
void BM_ParseCheckAndCompile100kRules(benchmark::State& state) {
  const std::string text = HundredThousandRules();
  for (auto _ : state) {
    terrafis::fis::RulesFile file = terrafis::fis::ParseRules(text, "big.rules");
    if (!file.ok()) {
      state.SkipWithError("the generated file has errors");
      break;
    }
    terrafis::fis::CompileResult compiled = terrafis::fis::Compile(file.model());
    if (!compiled.ok) {
      state.SkipWithError("the generated file does not compile");
      break;
    }
    benchmark::DoNotOptimize(compiled.program.num_inputs());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_ParseCheckAndCompile100kRules)->Unit(benchmark::kMillisecond);

void BM_ParseAndCheck100kRules(benchmark::State& state) {
  const std::string text = HundredThousandRules();
  for (auto _ : state) {
    terrafis::fis::RulesFile file = terrafis::fis::ParseRules(text, "big.rules");
    benchmark::DoNotOptimize(file.model().systems.size());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_ParseAndCheck100kRules)->Unit(benchmark::kMillisecond);

void BM_Compile100kRules(benchmark::State& state) {
  const terrafis::fis::RulesFile file = terrafis::fis::ParseRules(HundredThousandRules(), "big");
  for (auto _ : state) {
    terrafis::fis::CompileResult compiled = terrafis::fis::Compile(file.model());
    benchmark::DoNotOptimize(compiled.program.num_inputs());
  }
}
BENCHMARK(BM_Compile100kRules)->Unit(benchmark::kMillisecond);

void BM_Format100kRules(benchmark::State& state) {
  const terrafis::fis::RulesFile file = terrafis::fis::ParseRules(HundredThousandRules(), "big");
  for (auto _ : state) benchmark::DoNotOptimize(file.Format().size());
}
BENCHMARK(BM_Format100kRules)->Unit(benchmark::kMillisecond);

void BM_CheckTraversabilityFile(benchmark::State& state) {
  const std::string path = TERRAFIS_SOURCE_DIR "/rules/traversability.rules";
  for (auto _ : state) {
    terrafis::fis::RulesFile file = terrafis::fis::ReadRulesFile(path);
    benchmark::DoNotOptimize(file.ok());
  }
}
BENCHMARK(BM_CheckTraversabilityFile)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
