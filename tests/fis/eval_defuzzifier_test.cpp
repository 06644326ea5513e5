// Defuzzifiers: hand-computed values for centroid, bisector, mean/smallest/largest of maximum
// (exact and sampled), weighted average and sum (Takagi-Sugeno) and Tsukamoto; and the exact
// integrals against an independent 10^6-sample midpoint sum on random trapezoid systems.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "terrafis/fis/program.h"

namespace terrafis::fis {
namespace {

Term MakeTerm(const std::string& name, TermType type, std::vector<double> params) {
  Term t;
  t.name = name;
  t.type = type;
  t.params = std::move(params);
  return t;
}

Expression Is(int term, std::vector<Hedge> hedges = {}) {
  Expression e;
  e.variable.index = 0;
  e.term = term;
  e.hedges = std::move(hedges);
  return e;
}

// Input A with term T = Ramp 0 1 (so "A is T" is the value of A on (0, 1)); one output.
Model OneInput(Variable out, std::vector<std::pair<Expression, int>> rules) {
  System s;
  s.name = "d";
  Variable a;
  a.name = "A";
  a.terms.push_back(MakeTerm("T", TermType::kRamp, {0, 1}));
  s.inputs.push_back(a);
  s.outputs.push_back(std::move(out));
  RuleBlock block;
  for (auto& [antecedent, term] : rules) {
    Rule r;
    r.antecedent = antecedent;
    Consequent c;
    c.output = 0;
    c.term = term;
    r.consequents.push_back(c);
    block.rules.push_back(r);
  }
  s.blocks.push_back(block);
  Model m;
  m.source_name = "d";
  m.systems.push_back(s);
  return m;
}

double EvalOne(const Model& m, double a) {
  CompileResult r = Compile(m);
  EXPECT_TRUE(r.ok) << FormatAll(r.diagnostics);
  Scratch scratch(r.program);
  double out = std::nan("");
  Evaluate(r.program, &a, &out, scratch);
  return out;
}

Variable Output(std::vector<Term> terms, DefuzzifierType type, int resolution, double min = 0,
                double max = 10) {
  Variable v;
  v.name = "Out";
  v.min = min;
  v.max = max;
  v.terms = std::move(terms);
  v.defuzzifier.type = type;
  v.defuzzifier.resolution = resolution;
  return v;
}

double Integral(const std::vector<Term>& terms, DefuzzifierType type, int resolution, double a) {
  return EvalOne(OneInput(Output(terms, type, resolution), {{Is(0), 0}}), a);
}

TEST(EvalDefuzzifier, ExactOnASymmetricTrapezoid) {
  const std::vector<Term> t{MakeTerm("C", TermType::kTrapezoid, {2, 4, 6, 8})};
  EXPECT_NEAR(Integral(t, DefuzzifierType::kCentroid, 0, 1.0), 5.0, 1e-12);
  EXPECT_NEAR(Integral(t, DefuzzifierType::kBisector, 0, 1.0), 5.0, 1e-12);
  EXPECT_NEAR(Integral(t, DefuzzifierType::kMeanOfMaximum, 0, 1.0), 5.0, 1e-12);
  EXPECT_NEAR(Integral(t, DefuzzifierType::kSmallestOfMaximum, 0, 1.0), 4.0, 1e-12);
  EXPECT_NEAR(Integral(t, DefuzzifierType::kLargestOfMaximum, 0, 1.0), 6.0, 1e-12);
}

TEST(EvalDefuzzifier, SampledAsFuzzyliteSamples) {
  // Resolution 10 on [0, 10]: samples 0.5 … 9.5; the trapezoid is 0.25 0.75 1 1 0.75 0.25 from
  // 2.5 to 7.5. The first maximum is at 4.5, the last at 5.5.
  const std::vector<Term> t{MakeTerm("C", TermType::kTrapezoid, {2, 4, 6, 8})};
  EXPECT_NEAR(Integral(t, DefuzzifierType::kSmallestOfMaximum, 10, 1.0), 4.5, 1e-12);
  EXPECT_NEAR(Integral(t, DefuzzifierType::kLargestOfMaximum, 10, 1.0), 5.5, 1e-12);
  EXPECT_NEAR(Integral(t, DefuzzifierType::kMeanOfMaximum, 10, 1.0), 5.0, 1e-12);
  EXPECT_NEAR(Integral(t, DefuzzifierType::kCentroid, 10, 1.0), 5.0, 1e-12);
  EXPECT_NEAR(Integral(t, DefuzzifierType::kBisector, 10, 1.0), 5.0, 1e-12);
}

TEST(EvalDefuzzifier, ExactOnAClippedFallingTriangle) {
  // Triangle 0 0 10: (10 - x)/10. Unclipped, half its area (5) lies left of 10 - 5*sqrt(2).
  const std::vector<Term> t{MakeTerm("C", TermType::kTriangle, {0, 0, 10})};
  EXPECT_NEAR(Integral(t, DefuzzifierType::kBisector, 0, 1.0), 10 - 5 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(Integral(t, DefuzzifierType::kCentroid, 0, 1.0), 10.0 / 3.0, 1e-12);
  EXPECT_NEAR(Integral(t, DefuzzifierType::kSmallestOfMaximum, 0, 1.0), 0.0, 1e-12);
  // Clipped at 0.5: a plateau 0..5 (area 2.5, centre 2.5) and a triangle 5..10 (area 1.25,
  // centre 5 + 5/3): centroid 35/9; half the area (1.875) is reached at 3.75.
  EXPECT_NEAR(Integral(t, DefuzzifierType::kCentroid, 0, 0.5), 35.0 / 9.0, 1e-12);
  EXPECT_NEAR(Integral(t, DefuzzifierType::kBisector, 0, 0.5), 3.75, 1e-12);
  EXPECT_NEAR(Integral(t, DefuzzifierType::kSmallestOfMaximum, 0, 0.5), 0.0, 1e-12);
  EXPECT_NEAR(Integral(t, DefuzzifierType::kLargestOfMaximum, 0, 0.5), 5.0, 1e-12);
  EXPECT_NEAR(Integral(t, DefuzzifierType::kMeanOfMaximum, 0, 0.5), 2.5, 1e-12);
}

TEST(EvalDefuzzifier, WeightedAverageAndSum) {
  // Rules "A is T" (0.5) -> 10 and "A is very T" (0.25) -> 20.
  const std::vector<Term> t{MakeTerm("ten", TermType::kConstant, {10}),
                            MakeTerm("twenty", TermType::kConstant, {20})};
  const std::vector<std::pair<Expression, int>> rules{{Is(0), 0}, {Is(0, {Hedge::kVery}), 1}};
  EXPECT_NEAR(EvalOne(OneInput(Output(t, DefuzzifierType::kWeightedAverage, 0), rules), 0.5),
              (0.5 * 10 + 0.25 * 20) / 0.75, 1e-12);
  EXPECT_NEAR(EvalOne(OneInput(Output(t, DefuzzifierType::kWeightedSum, 0), rules), 0.5),
              0.5 * 10 + 0.25 * 20, 1e-12);
}

TEST(EvalDefuzzifier, LinearConsequent) {
  // Linear 2 1 over the one input A: 2 A + 1.
  const std::vector<Term> t{MakeTerm("lin", TermType::kLinear, {2, 1})};
  EXPECT_NEAR(EvalOne(OneInput(Output(t, DefuzzifierType::kWeightedAverage, 0), {{Is(0), 0}}), 0.5),
              2.0, 1e-12);
}

TEST(EvalDefuzzifier, FunctionConsequent) {
  Term f;
  f.name = "f";
  f.type = TermType::kFunction;
  f.formula = "A^2 + 3*x";  // x is the rule's degree in a weighted defuzzifier
  EXPECT_NEAR(
      EvalOne(OneInput(Output({f}, DefuzzifierType::kWeightedAverage, 0), {{Is(0), 0}}), 0.5),
      0.25 + 1.5, 1e-12);
}

TEST(EvalDefuzzifier, Tsukamoto) {
  // Ramp 0 10 inverts a degree w to 10 w; Sigmoid 5 2 to 5 + ln(1/w - 1) / -2.
  Variable ramp =
      Output({MakeTerm("r", TermType::kRamp, {0, 10})}, DefuzzifierType::kWeightedAverage, 0);
  EXPECT_NEAR(EvalOne(OneInput(ramp, {{Is(0), 0}}), 0.3), 3.0, 1e-12);
  Variable sigmoid =
      Output({MakeTerm("s", TermType::kSigmoid, {5, 2})}, DefuzzifierType::kWeightedAverage, 0);
  EXPECT_NEAR(EvalOne(OneInput(sigmoid, {{Is(0), 0}}), 0.3), 5.0 + std::log(1 / 0.3 - 1) / -2.0,
              1e-12);
  // Taken as Takagi-Sugeno instead, the ramp gives its membership at the degree: 0.03.
  ramp.defuzzifier.weighted = WeightedType::kTakagiSugeno;
  EXPECT_NEAR(EvalOne(OneInput(ramp, {{Is(0), 0}}), 0.3), 0.03, 1e-12);
}

// ----- exact vs an independent midpoint sum -----

std::vector<double> SortedUniform(std::mt19937_64& rng, int n, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> v(n);
  for (double& x : v) x = u(rng);
  std::sort(v.begin(), v.end());
  return v;
}

struct RandomSystem {
  Model model;
  std::vector<Term> x_terms, y_terms, out_terms;
  int table[3][3];
};

RandomSystem MakeRandom(std::mt19937_64& rng, TNorm implication, DefuzzifierType type,
                        int resolution) {
  RandomSystem rs;
  System s;
  s.name = "random";
  for (int v = 0; v < 2; ++v) {
    Variable in;
    in.name = v == 0 ? "X" : "Y";
    for (int t = 0; t < 3; ++t) {
      const std::vector<double> p = SortedUniform(rng, 4, 0.0, 1.0);
      in.terms.push_back(MakeTerm("t" + std::to_string(t), TermType::kTrapezoid, p));
    }
    (v == 0 ? rs.x_terms : rs.y_terms) = in.terms;
    s.inputs.push_back(in);
  }
  Variable out;
  out.name = "Out";
  out.min = -3;
  out.max = 7;
  for (int t = 0; t < 3; ++t) {
    // Supports may leave the range on either side: the integral is over the range only.
    out.terms.push_back(
        MakeTerm("o" + std::to_string(t), TermType::kTrapezoid, SortedUniform(rng, 4, -4, 8)));
  }
  out.defuzzifier.type = type;
  out.defuzzifier.resolution = resolution;
  rs.out_terms = out.terms;
  s.outputs.push_back(out);
  RuleBlock block;
  block.implication = implication;
  std::uniform_int_distribution<int> pick(0, 2);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      rs.table[i][j] = pick(rng);
      Expression a, b, e;
      a.variable.index = 0;
      a.term = i;
      b.variable.index = 1;
      b.term = j;
      e.kind = Expression::Kind::kAnd;
      e.children = {a, b};
      Rule r;
      r.antecedent = e;
      Consequent c;
      c.output = 0;
      c.term = rs.table[i][j];
      r.consequents.push_back(c);
      block.rules.push_back(r);
    }
  }
  s.blocks.push_back(block);
  rs.model.source_name = "random";
  rs.model.systems.push_back(s);
  return rs;
}

// The aggregated set computed independently of the evaluator, from Membership() alone.
std::vector<double> Activations(const RandomSystem& rs, double x, double y) {
  std::vector<double> act(3, 0.0);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double d = std::min(Membership(rs.x_terms[i], x), Membership(rs.y_terms[j], y));
      if (d >= 1e-6) act[rs.table[i][j]] = std::max(act[rs.table[i][j]], d);
    }
  }
  return act;
}

double Aggregated(const RandomSystem& rs, const std::vector<double>& act, TNorm implication,
                  double x) {
  double y = 0.0;
  for (int t = 0; t < 3; ++t) {
    const double mu = Membership(rs.out_terms[t], x);
    y = std::max(y, implication == TNorm::kMinimum ? std::min(mu, act[t]) : mu * act[t]);
  }
  return y;
}

TEST(EvalDefuzzifier, ExactCentroidAndBisectorMatchAMillionSamples) {
  std::mt19937_64 rng(20011);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int compared = 0;
  for (int config = 0; config < 12; ++config) {
    const TNorm implication = config % 2 ? TNorm::kAlgebraicProduct : TNorm::kMinimum;
    const RandomSystem centroid_sys = MakeRandom(rng, implication, DefuzzifierType::kCentroid, 0);
    RandomSystem bisector_sys = centroid_sys;
    bisector_sys.model.systems[0].outputs[0].defuzzifier.type = DefuzzifierType::kBisector;
    CompileResult c = Compile(centroid_sys.model), b = Compile(bisector_sys.model);
    ASSERT_TRUE(c.ok && b.ok);
    Scratch sc(c.program), sb(b.program);
    for (int row = 0; row < 3; ++row) {
      const double in[2] = {u(rng), u(rng)};
      const std::vector<double> act = Activations(centroid_sys, in[0], in[1]);
      if (*std::max_element(act.begin(), act.end()) == 0.0) continue;
      constexpr int kSamples = 1000000;
      const double lo = -3, hi = 7, dx = (hi - lo) / kSamples;
      std::vector<double> ys(kSamples);
      double area = 0, moment = 0;
      for (int i = 0; i < kSamples; ++i) {
        const double x = lo + (i + 0.5) * dx;
        ys[i] = Aggregated(centroid_sys, act, implication, x);
        area += ys[i];
        moment += ys[i] * x;
      }
      if (area * dx < 1e-3) continue;  // a sliver: the midpoint sum itself is not accurate
      double half = 0, bisector = hi;
      for (int i = 0; i < kSamples; ++i) {
        half += ys[i];
        if (half >= 0.5 * area) {
          bisector = lo + (i + 1) * dx - (half - 0.5 * area) / ys[i] * dx;
          break;
        }
      }
      double out_c = 0, out_b = 0;
      Evaluate(c.program, in, &out_c, sc);
      Evaluate(b.program, in, &out_b, sb);
      EXPECT_NEAR(out_c, moment / area, 1e-6 * (hi - lo)) << "config " << config;
      EXPECT_NEAR(out_b, bisector, 1e-6 * (hi - lo)) << "config " << config;
      ++compared;
    }
  }
  EXPECT_GE(compared, 12);
}

TEST(EvalDefuzzifier, ExactNeedsPiecewiseLinearTerms) {
  Variable out =
      Output({MakeTerm("g", TermType::kGaussian, {5, 1})}, DefuzzifierType::kCentroid, 0);
  out.terms[0].pos = SourcePos{7, 3};
  Model m = OneInput(out, {{Is(0), 0}});
  m.source_name = "g.rules";
  const CompileResult r = Compile(m);
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].Header(),
            "g.rules:7:3: error: exact centroid needs piecewise-linear terms, but term 'g' of "
            "output 'Out' is gaussian; give a resolution");
}

}  // namespace
}  // namespace terrafis::fis
