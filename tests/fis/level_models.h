// Test systems whose output clip levels are set directly by the inputs, and random concave output
// terms for them: shared by the fast-path tests of the exact defuzzifiers (closed-form centroid,
// plateau maxima), which compare each fast path with the general walk on the same sets.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <initializer_list>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "../../fis/src/eval_program.h"
#include "terrafis/fis/model.h"
#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"

namespace terrafis::fis::test_support {

inline Term MakeTerm(const std::string& name, TermType type, std::vector<double> params,
                     double height = 1.0) {
  Term t;
  t.name = name;
  t.type = type;
  t.params = std::move(params);
  t.height = height;
  return t;
}

// How RandomConcaveTerms draws: the number of shape kinds (8; 9 adds a second chance of a
// triangle) and how often the first and last terms are shoulders.
struct TermMix {
  int kinds = 8;
  double shoulder_probability = 0.5;
};

// Output terms over supports [q_i, q_{i+span}] of sorted points q (span 2: at most two overlap at
// any x; span 3: three), a random concave shape on each: trapezoids, triangles, rectangles,
// shoulders, ramps (first or last only: their support is open), heights below 1, near-vertical
// and vertical sides. The range may cut the first and last supports.
inline std::vector<Term> RandomConcaveTerms(std::mt19937_64& rng, int n, int span, double lo,
                                            double hi, TermMix mix = {}) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> q(n + span);
  for (double& x : q) x = lo - 1.0 + (hi - lo + 2.0) * u(rng);
  std::sort(q.begin(), q.end());
  std::vector<Term> terms;
  for (int i = 0; i < n; ++i) {
    const double a = q[i], d = q[i + span];
    double b = a + (d - a) * u(rng), c = a + (d - a) * u(rng);
    if (b > c) std::swap(b, c);
    const int kind = static_cast<int>(rng() % mix.kinds);
    if (kind == 6) b = a + 1e-5 * (d - a);  // near-vertical rising side
    if (kind == 7) c = d;                   // vertical falling side
    const double height = u(rng) < 0.3 ? 0.3 + 0.7 * u(rng) : 1.0;
    const std::string name = "t" + std::to_string(i);
    if (i == 0 && u(rng) < mix.shoulder_probability) {
      terms.push_back(MakeTerm(name, TermType::kLeftShoulder, {c, d}, height));
    } else if (i == n - 1 && u(rng) < mix.shoulder_probability) {
      terms.push_back(MakeTerm(name, TermType::kRightShoulder, {a, b}, height));
    } else if (kind == 0 || kind == 8) {
      terms.push_back(MakeTerm(name, TermType::kTriangle, {a, b, d}, height));
    } else if (kind == 1) {
      terms.push_back(MakeTerm(name, TermType::kRectangle, {a, d}, height));
    } else if (kind == 2 && i == n - 1) {
      terms.push_back(MakeTerm(name, TermType::kRamp, {a, b}, height));
    } else if (kind == 2 && i == 0) {
      terms.push_back(MakeTerm(name, TermType::kRamp, {d, c}, height));
    } else {
      terms.push_back(MakeTerm(name, TermType::kTrapezoid, {a, b, c, d}, height));
    }
  }
  return terms;
}

// One input per output term, X_i with term "on" = right shoulder 0 1, so that the clip level of
// output term i is X_i on [0, 1] (when it fires): rows set the levels directly. `extra_terms` are
// added to the output without any rule naming them (they never fire, so the aggregated set is the
// same, but they change which evaluation path the compiler picks).
inline Model LevelModel(const std::vector<Term>& out_terms, double lo, double hi,
                        DefuzzifierType type, const std::vector<Term>& extra_terms = {}) {
  System s;
  s.name = "levels";
  Variable out;
  out.name = "y";
  out.min = lo;
  out.max = hi;
  out.terms = out_terms;
  out.terms.insert(out.terms.end(), extra_terms.begin(), extra_terms.end());
  out.defuzzifier.type = type;
  out.defuzzifier.resolution = 0;
  out.default_value = -7.5;
  RuleBlock block;
  block.implication = TNorm::kMinimum;
  for (std::size_t i = 0; i < out_terms.size(); ++i) {
    Variable in;
    in.name = "x" + std::to_string(i);
    in.min = 0;
    in.max = 1;
    in.terms.push_back(MakeTerm("on", TermType::kRightShoulder, {0, 1}));
    s.inputs.push_back(in);
    Rule r;
    r.antecedent.variable.index = static_cast<int>(i);
    r.antecedent.term = 0;
    Consequent c;
    c.output = 0;
    c.term = static_cast<int>(i);
    r.consequents.push_back(c);
    block.rules.push_back(r);
  }
  s.outputs.push_back(out);
  s.blocks.push_back(block);
  Model m;
  m.source_name = "levels";
  m.systems.push_back(s);
  return m;
}

// The models of the shipped rules/ files named, then that of the system `text` (as kept.rules):
// what the row-function tests compare with the general path. A file that does not read is a test
// failure (and is left out).
inline std::vector<Model> ShippedModelsAnd(std::initializer_list<const char*> files,
                                           const std::string& text) {
  std::vector<Model> models;
  for (const char* file : files) {
    const RulesFile f = ReadRulesFile(std::string(TERRAFIS_SOURCE_DIR) + "/rules/" + file);
    EXPECT_TRUE(f.ok()) << FormatAll(f.diagnostics());
    if (f.ok()) models.push_back(f.model());
  }
  const RulesFile f = ParseRules(text, "kept.rules");
  EXPECT_TRUE(f.ok()) << FormatAll(f.diagnostics());
  if (f.ok()) models.push_back(f.model());
  return models;
}

// The plain reference program of `program`'s model (CompileOptions::fast_paths = false): what
// the fast-path tests compare with, bit for bit.
inline Program ReferenceProgram(const Program& program) {
  CompileOptions options;
  options.fast_paths = false;
  CompileResult r = Compile(program.model(), options);
  EXPECT_TRUE(r.ok) << FormatAll(r.diagnostics);
  return r.program;
}

}  // namespace terrafis::fis::test_support
