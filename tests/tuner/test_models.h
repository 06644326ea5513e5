// Models built in code for the tuner tests: Table 2 of Howard et al. (2001) with the membership
// functions of rules/traversability_table2.rules, so the tests do not depend on the parser.
#pragma once

#include <string>
#include <vector>

#include "terrafis/fis/model.h"
#include "terrafis/fis/program.h"
#include "terrafis/tuner/labeled_set.h"

namespace terrafis::tuner::testing {

inline fis::Term Trapezoid(std::string name, double a, double b, double c, double d,
                           bool tune = false) {
  fis::Term t;
  t.name = std::move(name);
  t.type = fis::TermType::kTrapezoid;
  t.params = {a, b, c, d};
  t.tune = tune;
  return t;
}

inline fis::Expression Is(int input, int term) {
  fis::Expression e;
  e.kind = fis::Expression::Kind::kProposition;
  e.variable.index = input;
  e.term = term;
  return e;
}

inline fis::Expression And(fis::Expression a, fis::Expression b) {
  fis::Expression e;
  e.kind = fis::Expression::Kind::kAnd;
  e.children = {std::move(a), std::move(b)};
  return e;
}

// roughness SMOOTH/ROUGH/ROCKY (input 0) x slope FLAT/SLOPED/STEEP (input 1) -> traversability
// LOW/MEDIUM/HIGH on 0..10, exact centroid; the six input terms are marked `tune`.
inline fis::Model TableTwo() {
  fis::System s;
  s.name = "traversability";
  fis::Variable roughness;
  roughness.name = "roughness";
  roughness.tune = true;
  roughness.terms = {Trapezoid("SMOOTH", 0, 0, 0.25, 0.45),
                     Trapezoid("ROUGH", 0.25, 0.45, 0.55, 0.75),
                     Trapezoid("ROCKY", 0.55, 0.75, 1, 1)};
  fis::Variable slope;
  slope.name = "slope";
  slope.tune = true;
  slope.terms = {Trapezoid("FLAT", 0, 0, 0.15, 0.35), Trapezoid("SLOPED", 0.15, 0.35, 0.55, 0.75),
                 Trapezoid("STEEP", 0.55, 0.75, 1, 1)};
  fis::Variable out;
  out.name = "traversability";
  out.min = 0;
  out.max = 10;
  out.terms = {Trapezoid("LOW", 0, 0, 2, 4), Trapezoid("MEDIUM", 2, 4, 6, 8),
               Trapezoid("HIGH", 6, 8, 10, 10)};
  out.defuzzifier.type = fis::DefuzzifierType::kCentroid;
  out.defuzzifier.resolution = 0;
  s.inputs = {roughness, slope};
  s.outputs = {out};
  // Table 2: rows slope, columns roughness; 0 LOW, 1 MEDIUM, 2 HIGH.
  const int table[3][3] = {{2, 1, 0}, {2, 1, 0}, {0, 0, 0}};
  fis::RuleBlock block;
  for (int sl = 0; sl < 3; ++sl) {
    for (int r = 0; r < 3; ++r) {
      fis::Rule rule;
      rule.antecedent = And(Is(1, sl), Is(0, r));
      fis::Consequent c;
      c.output = 0;
      c.term = table[sl][r];
      rule.consequents = {c};
      block.rules.push_back(rule);
    }
  }
  s.blocks = {block};
  fis::Model model;
  model.source_name = "table2";
  model.systems = {s};
  return model;
}

// A set over a grid of (roughness, slope) with no labels yet.
inline LabeledSet Grid(int per_axis) {
  LabeledSet set;
  set.feature_names = {"roughness", "slope"};
  for (int i = 0; i < per_axis; ++i) {
    for (int j = 0; j < per_axis; ++j) {
      Sample s;
      // Appended piecewise: `string&& + string&&` trips a GCC 12 -Wrestrict false positive.
      s.id = "g";
      s.id += std::to_string(i);
      s.id += '_';
      s.id += std::to_string(j);
      s.features = {(i + 0.5) / per_axis, (j + 0.5) / per_axis};
      set.samples.push_back(s);
    }
  }
  return set;
}

// Labels the set with `truth`'s output (its first), both phases; the features are in the order of
// the compiled program's inputs.
inline void LabelWith(const fis::Model& truth, LabeledSet* set) {
  fis::CompileResult compiled = fis::Compile(truth);
  if (!compiled.ok) return;
  fis::Scratch scratch(compiled.program);
  std::vector<double> out(compiled.program.num_outputs());
  for (Sample& s : set->samples) {
    fis::Evaluate(compiled.program, s.features.data(), out.data(), scratch);
    s.label_raw = s.label_processed = out[0];
  }
}

}  // namespace terrafis::tuner::testing
