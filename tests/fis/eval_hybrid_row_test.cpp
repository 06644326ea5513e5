// The one-row fast paths that systems like fuzzylite's hybrid/ObstacleAvoidance take (an input of
// ramps; a Mamdani output of exact centroid; a Takagi-Sugeno output of constant terms): the ramp
// degrees (CRamp in fis/src/eval_program.h), the weighted sums added up as the rules fire
// (COutput::direct_sums), the product-implication centroid from the pieces' values at the
// interval ends (ScaleCentroid), and the one-row function that runs such programs (RunDirectRow,
// ProgramData::direct_row) must give the bits of Run()'s term dispatch, rule loop, firing list
// and interval walk. On random systems of rising, falling, flat and nearly flat ramps, infinite
// ends and heights below 1, some with a second input, weights, hedges, two-degree antecedents,
// chained rules that read the outputs' activations, `lock-previous` outputs (with a State) and
// both weighted defuzzifiers; on random, out-of-range, infinite and NaN inputs, inputs at the
// ramps' ends and 1e-6 around them.
//
// The general path is the same model compiled as the plain reference program
// (CompileOptions::fast_paths = false); Explain() (the general rule loop with a
// recorder) and EvaluateBatch() must give the same outputs too.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "../../fis/src/eval_program.h"
#include "level_models.h"
#include "terrafis/fis/fll.h"
#include "terrafis/fis/program.h"

namespace terrafis::fis {
namespace {

bool SameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b));
}

// The same model compiled without fast paths: the general path.
Program GeneralPath(const Program& fast) { return test_support::ReferenceProgram(fast); }

std::string Number(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

// A random ramp on [lo, hi] (its ends appended to `ends` where finite): rising or falling, now
// and then flat, nearly flat (ends within 1e-6), with an infinite end or an end at 0, or with a
// height below 1.
// `plain`: none of the kinds that are not CRamp (flat, nearly flat, infinite).
std::string RandomRamp(std::mt19937_64& rng, double lo, double hi, std::vector<double>& ends,
                       bool plain) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double a = lo + (hi - lo) * u(rng), b = lo + (hi - lo) * u(rng);
  const int kind = static_cast<int>(plain ? 4 + rng() % 8 : rng() % 12);
  if (kind == 0) b = a;
  if (kind == 1) b = a + 5e-7;
  if (kind == 2) a = -std::numeric_limits<double>::infinity();
  if (kind == 3) b = std::numeric_limits<double>::infinity();
  if (kind == 4) a = lo, b = hi;
  if (kind == 5) a = hi, b = lo;
  if (kind == 6) (rng() % 2 ? a : b) = 0.0;  // x - 0 is 1e-6 exactly at x = 1e-6
  for (const double e : {a, b}) {
    if (std::isfinite(e)) ends.push_back(e);
  }
  std::ostringstream s;
  s << "Ramp " << Number(a) << " " << Number(b);
  if (u(rng) < 0.25) s << " " << Number(0.2 + 0.8 * u(rng));
  return s.str();
}

struct Hybrid {
  std::string fll;
  double lo, hi;
  std::vector<double> ends;  // the ramps' ends (for inputs at and around them)
  int inputs;
};

// A system shaped like hybrid/ObstacleAvoidance, with random variations.
Hybrid RandomHybrid(std::mt19937_64& rng, int config) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Hybrid h;
  h.lo = -2.0 + 4.0 * u(rng);
  h.hi = h.lo + 0.5 + 5.0 * u(rng);
  const int n_in = 2 + static_cast<int>(rng() % 3);
  // One system in three is kept to what RunDirectRow takes; the others vary more.
  const bool plain = rng() % 3 == 0;
  const bool second_input = config % 5 == 4;
  std::ostringstream f;
  f << "Engine: hybrid\n";
  f << "InputVariable: obstacle\n  enabled: true\n  range: " << Number(h.lo) << " " << Number(h.hi)
    << "\n  lock-range: " << (config % 3 == 0 ? "true" : "false") << "\n";
  for (int t = 0; t < n_in; ++t) {
    f << "  term: i" << t << " " << RandomRamp(rng, h.lo, h.hi, h.ends, plain) << "\n";
  }
  h.inputs = 1;
  if (second_input) {
    f << "InputVariable: other\n  enabled: true\n  range: 0 1\n  lock-range: false\n"
      << "  term: low " << (plain ? "Ramp 0.8 0.1" : "Triangle -1 0 1")
      << "\n  term: high Ramp 0.2 0.9\n";
    h.inputs = 2;
  }
  const int n_m = 2 + static_cast<int>(rng() % 2);
  f << "OutputVariable: mSteer\n  enabled: true\n  range: 0 1\n  lock-range: "
    << (config % 4 == 1 ? "true" : "false") << "\n  aggregation: Maximum\n"
    << "  defuzzifier: Centroid 100\n  default: " << (config % 2 ? "nan" : "0.25")
    << "\n  lock-previous: " << (config % 3 == 1 ? "true" : "false") << "\n";
  for (int t = 0; t < n_m; ++t) {
    const double c = u(rng);
    if (t < 2) {
      f << "  term: m" << t << " Ramp " << (t == 0 ? "1 0" : "0 1") << "\n";
    } else {
      f << "  term: m" << t << " Triangle " << Number(c - 0.4) << " " << Number(c) << " "
        << Number(c + 0.4) << "\n";
    }
  }
  const int n_s = 2 + static_cast<int>(rng() % 3);
  f << "OutputVariable: tsSteer\n  enabled: true\n  range: 0 1\n  lock-range: "
    << (config % 4 == 2 ? "true" : "false")
    << "\n  aggregation: " << (config % 6 == 5 ? "AlgebraicSum" : "Maximum")
    << "\n  defuzzifier: " << (config % 4 == 3 ? "WeightedSum" : "WeightedAverage")
    << " Automatic\n  default: " << (config % 2 ? "nan" : "-3")
    << "\n  lock-previous: " << (config % 3 == 2 ? "true" : "false") << "\n";
  for (int t = 0; t < n_s; ++t) f << "  term: s" << t << " Constant " << Number(u(rng)) << "\n";
  const auto antecedent = [&]() {
    std::string a = "obstacle is i" + std::to_string(rng() % n_in);
    if (second_input && rng() % 2) a += " and other is " + std::string(rng() % 2 ? "low" : "high");
    if (!plain && rng() % 8 == 0) a = "obstacle is not i" + std::to_string(rng() % n_in);
    return a;
  };
  const auto weight = [&]() {
    return rng() % 5 == 0 ? " with " + Number(0.1 + 0.9 * u(rng)) : std::string();
  };
  const std::string implication = rng() % 2 ? "AlgebraicProduct" : "Minimum";
  f << "RuleBlock: mamdani\n  enabled: true\n  conjunction: Minimum\n  disjunction: Maximum\n"
    << "  implication: " << implication << "\n  activation: General\n";
  for (int r = 0; r < 2 + static_cast<int>(rng() % 3); ++r) {
    f << "  rule: if " << antecedent() << " then mSteer is m" << rng() % n_m << weight() << "\n";
  }
  f << "RuleBlock: takagiSugeno\n  enabled: true\n  conjunction: Minimum\n  disjunction: Maximum\n"
    << "  implication: none\n  activation: General\n";
  for (int r = 0; r < 2 + static_cast<int>(rng() % 4); ++r) {
    const bool hedge = !plain && rng() % 10 == 0;
    f << "  rule: if " << antecedent() << " then tsSteer is " << (hedge ? "very " : "") << "s"
      << rng() % n_s << weight() << "\n";
  }
  if (!plain && config % 7 == 6) {  // chained rules: read the outputs' activations
    f << "  rule: if mSteer is m0 then tsSteer is s0\n";
    f << "RuleBlock: chained\n  enabled: true\n  conjunction: Minimum\n  disjunction: Maximum\n"
      << "  implication: " << implication << "\n  activation: General\n"
      << "  rule: if tsSteer is s1 then mSteer is m1\n";
  }
  h.fll = f.str();
  return h;
}

double RandomInput(std::mt19937_64& rng, const Hybrid& h) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int k = static_cast<int>(rng() % 40);
  if (k == 0) return std::nan("");
  if (k == 1) return std::numeric_limits<double>::infinity();
  if (k == 2) return -std::numeric_limits<double>::infinity();
  if (k == 3) return h.lo - 1.0 - u(rng);
  if (k == 4) return h.hi + 1.0 + u(rng);
  if (k < 14 && !h.ends.empty()) {  // at a ramp's end, 1e-6 around it, or one ulp beyond that
    static const double kOffsets[] = {0.0, 1e-6, -1e-6, 5e-7, -5e-7, 2e-6, -2e-6};
    const double e = h.ends[rng() % h.ends.size()];
    const double x = e + kOffsets[rng() % (sizeof kOffsets / sizeof kOffsets[0])];
    return rng() % 3 == 0 ? std::nextafter(x, rng() % 2 ? 1e300 : -1e300) : x;
  }
  return h.lo + (h.hi - h.lo) * u(rng);
}

TEST(EvalHybridRow, EqualsTheGeneralPath) {
  std::mt19937_64 rng(20261222);
  int ramp_systems = 0, scale_centroids = 0, direct_rows = 0, compared = 0, finite = 0;
  for (int config = 0; config < 400; ++config) {
    const Hybrid h = RandomHybrid(rng, config);
    FllReadResult read = ReadFll(h.fll, "hybrid.fll");
    ASSERT_TRUE(read.ok) << FormatAll(read.diagnostics) << "\n" << h.fll;
    for (Variable& out : read.model.systems[0].outputs) out.defuzzifier.resolution = 0;
    CompileResult r = Compile(read.model);
    ASSERT_TRUE(r.ok) << FormatAll(r.diagnostics) << "\n" << h.fll;
    const Program& fast = r.program;
    ramp_systems += fast.data().systems[0].ramp_mus;
    scale_centroids += fast.data().scale_centroids[0].ok;
    direct_rows += fast.data().direct_row;
    const Program general = GeneralPath(fast);
    Scratch sf(fast), sg(general);
    State tf(fast), tg(general), te(fast);
    const std::size_t no = fast.num_outputs();
    std::vector<double> in(h.inputs), yf(no), yg(no);
    constexpr int kRows = 300;
    std::vector<double> rows_in, rows_out;  // for EvaluateBatch()
    for (int row = 0; row < kRows; ++row) {
      for (double& x : in) x = RandomInput(rng, h);
      rows_in.insert(rows_in.end(), in.begin(), in.end());
      Evaluate(fast, in.data(), yf.data(), sf, &tf);
      rows_out.insert(rows_out.end(), yf.begin(), yf.end());
      Evaluate(general, in.data(), yg.data(), sg, &tg);
      const Explanation e = Explain(fast, in.data(), &te);
      for (std::size_t o = 0; o < no; ++o) {
        ASSERT_TRUE(SameBits(yf[o], yg[o]))
            << "config " << config << " row " << row << " output " << o << " input " << in[0]
            << ": " << yf[o] << " vs " << yg[o] << "\n"
            << h.fll;
        ASSERT_TRUE(SameBits(yf[o], e.outputs[o].value))
            << "config " << config << " row " << row << " output " << o << ": " << yf[o]
            << " vs Explain " << e.outputs[o].value;
        finite += std::isfinite(yf[o]);
        ++compared;
      }
    }
    // EvaluateBatch() gives the rows' bits too, its State carried from row to row.
    std::vector<double> batch(rows_out.size());
    Scratch sb(fast);
    State tb(fast);
    EvaluateBatch(fast, rows_in.data(), kRows, batch.data(), sb, &tb);
    for (std::size_t i = 0; i < batch.size(); ++i) {
      ASSERT_TRUE(SameBits(batch[i], rows_out[i]))
          << "config " << config << " row " << i / no << " output " << i % no;
    }
  }
  // Most systems read ramps only (the others: a second input, or a flat, nearly flat or infinite
  // ramp); a quarter have a product-implication centroid of two ramps (ScaleCentroid: the others
  // have min implication or three terms over one interval); many run through RunDirectRow (the
  // others: ramps that are not CRamp, a triangle on the second input, a negated antecedent, a
  // hedge, a chained rule); most outputs are numbers.
  EXPECT_GT(ramp_systems, 100);
  EXPECT_GT(scale_centroids, 60);
  EXPECT_GT(direct_rows, 100);
  EXPECT_GT(finite, compared / 2);
}

// fuzzylite's hybrid/ObstacleAvoidance.fll.
constexpr const char* kObstacleAvoidance = R"(Engine: ObstacleAvoidance
InputVariable: obstacle
  enabled: true
  range: 0.000 1.000
  lock-range: false
  term: left Ramp 1.000 0.000
  term: right Ramp 0.000 1.000
OutputVariable: mSteer
  enabled: true
  range: 0.000 1.000
  lock-range: false
  aggregation: Maximum
  defuzzifier: Centroid 100
  default: nan
  lock-previous: false
  term: left Ramp 1.000 0.000
  term: right Ramp 0.000 1.000
OutputVariable: tsSteer
  enabled: true
  range: 0.000 1.000
  lock-range: false
  aggregation: Maximum
  defuzzifier: WeightedAverage Automatic
  default: nan
  lock-previous: false
  term: left Constant 0.333
  term: right Constant 0.666
RuleBlock: mamdani
  enabled: true
  conjunction: none
  disjunction: none
  implication: AlgebraicProduct
  activation: General
  rule: if obstacle is left then mSteer is right
  rule: if obstacle is right then mSteer is left
RuleBlock: takagiSugeno
  enabled: true
  conjunction: none
  disjunction: none
  implication: none
  activation: General
  rule: if obstacle is left then tsSteer is right
  rule: if obstacle is right then tsSteer is left
)";

Model ObstacleAvoidance() {
  FllReadResult read = ReadFll(kObstacleAvoidance, "ObstacleAvoidance.fll");
  EXPECT_TRUE(read.ok) << FormatAll(read.diagnostics);
  for (Variable& out : read.model.systems[0].outputs) out.defuzzifier.resolution = 0;
  return read.model;
}

// fuzzylite's own example takes the fast paths.
TEST(EvalHybridRow, ObstacleAvoidanceTakesTheFastPaths) {
  CompileResult r = Compile(ObstacleAvoidance());
  ASSERT_TRUE(r.ok) << FormatAll(r.diagnostics);
  EXPECT_TRUE(r.program.data().systems[0].ramp_mus);
  EXPECT_TRUE(r.program.data().out[1].direct_sums);
  EXPECT_TRUE(r.program.data().scale_centroids[0].ok);
  EXPECT_TRUE(r.program.data().direct_row);
  const Program general = GeneralPath(r.program);
  Scratch sf(r.program), sg(general);
  double yf[2], yg[2];
  for (int i = -10; i <= 1010; ++i) {
    const double x = i / 1000.0;
    Evaluate(r.program, &x, yf, sf);
    Evaluate(general, &x, yg, sg);
    for (int o = 0; o < 2; ++o) ASSERT_TRUE(SameBits(yf[o], yg[o])) << "x " << x << " output " << o;
  }
}

// Whether a system's ramps are CRamp (and the program runs through RunDirectRow) depends on the
// parameters: UpdateTermParameters() decides it again, and the updated program gives the bits of
// one compiled from the tuned model, for ramps that move, become flat and come back.
TEST(EvalHybridRow, UpdatedRampsEqualAFreshCompile) {
  const Model base = ObstacleAvoidance();
  CompileResult r = Compile(base);
  ASSERT_TRUE(r.ok);
  Program program = r.program;
  const auto with_left = [&](double a, double b) {
    Model m = base;
    m.systems[0].inputs[0].terms[0].params = {a, b};
    return m;
  };
  const struct {
    double a, b;
    bool ramps;
  } kSteps[] = {{0.9, 0.1, true}, {0.5, 0.5, false}, {0.5, 0.5 + 5e-7, false}, {1.0, 0.0, true}};
  for (const auto& step : kSteps) {
    const Model tuned = with_left(step.a, step.b);
    ASSERT_TRUE(UpdateTermParameters(program, tuned));
    EXPECT_EQ(program.data().systems[0].ramp_mus, step.ramps) << step.a << " " << step.b;
    EXPECT_EQ(program.data().direct_row, step.ramps) << step.a << " " << step.b;
    CompileResult fresh = Compile(tuned);
    ASSERT_TRUE(fresh.ok);
    Scratch su(program), sf(fresh.program);
    double yu[2], yf[2];
    for (int i = -10; i <= 1010; ++i) {
      const double x = i / 1000.0;
      Evaluate(program, &x, yu, su);
      Evaluate(fresh.program, &x, yf, sf);
      for (int o = 0; o < 2; ++o) {
        ASSERT_TRUE(SameBits(yu[o], yf[o])) << step.a << " " << step.b << " x " << x;
      }
    }
  }
}

}  // namespace
}  // namespace terrafis::fis
