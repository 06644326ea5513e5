// terrafis against the fuzzylite 6.0 library itself (Debian's libfuzzylite-dev), beyond the
// example tables: every term shape at many points (vertices and the 1e-6 tolerance around them
// included), and whole systems over every T-norm, S-norm, hedge and defuzzifier, imported from
// the same FLL text by both and evaluated on the same random inputs.
#include <gtest/gtest.h>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include <fl/Headers.h>
#pragma GCC diagnostic pop

#include <cmath>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>

#include "terrafis/fis/fll.h"
#include "terrafis/fis/program.h"

namespace terrafis::fis {
namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool Same(double a, double b, double tolerance) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return std::abs(a - b) <= tolerance * std::max(1.0, std::abs(b));
}

const char* kEdgeTerms = R"(Engine: edges
InputVariable: x
  range: -1 7
  term: trapezoid_vertical Trapezoid 1 1 2 2
  term: trapezoid_height Trapezoid 0 1 3 5 0.7
  term: triangle_left Triangle 2 2 4
  term: triangle_right Triangle 2 4 4
  term: ramp_down Ramp 5 3
  term: ramp_flat Ramp 3 3
  term: binary_up Binary 2 5
  term: binary_down Binary 2 -1
  term: discrete_height Discrete 0 0.2 1 1 1 0.3 4 0.9 0.5
  term: rectangle Rectangle 1 2.5 0.4
  term: concave_down Concave 5 2
  term: sigmoid_steep Sigmoid 3 -100
  term: cosine Cosine 3 2
  term: pi PiShape 1 2 3 6
OutputVariable: y
  range: 0 1
  defuzzifier: Centroid
  term: t Triangle 0 0.5 1
RuleBlock: r
  rule: if x is trapezoid_vertical then y is t
)";

void CompareTerms(const std::string& fll_text, const std::string& name) {
  const FllReadResult ours = ReadFll(fll_text, name);
  ASSERT_TRUE(ours.ok) << FormatAll(ours.diagnostics);
  std::unique_ptr<fl::Engine> theirs(fl::FllImporter().fromString(fll_text));
  const Variable& var = ours.model.systems[0].inputs[0];
  const fl::InputVariable* fl_var = theirs->getInputVariable(0);
  ASSERT_EQ(var.terms.size(), fl_var->numberOfTerms());
  for (std::size_t t = 0; t < var.terms.size(); ++t) {
    const Term& term = var.terms[t];
    const fl::Term* fl_term = fl_var->getTerm(t);
    std::vector<double> xs;
    for (double x = var.min - 0.5; x <= var.max + 0.5; x += 0.0007) xs.push_back(x);
    for (double p : term.params) {
      for (double d : {0.0, 0.4e-6, -0.4e-6, 0.99e-6, -0.99e-6, 1.01e-6, -1.01e-6, 1e-3}) {
        xs.push_back(p + d);
      }
    }
    for (double x : xs) {
      const double a = Membership(term, x), b = fl_term->membership(x);
      ASSERT_TRUE(Same(a, b, 1e-12))
          << name << " term " << term.name << " at x = " << x << ": " << a << " vs fuzzylite " << b;
    }
    EXPECT_TRUE(std::isnan(Membership(term, std::nan(""))));
  }
}

TEST(FuzzyliteReference, EveryTermOfAllTerms) {
  const std::string path = "/usr/share/doc/fuzzylite/examples/mamdani/AllTerms.fll";
  CompareTerms(ReadText(path), path);
}

TEST(FuzzyliteReference, EdgeCaseTerms) { CompareTerms(kEdgeTerms, "edges.fll"); }

// A two-input system with every operator slot filled in.
std::string OpsFll(const std::string& conjunction, const std::string& disjunction,
                   const std::string& implication, const std::string& aggregation,
                   const std::string& defuzzifier, const std::string& hedge) {
  std::ostringstream s;
  s << "Engine: ops\n"
       "InputVariable: a\n  range: 0 1\n"
       "  term: lo Trapezoid -0.1 0 0.3 0.6\n  term: hi Triangle 0.3 0.8 1.2\n"
       "InputVariable: b\n  range: 0 1\n"
       "  term: lo Ramp 0.7 0.1\n  term: hi Gaussian 0.7 0.2\n"
       "OutputVariable: y\n  range: 0 10\n"
       "  aggregation: "
    << aggregation << "\n  defuzzifier: " << defuzzifier
    << "\n  default: -1\n"
       "  term: small Trapezoid 0 1 3 5\n  term: mid Triangle 3 5 7\n"
       "  term: big Trapezoid 5 8 9 10\n"
       "RuleBlock: r\n  conjunction: "
    << conjunction << "\n  disjunction: " << disjunction << "\n  implication: " << implication
    << "\n  rule: if a is lo and b is " << hedge
    << " lo then y is small\n"
       "  rule: if a is hi or b is hi then y is big with 0.8\n"
       "  rule: if a is "
    << hedge
    << " hi and b is lo then y is mid\n"
       "  rule: if a is lo or b is hi then y is mid with 0.6\n";
  return s.str();
}

void CompareSystem(const std::string& text, std::uint64_t seed) {
  const FllReadResult ours = ReadFll(text, "ops.fll");
  ASSERT_TRUE(ours.ok) << FormatAll(ours.diagnostics);
  const CompileResult compiled = Compile(ours.model);
  ASSERT_TRUE(compiled.ok) << FormatAll(compiled.diagnostics);
  std::unique_ptr<fl::Engine> theirs(fl::FllImporter().fromString(text));
  Scratch scratch(compiled.program);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int row = 0; row < 150; ++row) {
    const double in[2] = {u(rng), u(rng)};
    double out = 0;
    Evaluate(compiled.program, in, &out, scratch);
    theirs->setInputValue("a", in[0]);
    theirs->setInputValue("b", in[1]);
    theirs->process();
    const double expected = theirs->getOutputValue("y");
    ASSERT_TRUE(Same(out, expected, 1e-9))
        << text << "\na=" << in[0] << " b=" << in[1] << ": " << out << " vs fuzzylite " << expected;
  }
}

TEST(FuzzyliteReference, EveryNormHedgeAndDefuzzifier) {
  const std::vector<std::string> tnorms{"Minimum",         "AlgebraicProduct", "BoundedDifference",
                                        "DrasticProduct",  "EinsteinProduct",  "HamacherProduct",
                                        "NilpotentMinimum"};
  const std::vector<std::string> snorms{"Maximum",          "AlgebraicSum",  "BoundedSum",
                                        "DrasticSum",       "EinsteinSum",   "HamacherSum",
                                        "NilpotentMaximum", "NormalizedSum", "UnboundedSum"};
  const std::vector<std::string> hedges{"not",       "very",   "somewhat",
                                        "extremely", "seldom", "not very"};
  const std::vector<std::string> defuzzifiers{"Centroid 100",         "Bisector 150",
                                              "MeanOfMaximum 200",    "SmallestOfMaximum 120",
                                              "LargestOfMaximum 130", "WeightedAverage Tsukamoto",
                                              "WeightedSum Tsukamoto"};
  std::uint64_t seed = 1;
  for (std::size_t i = 0; i < tnorms.size(); ++i) {
    for (std::size_t j = 0; j < snorms.size(); ++j) {
      // conjunction i, disjunction j, and the aggregation and implication cycling with them.
      const std::string& implication = tnorms[(i + j) % tnorms.size()];
      const std::string& aggregation = snorms[(i * 3 + j) % snorms.size()];
      const std::string& defuzzifier = defuzzifiers[(i + 2 * j) % defuzzifiers.size()];
      const std::string& hedge = hedges[(i + j) % hedges.size()];
      SCOPED_TRACE(tnorms[i] + " " + snorms[j] + " " + implication + " " + aggregation + " " +
                   defuzzifier + " " + hedge);
      CompareSystem(OpsFll(tnorms[i], snorms[j], implication, aggregation, defuzzifier, hedge),
                    seed++);
    }
  }
}

}  // namespace
}  // namespace terrafis::fis
