// The canonical form (`terrafis fmt`), number rewriting in place (the tuner's output), the
// model-to-.rules exporter, and the shipped rule files.
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "rules_test_util.h"

namespace terrafis::fis {
namespace {

using testing::Headers;
using testing::ModelDifference;
using testing::Parse;

const char* kMessy =
    "# leading comment\n"
    "system   s{   # after brace\n"
    "  type    mamdani ;and min\n"
    "  input x [ 0 , 10.0 ] tune {\n"
    "     term LOW    left_shoulder 2.50 8   # low\n"
    "     term VERYHIGH right_shoulder 2.5 8e0 tune\n"
    "  }\n"
    "\n"
    "\n"
    "  # before output\n"
    "  output y [0,1] {\n"
    "    term A triangle 0 .25 0.5\n"
    "    term B triangle 0.5 0.75 1\n"
    "    default previous or 0.5\n"
    "  }\n"
    "  rules {\n"
    "    if x is LOW\n"
    "       and not (x is VERYHIGH)   # inner\n"
    "      then y is A with 0.50\n"
    "    if x is VERYHIGH then y is B\n"
    "  }\n"
    "  table {\n"
    "    x -> y\n"
    "    LOW -> A@0.5\n"
    "    VERYHIGH -> -   # none\n"
    "  }\n"
    "  # closing comment in system\n"
    "}\n"
    "# end\n";

const char* kMessyCanonical =
    "# leading comment\n"
    "system s {  # after brace\n"
    "  type mamdani\n"
    "  and min\n"
    "  input x [0, 10] tune {\n"
    "    term LOW      left_shoulder  2.5 8  # low\n"
    "    term VERYHIGH right_shoulder 2.5 8 tune\n"
    "  }\n"
    "\n"
    "  # before output\n"
    "  output y [0, 1] {\n"
    "    term A triangle 0 0.25 0.5\n"
    "    term B triangle 0.5 0.75 1\n"
    "    default previous or 0.5\n"
    "  }\n"
    "  rules {\n"
    "    # inner\n"
    "    if x is LOW and not (x is VERYHIGH) then y is A with 0.5\n"
    "    if x is VERYHIGH then y is B\n"
    "  }\n"
    "  table {\n"
    "    x         ->  y\n"
    "    LOW       ->  A@0.5\n"
    "    VERYHIGH  ->  -  # none\n"
    "  }\n"
    "  # closing comment in system\n"
    "}\n"
    "# end\n";

TEST(RulesFormat, CanonicalForm) {
  const RulesFile f = Parse(kMessy);
  ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
  EXPECT_EQ(f.Format(), kMessyCanonical);
}

TEST(RulesFormat, IdempotentAndEvaluatesAlike) {
  const RulesFile f = Parse(kMessy);
  const std::string once = f.Format();
  const RulesFile g = Parse(once);
  ASSERT_TRUE(g.ok()) << FormatAll(g.diagnostics());
  EXPECT_EQ(g.Format(), once);
  EXPECT_EQ(ModelDifference(f.model(), g.model()), "");
}

TEST(RulesFormat, KeepsEveryComment) {
  const std::string formatted = Parse(kMessy).Format();
  std::size_t at = 0;
  for (const char* comment : {"# leading comment", "# after brace", "# low", "# before output",
                              "# inner", "# none", "# closing comment in system", "# end"}) {
    const std::size_t p = formatted.find(comment, at);
    ASSERT_NE(p, std::string::npos) << comment;
    at = p;
  }
}

TEST(RulesFormat, TablesAndMatricesAlign) {
  const char* text =
      "system s {\n"
      "  input a [0, 1] { term LO left_shoulder 0.4 0.6; term HI right_shoulder 0.4 0.6 }\n"
      "  input b [0, 1] { term LO left_shoulder 0.4 0.6; term HIGHER right_shoulder 0.4 0.6 }\n"
      "  output y [0, 1] { term A triangle 0 0.5 1; term BB triangle 0 0.5 1 }\n"
      "  table y = a x b {\n"
      "  # columns\n"
      "  LO HIGHER\n"
      "  LO A BB@0.25 # first row\n"
      "\n"
      "  HI - A\n"
      "  }\n"
      "}\n";
  const RulesFile f = Parse(text);
  ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
  EXPECT_EQ(f.Format(),
            "system s {\n"
            "  input a [0, 1] {\n"
            "    term LO left_shoulder  0.4 0.6\n"
            "    term HI right_shoulder 0.4 0.6\n"
            "  }\n"
            "  input b [0, 1] {\n"
            "    term LO     left_shoulder  0.4 0.6\n"
            "    term HIGHER right_shoulder 0.4 0.6\n"
            "  }\n"
            "  output y [0, 1] {\n"
            "    term A  triangle 0 0.5 1\n"
            "    term BB triangle 0 0.5 1\n"
            "  }\n"
            "  table y = a x b {\n"
            "    # columns\n"
            "        LO  HIGHER\n"
            "    LO  A   BB@0.25  # first row\n"
            "\n"
            "    HI  -   A\n"
            "  }\n"
            "}\n");
  EXPECT_EQ(Parse(f.Format()).Format(), f.Format());
  EXPECT_EQ(ModelDifference(f.model(), Parse(f.Format()).model()), "");
}

TEST(RulesFormat, RulesKeepTheirStructure) {
  const char* text =
      "system s {\n"
      "  input a [0, 1] { term LO left_shoulder 0.4 0.6; term HI right_shoulder 0.4 0.6 }\n"
      "  output y [0, 1] { term A triangle 0 0.5 1 }\n"
      "  output z [0, 1] { term C triangle 0 0.5 1 }\n"
      "  rules {\n"
      "    if ((a is LO)) or not not a is very   HI and (a is LO or a is any) then y is A\n"
      "    if a is HI then y is somewhat A and z is C\n"
      "    if activation(y) is A then z is C with 1e-1\n"
      "  }\n"
      "}\n";
  const RulesFile f = Parse(text);
  ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
  const std::string once = f.Format();
  EXPECT_NE(once.find("    if (a is LO) or not not a is very HI and (a is LO or a is any) then "
                      "y is A\n"
                      "    if a is HI then y is somewhat A and z is C\n"
                      "    if activation(y) is A then z is C with 0.1\n"),
            std::string::npos)
      << once;
  const RulesFile g = Parse(once);
  EXPECT_EQ(g.Format(), once);
  EXPECT_EQ(ModelDifference(f.model(), g.model()), "");
}

TEST(RulesFormat, FileWithErrorsIsLeftAlone) {
  const std::string text = "system s {\n  input x [0, 1] {\n    term A triangel 0 1 2\n";
  const RulesFile f = Parse(text);
  EXPECT_FALSE(f.ok());
  EXPECT_EQ(f.Format(), text);
  EXPECT_EQ(f.RewriteNumbers(f.model()), text);
}

TEST(RulesFormat, RewriteNumbersChangesOnlyTheNumbers) {
  const RulesFile f = Parse(kMessy);
  ASSERT_TRUE(f.ok());
  // Nothing changed: the text comes back byte for byte, odd spellings included.
  EXPECT_EQ(f.RewriteNumbers(f.model()), kMessy);
  Model tuned = f.model();
  tuned.systems[0].inputs[0].max = 12;
  tuned.systems[0].inputs[0].terms[0].params[0] = 2.75;
  tuned.systems[0].inputs[0].terms[1].params[1] = 7.125;
  tuned.systems[0].outputs[0].terms[0].params[1] = 0.3;
  std::string expected = kMessy;
  const auto replace = [&](const std::string& from, const std::string& to) {
    const std::size_t p = expected.find(from);
    ASSERT_NE(p, std::string::npos) << from;
    expected.replace(p, from.size(), to);
  };
  replace("10.0 ]", "12 ]");
  replace("2.50 8", "2.75 8");
  replace("2.5 8e0", "2.5 7.125");
  replace(" .25 ", " 0.3 ");
  const std::string rewritten = f.RewriteNumbers(tuned);
  EXPECT_EQ(rewritten, expected);
  const RulesFile g = Parse(rewritten);
  ASSERT_TRUE(g.ok()) << FormatAll(g.diagnostics());
  EXPECT_EQ(ModelDifference(g.model(), tuned), "");
}

TEST(RulesFormat, RewriteNumbersWithNegativeAndLongerNumbers) {
  const std::string text =
      "system s {\n  input x [-1, 1] { term A triangle -1 0 1 }  # keep\n"
      "  output y [0, 1] { term B triangle 0 0.5 1 }\n"
      "  rules { if x is A then y is B }\n}\n";
  const RulesFile f = Parse(text);
  ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
  Model tuned = f.model();
  tuned.systems[0].inputs[0].min = -2.5;
  tuned.systems[0].inputs[0].terms[0].params = {-0.123456789, 1.0 / 3.0, 1};
  EXPECT_EQ(f.RewriteNumbers(tuned),
            "system s {\n  input x [-2.5, 1] { term A triangle -0.123456789 0.3333333333333333 1 }"
            "  # keep\n"
            "  output y [0, 1] { term B triangle 0 0.5 1 }\n"
            "  rules { if x is A then y is B }\n}\n");
}

TEST(RulesFormat, FormatNumberIsShortestRoundTrip) {
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(2), "2");
  EXPECT_EQ(FormatNumber(-0.0), "-0");
  EXPECT_EQ(FormatNumber(1e21), "1e+21");
  EXPECT_EQ(FormatNumber(1e-7), "1e-07");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(FormatNumber(-std::numeric_limits<double>::infinity()), "-inf");
  for (double v : {1.0 / 3.0, 0.1 + 0.2, 123456.789e-300, 5e-324, 1.7976931348623157e308}) {
    const std::string text = FormatNumber(v);
    double back = 0;
    std::from_chars(text.data(), text.data() + text.size(), back);
    EXPECT_EQ(back, v) << text;
  }
  // Every such spelling reads back through the language too.
  const RulesFile f =
      Parse("system s {\n  input x [1e-07, 1e+21] {}\n  output y [-0, 5e-324] {}\n}\n");
  ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
  EXPECT_EQ(f.model().systems[0].inputs[0].max, 1e21);
  EXPECT_EQ(f.model().systems[0].outputs[0].max, 5e-324);
}

TEST(RulesFormat, WriteRulesRoundTrips) {
  const char* text =
      "system a {\n"
      "  description \"first \\\"stage\\\"\"\n"
      "  input r [0, 1] tune { description \"rocks\"; clamp; term T triangle 0 0.5 1 height 0.5 "
      "tune;"
      " term U gaussian 0.5 0.2 }\n"
      "  output y [0, 1] { term T triangle 0 0.5 1; default previous or 0.25; aggregation probor;"
      " defuzzifier bisector resolution 300 }\n"
      "  rules first { and prod; or probor; implication prod\n"
      "    if (r is T or r is U) and not r is extremely T then y is very T with 0.5\n"
      "    if r is T or (r is U or r is seldom T) then y is T\n"
      "    if r is T and (r is U and r is any) then y is T\n"
      "  }\n"
      "  rules second { disabled; description \"off\"; if r is U then y is T }\n"
      "}\n"
      "system b {\n"
      "  type tsk\n"
      "  input y { term T triangle 0 0.5 1 }\n"
      "  input q [0, 2] { disabled; term Q rectangle 0 2 }\n"
      "  output z [0, 10] { term C constant 3; term L linear 1 2 3; term F function \"y + q\";"
      " default 1; defuzzifier weighted_sum tsk }\n"
      "  output w [0, 10] { term W discrete 0 0 5 1 10 0; defuzzifier weighted_average tsukamoto "
      "}\n"
      "  rules { if y is T then z is C and w is W; if q is Q then z is L; if activation(z) is C "
      "then z is F }\n"
      "}\n";
  const RulesFile f = Parse(text);
  ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
  const std::string written = WriteRules(f.model());
  const RulesFile g = Parse(written);
  ASSERT_TRUE(g.ok()) << FormatAll(g.diagnostics()) << written;
  EXPECT_EQ(ModelDifference(f.model(), g.model()), "") << written;
  EXPECT_EQ(g.Format(), written);  // the exporter writes canonical text
  EXPECT_NE(written.find("    if (r is T or r is U) and not r is extremely T then y is very T "
                         "with 0.5\n"
                         "    if r is T or (r is U or r is seldom T) then y is T\n"
                         "    if r is T and (r is U and r is any) then y is T\n"),
            std::string::npos)
      << written;
}

TEST(RulesFormat, WriteRulesOfAModelBuiltInCode) {
  Model m;
  System s;
  s.name = "built";
  Variable in;
  in.name = "x";
  in.min = -1;
  in.max = 1;
  Term t;
  t.name = "Z";
  t.type = TermType::kTriangle;
  t.params = {-1, 0, 1};
  in.terms.push_back(t);
  s.inputs.push_back(in);
  Variable out = in;
  out.name = "y";
  out.defuzzifier.resolution = 50;
  s.outputs.push_back(out);
  RuleBlock block;
  Rule rule;
  rule.antecedent.variable = VariableRef{false, 0};
  rule.antecedent.term = 0;
  rule.consequents.push_back(Consequent{0, 0, {}, {}});
  block.rules.push_back(rule);
  s.blocks.push_back(block);
  m.systems.push_back(s);
  EXPECT_EQ(WriteRules(m),
            "system built {\n"
            "  type mamdani\n"
            "\n"
            "  input x [-1, 1] {\n"
            "    term Z triangle -1 0 1\n"
            "  }\n"
            "\n"
            "  output y [-1, 1] {\n"
            "    term Z triangle -1 0 1\n"
            "    aggregation max\n"
            "    defuzzifier centroid resolution 50\n"
            "  }\n"
            "\n"
            "  rules {\n"
            "    and min\n"
            "    or max\n"
            "    implication min\n"
            "    if x is Z then y is Z\n"
            "  }\n"
            "}\n");
}

// Every shipped rule file is canonical-form stable and checks without errors or warnings.
TEST(RulesFormat, ShippedRuleFiles) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(TERRAFIS_SOURCE_DIR "/rules")) {
    if (entry.path().extension() == ".rules") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 1u);
  for (const auto& path : files) {
    const RulesFile f = ReadRulesFile(path.string());
    EXPECT_TRUE(f.ok()) << FormatAll(f.diagnostics());
    EXPECT_EQ(Headers(f), "") << path;
    const std::string once = f.Format();
    const RulesFile g = ParseRules(once, path.string());
    EXPECT_EQ(g.Format(), once) << path;
    EXPECT_EQ(ModelDifference(f.model(), g.model()), "") << path;
    EXPECT_EQ(f.RewriteNumbers(f.model()), f.text()) << path;
  }
}

}  // namespace
}  // namespace terrafis::fis
