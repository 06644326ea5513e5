// Every construct of the .rules language parses to the model it means.
#include <gtest/gtest.h>

#include "rules_test_util.h"

namespace terrafis::fis {
namespace {

using testing::Headers;
using testing::Parse;

// A system around `body` with one input x [0, 10] (LOW, HIGH) and one output y [0, 1] (A, B),
// so that a test can add what it is about; the two rules use every term.
std::string Wrap(const std::string& body, const std::string& head = "") {
  return "system s {\n" + head +
         "  input x [0, 10] {\n"
         "    term LOW left_shoulder 2 8\n"
         "    term HIGH right_shoulder 2 8\n"
         "  }\n"
         "  output y [0, 1] {\n"
         "    term A triangle 0 0.25 0.5\n"
         "    term B triangle 0.5 0.75 1\n"
         "  }\n"
         "  rules {\n"
         "    if x is LOW then y is A\n"
         "    if x is HIGH then y is B\n"
         "  }\n" +
         body + "}\n";
}

const System& OnlySystem(const RulesFile& f) {
  EXPECT_TRUE(f.ok()) << FormatAll(f.diagnostics());
  EXPECT_EQ(f.model().systems.size(), 1u);
  static const System empty;
  return f.model().systems.empty() ? empty : f.model().systems[0];
}

TEST(RulesParse, CompleteSystem) {
  const RulesFile f = Parse(
      "# header comment\n"
      "system traversability {\n"
      "  description \"Howard et al. \\\"2001\\\"\"\n"
      "  type mamdani\n"
      "  input slope [0, 1] {\n"
      "    description \"incline\"\n"
      "    term FLAT left_shoulder 0.1 0.3\n"
      "    term STEEP right_shoulder 0.1 0.3\n"
      "  }\n"
      "  output t [0, 10] {\n"
      "    term LOW trapezoid 0 0 2 6\n"
      "    term HIGH trapezoid 4 8 10 10\n"
      "    default 5\n"
      "  }\n"
      "  rules {\n"
      "    if slope is FLAT then t is HIGH\n"
      "    if slope is STEEP then t is LOW with 0.5\n"
      "  }\n"
      "}\n");
  const System& s = OnlySystem(f);
  EXPECT_EQ(s.name, "traversability");
  EXPECT_EQ(s.description, "Howard et al. \"2001\"");
  EXPECT_EQ(s.type, SystemType::kMamdani);
  ASSERT_EQ(s.inputs.size(), 1u);
  EXPECT_EQ(s.inputs[0].name, "slope");
  EXPECT_EQ(s.inputs[0].description, "incline");
  EXPECT_EQ(s.inputs[0].min, 0.0);
  EXPECT_EQ(s.inputs[0].max, 1.0);
  ASSERT_EQ(s.inputs[0].terms.size(), 2u);
  EXPECT_EQ(s.inputs[0].terms[0].name, "FLAT");
  EXPECT_EQ(s.inputs[0].terms[0].type, TermType::kLeftShoulder);
  EXPECT_EQ(s.inputs[0].terms[0].params, (std::vector<double>{0.1, 0.3}));
  EXPECT_EQ(s.inputs[0].terms[1].type, TermType::kRightShoulder);
  ASSERT_EQ(s.outputs.size(), 1u);
  EXPECT_EQ(s.outputs[0].terms[1].params, (std::vector<double>{4, 8, 10, 10}));
  EXPECT_EQ(s.outputs[0].default_value, 5.0);
  EXPECT_FALSE(s.outputs[0].lock_previous);
  // Defaults: max aggregation, centroid, exact because every output term is a trapezoid.
  EXPECT_EQ(s.outputs[0].aggregation, SNorm::kMaximum);
  EXPECT_EQ(s.outputs[0].defuzzifier.type, DefuzzifierType::kCentroid);
  EXPECT_EQ(s.outputs[0].defuzzifier.resolution, 0);
  ASSERT_EQ(s.blocks.size(), 1u);
  const RuleBlock& b = s.blocks[0];
  EXPECT_EQ(b.conjunction, TNorm::kMinimum);
  EXPECT_EQ(b.disjunction, SNorm::kMaximum);
  EXPECT_EQ(b.implication, TNorm::kMinimum);
  ASSERT_EQ(b.rules.size(), 2u);
  EXPECT_EQ(b.rules[0].text, "if slope is FLAT then t is HIGH");
  EXPECT_EQ(b.rules[0].antecedent.kind, Expression::Kind::kProposition);
  EXPECT_EQ(b.rules[0].antecedent.variable, (VariableRef{false, 0}));
  EXPECT_EQ(b.rules[0].antecedent.term, 0);
  ASSERT_EQ(b.rules[0].consequents.size(), 1u);
  EXPECT_EQ(b.rules[0].consequents[0].output, 0);
  EXPECT_EQ(b.rules[0].consequents[0].term, 1);
  EXPECT_EQ(b.rules[0].weight, 1.0);
  EXPECT_EQ(b.rules[1].weight, 0.5);
  // Positions: the system at its name, variables and terms at theirs, rules at `if`.
  EXPECT_EQ(s.pos, (SourcePos{2, 8}));
  EXPECT_EQ(s.inputs[0].pos, (SourcePos{5, 9}));
  EXPECT_EQ(s.inputs[0].terms[1].pos, (SourcePos{8, 10}));
  EXPECT_EQ(b.rules[1].pos, (SourcePos{17, 5}));
  EXPECT_EQ(b.rules[1].antecedent.pos, (SourcePos{17, 8}));
  EXPECT_EQ(b.rules[1].consequents[0].pos, (SourcePos{17, 28}));
}

TEST(RulesParse, NumberSpansPointAtTheNumbers) {
  const std::string text = Wrap("", "");
  const RulesFile f = Parse(text);
  const System& s = OnlySystem(f);
  const Variable& x = s.inputs[0];
  EXPECT_EQ(text.substr(x.min_span.offset, x.min_span.length), "0");
  EXPECT_EQ(text.substr(x.max_span.offset, x.max_span.length), "10");
  const Term& b = s.outputs[0].terms[1];
  ASSERT_EQ(b.param_spans.size(), 3u);
  EXPECT_EQ(text.substr(b.param_spans[0].offset, b.param_spans[0].length), "0.5");
  EXPECT_EQ(text.substr(b.param_spans[1].offset, b.param_spans[1].length), "0.75");
  EXPECT_EQ(text.substr(b.param_spans[2].offset, b.param_spans[2].length), "1");
  const RulesFile g = Parse(
      "system s {\n  input x [-1e-3, .5] {\n    term A triangle -inf 0 1\n"
      "  }\n}\n");
  // -inf is not a finite parameter: the point is that "-1e-3" and ".5" are single numbers.
  EXPECT_EQ(Headers(g), "t.rules:3:21: error: parameter '-inf' of term 'A' is not a finite number");
  const RulesFile h = Parse("system s {\n  input x [-1e-3, .5] {}\n  output y [0, 1] {}\n}\n");
  EXPECT_TRUE(h.ok()) << FormatAll(h.diagnostics());
  EXPECT_EQ(h.model().systems[0].inputs[0].min, -1e-3);
  EXPECT_EQ(h.model().systems[0].inputs[0].max, 0.5);
}

TEST(RulesParse, SystemLevelOperatorsAndOverrides) {
  const RulesFile f =
      Parse(Wrap("  rules careful {\n"
                 "    and prod\n"
                 "    or probor\n"
                 "    implication prod\n"
                 "    if x is LOW and x is HIGH then y is A\n"
                 "    if x is LOW or x is HIGH then z is C\n"
                 "  }\n"
                 "  output z [0, 1] {\n"
                 "    term C triangle 0 0.5 1\n"
                 "    aggregation bounded_sum\n"
                 "    defuzzifier bisector resolution 50\n"
                 "  }\n",
                 "  and bounded_difference\n"
                 "  or einstein_sum\n"
                 "  implication hamacher_product\n"
                 "  aggregation unbounded_sum\n"
                 "  defuzzifier lom resolution 300\n"));
  const System& s = OnlySystem(f);
  ASSERT_EQ(s.blocks.size(), 2u);
  EXPECT_EQ(s.blocks[0].name, "");
  EXPECT_EQ(s.blocks[0].conjunction, TNorm::kBoundedDifference);
  EXPECT_EQ(s.blocks[0].disjunction, SNorm::kEinsteinSum);
  EXPECT_EQ(s.blocks[0].implication, TNorm::kHamacherProduct);
  EXPECT_EQ(s.blocks[1].name, "careful");
  EXPECT_EQ(s.blocks[1].conjunction, TNorm::kAlgebraicProduct);
  EXPECT_EQ(s.blocks[1].disjunction, SNorm::kAlgebraicSum);
  EXPECT_EQ(s.blocks[1].implication, TNorm::kAlgebraicProduct);
  ASSERT_EQ(s.outputs.size(), 2u);
  EXPECT_EQ(s.outputs[0].aggregation, SNorm::kUnboundedSum);
  EXPECT_EQ(s.outputs[0].defuzzifier.type, DefuzzifierType::kLargestOfMaximum);
  EXPECT_EQ(s.outputs[0].defuzzifier.resolution, 300);
  EXPECT_EQ(s.outputs[1].aggregation, SNorm::kBoundedSum);
  EXPECT_EQ(s.outputs[1].defuzzifier.type, DefuzzifierType::kBisector);
  EXPECT_EQ(s.outputs[1].defuzzifier.resolution, 50);
}

TEST(RulesParse, EveryNormSpelling) {
  for (int i = 1; i <= static_cast<int>(TNorm::kNilpotentMinimum); ++i) {
    const TNorm norm = static_cast<TNorm>(i);
    const RulesFile f = Parse(Wrap(
        "", std::string("  and ") + ToString(norm) + "\n  implication " + ToString(norm) + "\n"));
    const System& s = OnlySystem(f);
    EXPECT_EQ(s.blocks[0].conjunction, norm) << ToString(norm);
    EXPECT_EQ(s.blocks[0].implication, norm) << ToString(norm);
  }
  for (int i = 1; i <= static_cast<int>(SNorm::kUnboundedSum); ++i) {
    const SNorm norm = static_cast<SNorm>(i);
    const RulesFile f =
        Parse(Wrap("", std::string("  or ") + ToString(norm) + "\n  aggregation " + ToString(norm) +
                           "\n  defuzzifier centroid resolution 10\n"));
    const System& s = OnlySystem(f);
    EXPECT_EQ(s.blocks[0].disjunction, norm) << ToString(norm);
    EXPECT_EQ(s.outputs[0].aggregation, norm) << ToString(norm);
  }
  const RulesFile none = Parse(Wrap("", "  implication none\n  aggregation none\n"));
  EXPECT_EQ(OnlySystem(none).blocks[0].implication, TNorm::kNone);
  EXPECT_EQ(OnlySystem(none).outputs[0].aggregation, SNorm::kNone);
}

struct DefuzzCase {
  std::string spelling;
  DefuzzifierType type;
  int resolution;
  WeightedType weighted;
};

TEST(RulesParse, EveryDefuzzifierSpelling) {
  const std::vector<DefuzzCase> cases = {
      {"centroid", DefuzzifierType::kCentroid, 0, WeightedType::kAutomatic},
      {"centroid exact", DefuzzifierType::kCentroid, 0, WeightedType::kAutomatic},
      {"centroid resolution 100", DefuzzifierType::kCentroid, 100, WeightedType::kAutomatic},
      {"bisector", DefuzzifierType::kBisector, 0, WeightedType::kAutomatic},
      {"bisector exact", DefuzzifierType::kBisector, 0, WeightedType::kAutomatic},
      {"bisector resolution 7", DefuzzifierType::kBisector, 7, WeightedType::kAutomatic},
      {"mom", DefuzzifierType::kMeanOfMaximum, 0, WeightedType::kAutomatic},
      {"mom resolution 20", DefuzzifierType::kMeanOfMaximum, 20, WeightedType::kAutomatic},
      {"som exact", DefuzzifierType::kSmallestOfMaximum, 0, WeightedType::kAutomatic},
      {"lom resolution 1", DefuzzifierType::kLargestOfMaximum, 1, WeightedType::kAutomatic},
      {"max_criterion", DefuzzifierType::kMeanOfMaximum, 0, WeightedType::kAutomatic},
      {"max_criterion resolution 9", DefuzzifierType::kMeanOfMaximum, 9, WeightedType::kAutomatic},
      {"weighted_average", DefuzzifierType::kWeightedAverage, 0, WeightedType::kAutomatic},
      {"weighted_average auto", DefuzzifierType::kWeightedAverage, 0, WeightedType::kAutomatic},
      {"weighted_average tsk", DefuzzifierType::kWeightedAverage, 0, WeightedType::kTakagiSugeno},
      {"weighted_sum tsukamoto", DefuzzifierType::kWeightedSum, 0, WeightedType::kTsukamoto},
      {"weighted_sum", DefuzzifierType::kWeightedSum, 0, WeightedType::kAutomatic},
  };
  for (const DefuzzCase& c : cases) {
    const RulesFile f = Parse(Wrap("", "  defuzzifier " + c.spelling + "\n"));
    const System& s = OnlySystem(f);
    const Defuzzifier& d = s.outputs[0].defuzzifier;
    EXPECT_EQ(d.type, c.type) << c.spelling;
    EXPECT_EQ(d.resolution, c.resolution) << c.spelling;
    EXPECT_EQ(d.weighted, c.weighted) << c.spelling;
  }
}

TEST(RulesParse, DefuzzifierWithoutModeIsExactOnlyForPiecewiseLinearSets) {
  const auto resolution = [](const std::string& output_body, const std::string& head) {
    const RulesFile f = Parse("system s {\n" + head +
                              "  input x [0, 1] {\n    term A triangle 0 0.5 1\n  }\n"
                              "  output y [0, 1] {\n" +
                              output_body + "  }\n  rules {\n    if x is A then y is T\n  }\n}\n");
    EXPECT_TRUE(f.ok()) << FormatAll(f.diagnostics());
    return f.ok() ? f.model().systems[0].outputs[0].defuzzifier.resolution : -1;
  };
  for (const char* pl : {"trapezoid 0 0.2 0.4 1", "triangle 0 0.5 1", "left_shoulder 0.2 0.4",
                         "right_shoulder 0.2 0.4", "rectangle 0.2 0.4", "discrete 0 0 0.5 1 1 0"}) {
    EXPECT_EQ(resolution(std::string("    term T ") + pl + "\n", ""), 0) << pl;
  }
  for (const char* curved : {"gaussian 0.5 0.1", "bell 0.5 0.2 2", "sigmoid 0.5 10"}) {
    EXPECT_EQ(resolution(std::string("    term T ") + curved + "\n", ""), 100) << curved;
  }
  // Aggregations and implications that bend the aggregated set also need sampling.
  EXPECT_EQ(resolution("    term T triangle 0 0.5 1\n", "  aggregation probor\n"), 100);
  EXPECT_EQ(resolution("    term T triangle 0 0.5 1\n", "  implication einstein_product\n"), 100);
  EXPECT_EQ(resolution("    term T triangle 0 0.5 1\n", "  implication prod\n"), 0);
  EXPECT_EQ(resolution("    term T triangle 0 0.5 1\n", "  aggregation bounded_sum\n"), 0);
}

TEST(RulesParse, VariableFlagsAndTermOptions) {
  const RulesFile f = Parse(
      "system s {\n"
      "  input x [0, 10] tune {\n"
      "    clamp\n"
      "    disabled\n"
      "    term LOW left_shoulder 2 8 height 0.5 tune\n"
      "    term HIGH singleton 4\n"
      "  }\n"
      "  output y [0, 1] {\n"
      "    term A triangle 0 0.5 1 tune\n"
      "  }\n"
      "}\n");
  ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
  const System& s = f.model().systems[0];
  EXPECT_TRUE(s.inputs[0].tune);
  EXPECT_TRUE(s.inputs[0].clamp);
  EXPECT_FALSE(s.inputs[0].enabled);
  EXPECT_EQ(s.inputs[0].terms[0].height, 0.5);
  EXPECT_TRUE(s.inputs[0].terms[0].tune);
  EXPECT_EQ(s.inputs[0].terms[1].type, TermType::kConstant);
  EXPECT_FALSE(s.inputs[0].terms[1].tune);
  EXPECT_FALSE(s.outputs[0].tune);
  EXPECT_FALSE(s.outputs[0].clamp);
  EXPECT_TRUE(s.outputs[0].enabled);
  EXPECT_TRUE(s.outputs[0].terms[0].tune);
}

TEST(RulesParse, DefaultForms) {
  const auto output = [](const std::string& line) {
    const RulesFile f = Parse(
        "system s {\n  input x [0, 1] {\n    term A triangle 0 0.5 1\n  }\n"
        "  output y [0, 1] {\n    term B triangle 0 0.5 1\n    " +
        line + "\n  }\n  rules {\n    if x is A then y is B\n  }\n}\n");
    EXPECT_TRUE(f.ok()) << line << "\n" << FormatAll(f.diagnostics());
    return f.ok() ? f.model().systems[0].outputs[0] : Variable{};
  };
  Variable v = output("default 0.25");
  EXPECT_EQ(v.default_value, 0.25);
  EXPECT_FALSE(v.lock_previous);
  v = output("default nan");
  EXPECT_TRUE(std::isnan(v.default_value));
  EXPECT_FALSE(v.lock_previous);
  v = output("default previous");
  EXPECT_TRUE(std::isnan(v.default_value));
  EXPECT_TRUE(v.lock_previous);
  v = output("default previous or 0.5");
  EXPECT_EQ(v.default_value, 0.5);
  EXPECT_TRUE(v.lock_previous);
  v = output("default -inf");
  EXPECT_EQ(v.default_value, -std::numeric_limits<double>::infinity());
}

TEST(RulesParse, EveryTermType) {
  for (int i = 0; i <= static_cast<int>(TermType::kFunction); ++i) {
    const TermType type = static_cast<TermType>(i);
    if (type == TermType::kLinear || type == TermType::kFunction) continue;
    int n = ParameterCount(type);
    if (type == TermType::kDiscrete) n = 4;
    std::string params;
    std::vector<double> expected;
    for (int p = 0; p < n; ++p) {
      params += ' ';
      params += std::to_string(p + 1);
      expected.push_back(p + 1);
    }
    const RulesFile f =
        Parse("system s {\n  input x [0, 10] {\n    term T " + std::string(ToString(type)) +
              params + "\n  }\n  output y [0, 1] {}\n}\n");
    ASSERT_TRUE(f.ok()) << ToString(type) << "\n" << FormatAll(f.diagnostics());
    const Term& t = f.model().systems[0].inputs[0].terms[0];
    EXPECT_EQ(t.type, type) << ToString(type);
    EXPECT_EQ(t.params, expected) << ToString(type);
    EXPECT_EQ(t.param_spans.size(), expected.size()) << ToString(type);
  }
}

TEST(RulesParse, TskTerms) {
  const RulesFile f = Parse(
      "system s {\n"
      "  type tsk\n"
      "  input a [0, 1] {\n    term A triangle 0 0.5 1\n  }\n"
      "  input b [0, 1] {\n    term B triangle 0 0.5 1\n  }\n"
      "  output y [0, 10] {\n"
      "    term C constant 4\n"
      "    term L linear 1 -2 0.5\n"
      "    term F function \"a * b + 1\"\n"
      "  }\n"
      "  rules {\n"
      "    if a is A then y is C\n"
      "    if b is B then y is L\n"
      "    if a is A and b is B then y is F\n"
      "  }\n"
      "}\n");
  const System& s = OnlySystem(f);
  EXPECT_EQ(s.type, SystemType::kTakagiSugeno);
  EXPECT_EQ(s.outputs[0].defuzzifier.type, DefuzzifierType::kWeightedAverage);
  EXPECT_EQ(s.outputs[0].terms[0].type, TermType::kConstant);
  EXPECT_EQ(s.outputs[0].terms[1].type, TermType::kLinear);
  EXPECT_EQ(s.outputs[0].terms[1].params, (std::vector<double>{1, -2, 0.5}));
  EXPECT_EQ(s.outputs[0].terms[2].type, TermType::kFunction);
  EXPECT_EQ(s.outputs[0].terms[2].formula, "a * b + 1");
  const RulesFile t = Parse(
      "system s {\n  type tsukamoto\n  input a [0, 1] {\n    term A triangle 0 0.5 1\n  }\n"
      "  output y [0, 1] {\n    term R ramp 0 1\n  }\n"
      "  rules {\n    if a is A then y is R\n  }\n}\n");
  EXPECT_EQ(OnlySystem(t).type, SystemType::kTsukamoto);
  EXPECT_EQ(OnlySystem(t).outputs[0].defuzzifier.type, DefuzzifierType::kWeightedAverage);
}

// The rule tests share two inputs (a: A1 A2, b: B1 B2) and two outputs (y: Y1 Y2, z: Z1).
std::string RuleSystem(const std::string& rules, const std::string& extra = "") {
  return "system s {\n" + extra +
         "  input a [0, 1] {\n    term A1 left_shoulder 0.2 0.8\n"
         "    term A2 right_shoulder 0.2 0.8\n  }\n"
         "  input b [0, 1] {\n    term B1 left_shoulder 0.2 0.8\n"
         "    term B2 right_shoulder 0.2 0.8\n  }\n"
         "  output y [0, 1] {\n    term Y1 triangle 0 0.25 0.5\n    term Y2 triangle 0.5 0.75 1\n"
         "  }\n"
         "  output z [0, 1] {\n    term Z1 triangle 0 0.5 1\n  }\n"
         "  rules {\n" +
         rules + "  }\n}\n";
}

const Rule& FirstRule(const RulesFile& f) {
  static const Rule empty;
  if (!f.ok() || f.model().systems.empty() || f.model().systems[0].blocks.empty() ||
      f.model().systems[0].blocks[0].rules.empty()) {
    ADD_FAILURE() << FormatAll(f.diagnostics());
    return empty;
  }
  return f.model().systems[0].blocks[0].rules[0];
}

TEST(RulesParse, AndBindsTighterThanOr) {
  const RulesFile f = Parse(RuleSystem("    if a is A1 or a is A2 and b is B1 then y is Y1\n"));
  const Expression& e = FirstRule(f).antecedent;
  ASSERT_EQ(e.kind, Expression::Kind::kOr);
  ASSERT_EQ(e.children.size(), 2u);
  EXPECT_EQ(e.children[0].kind, Expression::Kind::kProposition);
  EXPECT_EQ(e.children[0].term, 0);
  ASSERT_EQ(e.children[1].kind, Expression::Kind::kAnd);
  EXPECT_EQ(e.children[1].children[0].variable, (VariableRef{false, 0}));
  EXPECT_EQ(e.children[1].children[0].term, 1);
  EXPECT_EQ(e.children[1].children[1].variable, (VariableRef{false, 1}));
}

TEST(RulesParse, ChainsJoinLeftToRight) {
  const RulesFile f = Parse(RuleSystem("    if a is A1 and b is B1 and a is A2 then y is Y1\n"));
  const Expression& e = FirstRule(f).antecedent;
  ASSERT_EQ(e.kind, Expression::Kind::kAnd);
  ASSERT_EQ(e.children[0].kind, Expression::Kind::kAnd);
  EXPECT_EQ(e.children[0].children[0].term, 0);
  EXPECT_EQ(e.children[0].children[1].variable.index, 1);
  EXPECT_EQ(e.children[1].kind, Expression::Kind::kProposition);
  EXPECT_EQ(e.children[1].term, 1);
}

TEST(RulesParse, ParenthesesNotAndHedges) {
  const RulesFile f = Parse(RuleSystem(
      "    if not (a is A1 or b is very somewhat B2) and a is not A2 then y is extremely Y1\n"
      "    if a is seldom A1 then y is Y2\n"));
  const Rule& r = FirstRule(f);
  const Expression& e = r.antecedent;
  ASSERT_EQ(e.kind, Expression::Kind::kAnd);
  ASSERT_EQ(e.children[0].kind, Expression::Kind::kNot);
  ASSERT_EQ(e.children[0].children.size(), 1u);
  const Expression& inner = e.children[0].children[0];
  ASSERT_EQ(inner.kind, Expression::Kind::kOr);
  EXPECT_EQ(inner.children[1].hedges, (std::vector<Hedge>{Hedge::kVery, Hedge::kSomewhat}));
  EXPECT_EQ(inner.children[1].term, 1);
  EXPECT_EQ(e.children[1].hedges, (std::vector<Hedge>{Hedge::kNot}));
  EXPECT_EQ(r.consequents[0].hedges, (std::vector<Hedge>{Hedge::kExtremely}));
  EXPECT_EQ(f.model().systems[0].blocks[0].rules[1].antecedent.hedges,
            (std::vector<Hedge>{Hedge::kSeldom}));
}

TEST(RulesParse, AnySeveralConsequentsAndWeight) {
  const RulesFile f =
      Parse(RuleSystem("    if a is any then y is Y1 and z is Z1 with 0.25\n"
                       "    if a is A2 then y is Y2\n"
                       "    if b is B1 then y is Y1\n"
                       "    if b is B2 then y is Y2\n"));
  const Rule& r = FirstRule(f);
  EXPECT_EQ(r.antecedent.kind, Expression::Kind::kProposition);
  EXPECT_EQ(r.antecedent.term, -1);
  EXPECT_EQ(r.antecedent.hedges, (std::vector<Hedge>{Hedge::kAny}));
  ASSERT_EQ(r.consequents.size(), 2u);
  EXPECT_EQ(r.consequents[0].output, 0);
  EXPECT_EQ(r.consequents[1].output, 1);
  EXPECT_EQ(r.consequents[1].term, 0);
  EXPECT_EQ(r.weight, 0.25);
}

TEST(RulesParse, ActivationReadsAnOutputsTerm) {
  const RulesFile f =
      Parse(RuleSystem("    if a is A1 then y is Y1\n"
                       "    if activation(y) is Y1 then z is Z1\n"
                       "    if a is A2 and b is B1 then y is Y2\n"
                       "    if b is B2 then y is Y2\n"));
  ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
  const Expression& e = f.model().systems[0].blocks[0].rules[1].antecedent;
  EXPECT_EQ(e.variable, (VariableRef{true, 0}));
  EXPECT_EQ(e.term, 0);
}

TEST(RulesParse, MultiLineRules) {
  const RulesFile f =
      Parse(RuleSystem("    if a is A1\n"
                       "       and b is B1\n"
                       "       or (b is B2 and\n"
                       "           a is A2)\n"
                       "      then y is Y1\n"
                       "       and z is Z1\n"
                       "      with 0.5\n"
                       "    if a is A2 then y is Y2; if b is B2 then y is Y2\n"));
  ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
  const auto& rules = f.model().systems[0].blocks[0].rules;
  ASSERT_EQ(rules.size(), 3u);
  EXPECT_EQ(rules[0].text,
            "if a is A1 and b is B1 or (b is B2 and a is A2) then y is Y1 and z is Z1 with 0.5");
  EXPECT_EQ(rules[0].antecedent.kind, Expression::Kind::kOr);
  EXPECT_EQ(rules[0].consequents.size(), 2u);
  EXPECT_EQ(rules[2].pos, (SourcePos{25, 30}));
}

TEST(RulesParse, BlockSettingsDoNotContinueARule) {
  // `and prod` after a rule is the block's operator, not a second conclusion.
  const RulesFile f =
      Parse(RuleSystem("    if a is A1 then y is Y1\n"
                       "    and prod\n"
                       "    if a is A2 then y is Y2\n"
                       "    if b is B1 then y is Y1\n"
                       "    if b is B2 then z is Z1\n"));
  ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
  EXPECT_EQ(f.model().systems[0].blocks[0].conjunction, TNorm::kAlgebraicProduct);
  EXPECT_EQ(f.model().systems[0].blocks[0].rules.size(), 4u);
  EXPECT_EQ(f.model().systems[0].blocks[0].rules[0].consequents.size(), 1u);
}

TEST(RulesParse, BlockDescriptionAndDisabled) {
  const RulesFile f =
      Parse(Wrap("  rules off {\n    description \"spare\"\n    disabled\n"
                 "    if x is LOW then y is B\n  }\n"));
  const System& s = OnlySystem(f);
  ASSERT_EQ(s.blocks.size(), 2u);
  EXPECT_EQ(s.blocks[1].description, "spare");
  EXPECT_FALSE(s.blocks[1].enabled);
}

// Howard et al. (2001), Table 2 as a matrix.
const char* kTable2 =
    "system traversability {\n"
    "  input slope [0, 1] {\n"
    "    term FLAT left_shoulder 0.1 0.3\n"
    "    term SLOPED triangle 0.1 0.4 0.7\n"
    "    term STEEP right_shoulder 0.5 0.7\n"
    "  }\n"
    "  input roughness [0, 1] {\n"
    "    term SMOOTH left_shoulder 0.1 0.3\n"
    "    term ROUGH triangle 0.1 0.4 0.7\n"
    "    term ROCKY right_shoulder 0.5 0.7\n"
    "  }\n"
    "  output traversability [0, 10] {\n"
    "    term LOW triangle 0 0 5\n"
    "    term MEDIUM triangle 0 5 10\n"
    "    term HIGH triangle 5 10 10\n"
    "  }\n"
    "  table traversability = slope x roughness {\n"
    "            SMOOTH    ROUGH   ROCKY\n"
    "    FLAT    HIGH      MEDIUM  LOW\n"
    "    SLOPED  MEDIUM@0.5 -      LOW\n"
    "    STEEP   LOW       LOW     LOW\n"
    "  }\n"
    "}\n";

TEST(RulesParse, MatrixTable) {
  const RulesFile f = Parse(kTable2);
  const System& s = OnlySystem(f);
  ASSERT_EQ(s.blocks.size(), 1u);
  const auto& rules = s.blocks[0].rules;
  ASSERT_EQ(rules.size(), 8u);  // nine cells, one '-'
  EXPECT_EQ(rules[0].text, "if slope is FLAT and roughness is SMOOTH then traversability is HIGH");
  EXPECT_EQ(rules[3].text,
            "if slope is SLOPED and roughness is SMOOTH then traversability is MEDIUM with 0.5");
  EXPECT_EQ(rules[3].weight, 0.5);
  EXPECT_EQ(rules[4].text, "if slope is SLOPED and roughness is ROCKY then traversability is LOW");
  const Expression& e = rules[4].antecedent;
  ASSERT_EQ(e.kind, Expression::Kind::kAnd);
  EXPECT_EQ(e.children[0].variable, (VariableRef{false, 0}));
  EXPECT_EQ(e.children[0].term, 1);
  EXPECT_EQ(e.children[1].variable, (VariableRef{false, 1}));
  EXPECT_EQ(e.children[1].term, 2);
  EXPECT_EQ(rules[4].consequents[0].term, 0);
  EXPECT_EQ(rules[4].pos, (SourcePos{20, 31}));
}

TEST(RulesParse, ListTable) {
  const RulesFile f =
      Parse(RuleSystem("    table {\n"
                       "      a   b   -> y      z\n"
                       "      A1  B1  -> Y1     Z1@0.5\n"
                       "      A2  -   -> Y2     -\n"
                       "      -   B2  -> -      Z1\n"
                       "      -   -   -> Y1     -\n"
                       "    }\n",
                       "  allow contradiction\n"));
  const System& s = OnlySystem(f);
  const auto& rules = s.blocks[0].rules;
  ASSERT_EQ(rules.size(), 5u);
  EXPECT_EQ(rules[0].text, "if a is A1 and b is B1 then y is Y1");
  EXPECT_EQ(rules[1].text, "if a is A1 and b is B1 then z is Z1 with 0.5");
  EXPECT_EQ(rules[2].text, "if a is A2 then y is Y2");
  EXPECT_EQ(rules[2].antecedent.kind, Expression::Kind::kProposition);
  EXPECT_EQ(rules[3].text, "if b is B2 then z is Z1");
  EXPECT_EQ(rules[4].text, "if a is any then y is Y1");
  EXPECT_EQ(rules[4].antecedent.term, -1);
}

TEST(RulesParse, ChainingByName) {
  const RulesFile f = Parse(
      "system roughness {\n"
      "  input rocks [0, 100] {\n    term FEW left_shoulder 10 50\n"
      "    term MANY right_shoulder 10 50\n  }\n"
      "  output roughness [0, 1] {\n    term SMOOTH triangle 0 0 1\n"
      "    term ROCKY triangle 0 1 1\n  }\n"
      "  rules {\n    if rocks is FEW then roughness is SMOOTH\n"
      "    if rocks is MANY then roughness is ROCKY\n  }\n"
      "}\n"
      "system traversability {\n"
      "  input roughness {\n    term SMOOTH left_shoulder 0.2 0.6\n"
      "    term ROCKY right_shoulder 0.2 0.6\n  }\n"
      "  input rocks [0, 50] {\n    term ANY rectangle 0 50\n  }\n"
      "  output t [0, 10] {\n    term LOW triangle 0 0 10\n    term HIGH triangle 0 10 10\n  }\n"
      "  rules {\n    if roughness is SMOOTH and rocks is ANY then t is HIGH\n"
      "    if roughness is ROCKY then t is LOW\n  }\n"
      "}\n");
  ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
  ASSERT_EQ(f.model().systems.size(), 2u);
  const Variable& chained = f.model().systems[1].inputs[0];
  EXPECT_EQ(chained.name, "roughness");
  EXPECT_EQ(chained.min, 0.0);
  EXPECT_EQ(chained.max, 1.0);
  EXPECT_FALSE(chained.min_span.valid());
  EXPECT_EQ(f.model().systems[1].inputs[1].max, 50.0);
}

TEST(RulesParse, SemicolonsAndBracesOnTheirOwnLine) {
  const RulesFile f = Parse(
      "system s\n{\n  input x [0, 1]\n  {\n    term A triangle 0 0.5 1; term B triangle 0.5 1 1\n"
      "  }\n  output y [0, 1] { term C triangle 0 0.5 1 }\n"
      "  rules { if x is A then y is C; if x is B then y is C }\n}\n");
  const System& s = OnlySystem(f);
  EXPECT_EQ(s.inputs[0].terms.size(), 2u);
  EXPECT_EQ(s.outputs[0].terms.size(), 1u);
  EXPECT_EQ(s.blocks[0].rules.size(), 2u);
}

TEST(RulesParse, SeveralSystemsKeepTheirOrder) {
  const RulesFile f = Parse(Wrap("") +
                            "system t {\n"
                            "  input x [0, 10] {\n    term ALL rectangle 0 10\n  }\n"
                            "  output w [0, 1] {\n    term A triangle 0 0.5 1\n  }\n"
                            "  rules {\n    if x is ALL then w is A\n  }\n"
                            "}\n");
  ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
  ASSERT_EQ(f.model().systems.size(), 2u);
  EXPECT_EQ(f.model().systems[0].name, "s");
  EXPECT_EQ(f.model().systems[1].name, "t");
  EXPECT_EQ(f.model().systems[1].outputs[0].name, "w");
}

TEST(RulesParse, ReadRulesFileReadsTheExample) {
  const RulesFile f = ReadRulesFile(TERRAFIS_SOURCE_DIR "/rules/example.rules");
  ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
  EXPECT_EQ(f.name(), TERRAFIS_SOURCE_DIR "/rules/example.rules");
  EXPECT_EQ(f.model().systems[0].name, "tipper");
}

}  // namespace
}  // namespace terrafis::fis
