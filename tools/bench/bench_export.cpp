// Generated code against the engine on rules/traversability.rules (Howard et al. 2001's chained
// roughness → traversability system): evaluations per second of the C99 header that
// `terrafis export --c` writes (compiled as C at -O2 in this build) and of Evaluate(), plus the
// object size of the generated code, printed before the benchmarks run.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"

extern "C" void trav_bench_eval(const double* in, double* out);
extern "C" int trav_bench_inputs(void);
extern "C" int trav_bench_outputs(void);

namespace {

constexpr int kRows = 1024;

const terrafis::fis::Program& TraversabilityProgram() {
  static const terrafis::fis::Program program = [] {
    std::ifstream in(TERRAFIS_SOURCE_DIR "/rules/traversability.rules");
    std::stringstream text;
    text << in.rdbuf();
    terrafis::fis::RulesFile file = terrafis::fis::ParseRules(text.str(), "traversability.rules");
    terrafis::fis::CompileResult compiled = terrafis::fis::Compile(file.model());
    if (!file.ok() || !compiled.ok) std::abort();
    return compiled.program;
  }();
  return program;
}

std::vector<double> Inputs(std::size_t n) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> in(kRows * n);
  for (double& x : in) x = u(rng);
  return in;
}

void BM_Engine(benchmark::State& state) {
  const terrafis::fis::Program& program = TraversabilityProgram();
  terrafis::fis::Scratch scratch(program);
  const std::vector<double> in = Inputs(program.num_inputs());
  std::vector<double> out(program.num_outputs());
  int r = 0;
  for (auto _ : state) {
    terrafis::fis::Evaluate(program, in.data() + r * program.num_inputs(), out.data(), scratch);
    benchmark::DoNotOptimize(out.data());
    r = (r + 1) % kRows;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Engine);

void BM_GeneratedC(benchmark::State& state) {
  const std::vector<double> in = Inputs(static_cast<std::size_t>(trav_bench_inputs()));
  std::vector<double> out(static_cast<std::size_t>(trav_bench_outputs()));
  int r = 0;
  for (auto _ : state) {
    trav_bench_eval(in.data() + r * trav_bench_inputs(), out.data());
    benchmark::DoNotOptimize(out.data());
    r = (r + 1) % kRows;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GeneratedC);

}  // namespace

int main(int argc, char** argv) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(TERRAFIS_EXPORT_OBJECT, ec);
  std::printf("generated C for rules/traversability.rules: object file %s, %ju bytes\n",
              TERRAFIS_EXPORT_OBJECT, ec ? std::uintmax_t{0} : static_cast<std::uintmax_t>(size));
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
