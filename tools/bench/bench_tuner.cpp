// Speed of the DOP tuner (issue 4): Nelder-Mead over the 24 trapezoid parameters of the six input
// membership functions of Howard et al. (2001)'s Table 2 (rules/traversability_table2.rules, open
// sides not pinned, so all four parameters of every trapezoid move) against 17 labelled samples,
// run to convergence at a fixed relative ftol of 1e-8. Target: < 100 ms per tuning on the
// project's 2-core machine. (For scale: Octave's fminsearch with evalfis needs about 44 s to tune
// 4 trapezoid parameters on 17 samples there.)
#include <benchmark/benchmark.h>

#include <random>

#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"
#include "terrafis/tuner/tuner.h"

namespace {

using terrafis::tuner::LabeledSet;
using terrafis::tuner::Sample;

struct Problem {
  terrafis::fis::Model nominal;
  LabeledSet set;
};

// 17 samples spread over (roughness, slope), labelled by the nominal system with its roughness
// and slope sets moved (a known optimum the tuner must find from the nominal).
const Problem& GetProblem() {
  static const Problem problem = [] {
    Problem p;
    const terrafis::fis::RulesFile file =
        terrafis::fis::ReadRulesFile(TERRAFIS_SOURCE_DIR "/rules/traversability_table2.rules");
    if (!file.ok()) {
      std::fprintf(stderr, "%s", terrafis::fis::FormatAll(file.diagnostics()).c_str());
      std::abort();
    }
    p.nominal = file.model();
    terrafis::fis::Model truth = p.nominal;
    for (terrafis::fis::Variable& v : truth.systems[0].inputs) {
      for (terrafis::fis::Term& t : v.terms) {
        for (double& x : t.params) {
          if (x > v.min && x < v.max) x = std::min(v.max, x + 0.04);
        }
      }
    }
    terrafis::fis::CompileResult compiled = terrafis::fis::Compile(truth);
    terrafis::fis::Scratch scratch(compiled.program);
    const int roughness = compiled.program.FindInput("roughness");
    const int slope = compiled.program.FindInput("slope");
    std::mt19937_64 generator(17);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    p.set.feature_names = {"roughness", "slope"};
    for (int i = 0; i < 17; ++i) {
      Sample s;
      s.id = "s";  // then appended: `string&& + string&&` trips a GCC 12 -Wrestrict false positive
      s.id += std::to_string(i);
      s.features = {unit(generator), unit(generator)};
      double in[2];
      in[roughness] = s.features[0];
      in[slope] = s.features[1];
      double out = 0.0;
      terrafis::fis::Evaluate(compiled.program, in, &out, scratch);
      s.label_raw = s.label_processed = out;
      p.set.samples.push_back(s);
    }
    return p;
  }();
  return problem;
}

void BM_TuneTable2_24Parameters(benchmark::State& state) {
  const Problem& p = GetProblem();
  terrafis::tuner::TunerOptions options;
  options.pin_open_sides = false;  // 6 trapezoids x 4 parameters
  options.ftol = 1e-8;
  options.max_evaluations = 200000;  // never reached: convergence ends the run
  options.sensitivity = false;
  terrafis::tuner::Summary summary;
  for (auto _ : state) {
    summary = terrafis::tuner::Tune(p.nominal, p.set, options);
    benchmark::DoNotOptimize(summary.final_model);
  }
  if (!summary.ok || summary.tuned_parameter_names.size() != 24) {
    state.SkipWithError(summary.ok ? "expected 24 tuned parameters" : summary.error.c_str());
    return;
  }
  const auto& phase = summary.phases[0];
  state.counters["iterations"] = phase.iterations;
  state.counters["initial_pi"] = phase.initial_pi;
  state.counters["final_pi"] = phase.final_pi;
  state.counters["evals_per_s"] =
      benchmark::Counter(phase.iterations, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(terrafis::tuner::ToString(phase.stop_reason));
}
BENCHMARK(BM_TuneTable2_24Parameters)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
