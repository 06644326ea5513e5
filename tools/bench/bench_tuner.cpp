// Speed of the DOP tuner (issue 4) and of its gradient algorithms (issue 21): Nelder-Mead over the
// 24 trapezoid parameters of the six input membership functions of Howard et al. (2001)'s Table 2
// (rules/traversability_table2.rules, open sides not pinned, so all four parameters of every
// trapezoid move) against 17 labelled samples, run to convergence at a fixed relative ftol of 1e-8.
// Target: < 100 ms per tuning on the project's 2-core machine. (For scale: Octave's fminsearch with
// evalfis needs about 44 s to tune 4 trapezoid parameters on 17 samples there.)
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

// Gradient against simplex (issue 21): both systems of rules/traversability.rules tuned jointly
// (--params 'roughness.*.*' 'traversability.*.*': 44 free parameters, open sides pinned) on 200
// samples of (small_rocks, large_rocks, separation, slope) labelled by the file with its interior
// parameters moved by +0.04 of their range. Nelder–Mead runs to PI steady (ftol 1e-8), then
// L-BFGS on the exact gradient runs from the same start; the counters say how many PI evaluations
// the gradient run needed to reach Nelder–Mead's final PI (each gradient evaluation counts once,
// although it costs more time: the seconds are reported too).
struct JointProblem {
  terrafis::fis::Model nominal;
  LabeledSet set;
};

const JointProblem& GetJointProblem() {
  static const JointProblem problem = [] {
    JointProblem p;
    const terrafis::fis::RulesFile file =
        terrafis::fis::ReadRulesFile(TERRAFIS_SOURCE_DIR "/rules/traversability.rules");
    if (!file.ok()) {
      std::fprintf(stderr, "%s", terrafis::fis::FormatAll(file.diagnostics()).c_str());
      std::abort();
    }
    p.nominal = file.model();
    terrafis::fis::Model truth = p.nominal;
    for (terrafis::fis::System& system : truth.systems) {
      for (auto* variables : {&system.inputs, &system.outputs}) {
        for (terrafis::fis::Variable& v : *variables) {
          const double step = 0.04 * (v.max - v.min);
          for (terrafis::fis::Term& t : v.terms) {
            for (double& x : t.params) {
              if (x > v.min && x < v.max) x = std::min(v.max, x + step);
            }
          }
        }
      }
    }
    terrafis::fis::CompileResult compiled = terrafis::fis::Compile(truth);
    terrafis::fis::Scratch scratch(compiled.program);
    const terrafis::fis::Program& program = compiled.program;
    p.set.feature_names = terrafis::tuner::ExternalInputs(p.nominal);
    std::mt19937_64 generator(200);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<double> in(program.num_inputs()), out(program.num_outputs());
    const int output = program.FindOutput("traversability");
    for (int i = 0; i < 200; ++i) {
      Sample s;
      s.id = "s";
      s.id += std::to_string(i);
      for (const std::string& name : p.set.feature_names) {
        s.features.push_back(unit(generator));
        in[program.FindInput(name)] = s.features.back();
      }
      terrafis::fis::Evaluate(program, in.data(), out.data(), scratch);
      s.label_raw = s.label_processed = out[output];
      p.set.samples.push_back(s);
    }
    return p;
  }();
  return problem;
}

void BM_TuneTraversabilityJoint_GradientVsSimplex(benchmark::State& state) {
  const JointProblem& p = GetJointProblem();
  terrafis::tuner::TunerOptions options;
  options.params = {"roughness.*.*", "traversability.*.*"};
  options.ftol = 1e-8;
  options.max_evaluations = 200000;
  options.sensitivity = false;
  options.output_resolution = 0;
  terrafis::tuner::Summary simplex, gradient;
  double simplex_seconds = 0, gradient_seconds = 0;
  for (auto _ : state) {
    options.algorithm = "neldermead";
    simplex = terrafis::tuner::Tune(p.nominal, p.set, options);
    options.algorithm = "lbfgs";
    gradient = terrafis::tuner::Tune(p.nominal, p.set, options);
    simplex_seconds = simplex.ok ? simplex.phases[0].seconds : 0;
    gradient_seconds = gradient.ok ? gradient.phases[0].seconds : 0;
  }
  if (!simplex.ok || !gradient.ok) {
    state.SkipWithError(simplex.ok ? gradient.error.c_str() : simplex.error.c_str());
    return;
  }
  const auto& s = simplex.phases[0];
  const auto& g = gradient.phases[0];
  int reached = -1;  // the gradient run's first evaluation at or below the simplex's final PI
  for (std::size_t i = 0; i < g.best_pi_history.size(); ++i) {
    if (g.best_pi_history[i] <= s.final_pi) {
      reached = static_cast<int>(i) + 1;
      break;
    }
  }
  state.counters["parameters"] = static_cast<double>(simplex.tuned_parameter_names.size());
  state.counters["initial_pi"] = s.initial_pi;
  state.counters["nm_evals"] = s.iterations;
  state.counters["nm_pi"] = s.final_pi;
  state.counters["nm_s"] = simplex_seconds;
  state.counters["lbfgs_evals"] = g.iterations;
  state.counters["lbfgs_pi"] = g.final_pi;
  state.counters["lbfgs_s"] = gradient_seconds;
  state.counters["lbfgs_evals_to_nm_pi"] = reached;
  state.counters["ratio"] = reached > 0 ? static_cast<double>(reached) / s.iterations : -1.0;
}
BENCHMARK(BM_TuneTraversabilityJoint_GradientVsSimplex)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
