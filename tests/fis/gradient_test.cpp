// Exact derivatives (terrafis/fis/gradient.h) held against central finite differences of the
// evaluator itself: every term type's membership gradient, then random Mamdani (exact centroid,
// min and prod implication, hedges, and/or/not, chained systems) and Takagi–Sugeno systems
// (constant and linear consequents, weighted average and sum) differentiated with respect to every
// parameter of every term. Where a finite difference straddles a kink (its two step sizes
// disagree) the entry is skipped, and the test asserts that such entries are few.
#include "terrafis/fis/gradient.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"
#include "terrafis/fis/term_types.h"

namespace terrafis::fis {
namespace {

// Parameters of a random term of `type` on [0, 1], away from degenerate shapes.
std::vector<double> RandomParams(TermType type, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto sorted = [&](int n) {
    // n points at least 0.05 apart in [0, 1].
    std::vector<double> p;
    for (;;) {
      p.clear();
      for (int i = 0; i < n; ++i) p.push_back(unit(rng));
      std::sort(p.begin(), p.end());
      bool apart = true;
      for (int i = 1; i < n; ++i) apart &= p[i] - p[i - 1] > 0.05;
      if (apart) return p;
    }
  };
  auto between = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  switch (type) {
    case TermType::kTrapezoid:
    case TermType::kPiShape:
      return sorted(4);
    case TermType::kTriangle:
      return sorted(3);
    case TermType::kLeftShoulder:
    case TermType::kRightShoulder:
    case TermType::kSShape:
    case TermType::kZShape:
    case TermType::kSemiEllipse:
    case TermType::kRectangle:
      return sorted(2);
    case TermType::kRamp: {
      std::vector<double> p = sorted(2);
      if (unit(rng) < 0.5) std::swap(p[0], p[1]);
      return p;
    }
    case TermType::kGaussian:
      return {unit(rng), between(0.1, 0.4)};
    case TermType::kGaussianProduct: {
      const std::vector<double> m = sorted(2);
      return {m[0], between(0.1, 0.3), m[1], between(0.1, 0.3)};
    }
    case TermType::kBell:
      return {unit(rng), between(0.1, 0.4), between(1.5, 4.0)};
    case TermType::kSigmoid:
      return {unit(rng), (unit(rng) < 0.5 ? -1.0 : 1.0) * between(5.0, 20.0)};
    case TermType::kSigmoidDifference:
    case TermType::kSigmoidProduct: {
      const std::vector<double> m = sorted(2);
      return {m[0], between(5.0, 20.0), between(5.0, 20.0), m[1]};
    }
    case TermType::kCosine:
      return {unit(rng), between(0.3, 0.8)};
    case TermType::kSpike:
      return {unit(rng), between(0.3, 1.0)};
    case TermType::kConcave: {
      std::vector<double> p = sorted(2);
      if (unit(rng) < 0.5) std::swap(p[0], p[1]);
      return p;
    }
    case TermType::kDiscrete: {
      const std::vector<double> xs = sorted(3);
      return {xs[0], unit(rng), xs[1], unit(rng), xs[2], unit(rng)};
    }
    default: {
      // A type not listed: its table example, each parameter moved by up to 0.01.
      const TermTypeInfo& info = TermTypeOf(type);
      std::istringstream example(info.example);
      std::vector<double> p;
      for (double v; example >> v;) p.push_back(v + 0.02 * (unit(rng) - 0.5));
      if (info.ordered) std::sort(p.begin(), p.end());
      return p;
    }
  }
}

// Whether x is within `margin` of a point where the shape of `type` may have a kink.
bool NearKink(TermType type, const std::vector<double>& p, double x, double margin) {
  std::vector<double> kinks;
  switch (type) {
    case TermType::kGaussian:
    case TermType::kBell:
    case TermType::kSigmoid:
    case TermType::kSigmoidProduct:
      kinks.push_back(p[0]);  // |x - c| in the bell
      break;
    case TermType::kSShape:
    case TermType::kZShape:
      kinks = {p[0], p[1], 0.5 * (p[0] + p[1])};
      break;
    case TermType::kPiShape:
      kinks = {p[0], p[1], p[2], p[3], 0.5 * (p[0] + p[1]), 0.5 * (p[2] + p[3])};
      break;
    case TermType::kCosine:
      kinks = {p[0] - 0.5 * p[1], p[0] + 0.5 * p[1]};
      break;
    case TermType::kDiscrete:
      kinks = {p[0], p[2], p[4]};
      break;
    case TermType::kSigmoidDifference: {
      kinks = p;
      // |a - b| has a kink where the two sigmoids cross; found by bisection on a sign change.
      auto diff = [&](double t) {
        return 1.0 / (1.0 + std::exp(-p[1] * (t - p[0]))) -
               1.0 / (1.0 + std::exp(-p[2] * (t - p[3])));
      };
      for (double t = -1.0; t < 2.0; t += 0.001) {
        if ((diff(t) < 0) != (diff(t + 0.001) < 0)) kinks.push_back(t);
      }
      break;
    }
    default:
      kinks = p;
  }
  for (double k : kinks) {
    if (std::abs(x - k) < margin) return true;
  }
  return false;
}

TEST(TermGradient, TheStepsAndTheConsequentsHaveNone) {
  std::set<std::string> without;
  for (const TermTypeInfo& info : TermTypes()) {
    if (info.gradient == nullptr) without.insert(info.name);
  }
  EXPECT_EQ(without,
            (std::set<std::string>{"rectangle", "binary", "constant", "linear", "function"}));
}

// Every type's gradient: the membership's value exactly, and each partial within 1e-6 (relative
// to max(1, |derivative|)) of a central difference, at random points away from its kinks.
TEST(TermGradient, EveryTypeMatchesCentralDifferences) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-0.2, 1.2);
  for (const TermTypeInfo& info : TermTypes()) {
    if (info.gradient == nullptr) continue;
    SCOPED_TRACE(info.name);
    int checked = 0;
    for (int trial = 0; trial < 200; ++trial) {
      std::vector<double> p = RandomParams(info.type, rng);
      ASSERT_FALSE(p.empty());
      const double h = 0.5 + 0.5 * (trial % 3);  // heights 0.5, 1, 1.5
      const double x = unit(rng);
      if (NearKink(info.type, p, x, 1e-3)) continue;
      std::vector<double> d_params(p.size());
      double d_x = 0.0;
      const double value = info.gradient(p.data(), p.size(), h, x, d_params.data(), &d_x);
      EXPECT_EQ(value, info.membership(p.data(), p.size(), h, x));
      const double step = 1e-6;
      for (std::size_t i = 0; i <= p.size(); ++i) {
        std::vector<double> up = p, down = p;
        double xu = x, xd = x;
        if (i < p.size()) {
          up[i] += step;
          down[i] -= step;
        } else {
          xu += step;
          xd -= step;
        }
        const double fd = (info.membership(up.data(), up.size(), h, xu) -
                           info.membership(down.data(), down.size(), h, xd)) /
                          (2.0 * step);
        const double exact = i < p.size() ? d_params[i] : d_x;
        EXPECT_NEAR(exact, fd, 1e-6 * std::max(1.0, std::abs(fd)))
            << "parameter " << i << " of " << p.size() << " (" << p.size() << " = x) at x = " << x;
      }
      ++checked;
    }
    EXPECT_GT(checked, 100);
  }
}

// --- Random systems ---------------------------------------------------------------------------

const std::vector<TermType> kInputTypes = {
    TermType::kTrapezoid,      TermType::kTriangle, TermType::kLeftShoulder,
    TermType::kRightShoulder,  TermType::kGaussian, TermType::kGaussianProduct,
    TermType::kBell,           TermType::kSigmoid,  TermType::kSigmoidDifference,
    TermType::kSigmoidProduct, TermType::kPiShape,  TermType::kSShape,
    TermType::kZShape,         TermType::kRamp,     TermType::kCosine,
    TermType::kConcave,        TermType::kSpike,    TermType::kDiscrete,
    TermType::kSemiEllipse};
const std::vector<TermType> kOutputTypes = {TermType::kTrapezoid,    TermType::kTriangle,
                                            TermType::kLeftShoulder, TermType::kRightShoulder,
                                            TermType::kRamp,         TermType::kDiscrete};

std::string Params(const std::vector<double>& p) {
  std::ostringstream out;
  out.precision(17);
  for (double v : p) out << " " << v;
  return out.str();
}

std::string RandomTerm(const std::string& name, const std::vector<TermType>& types,
                       std::mt19937_64& rng) {
  const TermType type = types[rng() % types.size()];
  return "    term " + name + " " + TermTypeOf(type).name + Params(RandomParams(type, rng)) + "\n";
}

std::string RandomProposition(const std::vector<std::string>& inputs, std::mt19937_64& rng) {
  static const char* kHedges[] = {"",          "",     "",           "very ",
                                  "somewhat ", "not ", "extremely ", "seldom "};
  const std::string& input = inputs[rng() % inputs.size()];
  return input + " is " + kHedges[rng() % 8] + "T" + std::to_string(rng() % 3);
}

// A system over `inputs` (each on [0, 1] with three random terms T0..T2) with output `output`.
std::string RandomSystem(const std::string& name, const std::vector<std::string>& inputs,
                         const std::string& output, bool takagi_sugeno, std::mt19937_64& rng) {
  static const char* kAnd[] = {"min", "prod", "bounded_difference"};
  static const char* kOr[] = {"max", "probor", "bounded_sum"};
  std::ostringstream s;
  s << "system " << name << " {\n  allow gap\n  allow contradiction\n";
  s << "  and " << kAnd[rng() % 3] << "\n  or " << kOr[rng() % 3] << "\n";
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  if (takagi_sugeno) {
    s << "  type tsk\n  defuzzifier " << (rng() % 2 ? "weighted_average" : "weighted_sum") << "\n";
  } else {
    s << "  implication " << (rng() % 2 ? "min" : "prod") << "\n  aggregation max\n"
      << "  defuzzifier centroid exact\n";
  }
  for (const std::string& input : inputs) {
    s << "  input " << input << " [0, 1] {\n";
    for (int t = 0; t < 3; ++t) s << RandomTerm("T" + std::to_string(t), kInputTypes, rng);
    s << "  }\n";
  }
  s << "  output " << output << " [0, 1] {\n";
  for (int t = 0; t < 3; ++t) {
    if (takagi_sugeno) {
      if (t == 2) {
        std::vector<double> c;
        for (std::size_t i = 0; i <= inputs.size(); ++i) c.push_back(unit(rng) - 0.5);
        s << "    term O2 linear" << Params(c) << "\n";
      } else {
        s << "    term O" << t << " constant" << Params({unit(rng)}) << "\n";
      }
    } else {
      s << RandomTerm("O" + std::to_string(t), kOutputTypes, rng);
    }
  }
  s << "  }\n  rules {\n";
  for (int r = 0; r < 6; ++r) {
    std::string antecedent = RandomProposition(inputs, rng);
    const int shape = static_cast<int>(rng() % 3);
    if (shape == 1) antecedent += " and " + RandomProposition(inputs, rng);
    if (shape == 2) antecedent += " or " + RandomProposition(inputs, rng);
    s << "    if " << antecedent << " then " << output << " is O" << (rng() % 3);
    if (rng() % 3 == 0) s << " with " << 0.5 + 0.5 * unit(rng);
    s << "\n";
  }
  s << "  }\n}\n";
  return s.str();
}

// Every parameter of every term of the model.
std::vector<ParameterRef> EveryParameter(const Model& model) {
  std::vector<ParameterRef> refs;
  for (std::size_t s = 0; s < model.systems.size(); ++s) {
    for (int kind = 0; kind < 2; ++kind) {
      const auto& variables = kind ? model.systems[s].outputs : model.systems[s].inputs;
      for (std::size_t v = 0; v < variables.size(); ++v) {
        for (std::size_t t = 0; t < variables[v].terms.size(); ++t) {
          for (std::size_t p = 0; p < variables[v].terms[t].params.size(); ++p) {
            refs.push_back({static_cast<int>(s), kind == 1, static_cast<int>(v),
                            static_cast<int>(t), static_cast<int>(p)});
          }
        }
      }
    }
  }
  return refs;
}

double& ParameterOf(Model& model, const ParameterRef& r) {
  System& system = model.systems[r.system];
  return (r.output ? system.outputs : system.inputs)[r.variable].terms[r.term].params[r.parameter];
}

// The evaluator's outputs for `model` at one row.
std::vector<double> Outputs(const Model& model, const std::vector<double>& row) {
  const CompileResult compiled = Compile(model);
  EXPECT_TRUE(compiled.ok);
  if (!compiled.ok) return {};
  Scratch scratch(compiled.program);
  std::vector<double> out(compiled.program.num_outputs());
  Evaluate(compiled.program, row.data(), out.data(), scratch);
  return out;
}

struct Tally {
  int checked = 0, kinks = 0;
};

// Values equal to the evaluator's, derivatives within 1e-6 of central differences of the evaluator
// (relative to max(1, |difference|)), for every output and parameter at `rows` random rows.
void CheckModel(const std::string& text, int rows, std::mt19937_64& rng, Tally* tally) {
  const RulesFile file = ParseRules(text, "random.rules");
  ASSERT_FALSE(!file.ok()) << text << "\n" << file.diagnostics().front().Header();
  Model model = file.model();
  const std::vector<ParameterRef> refs = EveryParameter(model);
  Differentiator differentiator;
  std::string why;
  ASSERT_TRUE(Differentiator::Build(model, refs, &differentiator, &why)) << why << "\n" << text;
  const CompileResult compiled = Compile(model);
  ASSERT_TRUE(compiled.ok);
  const std::size_t inputs = compiled.program.num_inputs();
  const std::size_t outputs = compiled.program.num_outputs();
  ASSERT_EQ(differentiator.num_inputs(), inputs);
  ASSERT_EQ(differentiator.num_outputs(), outputs);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int r = 0; r < rows; ++r) {
    std::vector<double> row(inputs);
    for (double& x : row) x = unit(rng);
    std::vector<double> value(outputs), jacobian(outputs * refs.size());
    differentiator.Evaluate(row.data(), value.data(), jacobian.data());
    const std::vector<double> expected = Outputs(model, row);
    for (std::size_t o = 0; o < outputs; ++o) {
      if (std::isnan(expected[o])) {
        EXPECT_TRUE(std::isnan(value[o])) << text;
      } else {
        EXPECT_NEAR(value[o], expected[o], 1e-9 * std::max(1.0, std::abs(expected[o]))) << text;
      }
    }
    for (std::size_t j = 0; j < refs.size(); ++j) {
      // Central differences at two steps: where they disagree the steps straddle a kink.
      std::vector<double> fd[2];
      const double steps[2] = {1e-6, 4e-6};
      for (int k = 0; k < 2; ++k) {
        Model up = model, down = model;
        ParameterOf(up, refs[j]) += steps[k];
        ParameterOf(down, refs[j]) -= steps[k];
        const std::vector<double> fu = Outputs(up, row), fl = Outputs(down, row);
        fd[k].resize(outputs);
        for (std::size_t o = 0; o < outputs; ++o) fd[k][o] = (fu[o] - fl[o]) / (2.0 * steps[k]);
      }
      for (std::size_t o = 0; o < outputs; ++o) {
        if (std::isnan(expected[o])) continue;
        const double scale = std::max(1.0, std::abs(fd[0][o]));
        if (!(std::abs(fd[0][o] - fd[1][o]) <= 1e-7 * scale)) {
          ++tally->kinks;
          continue;
        }
        ++tally->checked;
        EXPECT_NEAR(jacobian[o * refs.size() + j], fd[0][o], 1e-6 * scale)
            << "output " << o << ", parameter " << j << " (system " << refs[j].system
            << (refs[j].output ? " output " : " input ") << refs[j].variable << " term "
            << refs[j].term << " [" << refs[j].parameter << "])\n"
            << text;
      }
    }
  }
}

TEST(ModelGradient, RandomMamdaniSystemsChainedMatchCentralDifferences) {
  std::mt19937_64 rng(11);
  Tally tally;
  for (int m = 0; m < 12; ++m) {
    const std::string text = RandomSystem("first", {"a", "b"}, "y", false, rng) +
                             RandomSystem("second", {"y", "c"}, "z", false, rng);
    CheckModel(text, 6, rng, &tally);
  }
  EXPECT_GT(tally.checked, 5000);
  EXPECT_LT(tally.kinks, tally.checked / 50) << tally.kinks << " of " << tally.checked;
}

TEST(ModelGradient, RandomTakagiSugenoSystemsChainedMatchCentralDifferences) {
  std::mt19937_64 rng(12);
  Tally tally;
  for (int m = 0; m < 12; ++m) {
    const std::string text = RandomSystem("first", {"a", "b"}, "y", true, rng) +
                             RandomSystem("second", {"y", "c"}, "z", m % 2 == 0, rng);
    CheckModel(text, 6, rng, &tally);
  }
  EXPECT_GT(tally.checked, 5000);
  EXPECT_LT(tally.kinks, tally.checked / 50) << tally.kinks << " of " << tally.checked;
}

// What has no derivative is refused by name.
std::string WhyNot(const std::string& text, bool every_parameter = true) {
  const RulesFile file = ParseRules(text, "t.rules");
  EXPECT_FALSE(!file.ok()) << file.diagnostics().front().Header();
  Differentiator differentiator;
  std::string why;
  const std::vector<ParameterRef> refs =
      every_parameter ? EveryParameter(file.model()) : std::vector<ParameterRef>{};
  EXPECT_FALSE(Differentiator::Build(file.model(), refs, &differentiator, &why));
  return why;
}

std::string OneSystem(const std::string& settings, const std::string& input_term,
                      const std::string& output_terms) {
  return "system s {\n  allow gap\n  defuzzifier centroid exact\n" + settings +
         "  input x [0, 1] {\n    term A " + input_term +
         "\n    term B trapezoid 0.3 0.6 1 1\n  }\n  output y [0, 1] {\n" + output_terms +
         "  }\n  rules {\n    if x is A then y is L\n    if x is B then y is H\n  }\n}\n";
}
const char* kPiecewise = "    term L triangle 0 0.25 0.5\n    term H triangle 0.5 0.75 1\n";

TEST(ModelGradient, RefusesWhatHasNoDerivativeByName) {
  EXPECT_EQ(WhyNot(OneSystem("", "rectangle 0 0.4", kPiecewise)),
            "term 's.x.A' is a rectangle, a step, which has no derivative");
  EXPECT_EQ(
      WhyNot(OneSystem("  defuzzifier bisector exact\n", "trapezoid 0 0 0.3 0.6", kPiecewise)),
      "output 's.y' is defuzzified by bisector: derivatives need the exact centroid "
      "(resolution 0) or a weighted defuzzifier");
  EXPECT_EQ(WhyNot(OneSystem("  defuzzifier centroid resolution 100\n", "trapezoid 0 0 0.3 0.6",
                             kPiecewise)),
            "output 's.y' is defuzzified by a sampled centroid (resolution 100): derivatives "
            "need the exact centroid (resolution 0) or a weighted defuzzifier");
  EXPECT_EQ(
      WhyNot(OneSystem("  aggregation bounded_sum\n", "trapezoid 0 0 0.3 0.6", kPiecewise)),
      "output 's.y' aggregates with 'bounded_sum': derivatives of the exact centroid need max");
  std::string einstein = OneSystem("  and einstein_product\n", "trapezoid 0 0 0.3 0.6", kPiecewise);
  einstein.replace(einstein.find("if x is A then"), 14, "if x is A and x is B then");
  EXPECT_EQ(WhyNot(einstein),
            "conjunction 'einstein_product' of rule block '' (system 's') has no derivative here: "
            "use min, prod or bounded_difference");
  EXPECT_EQ(
      WhyNot(OneSystem("  type tsk\n  defuzzifier weighted_average\n", "trapezoid 0 0 0.3 0.6",
                       "    term L function \"x * x\"\n    term H constant 1\n")),
      "term 's.y.L' is a function: weighted outputs have derivatives with constant and "
      "linear terms only");
  // An untuned rectangle on an external input needs no derivative.
  const RulesFile fine = ParseRules(OneSystem("", "rectangle 0 0.4", kPiecewise), "t.rules");
  Differentiator differentiator;
  std::string why;
  EXPECT_TRUE(Differentiator::Build(fine.model(), {{0, true, 0, 0, 1}}, &differentiator, &why))
      << why;
}

}  // namespace
}  // namespace terrafis::fis
