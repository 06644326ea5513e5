// Evaluation speed of the compiled evaluator (issue 2, section 7): Howard et al. (2001) Table 2
// alone and chained behind Table 1 (rocks -> roughness -> traversability), with the exact centroid
// and with `resolution 100`, one row per call and in batches. Single thread.
//
// Targets on the project's 2-core machine: Table 2 exact >= 10 M evaluations/s in batch,
// resolution 100 >= 3 M/s. Run: build/tools/bench/bench_fis
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "terrafis/fis/model.h"
#include "terrafis/fis/program.h"

namespace terrafis::fis {
namespace {

Term Trap(const std::string& name, double a, double b, double c, double d) {
  Term t;
  t.name = name;
  t.type = TermType::kTrapezoid;
  t.params = {a, b, c, d};
  return t;
}

Variable Var(const std::string& name, double min, double max, std::vector<Term> terms) {
  Variable v;
  v.name = name;
  v.min = min;
  v.max = max;
  v.terms = std::move(terms);
  return v;
}

Expression And(int a_var, int a_term, int b_var, int b_term) {
  Expression a, b, e;
  a.variable.index = a_var;
  a.term = a_term;
  b.variable.index = b_var;
  b.term = b_term;
  e.kind = Expression::Kind::kAnd;
  e.children = {a, b};
  return e;
}

Rule MakeRule(Expression antecedent, int term) {
  Rule r;
  r.antecedent = std::move(antecedent);
  Consequent c;
  c.output = 0;
  c.term = term;
  r.consequents.push_back(c);
  return r;
}

// Table 2: slope FLAT/SLOPED/STEEP x roughness SMOOTH/ROUGH/ROCKY -> traversability on 0..10.
System Table2(int resolution, bool roughness_input_last) {
  System s;
  s.name = "traversability";
  Variable slope = Var("slope", 0, 1,
                       {Trap("FLAT", 0, 0, 0.2, 0.4), Trap("SLOPED", 0.2, 0.4, 0.6, 0.8),
                        Trap("STEEP", 0.6, 0.8, 1, 1)});
  Variable roughness = Var("roughness", 0, 1,
                           {Trap("SMOOTH", 0, 0, 0.2, 0.4), Trap("ROUGH", 0.2, 0.4, 0.6, 0.8),
                            Trap("ROCKY", 0.6, 0.8, 1, 1)});
  s.inputs = {slope, roughness};
  (void)roughness_input_last;
  Variable out =
      Var("traversability", 0, 10,
          {Trap("LOW", 0, 0, 2, 4), Trap("MEDIUM", 2, 4, 6, 8), Trap("HIGH", 6, 8, 10, 10)});
  out.defuzzifier.resolution = resolution;
  s.outputs.push_back(out);
  RuleBlock block;
  const int table[3][3] = {{2, 1, 0}, {2, 1, 0}, {0, 0, 0}};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) block.rules.push_back(MakeRule(And(0, i, 1, j), table[i][j]));
  }
  s.blocks.push_back(block);
  return s;
}

// Table 1: small rocks, large rocks, separation -> roughness (empty cells are don't-cares).
System Table1(int resolution) {
  System s;
  s.name = "roughness";
  s.inputs = {
      Var("small_rocks", 0, 1, {Trap("FEW", 0, 0, 0.2, 0.5), Trap("MANY", 0.2, 0.5, 1, 1)}),
      Var("large_rocks", 0, 1, {Trap("FEW", 0, 0, 0.2, 0.5), Trap("MANY", 0.2, 0.5, 1, 1)}),
      Var("separation", 0, 1, {Trap("CLOSE", 0, 0, 0.3, 0.6), Trap("FAR", 0.3, 0.6, 1, 1)})};
  Variable out = Var("roughness", 0, 1,
                     {Trap("SMOOTH", 0, 0, 0.2, 0.4), Trap("ROUGH", 0.2, 0.4, 0.6, 0.8),
                      Trap("ROCKY", 0.6, 0.8, 1, 1)});
  out.defuzzifier.resolution = resolution;
  s.outputs.push_back(out);
  RuleBlock block;
  block.rules = {MakeRule(And(0, 0, 1, 0), 0), MakeRule(And(0, 1, 1, 0), 1),
                 MakeRule(And(1, 1, 2, 1), 1), MakeRule(And(1, 1, 2, 0), 2)};
  s.blocks.push_back(block);
  return s;
}

Program Build(bool chained, int resolution) {
  Model m;
  m.source_name = chained ? "chained" : "table2";
  if (chained) m.systems.push_back(Table1(resolution));
  m.systems.push_back(Table2(resolution, chained));
  CompileResult r = Compile(m);
  if (!r.ok) std::abort();
  return r.program;
}

std::vector<double> RandomInputs(std::size_t rows, std::size_t columns) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> v(rows * columns);
  for (double& x : v) x = u(rng);
  return v;
}

void Single(benchmark::State& bs, bool chained, int resolution) {
  const Program p = Build(chained, resolution);
  constexpr std::size_t kRows = 4096;
  const std::vector<double> in = RandomInputs(kRows, p.num_inputs());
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

void Batch(benchmark::State& bs, bool chained, int resolution) {
  const Program p = Build(chained, resolution);
  constexpr std::size_t kRows = 4096;
  const std::vector<double> in = RandomInputs(kRows, p.num_inputs());
  std::vector<double> out(kRows * p.num_outputs());
  Scratch scratch(p);
  for (auto _ : bs) {
    EvaluateBatch(p, in.data(), kRows, out.data(), scratch);
    benchmark::DoNotOptimize(out.data());
  }
  bs.SetItemsProcessed(bs.iterations() * kRows);
}

BENCHMARK_CAPTURE(Single, Table2_exact, false, 0);
BENCHMARK_CAPTURE(Batch, Table2_exact, false, 0);
BENCHMARK_CAPTURE(Single, Table2_resolution100, false, 100);
BENCHMARK_CAPTURE(Batch, Table2_resolution100, false, 100);
BENCHMARK_CAPTURE(Single, Chained_exact, true, 0);
BENCHMARK_CAPTURE(Batch, Chained_exact, true, 0);
BENCHMARK_CAPTURE(Single, Chained_resolution100, true, 100);
BENCHMARK_CAPTURE(Batch, Chained_resolution100, true, 100);

}  // namespace
}  // namespace terrafis::fis

BENCHMARK_MAIN();
