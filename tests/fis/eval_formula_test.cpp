// The formulas of Function terms (fuzzylite's Function): precedence, associativity, functions,
// variables, and the compile errors of malformed formulas.
#include <gtest/gtest.h>

#include <cmath>

#include "terrafis/fis/program.h"

namespace terrafis::fis {
namespace {

// Input A (term T = Ramp 0 1), one rule "if A is T then F is f" and F = weighted average of the
// Function term f: the output is the formula evaluated with x = the rule's degree (= A).
CompileResult CompileFormula(const std::string& formula) {
  System s;
  s.name = "f";
  Variable a;
  a.name = "A";
  Term t;
  t.name = "T";
  t.type = TermType::kRamp;
  t.params = {0, 1};
  a.terms.push_back(t);
  s.inputs.push_back(a);
  Variable out;
  out.name = "F";
  Term f;
  f.name = "f";
  f.type = TermType::kFunction;
  f.formula = formula;
  f.pos = SourcePos{3, 5};
  out.terms.push_back(f);
  out.defuzzifier.type = DefuzzifierType::kWeightedAverage;
  s.outputs.push_back(out);
  RuleBlock b;
  Rule r;
  r.antecedent.variable.index = 0;
  r.antecedent.term = 0;
  Consequent c;
  c.output = 0;
  c.term = 0;
  r.consequents.push_back(c);
  b.rules.push_back(r);
  s.blocks.push_back(b);
  Model m;
  m.source_name = "f.rules";
  m.systems.push_back(s);
  return Compile(m);
}

double Value(const std::string& formula, double a = 0.25) {
  const CompileResult r = CompileFormula(formula);
  EXPECT_TRUE(r.ok) << formula << "\n" << FormatAll(r.diagnostics);
  if (!r.ok) return std::nan("");
  Scratch scratch(r.program);
  double out;
  Evaluate(r.program, &a, &out, scratch);
  return out;
}

TEST(EvalFormula, PrecedenceAndAssociativity) {
  EXPECT_DOUBLE_EQ(Value("1 + 2 * 3"), 7);
  EXPECT_DOUBLE_EQ(Value("(1 + 2) * 3"), 9);
  EXPECT_DOUBLE_EQ(Value("8 - 3 - 2"), 3);    // left-associative
  EXPECT_DOUBLE_EQ(Value("2 ^ 3 ^ 2"), 512);  // right-associative
  EXPECT_DOUBLE_EQ(Value("-2 ^ 2"), -4);      // unary minus below ^
  EXPECT_DOUBLE_EQ(Value("~2 ^ 2"), 4);       // fuzzylite's ~ binds tighter than ^
  EXPECT_DOUBLE_EQ(Value("2 * -3"), -6);
  EXPECT_DOUBLE_EQ(Value("10 % 4"), 2);
  EXPECT_DOUBLE_EQ(Value("1.5e1 / 3"), 5);
}

TEST(EvalFormula, FunctionsAndVariables) {
  EXPECT_DOUBLE_EQ(Value("fabs(A - 1)"), 0.75);
  EXPECT_DOUBLE_EQ(Value("x * 2"), 0.5);  // x: the rule's degree
  EXPECT_DOUBLE_EQ(Value("pow(2, 10)"), 1024);
  EXPECT_DOUBLE_EQ(Value("atan2(1, 1)"), std::atan(1.0));
  EXPECT_DOUBLE_EQ(Value("max(A, nan)"), 0.25);  // fuzzylite's max ignores NaN
  EXPECT_DOUBLE_EQ(Value("round(2.5) + round(-2.5)"), 0);
  EXPECT_DOUBLE_EQ(Value("sin(A) / A"), std::sin(0.25) / 0.25);
  EXPECT_DOUBLE_EQ(Value("gt(2, 1) + le(2, 1)"), 1);
  EXPECT_DOUBLE_EQ(Value("1 and 1"), 1);
  EXPECT_DOUBLE_EQ(Value("1 and 0.5"), 0);
  EXPECT_DOUBLE_EQ(Value("0 or 1"), 1);
  EXPECT_DOUBLE_EQ(Value("!1 + !0"), 1);
}

std::string Error(const std::string& formula) {
  const CompileResult r = CompileFormula(formula);
  EXPECT_FALSE(r.ok);
  return r.diagnostics.empty() ? "" : r.diagnostics[0].Header();
}

TEST(EvalFormula, Errors) {
  EXPECT_EQ(Error("sin("),
            "f.rules:3:5: error: in the formula of term 'f': unexpected end of formula");
  EXPECT_EQ(Error("foo + 1"),
            "f.rules:3:5: error: in the formula of term 'f': unknown variable 'foo'");
  EXPECT_EQ(Error("sine(A)"),
            "f.rules:3:5: error: in the formula of term 'f': unknown function 'sine'");
  EXPECT_EQ(Error("pow(2)"),
            "f.rules:3:5: error: in the formula of term 'f': function 'pow' takes 2 arguments");
  EXPECT_EQ(Error("(1 + 2"), "f.rules:3:5: error: in the formula of term 'f': expected ')'");
  EXPECT_EQ(Error("1 2"), "f.rules:3:5: error: in the formula of term 'f': unexpected '2'");
  EXPECT_EQ(Error(""), "f.rules:3:5: error: in the formula of term 'f': empty formula");
  std::string deep;
  for (int i = 0; i < 10000; ++i) deep += '(';
  EXPECT_EQ(Error(deep),
            "f.rules:3:5: error: in the formula of term 'f': formula nested too deeply");
}

}  // namespace
}  // namespace terrafis::fis
