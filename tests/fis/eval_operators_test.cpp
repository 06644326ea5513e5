// Every T-norm, S-norm and hedge, rule weights, the firing threshold and the implications,
// checked through Explain() against values computed by hand from their definitions (fuzzylite 6).
#include <gtest/gtest.h>

#include <cmath>

#include "terrafis/fis/program.h"

namespace terrafis::fis {
namespace {

// Two inputs A and B whose single term T is Ramp 0 1, so that "A is T" is exactly the value of A
// on (0, 1); one Mamdani output with a triangle, so that rules can fire.
Model TwoInputModel(Expression antecedent, TNorm conjunction, SNorm disjunction,
                    double weight = 1.0) {
  System s;
  s.name = "ops";
  for (const char* name : {"A", "B"}) {
    Variable v;
    v.name = name;
    Term t;
    t.name = "T";
    t.type = TermType::kRamp;
    t.params = {0, 1};
    v.terms.push_back(t);
    s.inputs.push_back(v);
  }
  Variable out;
  out.name = "Out";
  Term c;
  c.name = "C";
  c.type = TermType::kTriangle;
  c.params = {0, 0.5, 1};
  out.terms.push_back(c);
  out.defuzzifier.resolution = 100;
  s.outputs.push_back(out);
  RuleBlock block;
  block.conjunction = conjunction;
  block.disjunction = disjunction;
  Rule r;
  r.antecedent = std::move(antecedent);
  r.weight = weight;
  Consequent cons;
  cons.output = 0;
  cons.term = 0;
  r.consequents.push_back(cons);
  block.rules.push_back(r);
  s.blocks.push_back(block);
  Model m;
  m.source_name = "ops";
  m.systems.push_back(s);
  return m;
}

Expression Is(int variable, std::vector<Hedge> hedges = {}) {
  Expression e;
  e.variable.index = variable;
  e.term = 0;
  e.hedges = std::move(hedges);
  return e;
}
Expression Op(Expression::Kind kind, Expression a, Expression b) {
  Expression e;
  e.kind = kind;
  e.children = {std::move(a), std::move(b)};
  return e;
}

double RuleDegree(const Model& m, double a, double b) {
  CompileResult r = Compile(m);
  EXPECT_TRUE(r.ok) << FormatAll(r.diagnostics);
  const double in[2] = {a, b};
  const Explanation e = Explain(r.program, in);
  EXPECT_EQ(e.rules.size(), 1u);
  return e.rules.empty() ? std::nan("") : e.rules[0].degree;
}

double And(TNorm t, double a, double b) {
  return RuleDegree(TwoInputModel(Op(Expression::Kind::kAnd, Is(0), Is(1)), t, SNorm::kMaximum), a,
                    b);
}
double Or(SNorm s, double a, double b) {
  return RuleDegree(TwoInputModel(Op(Expression::Kind::kOr, Is(0), Is(1)), TNorm::kMinimum, s), a,
                    b);
}

TEST(EvalOperators, TNorms) {
  const double a = 0.3, b = 0.5;
  EXPECT_DOUBLE_EQ(And(TNorm::kMinimum, a, b), 0.3);
  EXPECT_DOUBLE_EQ(And(TNorm::kAlgebraicProduct, a, b), 0.15);
  EXPECT_DOUBLE_EQ(And(TNorm::kBoundedDifference, a, b), 0.0);  // max(0, a+b-1)
  EXPECT_DOUBLE_EQ(And(TNorm::kBoundedDifference, 0.7, 0.6), 0.7 + 0.6 - 1.0);
  EXPECT_DOUBLE_EQ(And(TNorm::kDrasticProduct, a, b), 0.0);  // neither is 1
  EXPECT_DOUBLE_EQ(And(TNorm::kDrasticProduct, 1.0, b), 0.5);
  EXPECT_DOUBLE_EQ(And(TNorm::kEinsteinProduct, a, b), 0.15 / (2.0 - (0.8 - 0.15)));
  EXPECT_DOUBLE_EQ(And(TNorm::kHamacherProduct, a, b), 0.15 / (0.8 - 0.15));
  EXPECT_DOUBLE_EQ(And(TNorm::kNilpotentMinimum, a, b), 0.0);  // a+b <= 1
  EXPECT_DOUBLE_EQ(And(TNorm::kNilpotentMinimum, 0.7, b), 0.5);
}

TEST(EvalOperators, SNorms) {
  const double a = 0.3, b = 0.5;
  EXPECT_DOUBLE_EQ(Or(SNorm::kMaximum, a, b), 0.5);
  EXPECT_DOUBLE_EQ(Or(SNorm::kAlgebraicSum, a, b), 0.8 - 0.15);
  EXPECT_DOUBLE_EQ(Or(SNorm::kBoundedSum, a, b), 0.8);
  EXPECT_DOUBLE_EQ(Or(SNorm::kBoundedSum, 0.7, b), 1.0);
  EXPECT_DOUBLE_EQ(Or(SNorm::kDrasticSum, a, b), 1.0);  // neither is 0
  EXPECT_DOUBLE_EQ(Or(SNorm::kEinsteinSum, a, b), 0.8 / (1.0 + 0.15));
  EXPECT_DOUBLE_EQ(Or(SNorm::kHamacherSum, a, b), (0.8 - 0.3) / (1.0 - 0.15));
  EXPECT_DOUBLE_EQ(Or(SNorm::kNilpotentMaximum, a, b), 0.5);  // a+b < 1
  EXPECT_DOUBLE_EQ(Or(SNorm::kNilpotentMaximum, 0.7, b), 1.0);
  EXPECT_DOUBLE_EQ(Or(SNorm::kNormalizedSum, a, b), 0.8);
  EXPECT_DOUBLE_EQ(Or(SNorm::kNormalizedSum, 0.7, b), 1.0);  // 1.2 / 1.2
  EXPECT_DOUBLE_EQ(Or(SNorm::kUnboundedSum, 0.7, b), 1.2);
}

double Hedged(std::vector<Hedge> hedges, double a) {
  return RuleDegree(TwoInputModel(Is(0, std::move(hedges)), TNorm::kMinimum, SNorm::kMaximum), a,
                    0.0);
}

TEST(EvalOperators, Hedges) {
  EXPECT_DOUBLE_EQ(Hedged({Hedge::kNot}, 0.3), 0.7);
  EXPECT_DOUBLE_EQ(Hedged({Hedge::kVery}, 0.3), 0.09);
  EXPECT_DOUBLE_EQ(Hedged({Hedge::kSomewhat}, 0.25), 0.5);
  EXPECT_DOUBLE_EQ(Hedged({Hedge::kExtremely}, 0.3), 2 * 0.09);           // x <= 0.5
  EXPECT_DOUBLE_EQ(Hedged({Hedge::kExtremely}, 0.8), 1 - 2 * 0.2 * 0.2);  // x > 0.5
  EXPECT_DOUBLE_EQ(Hedged({Hedge::kSeldom}, 0.32), std::sqrt(0.16));      // sqrt(x/2)
  EXPECT_DOUBLE_EQ(Hedged({Hedge::kSeldom}, 0.82), 1 - std::sqrt(0.09));  // 1-sqrt((1-x)/2)
  EXPECT_DOUBLE_EQ(Hedged({Hedge::kAny}, 0.3), 1.0);
  // Written order is outermost first: "not very" is 1 - x^2, "very not" is (1 - x)^2.
  EXPECT_DOUBLE_EQ(Hedged({Hedge::kNot, Hedge::kVery}, 0.3), 1 - 0.09);
  EXPECT_DOUBLE_EQ(Hedged({Hedge::kVery, Hedge::kNot}, 0.3), 0.49);
  // "not any": the hedges before `any` apply to its 1.
  EXPECT_DOUBLE_EQ(Hedged({Hedge::kNot, Hedge::kAny}, 0.3), 0.0);
}

TEST(EvalOperators, NotExpressionAndWeight) {
  Expression e;
  e.kind = Expression::Kind::kNot;
  e.children.push_back(Op(Expression::Kind::kAnd, Is(0), Is(1)));
  EXPECT_DOUBLE_EQ(RuleDegree(TwoInputModel(e, TNorm::kMinimum, SNorm::kMaximum), 0.3, 0.5), 0.7);
  EXPECT_DOUBLE_EQ(
      RuleDegree(TwoInputModel(Is(0), TNorm::kMinimum, SNorm::kMaximum, 0.5), 0.3, 0.0), 0.15);
}

TEST(EvalOperators, FiringThresholdIsFuzzyliteTolerance) {
  // A degree below 1e-6 does not fire: the output falls back to its default.
  Model m = TwoInputModel(Is(0), TNorm::kMinimum, SNorm::kMaximum);
  m.systems[0].outputs[0].default_value = -1.0;
  CompileResult r = Compile(m);
  ASSERT_TRUE(r.ok);
  Scratch scratch(r.program);
  double out = 0.0;
  const double below[2] = {0.9e-6, 0.0};
  Evaluate(r.program, below, &out, scratch);
  EXPECT_EQ(out, -1.0);
  const double above[2] = {2e-6, 0.0};
  Evaluate(r.program, above, &out, scratch);
  EXPECT_NEAR(out, 0.5, 1e-12);  // the clipped triangle is symmetric about 0.5
}

// Aggregated membership with one rule of degree 0.4 at x = 0.25 (triangle 0 0.5 1 is 0.5 there).
double AggregatedAt(TNorm implication, double x) {
  Model m = TwoInputModel(Is(0), TNorm::kMinimum, SNorm::kMaximum);
  m.systems[0].blocks[0].implication = implication;
  CompileResult r = Compile(m);
  EXPECT_TRUE(r.ok);
  const double in[2] = {0.4, 0.0};
  const Explanation e = Explain(r.program, in);
  for (const auto& [sx, y] : e.outputs[0].samples) {
    if (std::abs(sx - x) < 1e-12) return y;
  }
  ADD_FAILURE() << "no sample at " << x;
  return std::nan("");
}

TEST(EvalOperators, Implications) {
  // Resolution 100 on [0, 1]: samples at 0.005 + 0.01 i; 0.255 is one of them (membership 0.51).
  EXPECT_DOUBLE_EQ(AggregatedAt(TNorm::kMinimum, 0.255), 0.4);
  EXPECT_DOUBLE_EQ(AggregatedAt(TNorm::kAlgebraicProduct, 0.255), 0.4 * 0.51);
  EXPECT_DOUBLE_EQ(AggregatedAt(TNorm::kMinimum, 0.105), 0.21);
}

}  // namespace
}  // namespace terrafis::fis
