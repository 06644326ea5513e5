// The FLL importer: how each construct lands in the model, and every error message in full.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "terrafis/fis/fll.h"
#include "terrafis/fis/program.h"

namespace terrafis::fis {
namespace {

const char* kSystem = R"(Engine: demo
description: a small system
InputVariable: speed
  enabled: true
  range: 0.000 10.000
  lock-range: true
  term: slow Trapezoid 0 0 2 5
  term: fast Triangle 2 5 10 0.5
  term: odd Discrete 0 0 5 1 10 0 0.8
InputVariable: load
  range: 0 1
  term: light Ramp 1 0
  term: heavy Ramp 0 1
OutputVariable: power
  range: 0 100
  lock-range: false
  aggregation: Maximum
  defuzzifier: Centroid
  default: nan
  lock-previous: true
  term: low Triangle 0 25 50
  term: high Triangle 50 75 100
OutputVariable: gain
  range: 0 1
  aggregation: none
  defuzzifier: WeightedAverage TakagiSugeno
  term: k Constant 0.25
  term: lin Linear 0.1 0.2 0.3
  term: f Function sin(speed) / 2 + load
RuleBlock: main
  enabled: true
  conjunction: Minimum
  disjunction: AlgebraicSum
  implication: AlgebraicProduct
  activation: General
  rule: if speed is slow or speed is fast and load is heavy then power is high
  rule: if (speed is slow or speed is fast) and load is very heavy then power is low with 0.5
  rule: if speed is not somewhat slow then power is low and gain is k   # a comment
  rule: if load is any then gain is very lin and gain is not f
  rule: if power is high then gain is k
)";

TEST(FllReader, ReadsEveryConstruct) {
  const FllReadResult r = ReadFll(kSystem, "demo.fll");
  ASSERT_TRUE(r.ok) << FormatAll(r.diagnostics);
  ASSERT_EQ(r.model.systems.size(), 1u);
  const System& s = r.model.systems[0];
  EXPECT_EQ(r.model.source_name, "demo.fll");
  EXPECT_EQ(s.name, "demo");
  EXPECT_EQ(s.description, "a small system");
  EXPECT_EQ(s.type, SystemType::kMamdani);
  ASSERT_EQ(s.inputs.size(), 2u);
  const Variable& speed = s.inputs[0];
  EXPECT_EQ(speed.max, 10.0);
  EXPECT_TRUE(speed.clamp);
  EXPECT_EQ(speed.terms[0].type, TermType::kTrapezoid);
  EXPECT_EQ(speed.terms[0].params, (std::vector<double>{0, 0, 2, 5}));
  EXPECT_EQ(speed.terms[0].pos, (SourcePos{7, 9}));
  EXPECT_EQ(speed.terms[1].params, (std::vector<double>{2, 5, 10}));  // trailing 0.5 = height
  EXPECT_EQ(speed.terms[1].height, 0.5);
  EXPECT_EQ(speed.terms[2].params, (std::vector<double>{0, 0, 5, 1, 10, 0}));
  EXPECT_EQ(speed.terms[2].height, 0.8);
  const Variable& power = s.outputs[0];
  EXPECT_EQ(power.defuzzifier.type, DefuzzifierType::kCentroid);
  EXPECT_EQ(power.defuzzifier.resolution, 100);  // fuzzylite's default
  EXPECT_TRUE(std::isnan(power.default_value));
  EXPECT_TRUE(power.lock_previous);
  const Variable& gain = s.outputs[1];
  EXPECT_EQ(gain.aggregation, SNorm::kNone);
  EXPECT_EQ(gain.defuzzifier.type, DefuzzifierType::kWeightedAverage);
  EXPECT_EQ(gain.defuzzifier.weighted, WeightedType::kTakagiSugeno);
  EXPECT_EQ(gain.terms[1].params, (std::vector<double>{0.1, 0.2, 0.3}));
  EXPECT_EQ(gain.terms[2].type, TermType::kFunction);
  EXPECT_EQ(gain.terms[2].formula, "sin(speed) / 2 + load");

  ASSERT_EQ(s.blocks.size(), 1u);
  const RuleBlock& b = s.blocks[0];
  EXPECT_EQ(b.disjunction, SNorm::kAlgebraicSum);
  EXPECT_EQ(b.implication, TNorm::kAlgebraicProduct);
  ASSERT_EQ(b.rules.size(), 5u);
  // `and` binds tighter than `or`.
  const Expression& e0 = b.rules[0].antecedent;
  EXPECT_EQ(e0.kind, Expression::Kind::kOr);
  EXPECT_EQ(e0.children[0].kind, Expression::Kind::kProposition);
  EXPECT_EQ(e0.children[1].kind, Expression::Kind::kAnd);
  EXPECT_EQ(b.rules[0].text,
            "if speed is slow or speed is fast and load is heavy then power is high");
  // Parentheses, hedges and the weight.
  const Rule& r1 = b.rules[1];
  EXPECT_EQ(r1.antecedent.kind, Expression::Kind::kAnd);
  EXPECT_EQ(r1.antecedent.children[0].kind, Expression::Kind::kOr);
  EXPECT_EQ(r1.antecedent.children[1].hedges, (std::vector<Hedge>{Hedge::kVery}));
  EXPECT_EQ(r1.weight, 0.5);
  EXPECT_EQ(r1.antecedent.children[1].pos, (SourcePos{37, 49}));
  // Hedges in written order; the comment is not part of the rule.
  const Rule& r2 = b.rules[2];
  EXPECT_EQ(r2.antecedent.hedges, (std::vector<Hedge>{Hedge::kNot, Hedge::kSomewhat}));
  ASSERT_EQ(r2.consequents.size(), 2u);
  EXPECT_EQ(r2.consequents[1].output, 1);
  // `any`, and fuzzylite's accumulation of consequent hedges: the second conclusion also gets
  // the first one's `very`.
  const Rule& r3 = b.rules[3];
  EXPECT_EQ(r3.antecedent.term, -1);
  EXPECT_EQ(r3.antecedent.hedges, (std::vector<Hedge>{Hedge::kAny}));
  EXPECT_EQ(r3.consequents[0].hedges, (std::vector<Hedge>{Hedge::kVery}));
  EXPECT_EQ(r3.consequents[1].hedges, (std::vector<Hedge>{Hedge::kNot, Hedge::kVery}));
  // An output in an antecedent reads its activation degree.
  EXPECT_TRUE(b.rules[4].antecedent.variable.output);
  EXPECT_EQ(b.rules[4].antecedent.variable.index, 0);

  EXPECT_TRUE(Compile(r.model).ok);
}

TEST(FllReader, ConsequentHedgesAccumulateAsInFuzzylite) {
  Rule r;
  r.consequents.resize(3);
  r.consequents[0].hedges = {Hedge::kExtremely};
  r.consequents[1].hedges = {Hedge::kVery};
  Rule accumulated = r;
  AccumulateConsequentHedges(accumulated);
  EXPECT_EQ(accumulated.consequents[1].hedges,
            (std::vector<Hedge>{Hedge::kVery, Hedge::kExtremely}));
  EXPECT_EQ(accumulated.consequents[2].hedges,
            (std::vector<Hedge>{Hedge::kVery, Hedge::kExtremely}));
  Rule separated = accumulated;
  ASSERT_TRUE(SeparateConsequentHedges(separated));
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(separated.consequents[k].hedges, r.consequents[k].hedges);
  }
  // "a is very X and b is Y" in the model has no fuzzylite spelling: b would get `very` too.
  Rule lone;
  lone.consequents.resize(2);
  lone.consequents[0].hedges = {Hedge::kVery};
  EXPECT_FALSE(SeparateConsequentHedges(lone));
}

std::string Errors(const std::string& text) {
  const FllReadResult r = ReadFll(text, "bad.fll");
  EXPECT_FALSE(r.ok);
  return FormatAll(r.diagnostics);
}

const char* kHeader =
    "InputVariable: x\n  range: 0 1\n  term: a Ramp 0 1\n"
    "OutputVariable: y\n  range: 0 1\n  defuzzifier: Centroid 50\n"
    "  term: b Triangle 0 0.5 1\n";

TEST(FllReader, UnknownTermClass) {
  EXPECT_EQ(Errors("InputVariable: x\n  term: a Trapezoidd 0 1 2 3\n"),
            "bad.fll:2:11: error: unknown term class 'Trapezoidd'; did you mean 'Trapezoid'?\n"
            " 2 |   term: a Trapezoidd 0 1 2 3\n"
            "   |           ^\n");
}

TEST(FllReader, WrongParameterCount) {
  EXPECT_EQ(Errors("InputVariable: x\n  term: a Triangle 0 1\n"),
            "bad.fll:2:11: error: Triangle takes 3 parameters (and an optional height), found 2\n"
            " 2 |   term: a Triangle 0 1\n"
            "   |           ^\n");
}

TEST(FllReader, BadNumber) {
  EXPECT_EQ(Errors("InputVariable: x\n  range: 0 1x\n"),
            "bad.fll:2:12: error: expected a number, found '1x'\n"
            " 2 |   range: 0 1x\n"
            "   |            ^\n");
}

TEST(FllReader, UnknownKeyWithSuggestion) {
  EXPECT_EQ(Errors("OutputVariable: y\n  defuzifier: Centroid\n"),
            "bad.fll:2:3: error: unknown key 'defuzifier' in OutputVariable 'y'; did you mean "
            "'defuzzifier'?\n"
            " 2 |   defuzifier: Centroid\n"
            "   |   ^\n");
}

TEST(FllReader, UnknownKey) {
  EXPECT_EQ(Errors("InputVariable: x\n  rnage: 0 1\n"),
            "bad.fll:2:3: error: unknown key 'rnage' in InputVariable 'x'; did you mean 'range'?\n"
            " 2 |   rnage: 0 1\n"
            "   |   ^\n");
}

TEST(FllReader, MissingColon) {
  EXPECT_EQ(Errors("Engine: e\n  what is this\n"),
            "bad.fll:2:3: error: expected 'key: value'\n"
            " 2 |   what is this\n"
            "   |   ^\n");
}

TEST(FllReader, UnknownVariableInRule) {
  EXPECT_EQ(Errors(std::string(kHeader) + "RuleBlock: r\n  rule: if xx is a then y is b\n"),
            "bad.fll:9:12: error: unknown variable 'xx'; did you mean 'x'?\n"
            " 9 |   rule: if xx is a then y is b\n"
            "   |            ^\n");
}

TEST(FllReader, UnknownTermInRule) {
  EXPECT_EQ(Errors(std::string(kHeader) + "RuleBlock: r\n  rule: if x is aa then y is b\n"),
            "bad.fll:9:17: error: variable 'x' has no term 'aa'; did you mean 'a'?\n"
            " 9 |   rule: if x is aa then y is b\n"
            "   |                 ^\n");
}

TEST(FllReader, MissingThen) {
  EXPECT_EQ(Errors(std::string(kHeader) + "RuleBlock: r\n  rule: if x is a y is b\n"),
            "bad.fll:9:25: error: expected 'then'\n"
            " 9 |   rule: if x is a y is b\n"
            "   |                         ^\n");
}

TEST(FllReader, InputInConsequent) {
  EXPECT_EQ(Errors(std::string(kHeader) + "RuleBlock: r\n  rule: if x is a then x is a\n"),
            "bad.fll:9:24: error: 'x' is an input; a consequent needs an output\n"
            " 9 |   rule: if x is a then x is a\n"
            "   |                        ^\n");
}

TEST(FllReader, UnbalancedParenthesis) {
  EXPECT_EQ(Errors(std::string(kHeader) + "RuleBlock: r\n  rule: if (x is a then y is b\n"),
            "bad.fll:9:20: error: expected ')'\n"
            " 9 |   rule: if (x is a then y is b\n"
            "   |                    ^\n");
}

TEST(FllReader, BadWeight) {
  EXPECT_EQ(Errors(std::string(kHeader) + "RuleBlock: r\n  rule: if x is a then y is b with w\n"),
            "bad.fll:9:36: error: expected a number, found 'w'\n"
            " 9 |   rule: if x is a then y is b with w\n"
            "   |                                    ^\n");
}

TEST(FllReader, BadResolution) {
  EXPECT_EQ(Errors("OutputVariable: y\n  defuzzifier: Centroid 0\n"),
            "bad.fll:2:25: error: expected a positive whole resolution, found '0'\n"
            " 2 |   defuzzifier: Centroid 0\n"
            "   |                         ^\n");
}

TEST(FllReader, GarbageAndDeepNestingNeverCrash) {
  std::string garbage;
  for (int i = 0; i < 4096; ++i) garbage += static_cast<char>((i * 7919) % 256);
  EXPECT_FALSE(ReadFll(garbage, "garbage.fll").ok);
  std::string deep = std::string(kHeader) + "RuleBlock: r\n  rule: if ";
  for (int i = 0; i < 100000; ++i) deep += '(';
  deep += "x is a then y is b\n";
  const FllReadResult r = ReadFll(deep, "deep.fll");
  EXPECT_FALSE(r.ok);
  ASSERT_FALSE(r.diagnostics.empty());
  EXPECT_EQ(r.diagnostics[0].message, "rule is nested too deeply");
  EXPECT_TRUE(ReadFll("", "empty.fll").ok);
}

}  // namespace
}  // namespace terrafis::fis
