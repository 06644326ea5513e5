// Evaluation speed of the compiled evaluator (issue 2, section 7) on the shipped systems: Howard
// et al. (2001) Table 2 alone (rules/traversability_table2.rules) and chained behind Table 1
// (rules/traversability.rules: rocks -> roughness -> traversability), each with the file's exact
// centroid and with `resolution 100`, one row per call and in batches of 4096 rows. Single thread;
// inputs drawn uniformly over the input ranges.
//
// Targets on the project's 2-core machine: Table 2 exact >= 10 M evaluations/s in batch,
// resolution 100 >= 3 M/s. Run: build/tools/bench/bench_fis
// Instruction counts (load-independent):
//   valgrind --tool=callgrind --toggle-collect='terrafis::fis::EvaluateBatch*'
//     build/tools/bench/bench_fis --benchmark_filter=Batch/Table2_exact
// then Ir / (calls x 4096) is the cost of one evaluation.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "terrafis/fis/model.h"
#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"

namespace terrafis::fis {
namespace {

// The shipped file's model, every integral output at `resolution` samples (0: exact).
Program Build(const std::string& file, int resolution) {
  const RulesFile rules = ReadRulesFile(std::string(TERRAFIS_SOURCE_DIR) + "/rules/" + file);
  if (!rules.ok()) {
    std::fprintf(stderr, "%s", FormatAll(rules.diagnostics()).c_str());
    std::abort();
  }
  Model model = rules.model();
  for (System& system : model.systems) {
    for (Variable& output : system.outputs) output.defuzzifier.resolution = resolution;
  }
  CompileResult r = Compile(model);
  if (!r.ok) {
    std::fprintf(stderr, "%s", FormatAll(r.diagnostics).c_str());
    std::abort();
  }
  return r.program;
}

std::vector<double> RandomInputs(const Program& p, std::size_t rows) {
  std::mt19937_64 rng(42);
  std::vector<double> v;
  v.reserve(rows * p.num_inputs());
  for (std::size_t r = 0; r < rows; ++r) {
    for (const VariableInfo& in : p.inputs()) {
      v.push_back(std::uniform_real_distribution<double>(in.min, in.max)(rng));
    }
  }
  return v;
}

constexpr std::size_t kRows = 4096;

void Single(benchmark::State& bs, const char* file, int resolution) {
  const Program p = Build(file, resolution);
  const std::vector<double> in = RandomInputs(p, kRows);
  std::vector<double> out(p.num_outputs());
  Scratch scratch(p);
  std::size_t r = 0;
  for (auto _ : bs) {
    Evaluate(p, in.data() + r * p.num_inputs(), out.data(), scratch);
    benchmark::DoNotOptimize(out.data());
    r = (r + 1) % kRows;
  }
  bs.SetItemsProcessed(bs.iterations());
}

void Batch(benchmark::State& bs, const char* file, int resolution) {
  const Program p = Build(file, resolution);
  const std::vector<double> in = RandomInputs(p, kRows);
  std::vector<double> out(kRows * p.num_outputs());
  Scratch scratch(p);
  for (auto _ : bs) {
    EvaluateBatch(p, in.data(), kRows, out.data(), scratch);
    benchmark::DoNotOptimize(out.data());
  }
  bs.SetItemsProcessed(bs.iterations() * kRows);
}

const char* kTable2 = "traversability_table2.rules";
const char* kChained = "traversability.rules";

BENCHMARK_CAPTURE(Single, Table2_exact, kTable2, 0);
BENCHMARK_CAPTURE(Batch, Table2_exact, kTable2, 0);
BENCHMARK_CAPTURE(Single, Table2_resolution100, kTable2, 100);
BENCHMARK_CAPTURE(Batch, Table2_resolution100, kTable2, 100);
BENCHMARK_CAPTURE(Single, Chained_exact, kChained, 0);
BENCHMARK_CAPTURE(Batch, Chained_exact, kChained, 0);
BENCHMARK_CAPTURE(Single, Chained_resolution100, kChained, 100);
BENCHMARK_CAPTURE(Batch, Chained_resolution100, kChained, 100);

}  // namespace
}  // namespace terrafis::fis

BENCHMARK_MAIN();
