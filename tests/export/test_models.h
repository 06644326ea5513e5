// Small models built in code for the export tests: every construct the exporter handles, without
// depending on a reader (the .rules and .fll files are tested through their readers as well).
#pragma once

#include <string>
#include <vector>

#include "terrafis/fis/model.h"

namespace terrafis::fis::testing {

inline Term T(std::string name, TermType type, std::vector<double> params, double height = 1.0) {
  Term t;
  t.name = std::move(name);
  t.type = type;
  t.params = std::move(params);
  t.height = height;
  return t;
}

inline Variable V(std::string name, double min, double max, std::vector<Term> terms) {
  Variable v;
  v.name = std::move(name);
  v.min = min;
  v.max = max;
  v.terms = std::move(terms);
  return v;
}

inline Expression P(int input, int term, std::vector<Hedge> hedges = {}, bool output = false) {
  Expression e;
  e.kind = Expression::Kind::kProposition;
  e.variable.output = output;
  e.variable.index = input;
  e.term = term;
  e.hedges = std::move(hedges);
  return e;
}
inline Expression And(Expression a, Expression b) {
  Expression e;
  e.kind = Expression::Kind::kAnd;
  e.children = {std::move(a), std::move(b)};
  return e;
}
inline Expression Or(Expression a, Expression b) {
  Expression e;
  e.kind = Expression::Kind::kOr;
  e.children = {std::move(a), std::move(b)};
  return e;
}
inline Expression Not(Expression a) {
  Expression e;
  e.kind = Expression::Kind::kNot;
  e.children = {std::move(a)};
  return e;
}
inline Rule R(Expression antecedent, int output, int term, double weight = 1.0,
              std::vector<Hedge> hedges = {}) {
  Rule r;
  r.antecedent = std::move(antecedent);
  Consequent c;
  c.output = output;
  c.term = term;
  c.hedges = std::move(hedges);
  r.consequents.push_back(c);
  r.weight = weight;
  return r;
}

// Howard et al. (2001)-style traversability: slope × roughness → traversability, Mamdani.
inline System Traversability(int resolution,
                             DefuzzifierType defuzzifier = DefuzzifierType::kCentroid) {
  System s;
  s.name = "traversability";
  s.inputs.push_back(V("slope", 0, 1,
                       {T("FLAT", TermType::kLeftShoulder, {0.1, 0.3}),
                        T("SLOPED", TermType::kTrapezoid, {0.1, 0.3, 0.5, 0.7}),
                        T("STEEP", TermType::kRightShoulder, {0.5, 0.7})}));
  s.inputs.push_back(V("roughness", 0, 1,
                       {T("SMOOTH", TermType::kTriangle, {0, 0, 0.5}),
                        T("ROUGH", TermType::kTriangle, {0.2, 0.5, 0.8}),
                        T("ROCKY", TermType::kTriangle, {0.5, 1, 1})}));
  Variable out =
      V("traversability", 0, 10,
        {T("LOW", TermType::kTrapezoid, {0, 0, 2, 4}), T("MEDIUM", TermType::kTriangle, {3, 5, 7}),
         T("HIGH", TermType::kTrapezoid, {6, 8, 10, 10})});
  out.defuzzifier.type = defuzzifier;
  out.defuzzifier.resolution = resolution;
  out.default_value = 5;
  s.outputs.push_back(out);
  RuleBlock b;
  const int table[3][3] = {{2, 1, 0}, {2, 1, 0}, {0, 0, 0}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) b.rules.push_back(R(And(P(0, i), P(1, j)), 0, table[i][j]));
  b.rules.push_back(R(Or(P(0, 2, {Hedge::kVery}), Not(P(1, 0, {Hedge::kSomewhat}))), 0, 0, 0.5));
  s.blocks.push_back(b);
  return s;
}

}  // namespace terrafis::fis::testing
