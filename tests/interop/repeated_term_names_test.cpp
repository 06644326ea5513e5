// Files whose variables give several terms one name. MATLAB's .fis rules refer to terms by index:
// the repeats are renamed NAME_2, NAME_3, … with one warning per variable, and the system
// evaluates like fuzzylite's reading of the same file with the repeats renamed (fuzzylite 6 reads
// the raw file's rules by name, so every rule would reach the first term: at x = 0.5 the system
// below would be NaN, not 5). FLL and FCL refer to terms by name, and fuzzylite's rules reach the
// first term of a name: the later ones are ignored with a warning each, and the system evaluates
// like fuzzylite's reading of the raw file.
#include <gtest/gtest.h>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include <fl/Headers.h>
#pragma GCC diagnostic pop

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "terrafis/fis/formats.h"
#include "terrafis/fis/program.h"

namespace terrafis::fis {
namespace {

// A Sugeno system in MATLAB's style: nine constant output terms all named out1mf, and three
// input terms named in1mf, the rules by index.
std::string RepeatedFis() {
  std::string text = R"([System]
Name='dup'
Type='sugeno'
Version=2.0
NumInputs=1
NumOutputs=1
NumRules=9
AndMethod='prod'
OrMethod='probor'
ImpMethod='prod'
AggMethod='sum'
DefuzzMethod='wtaver'

[Input1]
Name='x'
Range=[0 1]
NumMFs=9
)";
  for (int k = 0; k < 9; ++k) {
    const double c = k / 8.0;
    text += "MF" + std::to_string(k + 1) + "='in1mf':'trimf',[" + std::to_string(c - 0.125) + " " +
            std::to_string(c) + " " + std::to_string(c + 0.125) + "]\n";
  }
  text += "\n[Output1]\nName='theta'\nRange=[0 10]\nNumMFs=9\n";
  for (int k = 0; k < 9; ++k) {
    text += "MF" + std::to_string(k + 1) + "='out1mf':'constant',[" + std::to_string(k + 1) + "]\n";
  }
  text += "\n[Rules]\n";
  for (int k = 0; k < 9; ++k) {
    text += std::to_string(k + 1) + ", " + std::to_string(9 - k) + " (1) : 1\n";
  }
  return text;
}

std::vector<double> Inputs() {
  std::vector<double> xs;
  for (int k = 0; k <= 64; ++k) xs.push_back(k / 64.0);
  return xs;
}

std::vector<double> EvaluateTerrafis(const Model& model) {
  CompileResult r = Compile(model);
  EXPECT_TRUE(r.ok) << FormatAll(r.diagnostics);
  std::vector<double> out;
  Scratch scratch(r.program);
  for (double x : Inputs()) {
    double y = 0;
    Evaluate(r.program, &x, &y, scratch);
    out.push_back(y);
  }
  return out;
}

std::vector<double> EvaluateFuzzylite(fl::Engine* engine) {
  std::vector<double> out;
  for (double x : Inputs()) {
    engine->getInputVariable(0)->setValue(x);
    engine->process();
    out.push_back(engine->getOutputVariable(0)->getValue());
  }
  return out;
}

void ExpectSame(const std::vector<double>& a, const std::vector<double>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) || std::isnan(b[i])) {
      EXPECT_TRUE(std::isnan(a[i]) && std::isnan(b[i])) << what << " at x = " << Inputs()[i];
    } else {
      EXPECT_NEAR(a[i], b[i], 1e-12) << what << " at x = " << Inputs()[i];
    }
  }
}

TEST(RepeatedTermNames, FisRepeatsAreRenamedAndTheRulesKeepTheirIndices) {
  const ImportResult r = ParseModel(RepeatedFis(), "dup.fis", Format::kFis);
  ASSERT_TRUE(r.ok) << FormatAll(r.diagnostics);
  // One warning per variable, however many repeats.
  ASSERT_EQ(r.diagnostics.size(), 2u) << FormatAll(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].severity, Severity::kWarning);
  EXPECT_EQ(r.diagnostics[0].message,
            "input 'x' gives several terms one name; the repeats are read as 'in1mf_2', "
            "'in1mf_3', 'in1mf_4', 'in1mf_5', 'in1mf_6', 'in1mf_7', 'in1mf_8' and 'in1mf_9' (the "
            "rules refer to terms by index)");
  EXPECT_EQ(r.diagnostics[1].message,
            "output 'theta' gives several terms one name; the repeats are read as 'out1mf_2', "
            "'out1mf_3', 'out1mf_4', 'out1mf_5', 'out1mf_6', 'out1mf_7', 'out1mf_8' and "
            "'out1mf_9' (the rules refer to terms by index)");
  const System& s = r.model.systems[0];
  EXPECT_EQ(s.outputs[0].terms[0].name, "out1mf");
  EXPECT_EQ(s.outputs[0].terms[8].name, "out1mf_9");
  // Rule k: x is its k-th term, theta is its (10 - k)-th term.
  ASSERT_EQ(s.blocks[0].rules.size(), 9u);
  EXPECT_EQ(s.blocks[0].rules[2].consequents[0].term, 6);
  // At the peak of the k-th input term only rule k fires: theta is 9 - k (0-based k).
  const std::vector<double> ours = EvaluateTerrafis(r.model);
  EXPECT_NEAR(ours[32], 5.0, 1e-12);  // x = 0.5, the fifth term: its rule concludes out1mf_5

  // fuzzylite on the same file with the repeats renamed (written back by terrafis: unique names).
  const WriteResult renamed = WriteModel(r.model, Format::kFis);
  ASSERT_TRUE(renamed.ok) << renamed.error;
  std::unique_ptr<fl::Engine> engine(fl::FisImporter().fromString(renamed.text));
  ExpectSame(ours, EvaluateFuzzylite(engine.get()), "renamed .fis");
}

TEST(RepeatedTermNames, FllAndFclKeepTheFirstTermOfANameAsFuzzyliteDoes) {
  const std::string fll = R"(Engine: dup
InputVariable: x
  range: 0 1
  term: low Triangle 0 0.25 0.5
  term: high Triangle 0.5 0.75 1
  term: low Triangle 0.2 0.6 1
OutputVariable: y
  range: 0 10
  defuzzifier: Centroid 200
  aggregation: Maximum
  term: small Triangle 0 2 4
  term: big Triangle 6 8 10
  term: small Triangle 4 5 6
RuleBlock: r
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  activation: General
  rule: if x is low then y is small
  rule: if x is high then y is big
)";
  const ImportResult r = ParseModel(fll, "dup.fll", Format::kFll);
  ASSERT_TRUE(r.ok) << FormatAll(r.diagnostics);
  ASSERT_EQ(r.diagnostics.size(), 2u) << FormatAll(r.diagnostics);
  EXPECT_EQ(FormatAll(r.diagnostics)
                .substr(0, 120)
                .find("dup.fll:6:9: warning: variable 'x' "
                      "already has a term 'low'; this one "
                      "is ignored"),
            0u)
      << FormatAll(r.diagnostics);
  EXPECT_EQ(r.diagnostics[1].message,
            "variable 'y' already has a term 'small'; this one is ignored (rules naming 'small' "
            "use the first, as in fuzzylite)");
  std::unique_ptr<fl::Engine> engine(fl::FllImporter().fromString(fll));
  const std::vector<double> ours = EvaluateTerrafis(r.model);
  ExpectSame(ours, EvaluateFuzzylite(engine.get()), "FLL");

  // The same system as FCL, read by terrafis and by fuzzylite.
  std::unique_ptr<fl::Engine> from_fll(fl::FllImporter().fromString(fll));
  const std::string fcl = fl::FclExporter().toString(from_fll.get());
  const ImportResult c = ParseModel(fcl, "dup.fcl", Format::kFcl);
  ASSERT_TRUE(c.ok) << FormatAll(c.diagnostics) << "\n" << fcl;
  int warnings = 0;
  for (const Diagnostic& d : c.diagnostics) {
    warnings += d.severity == Severity::kWarning &&
                d.message.find("this one is ignored") != std::string::npos;
  }
  EXPECT_EQ(warnings, 2) << FormatAll(c.diagnostics);
  std::unique_ptr<fl::Engine> fcl_engine(fl::FclImporter().fromString(fcl));
  ExpectSame(EvaluateTerrafis(c.model), EvaluateFuzzylite(fcl_engine.get()), "FCL");
  ExpectSame(EvaluateTerrafis(c.model), ours, "FCL against FLL");
}

}  // namespace
}  // namespace terrafis::fis
