// The term-type table (terrafis/fis/term_types.h) and every type in it, driven by the table itself
// so that a new type is tested by adding its entry: lookups by every name, its example through the
// checker and the evaluator, piecewise-linear shapes linear between their knots, ordered points
// warned about out of order, every format writing the types it has a name for (and reading them
// back to the same membership) and refusing the others by name, and each type documented in the
// rule reference and the image format. The exported C of every type is checked against the
// engine by the export tests (the `every_shape` model of tests/export/test_models.h).
#include "terrafis/fis/term_types.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "terrafis/fis/defuzzifier_types.h"
#include "terrafis/fis/formats.h"
#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"

namespace terrafis::fis {
namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// One system: input x on [0, 1] with the term `A` of `type` with `params` (.rules text), one
// output whose term the term A concludes.
std::string OneTermRules(const TermTypeInfo& type, const std::string& params) {
  return std::string("system s {\n  allow gap\n  defuzzifier centroid resolution 100\n") +
         "  input x [0, 1] { term A " + type.name + " " + params + " }\n" +
         "  output y [0, 1] { term HIGH triangle 0.5 1 1 }\n" +
         "  rules { if x is A then y is HIGH }\n}\n";
}

std::vector<double> Numbers(const std::string& text) {
  std::istringstream in(text);
  std::vector<double> out;
  for (double v; in >> v;) out.push_back(v);
  return out;
}

TEST(TermTypes, TheTableIsIndexedByTypeAndEveryNameFindsItsEntry) {
  std::set<std::string> names;
  for (const TermTypeInfo& info : TermTypes()) {
    EXPECT_EQ(&TermTypeOf(info.type), &info) << info.name;
    EXPECT_TRUE(names.insert(info.name).second) << "two types named " << info.name;
    EXPECT_STREQ(ToString(info.type), info.name);
    EXPECT_EQ(ParameterCount(info.type), info.parameter_count) << info.name;
    EXPECT_EQ(FindTermTypeByName(info.name), &info) << info.name;
    if (info.fuzzylite_class != nullptr) {
      EXPECT_EQ(FindTermTypeByFuzzyliteClass(info.fuzzylite_class), &info) << info.name;
    }
    if (info.matlab_name != nullptr) {
      EXPECT_EQ(FindTermTypeByMatlabName(info.matlab_name), &info) << info.name;
    }
    EXPECT_EQ(info.consequent, info.membership == nullptr) << info.name;
    EXPECT_EQ(info.ordered && !info.points, false) << info.name << ": ordered implies points";
  }
  EXPECT_EQ(FindTermTypeByName("no_such_type"), nullptr);
  EXPECT_EQ(FindTermTypeByFuzzyliteClass("trapezoid"), &TermTypeOf(TermType::kTrapezoid));
  EXPECT_EQ(FindTermTypeByMatlabName("GAUSSMF"), &TermTypeOf(TermType::kGaussian));
}

TEST(TermTypes, EveryShapesExampleChecksCleanAndEvaluatesWithinItsHeight) {
  for (const TermTypeInfo& info : TermTypes()) {
    if (info.consequent) continue;
    const RulesFile f = ParseRules(OneTermRules(info, info.example), "t.rules");
    ASSERT_TRUE(f.ok()) << info.name << ":\n" << FormatAll(f.diagnostics());
    EXPECT_TRUE(f.diagnostics().empty()) << info.name << ":\n" << FormatAll(f.diagnostics());
    const Term& term = f.model().systems[0].inputs[0].terms[0];
    EXPECT_EQ(term.type, info.type);
    if (info.parameter_count >= 0) {
      EXPECT_EQ(term.params.size(), static_cast<std::size_t>(info.parameter_count)) << info.name;
    }
    CompileResult r = Compile(f.model());
    ASSERT_TRUE(r.ok) << info.name << ":\n" << FormatAll(r.diagnostics);
    bool any_positive = false;
    for (int k = 0; k <= 200; ++k) {
      const double x = k / 200.0;
      const double mu = Membership(term, x);
      EXPECT_TRUE(mu >= 0.0 && mu <= 1.0 + 1e-12) << info.name << " at " << x << ": " << mu;
      any_positive = any_positive || mu > 0.0;
      Term scaled = term;
      scaled.height = 0.5;
      EXPECT_DOUBLE_EQ(Membership(scaled, x), 0.5 * mu) << info.name << " at " << x;
      const Explanation e = Explain(r.program, std::vector<double>{x}.data());
      ASSERT_FALSE(e.inputs.empty());
      EXPECT_EQ(e.inputs[0].degrees[0].second, mu) << info.name << " at " << x;
    }
    EXPECT_TRUE(any_positive) << info.name << "'s example is 0 on all of [0, 1]";
    EXPECT_TRUE(std::isnan(Membership(term, std::nan("")))) << info.name;
  }
}

TEST(TermTypes, PiecewiseLinearShapesAreLinearBetweenTheirKnots) {
  for (const TermTypeInfo& info : TermTypes()) {
    if (!info.piecewise_linear) continue;
    const RulesFile f = ParseRules(OneTermRules(info, info.example), "t.rules");
    ASSERT_TRUE(f.ok()) << info.name;
    const Term& term = f.model().systems[0].inputs[0].terms[0];
    std::vector<double> knots{-1.0, 2.0};
    int taken = 0;
    for (std::size_t i = 0;
         i < term.params.size() && (info.knot_count < 0 || taken < info.knot_count);
         i += static_cast<std::size_t>(info.knot_stride), ++taken) {
      knots.push_back(term.params[i]);
    }
    std::sort(knots.begin(), knots.end());
    for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
      const double a = knots[k], b = knots[k + 1];
      if (b - a < 1e-3) continue;
      // Away from the knots (fuzzylite's comparisons have a 1e-6 tolerance there).
      const double x1 = a + 0.25 * (b - a), x2 = a + 0.5 * (b - a), x3 = a + 0.75 * (b - a);
      EXPECT_NEAR(Membership(term, x2), 0.5 * (Membership(term, x1) + Membership(term, x3)), 1e-12)
          << info.name << " between " << a << " and " << b;
    }
  }
}

TEST(TermTypes, OrderedPointsOutOfOrderAreWarnedAbout) {
  for (const TermTypeInfo& info : TermTypes()) {
    if (!info.ordered) continue;
    std::vector<double> p = Numbers(info.example);
    std::swap(p.front(), p.back());
    std::string text;
    for (double v : p) {
      if (!text.empty()) text += ' ';
      text += std::to_string(v);
    }
    const RulesFile f = ParseRules(OneTermRules(info, text), "t.rules");
    ASSERT_TRUE(f.ok()) << info.name << ":\n" << FormatAll(f.diagnostics());
    ASSERT_EQ(f.diagnostics().size(), 1u) << info.name << ":\n" << FormatAll(f.diagnostics());
    EXPECT_NE(f.diagnostics()[0].message.find("the points of " + std::string(info.name) +
                                              " 'A' are out of order"),
              std::string::npos)
        << f.diagnostics()[0].message;
  }
}

TEST(TermTypes, EveryFormatWritesTheTypesItHasANameForAndRefusesTheOthers) {
  for (const TermTypeInfo& info : TermTypes()) {
    if (info.consequent) continue;
    const RulesFile f = ParseRules(OneTermRules(info, info.example), "t.rules");
    ASSERT_TRUE(f.ok()) << info.name;
    const Term& term = f.model().systems[0].inputs[0].terms[0];
    // The shoulders have no name in fuzzylite's formats and are written as ramps.
    const bool shoulder =
        info.type == TermType::kLeftShoulder || info.type == TermType::kRightShoulder;
    for (Format format : {Format::kFll, Format::kFis, Format::kFcl}) {
      const bool named = shoulder || (info.fuzzylite_class != nullptr &&
                                      (format != Format::kFis || info.matlab_name != nullptr));
      const WriteResult w = WriteModel(f.model(), format);
      if (!named) {
        EXPECT_FALSE(w.ok) << info.name << " in " << ToString(format);
        EXPECT_NE(w.error.find("term 'A' is a " + std::string(info.name) + ", which"),
                  std::string::npos)
            << w.error;
        continue;
      }
      ASSERT_TRUE(w.ok) << info.name << " in " << ToString(format) << ": " << w.error;
      const ImportResult back = ParseModel(w.text, "back", format);
      ASSERT_TRUE(back.ok) << info.name << " in " << ToString(format) << ":\n"
                           << FormatAll(back.diagnostics) << "\n"
                           << w.text;
      const Term& read = back.model.systems[0].inputs[0].terms[0];
      for (int k = 0; k <= 100; ++k) {
        const double x = k / 100.0;
        EXPECT_NEAR(Membership(read, x), Membership(term, x), 1e-12)
            << info.name << " through " << ToString(format) << " at " << x;
      }
    }
  }
}

TEST(TermTypes, EveryTypeIsDocumentedInTheRuleReferenceAndTheImageFormat) {
  const std::string reference = ReadText(TERRAFIS_SOURCE_DIR "/rules/README.md");
  const std::string image_format = ReadText(TERRAFIS_SOURCE_DIR "/fis/runtime/FORMAT.md");
  // FORMAT.md's list of term type numbers, joined over its line breaks.
  std::string numbers;
  for (char c : image_format) numbers += c == '\n' ? ' ' : c;
  for (std::string::size_type at; (at = numbers.find("  ")) != std::string::npos;)
    numbers.erase(at, 1);
  for (const TermTypeInfo& info : TermTypes()) {
    std::string quoted = "`";  // appended piecewise: `"`" + string&&` trips GCC 12's -Wrestrict
    quoted += info.name;
    quoted += '`';
    EXPECT_NE(reference.find(quoted), std::string::npos)
        << "rules/README.md does not name " << info.name;
    std::string entry = std::to_string(static_cast<int>(info.type));
    entry += ' ';
    entry += info.name;
    EXPECT_NE(numbers.find(entry), std::string::npos)
        << "fis/runtime/FORMAT.md does not list '" << entry << "'";
  }
}

// Every defuzzifier of its table, written to every format and read back as itself; its .rules
// name (and alias) reads as it.
TEST(DefuzzifierTypes, EveryFormatWritesAndReadsEveryDefuzzifier) {
  for (const DefuzzifierTypeInfo& info : DefuzzifierTypes()) {
    EXPECT_EQ(&DefuzzifierTypeOf(info.type), &info) << info.name;
    EXPECT_STREQ(ToString(info.type), info.name);
    const bool weighted = info.type == DefuzzifierType::kWeightedAverage ||
                          info.type == DefuzzifierType::kWeightedSum;
    std::vector<std::string> spellings{info.name};
    if (info.alias != nullptr) spellings.emplace_back(info.alias);
    for (const std::string& spelling : spellings) {
      const std::string text = std::string("system s {\n  allow gap\n") +
                               (weighted ? "  type tsk\n" : "") + "  defuzzifier " + spelling +
                               (weighted ? "" : " resolution 100") + "\n" +
                               "  input x [0, 1] { term A triangle 0 0.5 1 }\n" +
                               (weighted ? "  output y [0, 1] { term HIGH constant 0.8 }\n"
                                         : "  output y [0, 1] { term HIGH triangle 0.5 1 1 }\n") +
                               "  rules { if x is A then y is HIGH }\n}\n";
      const RulesFile f = ParseRules(text, "d.rules");
      ASSERT_TRUE(f.ok()) << spelling << ":\n" << FormatAll(f.diagnostics());
      EXPECT_EQ(f.model().systems[0].outputs[0].defuzzifier.type, info.type) << spelling;
      for (Format format : {Format::kFll, Format::kFis, Format::kFcl}) {
        const WriteResult w = WriteModel(f.model(), format);
        ASSERT_TRUE(w.ok) << info.name << " in " << ToString(format) << ": " << w.error;
        const ImportResult back = ParseModel(w.text, "back", format);
        ASSERT_TRUE(back.ok) << info.name << " in " << ToString(format) << ":\n"
                             << FormatAll(back.diagnostics) << "\n"
                             << w.text;
        EXPECT_EQ(back.model.systems[0].outputs[0].defuzzifier.type, info.type)
            << info.name << " through " << ToString(format);
      }
    }
  }
}

}  // namespace
}  // namespace terrafis::fis
