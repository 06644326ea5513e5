// The bad-input table for the evaluator and the interchange readers (issue 10): each input has a
// defined result or a clear error, never a crash, a hang or unbounded recursion. The .rules front
// end's own table (empty and binary files, non-UTF-8 bytes, 100 000 rules, 10 000-deep nesting)
// is rules_robustness_test.cpp; NaN and out-of-range inputs are eval_runtime_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "terrafis/fis/formats.h"
#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"

namespace terrafis::fis {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Program CompileText(const std::string& text) {
  const RulesFile file = ParseRules(text, "t.rules");
  EXPECT_TRUE(file.ok()) << FormatAll(file.diagnostics());
  CompileResult compiled = Compile(file.model());
  EXPECT_TRUE(compiled.ok) << FormatAll(compiled.diagnostics);
  return compiled.program;
}

double Eval1(const Program& program, double x) {
  Scratch scratch(program);
  double out = -12345;
  Evaluate(program, &x, &out, scratch);
  return out;
}

std::string Shoulders(const std::string& defuzzifier, const std::string& extra) {
  return "system s {\n"
         "  input a [0, 1] {" +
         extra +
         " term LO left_shoulder 0.4 0.6; term HI right_shoulder 0.4 0.6 }\n"
         "  output y [0, 1] { term A triangle 0 0.25 0.5; term B triangle 0.5 0.75 1\n"
         "    defuzzifier " +
         defuzzifier +
         " }\n"
         "  rules { if a is LO then y is A\n if a is HI then y is B }\n}\n";
}

// ±Inf is a value beyond the range: shoulders saturate, so the answer is the bound's (with and
// without clamp, exact and sampled).
TEST(BadInput, InfiniteInputsEvaluateAsFarBeyondTheRange) {
  for (const char* defuzzifier : {"centroid exact", "centroid resolution 100", "mom exact"}) {
    for (const char* clamp : {"", " clamp;"}) {
      SCOPED_TRACE(std::string(defuzzifier) + clamp);
      const Program p = CompileText(Shoulders(defuzzifier, clamp));
      const double at_max = Eval1(p, 1.0), at_min = Eval1(p, 0.0);
      ASSERT_TRUE(std::isfinite(at_max));
      ASSERT_TRUE(std::isfinite(at_min));
      EXPECT_EQ(Eval1(p, kInf), at_max);
      EXPECT_EQ(Eval1(p, -kInf), at_min);
      EXPECT_EQ(Eval1(p, std::numeric_limits<double>::max()), at_max);
      EXPECT_EQ(Eval1(p, -std::numeric_limits<double>::max()), at_min);
    }
  }
}

// With an empty rule base nothing fires: the output is its default (NaN without one).
TEST(BadInput, EmptyRuleBaseGivesTheDefault) {
  const std::string head =
      "system s {\n  input a [0, 1] { term LO left_shoulder 0.4 0.6 }\n"
      "  output y [0, 1] { term A triangle 0 0.25 0.5";
  const Program with_default = CompileText(head + "; default 0.3 }\n  rules { }\n}\n");
  const Program without = CompileText(head + " }\n  rules { }\n}\n");
  for (double x : {0.0, 0.5, 1.0, kInf}) {
    EXPECT_EQ(Eval1(with_default, x), 0.3);
    EXPECT_TRUE(std::isnan(Eval1(without, x)));
  }
}

// Zero-width and degenerate terms: a crisp spike as input term, a zero-area output set. The
// result is a value inside the output's range: where a fired set has no area to defuzzify, the
// output's default (0.9 here) answers, as when no rule fired (fuzzylite 6 answers NaN there; its
// examples all declare `default: nan`, which gives the same).
TEST(BadInput, ZeroWidthAndDegenerateTrapezoids) {
  const std::vector<std::string> input_terms = {"trapezoid 0.5 0.5 0.5 0.5", "triangle 0.5 0.5 0.5",
                                                "trapezoid 0 0 1 1", "trapezoid 0.2 0.2 0.8 0.8",
                                                "trapezoid 0.5 0.5 0.5 1"};
  const std::vector<std::string> output_terms = {
      "trapezoid 0.5 0.5 0.5 0.5", "triangle 0.7 0.7 0.7", "trapezoid 0.2 0.2 0.8 0.8"};
  for (const std::string& in_term : input_terms) {
    for (const std::string& out_term : output_terms) {
      for (const char* defuzzifier : {"centroid exact", "centroid resolution 100", "bisector exact",
                                      "mom exact", "lom resolution 100"}) {
        SCOPED_TRACE(in_term + " / " + out_term + " / " + defuzzifier);
        const Program p = CompileText("system s {\n  input a [0, 1] { term T " + in_term +
                                      " }\n  output y [0, 1] { term Z " + out_term +
                                      "; default 0.9; defuzzifier " + defuzzifier +
                                      " }\n  rules { if a is T then y is Z }\n}\n");
        for (double x : {0.0, 0.2, 0.5, 0.8, 1.0, 2.0}) {
          const double y = Eval1(p, x);
          ASSERT_FALSE(std::isnan(y)) << "x=" << x;
          ASSERT_GE(y, 0.0) << "x=" << x;
          ASSERT_LE(y, 1.0) << "x=" << x;
        }
      }
    }
  }
}

// A rule fires (degree 1) on an output term with no area: the centroid is 0/0, so the output
// gives what it declares for an undefined result (rules/README.md, `default`): the number, NaN, or
// the previous value kept in the caller's State.
TEST(BadInput, ZeroAreaOutputSetGivesTheDefault) {
  for (const char* defuzzifier : {"centroid exact", "centroid resolution 100", "bisector exact"}) {
    SCOPED_TRACE(defuzzifier);
    const auto text = [&](const std::string& fallback) {
      return "system s {\n  input a [0, 1] { term T triangle 0 0.5 1 }\n"
             "  output y [0, 1] { term Z trapezoid 0.7 0.7 0.7 0.7; default " +
             fallback + "; defuzzifier " + defuzzifier +
             " }\n  rules { if a is T then y is Z }\n}\n";
    };
    EXPECT_EQ(Eval1(CompileText(text("0.9")), 0.5), 0.9);
    EXPECT_TRUE(std::isnan(Eval1(CompileText(text("nan")), 0.5)));
    const Program p = CompileText(text("previous or 0.2"));
    Scratch scratch(p);
    State state(p);
    double x = 0.5, y = -1;
    Evaluate(p, &x, &y, scratch, &state);
    EXPECT_EQ(y, 0.2);  // no previous value yet
  }
}

// A spike input term fires only at its point; elsewhere nothing fires and the default answers.
TEST(BadInput, ZeroWidthInputTermFiresOnlyAtItsPoint) {
  const Program p = CompileText(
      "system s {\n  input a [0, 1] { term T trapezoid 0.5 0.5 0.5 0.5 }\n"
      "  output y [0, 1] { term Z triangle 0 0.5 1; default 0.9; defuzzifier centroid exact }\n"
      "  rules { if a is T then y is Z }\n}\n");
  EXPECT_EQ(Eval1(p, 0.25), 0.9);
  EXPECT_EQ(Eval1(p, 0.75), 0.9);
  EXPECT_NEAR(Eval1(p, 0.5), 0.5, 1e-12);  // the symmetric triangle's centroid
}

// fuzzylite-format texts with a rule nested 10 000 parentheses deep, and with bytes that are not
// UTF-8: each reader answers with diagnostics (or a model), never a stack overflow.
std::string DeepRule(int depth) {
  return std::string(depth, '(') + "a is LO" + std::string(depth, ')');
}

TEST(BadInput, InterchangeReadersSurviveDeepNesting) {
  const std::string deep = DeepRule(10000);
  const std::string fll =
      "Engine: e\nInputVariable: a\n  range: 0 1\n  term: LO Triangle 0 0.5 1\n"
      "OutputVariable: y\n  range: 0 1\n  defuzzifier: Centroid 100\n  term: A Triangle 0 0.5 1\n"
      "RuleBlock: b\n  activation: Minimum\n  rule: if " +
      deep + " then y is A\n";
  const std::string fcl =
      "FUNCTION_BLOCK e\nVAR_INPUT\n a : REAL;\nEND_VAR\nVAR_OUTPUT\n y : REAL;\nEND_VAR\n"
      "FUZZIFY a\n RANGE := (0 .. 1);\n TERM LO := Triangle 0 0.5 1;\nEND_FUZZIFY\n"
      "DEFUZZIFY y\n RANGE := (0 .. 1);\n TERM A := Triangle 0 0.5 1;\n METHOD : COG;\n"
      "END_DEFUZZIFY\nRULEBLOCK b\n ACT : MIN;\n RULE 1 : IF " +
      deep +
      " THEN y IS A;\n"
      "END_RULEBLOCK\nEND_FUNCTION_BLOCK\n";
  for (const auto& [format, text, expected] :
       {std::tuple{Format::kFll, fll, std::string("deep:11:79: error: rule is nested too deeply")},
        std::tuple{Format::kFcl, fcl,
                   std::string("deep:19:214: error: rule is nested too deeply")}}) {
    SCOPED_TRACE(ToString(format));
    const ImportResult r = ParseModel(text, "deep", format);
    ASSERT_FALSE(r.ok);
    ASSERT_FALSE(r.diagnostics.empty());
    EXPECT_EQ(r.diagnostics[0].Header(), expected);
  }
}

TEST(BadInput, InterchangeReadersReportNonUtf8) {
  const std::string bad = "\xFF\xFE\xC0\xAF";
  for (const auto& [format, expected] :
       {std::pair{Format::kFll, "bytes:1:1: error: expected 'key: value'"},
        std::pair{Format::kFis, "bytes:1:1: error: this line belongs to no section"},
        std::pair{Format::kFcl, "bytes:1:1: error: unexpected '\xFF'"}}) {
    SCOPED_TRACE(ToString(format));
    const ImportResult r = ParseModel(bad, "bytes", format);
    EXPECT_FALSE(r.ok);
    ASSERT_FALSE(r.diagnostics.empty());
    EXPECT_EQ(r.diagnostics[0].Header(), expected);
  }
}

}  // namespace
}  // namespace terrafis::fis
