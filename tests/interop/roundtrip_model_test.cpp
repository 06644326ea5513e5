// Model-level round trips of the .fis and .fcl formats (write → read gives the same model), the
// writers' refusals of what a format cannot hold, and the readers' diagnostics on bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "terrafis/fis/fcl.h"
#include "terrafis/fis/fll_writer.h"
#include "terrafis/fis/formats.h"
#include "terrafis/fis/matlab_fis.h"

namespace terrafis::fis {
namespace {

const char* kExamples = "/usr/share/doc/fuzzylite/examples";

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// Every example file of an extension, outside fuzzylite's `original` folder (older files
// without twins).
std::vector<std::filesystem::path> Examples(const std::string& extension) {
  std::vector<std::filesystem::path> out;
  if (!std::filesystem::exists(kExamples)) return out;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(kExamples)) {
    if (entry.path().extension() == extension &&
        entry.path().string().find("/original/") == std::string::npos) {
      out.push_back(entry.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool SameNumber(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

// The semantic content of two models, field by field; positions, spans and rule text aside.
void ExpectSameExpression(const Expression& a, const Expression& b, const std::string& where) {
  ASSERT_EQ(a.kind, b.kind) << where;
  EXPECT_EQ(a.variable, b.variable) << where;
  EXPECT_EQ(a.hedges, b.hedges) << where;
  EXPECT_EQ(a.term, b.term) << where;
  ASSERT_EQ(a.children.size(), b.children.size()) << where;
  for (std::size_t i = 0; i < a.children.size(); ++i) {
    ExpectSameExpression(a.children[i], b.children[i], where);
  }
}

void ExpectSameVariable(const Variable& a, const Variable& b, const std::string& where) {
  EXPECT_EQ(a.name, b.name) << where;
  EXPECT_TRUE(SameNumber(a.min, b.min)) << where;
  EXPECT_TRUE(SameNumber(a.max, b.max)) << where;
  EXPECT_EQ(a.enabled, b.enabled) << where;
  EXPECT_EQ(a.clamp, b.clamp) << where;
  ASSERT_EQ(a.terms.size(), b.terms.size()) << where;
  for (std::size_t t = 0; t < a.terms.size(); ++t) {
    const std::string at = where + " term " + a.terms[t].name;
    EXPECT_EQ(a.terms[t].name, b.terms[t].name) << at;
    EXPECT_EQ(a.terms[t].type, b.terms[t].type) << at;
    EXPECT_EQ(a.terms[t].params, b.terms[t].params) << at;
    EXPECT_EQ(a.terms[t].height, b.terms[t].height) << at;
    EXPECT_EQ(a.terms[t].formula, b.terms[t].formula) << at;
  }
  EXPECT_EQ(a.aggregation, b.aggregation) << where;
  EXPECT_EQ(a.defuzzifier.type, b.defuzzifier.type) << where;
  EXPECT_EQ(a.defuzzifier.resolution, b.defuzzifier.resolution) << where;
  EXPECT_EQ(a.defuzzifier.weighted, b.defuzzifier.weighted) << where;
  EXPECT_TRUE(SameNumber(a.default_value, b.default_value)) << where;
  EXPECT_EQ(a.lock_previous, b.lock_previous) << where;
}

void ExpectSameModel(const Model& a, const Model& b) {
  ASSERT_EQ(a.systems.size(), b.systems.size());
  for (std::size_t s = 0; s < a.systems.size(); ++s) {
    const System& x = a.systems[s];
    const System& y = b.systems[s];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.type, y.type) << x.name;
    ASSERT_EQ(x.inputs.size(), y.inputs.size()) << x.name;
    ASSERT_EQ(x.outputs.size(), y.outputs.size()) << x.name;
    for (std::size_t i = 0; i < x.inputs.size(); ++i) {
      ExpectSameVariable(x.inputs[i], y.inputs[i], x.name + " input " + x.inputs[i].name);
    }
    for (std::size_t i = 0; i < x.outputs.size(); ++i) {
      ExpectSameVariable(x.outputs[i], y.outputs[i], x.name + " output " + x.outputs[i].name);
    }
    ASSERT_EQ(x.blocks.size(), y.blocks.size()) << x.name;
    for (std::size_t k = 0; k < x.blocks.size(); ++k) {
      const RuleBlock& p = x.blocks[k];
      const RuleBlock& q = y.blocks[k];
      EXPECT_EQ(p.name, q.name);
      EXPECT_EQ(p.enabled, q.enabled);
      EXPECT_EQ(p.conjunction, q.conjunction) << x.name;
      EXPECT_EQ(p.disjunction, q.disjunction) << x.name;
      EXPECT_EQ(p.implication, q.implication) << x.name;
      ASSERT_EQ(p.rules.size(), q.rules.size()) << x.name;
      for (std::size_t r = 0; r < p.rules.size(); ++r) {
        const std::string where = x.name + " rule " + p.rules[r].text;
        ExpectSameExpression(p.rules[r].antecedent, q.rules[r].antecedent, where);
        ASSERT_EQ(p.rules[r].consequents.size(), q.rules[r].consequents.size()) << where;
        for (std::size_t c = 0; c < p.rules[r].consequents.size(); ++c) {
          EXPECT_EQ(p.rules[r].consequents[c].output, q.rules[r].consequents[c].output) << where;
          EXPECT_EQ(p.rules[r].consequents[c].term, q.rules[r].consequents[c].term) << where;
          EXPECT_EQ(p.rules[r].consequents[c].hedges, q.rules[r].consequents[c].hedges) << where;
        }
        EXPECT_EQ(p.rules[r].weight, q.rules[r].weight) << where;
      }
    }
  }
}

std::string Errors(const ImportResult& result) { return FormatAll(result.diagnostics); }

TEST(FisRoundTrip, EveryExampleReadsWritesAndReadsBackTheSameModel) {
  const auto files = Examples(".fis");
  ASSERT_EQ(files.size(), 18u) << "fuzzylite's examples are missing (package fuzzylite)";
  for (const auto& path : files) {
    SCOPED_TRACE(path.string());
    const ImportResult first = ReadFis(ReadText(path), path.string());
    ASSERT_TRUE(first.ok) << Errors(first);
    const WriteResult written = WriteFis(first.model);
    ASSERT_TRUE(written.ok) << written.error;
    const ImportResult second = ReadFis(written.text, "written.fis");
    ASSERT_TRUE(second.ok) << Errors(second) << written.text;
    ExpectSameModel(first.model, second.model);
  }
}

TEST(FclRoundTrip, EveryExampleReadsWritesAndReadsBackTheSameModel) {
  const auto files = Examples(".fcl");
  ASSERT_EQ(files.size(), 18u) << "fuzzylite's examples are missing (package fuzzylite)";
  for (const auto& path : files) {
    SCOPED_TRACE(path.string());
    const ImportResult first = ReadFcl(ReadText(path), path.string());
    ASSERT_TRUE(first.ok) << Errors(first);
    const WriteResult written = WriteFcl(first.model);
    ASSERT_TRUE(written.ok) << written.error;
    const ImportResult second = ReadFcl(written.text, "written.fcl");
    ASSERT_TRUE(second.ok) << Errors(second) << written.text;
    ExpectSameModel(first.model, second.model);
  }
}

// Hand-checked readings of fuzzylite's AllTerms twins: parameter orders differ in .fis.
TEST(FisReader, ReordersMatlabParametersAsFuzzyliteDoes) {
  const ImportResult fis =
      ReadFis(ReadText(std::string(kExamples) + "/mamdani/AllTerms.fis"), "AllTerms.fis");
  ASSERT_TRUE(fis.ok) << Errors(fis);
  const Variable& in = fis.model.systems[0].inputs[0];
  auto params = [&](const char* name) { return in.terms[in.FindTerm(name)].params; };
  // MF1='A':'sigmf',[-20.000 0.500] → Sigmoid 0.5 -20 (inflection, slope)
  EXPECT_EQ(params("A"), (std::vector<double>{0.5, -20}));
  EXPECT_EQ(in.terms[in.FindTerm("A")].type, TermType::kSigmoid);
  // MF9='I':'gaussmf',[0.200 3.000] → Gaussian 3 0.2 (mean, sigma)
  EXPECT_EQ(params("I"), (std::vector<double>{3, 0.2}));
  // MF11='K':'gauss2mf',[0.100 3.500 0.300 3.300] → GaussianProduct 3.5 0.1 3.3 0.3
  EXPECT_EQ(params("K"), (std::vector<double>{3.5, 0.1, 3.3, 0.3}));
  // MF13='M':'gbellmf',[0.250 3.000 4.000] → Bell 4 0.25 3 (center, width, slope)
  EXPECT_EQ(params("M"), (std::vector<double>{4, 0.25, 3}));
  // MF16='P':'dsigmf',[10.000 4.750 30.000 5.250] → SigmoidDifference 4.75 10 30 5.25
  EXPECT_EQ(params("P"), (std::vector<double>{4.75, 10, 30, 5.25}));
  EXPECT_EQ(in.terms[in.FindTerm("H")].type, TermType::kDiscrete);
  EXPECT_EQ(params("H"), (std::vector<double>{2, 0, 2.25, 1, 2.5, 0.5, 2.75, 1, 3, 0}));
  const Variable& out = fis.model.systems[0].outputs[0];
  EXPECT_EQ(out.defuzzifier.type, DefuzzifierType::kCentroid);
  EXPECT_EQ(out.defuzzifier.resolution, 100);  // fuzzylite's default: .fis has no sample count

  // The FCL twin names the same terms in fuzzylite's order; both readers agree term by term.
  const ImportResult fcl =
      ReadFcl(ReadText(std::string(kExamples) + "/mamdani/AllTerms.fcl"), "AllTerms.fcl");
  ASSERT_TRUE(fcl.ok) << Errors(fcl);
  ExpectSameModel(fis.model, fcl.model);
}

TEST(FisReader, DecodesHedgesNegationAndWeights) {
  const char* text =
      "[System]\nName='h'\nAndMethod='prod'\nOrMethod='max'\nImpMethod='min'\nAggMethod='max'\n"
      "DefuzzMethod='centroid'\n"
      "[Input1]\nName='x'\nRange=[0 1]\nMF1='lo':'trimf',[0 0 1]\nMF2='hi':'trimf',[0 1 1]\n"
      "[Input2]\nName='y'\nRange=[0 1]\nMF1='lo':'trimf',[0 0 1]\n"
      "[Output1]\nName='z'\nRange=[0 1]\nMF1='a':'trimf',[0 0.5 1]\nDefault=0.25\n"
      "LockPrevious=1\n"
      "[Rules]\n-2.2 0.99, 1 (0.5) : 2\n1.4 1.05, -1.3 (1) : 1\n";
  const ImportResult r = ReadFis(text, "h.fis");
  ASSERT_TRUE(r.ok) << Errors(r);
  const RuleBlock& block = r.model.systems[0].blocks[0];
  EXPECT_EQ(block.conjunction, TNorm::kAlgebraicProduct);
  ASSERT_EQ(block.rules.size(), 2u);
  const Rule& first = block.rules[0];
  EXPECT_EQ(first.text, "if x is not very hi or y is any then z is a with 0.5");
  EXPECT_EQ(first.weight, 0.5);
  EXPECT_EQ(first.antecedent.kind, Expression::Kind::kOr);
  EXPECT_EQ(block.rules[1].text,
            "if x is very very lo and y is somewhat lo then z is not extremely a");
  const Variable& z = r.model.systems[0].outputs[0];
  EXPECT_EQ(z.default_value, 0.25);
  EXPECT_TRUE(z.lock_previous);
}

TEST(FisReader, ReportsBadInputWithPositions) {
  const char* text =
      "[System]\nName='b'\nAndMethod='mni'\nDefuzzMethod='centroid'\n"
      "[Input1]\nName='x'\nRange=[0 1]\nMF1='lo':'trimff',[0 0 1]\n"
      "[Output1]\nName='z'\nRange=[1 0]\n"
      "[Rules]\n1, 1 (1) : 1\n";
  const ImportResult r = ReadFis(text, "b.fis");
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(FormatAll(r.diagnostics),
            "b.fis:8:10: error: unknown membership function 'trimff'; did you mean 'trimf'?\n"
            " 8 | MF1='lo':'trimff',[0 0 1]\n"
            "   |          ^\n"
            "b.fis:11:7: error: the range's minimum 1 is above its maximum 0\n"
            " 11 | Range=[1 0]\n"
            "    |       ^\n"
            "b.fis:3:11: error: unknown AndMethod 'mni'; did you mean 'min'?\n"
            " 3 | AndMethod='mni'\n"
            "   |           ^\n");
}

TEST(FisReader, RuleCodesOutOfRangeAreErrorsNotCrashes) {
  const char* text =
      "[System]\nName='b'\nAndMethod='min'\nDefuzzMethod='centroid'\nImpMethod='min'\n"
      "AggMethod='max'\n[Input1]\nName='x'\nRange=[0 1]\nMF1='lo':'trimf',[0 0 1]\n"
      "[Output1]\nName='z'\nRange=[0 1]\nMF1='a':'trimf',[0 0 1]\n"
      "[Rules]\n7, 1 (1) : 1\n1 1, 1 (1) : 1\n1, 1 (x) : 1\n1, 1 (1) : 3\n";
  const ImportResult r = ReadFis(text, "b.fis");
  EXPECT_FALSE(r.ok);
  std::string headers;
  for (const Diagnostic& d : r.diagnostics) headers += d.Header() + "\n";
  EXPECT_EQ(headers,
            "b.fis:16:1: error: the code 7 refers to no term of 'x', which has 1\n"
            "b.fis:17:1: error: expected 1 input codes, found 2\n"
            "b.fis:18:7: error: expected a rule weight, found 'x'\n"
            "b.fis:19:11: error: expected the connector 1 (and) or 2 (or), found '3'\n");
}

TEST(FclReader, ReadsTheStandardsSpellings) {
  // IEC 61131-7 style: mixed-case keywords, (* *) comments, points, singletons, ACCU in the
  // rule block, NOT before a condition, ',' between conclusions, no RANGE for the input.
  const char* text =
      "FUNCTION_BLOCK tank (* a tank *)\n"
      "VAR_INPUT level : REAL; END_VAR\n"
      "VAR_OUTPUT valve : REAL; pump : REAL; END_VAR\n"
      "FUZZIFY level\n"
      "  TERM low := (0, 1) (5, 0);\n"
      "  TERM high := (5, 0) (10, 1);\n"
      "END_FUZZIFY\n"
      "DEFUZZIFY valve\n"
      "  RANGE := (0 .. 1);\n"
      "  TERM closed := 0; TERM open := 1;\n"
      "  METHOD : CoGS;\n"
      "  DEFAULT := 0 | NC;\n"
      "END_DEFUZZIFY\n"
      "DEFUZZIFY pump\n"
      "  RANGE := (0 .. 1);\n"
      "  TERM off := Triangle 0 0 0.5; TERM on := Triangle 0.5 1 1 0.8;\n"
      "  METHOD : COG;\n"
      "END_DEFUZZIFY\n"
      "RULEBLOCK first\n"
      "  AND : MIN; ACT : MIN; ACCU : MAX;\n"
      "  RULE 1 : IF NOT (level IS low) THEN valve IS open, pump IS on WITH 0.5;\n"
      "  RULE 2 : IF level IS low AND\n"
      "           level IS NOT high THEN valve IS closed;\n"
      "END_RULEBLOCK\n"
      "END_FUNCTION_BLOCK\n";
  const ImportResult r = ReadFcl(text, "tank.fcl");
  ASSERT_TRUE(r.ok) << Errors(r);
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].Header(),
            "tank.fcl:2:11: warning: 'level' has no RANGE; using (0 .. 10), the extent of its "
            "terms");
  const System& s = r.model.systems[0];
  EXPECT_EQ(s.name, "tank");
  EXPECT_EQ(s.outputs[0].defuzzifier.type, DefuzzifierType::kWeightedAverage);
  EXPECT_EQ(s.outputs[0].terms[1].type, TermType::kConstant);
  EXPECT_TRUE(s.outputs[0].lock_previous);
  EXPECT_EQ(s.outputs[0].aggregation, SNorm::kMaximum);
  EXPECT_EQ(s.outputs[1].terms[1].height, 0.8);
  EXPECT_EQ(s.outputs[1].defuzzifier.resolution, 100);
  ASSERT_EQ(s.blocks[0].rules.size(), 2u);
  EXPECT_EQ(s.blocks[0].rules[0].text,
            "if not (level is low) then valve is open and pump is on with 0.5");
  EXPECT_EQ(s.blocks[0].rules[1].text,
            "if level is low and level is not high then valve is closed");
  EXPECT_EQ(s.blocks[0].disjunction, SNorm::kNone);

  // Written back with fuzzylite's spellings, the `not (…)` pushed into a hedge.
  const WriteResult fcl = WriteFcl(r.model);
  ASSERT_TRUE(fcl.ok) << fcl.error;
  EXPECT_NE(fcl.text.find("  RULE 1 : if level is not low then valve is open and pump is on "
                          "with 0.5;\n"),
            std::string::npos)
      << fcl.text;
  EXPECT_NE(fcl.text.find("  TERM low := (0, 1) (5, 0);\n"), std::string::npos) << fcl.text;
  EXPECT_NE(fcl.text.find("  TERM on := Triangle 0.5 1 1 0.8;\n"), std::string::npos);
  EXPECT_NE(fcl.text.find("  DEFAULT := 0 | NC;\n"), std::string::npos);
}

TEST(FclReader, ReportsBadInputWithPositions) {
  const char* text =
      "FUNCTION_BLOCK x\n"
      "VAR_INPUT a : REAL; END_VAR\n"
      "VAR_OUTPUT b : REAL; END_VAR\n"
      "FUZZIFY a\n"
      "  RANGE := (0 .. 1);\n"
      "  TERM t := Triangel 0 1 2;\n"
      "END_FUZZIFY\n"
      "DEFUZZIFY b\n"
      "  RANGE := (0 .. 1);\n"
      "  TERM u := Triangle 0 1;\n"
      "  METHOD : COGG;\n"
      "END_DEFUZZIFY\n"
      "RULEBLOCK\n"
      "  RULE 1 : if a is t then b is u\n"
      "END_RULEBLOCK\n"
      "END_FUNCTION_BLOCK\n";
  const ImportResult r = ReadFcl(text, "x.fcl");
  EXPECT_FALSE(r.ok);
  std::string headers;
  for (const Diagnostic& d : r.diagnostics) headers += d.Header() + "\n";
  EXPECT_EQ(headers,
            "x.fcl:6:13: error: unknown term type 'Triangel'; did you mean 'Triangle'?\n"
            "x.fcl:10:13: error: 'Triangle' takes 3 parameters, found 2\n"
            "x.fcl:11:12: error: unknown METHOD 'COGG'; did you mean 'COG'?\n"
            "x.fcl:8:1: error: DEFUZZIFY b has no METHOD\n");
}

TEST(FclReader, RuleErrorsPointIntoTheRule) {
  const char* text =
      "FUNCTION_BLOCK x\n"
      "VAR_INPUT a : REAL; END_VAR\n"
      "VAR_OUTPUT b : REAL; END_VAR\n"
      "FUZZIFY a\n  RANGE := (0 .. 1);\n  TERM low := Triangle 0 0 1;\nEND_FUZZIFY\n"
      "DEFUZZIFY b\n  RANGE := (0 .. 1);\n  TERM u := Triangle 0 1 1;\n  METHOD : COG;\n"
      "END_DEFUZZIFY\n"
      "RULEBLOCK\n"
      "  RULE 1 : if a is lou then b is u;\n"
      "END_RULEBLOCK\n"
      "END_FUNCTION_BLOCK\n";
  const ImportResult r = ReadFcl(text, "x.fcl");
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(FormatAll(r.diagnostics),
            "x.fcl:14:20: error: unknown term 'lou' of variable 'a'; did you mean 'low'?\n"
            " 14 |   RULE 1 : if a is lou then b is u;\n"
            "    |                    ^\n");
}

TEST(FclReader, SpellsOutFuzzylitesHedgeAccumulationAcrossConclusions) {
  // fuzzylite 6 hedges one degree in place: `b` receives `very` as well as `somewhat`.
  const char* text =
      "FUNCTION_BLOCK x\n"
      "VAR_INPUT i : REAL; END_VAR\n"
      "VAR_OUTPUT a : REAL; b : REAL; END_VAR\n"
      "FUZZIFY i\n  RANGE := (0 .. 1);\n  TERM t := Triangle 0 0 1;\nEND_FUZZIFY\n"
      "DEFUZZIFY a\n  RANGE := (0 .. 1);\n  TERM u := 1;\n  METHOD : COGS;\nEND_DEFUZZIFY\n"
      "DEFUZZIFY b\n  RANGE := (0 .. 1);\n  TERM u := 1;\n  METHOD : COGS;\nEND_DEFUZZIFY\n"
      "RULEBLOCK\n"
      "  RULE 1 : if i is t then a is very u and b is somewhat u\n"
      "END_RULEBLOCK\n"
      "END_FUNCTION_BLOCK\n";
  const ImportResult r = ReadFcl(text, "x.fcl");
  ASSERT_TRUE(r.ok) << Errors(r);
  const Rule& rule = r.model.systems[0].blocks[0].rules[0];
  EXPECT_EQ(rule.consequents[0].hedges, (std::vector<Hedge>{Hedge::kVery}));
  EXPECT_EQ(rule.consequents[1].hedges, (std::vector<Hedge>{Hedge::kSomewhat, Hedge::kVery}));
  const WriteResult fcl = WriteFcl(r.model);
  ASSERT_TRUE(fcl.ok) << fcl.error;
  EXPECT_NE(fcl.text.find("RULE 1 : if i is t then a is very u and b is somewhat u;"),
            std::string::npos)
      << fcl.text;
  const WriteResult fis = WriteFis(r.model);
  ASSERT_TRUE(fis.ok) << fis.error;
  EXPECT_NE(fis.text.find("[Rules]\n1 , 1.2 1.05 (1) : 1\n"), std::string::npos) << fis.text;

  Model alone = r.model;  // `b` without `very`: no fuzzylite text evaluates like that
  alone.systems[0].blocks[0].rules[0].consequents[1].hedges = {Hedge::kSomewhat};
  EXPECT_EQ(WriteFll(alone).error,
            "system 'x', rule block '': the hedges of a later conclusion do not include those of "
            "the one before it, which fuzzylite applies to every later conclusion of the rule");
}

TEST(Readers, GarbageNeverCrashes) {
  // Truncations of real files and random bytes: every reader returns, with errors.
  std::vector<std::string> inputs = {"",
                                     "[",
                                     "[Rules]\n1 , 1 (1) : 1\n",
                                     "FUNCTION_BLOCK",
                                     "FUNCTION_BLOCK x\nFUZZIFY\n",
                                     "(*",
                                     "[System]\nName=",
                                     std::string("\0\xff\x01[", 4)};
  const std::string fis = ReadText(std::string(kExamples) + "/mamdani/Laundry.fis");
  const std::string fcl = ReadText(std::string(kExamples) + "/mamdani/Laundry.fcl");
  for (std::size_t cut = 0; cut < fis.size(); cut += 37) inputs.push_back(fis.substr(0, cut));
  for (std::size_t cut = 0; cut < fcl.size(); cut += 37) inputs.push_back(fcl.substr(0, cut));
  std::uint32_t state = 12345;
  for (int n = 0; n < 50; ++n) {
    std::string noise;
    for (int i = 0; i < 200; ++i) {
      state = state * 1664525u + 1013904223u;
      noise += "[]()=:;,.'|*# \n\tabcTERM01-"[state % 27];
    }
    inputs.push_back(noise);
  }
  for (const std::string& text : inputs) {
    const ImportResult a = ReadFis(text, "g.fis");
    const ImportResult b = ReadFcl(text, "g.fcl");
    if (a.ok) {
      EXPECT_EQ(a.model.systems.size(), 1u);
    }
    if (b.ok) {
      EXPECT_EQ(b.model.systems.size(), 1u);
    }
  }
  EXPECT_FALSE(ReadFis("", "g.fis").ok);
  EXPECT_FALSE(ReadFcl("", "g.fcl").ok);
}

Term MakeTerm(std::string name, TermType type, std::vector<double> params) {
  Term term;
  term.name = std::move(name);
  term.type = type;
  term.params = std::move(params);
  return term;
}

// A small model built in code, used for the writers' refusals.
Model Dimmer() {
  Model m;
  System s;
  s.name = "dimmer";
  Variable in;
  in.name = "ambient";
  in.terms = {MakeTerm("dark", TermType::kLeftShoulder, {0.25, 0.5}),
              MakeTerm("bright", TermType::kRightShoulder, {0.5, 0.75})};
  s.inputs.push_back(in);
  Variable out;
  out.name = "power";
  out.terms = {MakeTerm("low", TermType::kTriangle, {0, 0.25, 0.5}),
               MakeTerm("high", TermType::kTriangle, {0.5, 0.75, 1})};
  out.defuzzifier.resolution = 100;
  s.outputs.push_back(out);
  RuleBlock block;
  Rule r1;
  r1.antecedent.variable = {false, 0};
  r1.antecedent.term = 0;
  r1.consequents = {{0, 1, {}, {}}};
  Rule r2 = r1;
  r2.antecedent.term = 1;
  r2.antecedent.hedges = {Hedge::kVery};
  r2.consequents = {{0, 0, {}, {}}};
  r2.weight = 0.5;
  block.rules = {r1, r2};
  s.blocks.push_back(block);
  m.systems.push_back(s);
  return m;
}

TEST(Writers, WriteShouldersAsFuzzyliteRamps) {
  const WriteResult fll = WriteFll(Dimmer());
  ASSERT_TRUE(fll.ok) << fll.error;
  EXPECT_EQ(fll.text,
            "Engine: dimmer\n"
            "InputVariable: ambient\n"
            "  enabled: true\n"
            "  range: 0 1\n"
            "  lock-range: false\n"
            "  term: dark Ramp 0.5 0.25\n"
            "  term: bright Ramp 0.5 0.75\n"
            "OutputVariable: power\n"
            "  enabled: true\n"
            "  range: 0 1\n"
            "  lock-range: false\n"
            "  aggregation: Maximum\n"
            "  defuzzifier: Centroid 100\n"
            "  default: nan\n"
            "  lock-previous: false\n"
            "  term: low Triangle 0 0.25 0.5\n"
            "  term: high Triangle 0.5 0.75 1\n"
            "RuleBlock: \n"
            "  enabled: true\n"
            "  conjunction: Minimum\n"
            "  disjunction: Maximum\n"
            "  implication: Minimum\n"
            "  activation: General\n"
            "  rule: if ambient is dark then power is high\n"
            "  rule: if ambient is very bright then power is low with 0.5\n");
  const WriteResult fis = WriteFis(Dimmer());
  ASSERT_TRUE(fis.ok) << fis.error;
  EXPECT_NE(fis.text.find("MF1='dark':'rampmf',[0.5 0.25]\n"), std::string::npos) << fis.text;
  EXPECT_NE(fis.text.find("[Rules]\n1 , 2 (1) : 1\n2.2 , 1 (0.5) : 1\n"), std::string::npos)
      << fis.text;
}

TEST(Writers, RefuseWhatTheFormatCannotHold) {
  Model exact = Dimmer();
  exact.systems[0].outputs[0].defuzzifier.resolution = 0;
  EXPECT_EQ(WriteFll(exact).error,
            "system 'dimmer', output 'power': the exact centroid is terrafis' own; give a sample "
            "count (e.g. `terrafis convert --resolution 100`)");
  WriteOptions with_resolution;
  with_resolution.exact_resolution = 300;
  const WriteResult fll300 = WriteFll(exact, with_resolution);
  ASSERT_TRUE(fll300.ok);
  EXPECT_NE(fll300.text.find("  defuzzifier: Centroid 300\n"), std::string::npos);
  EXPECT_EQ(WriteFis(exact, with_resolution).error,
            "system 'dimmer', output 'power': resolution 300 cannot be written; .fis has no "
            "sample count and readers use 100");
  EXPECT_EQ(WriteFcl(exact, with_resolution).error,
            "system 'dimmer', output 'power': resolution 300 cannot be written; FCL has no "
            "sample count and readers use 100");

  Model two = Dimmer();
  two.systems.push_back(two.systems[0]);
  two.systems[1].name = "second";
  EXPECT_EQ(WriteFll(two).error,
            "an FLL file holds one engine, but the model has 2 systems (write each system to its "
            "own file)");
  EXPECT_EQ(WriteFis(two).error,
            "a .fis file holds one system, but the model has 2 (write each system to its own "
            "file)");

  Model mixed = Dimmer();
  Expression both;
  both.kind = Expression::Kind::kOr;
  Expression inner;
  inner.kind = Expression::Kind::kAnd;
  inner.children = {mixed.systems[0].blocks[0].rules[0].antecedent,
                    mixed.systems[0].blocks[0].rules[1].antecedent};
  both.children = {inner, mixed.systems[0].blocks[0].rules[0].antecedent};
  mixed.systems[0].blocks[0].rules[0].antecedent = both;
  mixed.systems[0].blocks[0].rules[0].text = "r";
  EXPECT_EQ(WriteFis(mixed).error,
            "system 'dimmer', rule 'if (ambient is dark and ambient is very bright) or ambient "
            "is dark then power is high': a .fis rule joins all its conditions with one connector");
  const WriteResult fll_mixed = WriteFll(mixed);
  ASSERT_TRUE(fll_mixed.ok);
  EXPECT_NE(fll_mixed.text.find("  rule: if ambient is dark and ambient is very bright or ambient "
                                "is dark then power is high\n"),
            std::string::npos)
      << fll_mixed.text;

  Model chained = Dimmer();
  chained.systems[0].blocks[0].rules[1].antecedent.variable = {true, 0};
  chained.systems[0].blocks[0].rules[1].antecedent.term = 1;
  chained.systems[0].blocks[0].rules[1].antecedent.hedges.clear();
  EXPECT_EQ(WriteFis(chained).error,
            "system 'dimmer', rule 'if power is high then power is low with 0.5': a .fis rule "
            "cannot read an output (fuzzylite's chaining)");
  EXPECT_TRUE(WriteFcl(chained).ok);

  Model height = Dimmer();
  height.systems[0].outputs[0].terms[0].height = 0.5;
  EXPECT_EQ(WriteFis(height).error,
            "system 'dimmer', output 'power': term 'low' has height 0.5, which .fis cannot hold");
  EXPECT_TRUE(WriteFcl(height).ok);

  Model locked = Dimmer();
  locked.systems[0].inputs[0].clamp = true;
  EXPECT_EQ(WriteFis(locked).error,
            "system 'dimmer', input 'ambient': .fis cannot lock an "
            "input's range");
  EXPECT_EQ(WriteFcl(locked).error,
            "system 'dimmer', input 'ambient': FCL cannot lock an "
            "input's range");
  EXPECT_TRUE(WriteFll(locked).ok);

  Model hedged = Dimmer();
  hedged.systems[0].blocks[0].rules[1].antecedent.hedges = {Hedge::kVery, Hedge::kNot};
  EXPECT_EQ(WriteFis(hedged).error,
            "system 'dimmer', rule 'if ambient is very not bright then power is low with 0.5': "
            "the hedges 'very not ' have no .fis code (one of seldom, somewhat, very, extremely, "
            "very very, each optionally after not)");

  Model per_output = Dimmer();
  per_output.systems[0].outputs.push_back(per_output.systems[0].outputs[0]);
  per_output.systems[0].outputs[1].name = "other";
  per_output.systems[0].outputs[1].defuzzifier.type = DefuzzifierType::kBisector;
  EXPECT_EQ(WriteFis(per_output).error,
            "system 'dimmer': outputs 'power' and 'other' use different defuzzifiers; a .fis "
            "file has one DefuzzMethod");
  EXPECT_TRUE(WriteFcl(per_output).ok);

  Model negated = Dimmer();
  Expression not_node;
  not_node.kind = Expression::Kind::kNot;
  not_node.children = {inner};
  negated.systems[0].blocks[0].rules[0].antecedent = not_node;
  negated.systems[0].blocks[0].conjunction = TNorm::kAlgebraicProduct;
  EXPECT_EQ(WriteFll(negated).error,
            "system 'dimmer', rule block '': `not (…)` over a compound needs De Morgan duals, "
            "but the block's norms are prod and max");
  negated.systems[0].blocks[0].conjunction = TNorm::kMinimum;
  const WriteResult demorgan = WriteFll(negated);
  ASSERT_TRUE(demorgan.ok) << demorgan.error;
  EXPECT_NE(demorgan.text.find("  rule: if ambient is not dark or ambient is not very bright then "
                               "power is high\n"),
            std::string::npos)
      << demorgan.text;

  Model keyword = Dimmer();
  keyword.systems[0].inputs[0].terms[0].name = "very";
  EXPECT_EQ(WriteFll(keyword).error,
            "system 'dimmer', input 'ambient': term 'very' is named like a keyword of "
            "fuzzylite's rules");
}

TEST(Formats, PickByExtensionOrName) {
  EXPECT_EQ(FormatFromPath("a/b.rules"), Format::kRules);
  EXPECT_EQ(FormatFromPath("x.FLL"), Format::kFll);
  EXPECT_EQ(FormatFromPath("x.fis"), Format::kFis);
  EXPECT_EQ(FormatFromPath("x.fcl"), Format::kFcl);
  EXPECT_EQ(FormatFromPath("x.txt"), std::nullopt);
  EXPECT_EQ(FormatFromPath("fis"), std::nullopt);
  EXPECT_EQ(ParseFormat(".fcl"), Format::kFcl);
  EXPECT_EQ(ParseFormat("matlab"), std::nullopt);
}

TEST(Formats, SaveIsAtomicAndRefusalsLeaveNoFile) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("terrafis_interop_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "out.fis").string();
  {
    std::ofstream existing(path);
    existing << "keep me";
  }
  Model two = Dimmer();
  two.systems.push_back(two.systems[0]);
  const SaveResult refused = SaveModel(two, path);
  EXPECT_FALSE(refused.ok);
  EXPECT_EQ(refused.error, path +
                               ": cannot write as .fis: a .fis file holds one system, but the "
                               "model has 2 (write each system to its own file)");
  EXPECT_EQ(ReadText(path), "keep me");  // untouched
  const SaveResult saved = SaveModel(Dimmer(), path);
  ASSERT_TRUE(saved.ok) << saved.error;
  const ImportResult back = LoadModel(path);
  ASSERT_TRUE(back.ok) << Errors(back);
  EXPECT_EQ(back.model.systems[0].name, "dimmer");
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1u);  // no temporary left behind
  const ImportResult missing = LoadModel((dir / "none.fcl").string());
  EXPECT_FALSE(missing.ok);
  EXPECT_EQ(missing.diagnostics.at(0).Header(),
            (dir / "none.fcl").string() + ": error: cannot open the file for reading");
  std::filesystem::remove_all(dir);
}

TEST(Convert, ConvertsFisToFclAndRejectsUnknownFormats) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("terrafis_convert_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ConvertOptions options;
  options.input_path = std::string(kExamples) + "/mamdani/ObstacleAvoidance.fis";
  options.output_path = (dir / "o.fcl").string();
  std::string err;
  EXPECT_EQ(RunConvert(options, &err), 0) << err;
  EXPECT_EQ(err, "");
  const ImportResult fcl = LoadModel(options.output_path);
  ASSERT_TRUE(fcl.ok) << Errors(fcl);
  const ImportResult fis = LoadModel(options.input_path);
  ASSERT_TRUE(fis.ok);
  ExpectSameModel(fis.model, fcl.model);

  options.to = "xml";
  err.clear();
  EXPECT_EQ(RunConvert(options, &err), 2);
  EXPECT_EQ(err, "terrafis convert: unknown format 'xml' (expected rules, fll, fis or fcl)\n");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace terrafis::fis
