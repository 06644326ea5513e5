// Small models built in code for the export tests: every construct the exporter handles, without
// depending on a reader (the .rules and .fll files are tested through their readers as well).
#pragma once

#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "terrafis/fis/model.h"
#include "terrafis/fis/term_types.h"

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

// Two chained systems: traversability feeds `speed`, which keeps its previous value when no rule
// fires and uses hedges, weights, not, prod/probor, a sampled bisector and a clamped input.
inline Model Chained() {
  Model m;
  m.source_name = "chained";
  System first = Traversability(0);
  first.outputs[0].default_value = std::numeric_limits<double>::quiet_NaN();
  first.inputs[0].clamp = true;
  m.systems.push_back(first);
  System s;
  s.name = "speed";
  s.inputs.push_back(V("traversability", 0, 10,
                       {T("POOR", TermType::kRamp, {6, 2}), T("GOOD", TermType::kRamp, {4, 8})}));
  s.inputs.push_back(
      V("battery", 0, 1,
        {T("LOW", TermType::kZShape, {0.1, 0.4}), T("FULL", TermType::kSShape, {0.3, 0.9})}));
  Variable out =
      V("speed", 0, 2,
        {T("CRAWL", TermType::kGaussian, {0.2, 0.2}), T("CRUISE", TermType::kBell, {1.0, 0.3, 2.0}),
         T("FAST", TermType::kSigmoid, {1.6, 12.0}, 0.9)});
  out.defuzzifier.type = DefuzzifierType::kBisector;
  out.defuzzifier.resolution = 200;
  out.lock_previous = true;
  out.default_value = 0.0;
  out.clamp = true;
  s.outputs.push_back(out);
  Variable mode =
      V("mode", -1, 1,
        {T("BACK", TermType::kTriangle, {-1, -1, 0}), T("FWD", TermType::kTriangle, {0, 1, 1})});
  mode.defuzzifier.type = DefuzzifierType::kMeanOfMaximum;
  mode.defuzzifier.resolution = 0;
  mode.lock_previous = true;
  s.outputs.push_back(mode);
  RuleBlock b;
  b.conjunction = TNorm::kAlgebraicProduct;
  b.disjunction = SNorm::kAlgebraicSum;
  b.implication = TNorm::kAlgebraicProduct;
  b.rules.push_back(R(And(P(0, 1), P(1, 1, {Hedge::kVery})), 0, 2));
  b.rules.push_back(R(Or(P(0, 0, {Hedge::kExtremely}), P(1, 0)), 0, 0, 0.8));
  b.rules.push_back(R(And(Not(P(0, 0)), P(1, 1, {Hedge::kSeldom})), 0, 1, 1.0, {Hedge::kSomewhat}));
  b.rules.push_back(R(P(1, 1, {Hedge::kNot}), 1, 0));
  b.rules.push_back(R(P(0, 1), 1, 1, 0.7));
  s.blocks.push_back(b);
  m.systems.push_back(s);
  return m;
}

// Takagi-Sugeno with linear and constant consequents (weighted sum) and a Tsukamoto output.
inline Model Sugeno() {
  Model m;
  m.source_name = "sugeno";
  System s;
  s.name = "sugeno";
  s.type = SystemType::kTakagiSugeno;
  s.inputs.push_back(
      V("a", -1, 1, {T("NEG", TermType::kSigmoid, {0, -6}), T("POS", TermType::kSigmoid, {0, 6})}));
  s.inputs.push_back(V("b", 0, 4,
                       {T("LOW", TermType::kTrapezoid, {0, 0, 1, 3}),
                        T("HIGH", TermType::kTrapezoid, {1, 3, 4, 4})}));
  Variable y = V("y", -10, 10,
                 {T("L1", TermType::kLinear, {2, -1, 0.5}), T("C", TermType::kConstant, {3}),
                  T("L2", TermType::kLinear, {-1, 0.25, 1})});
  y.defuzzifier.type = DefuzzifierType::kWeightedSum;
  y.aggregation = SNorm::kNone;
  s.outputs.push_back(y);
  Variable z = V("z", 0, 1,
                 {T("UP", TermType::kRamp, {0.1, 0.9}), T("DOWN", TermType::kRamp, {0.9, 0.2}),
                  T("CC", TermType::kConcave, {0.3, 0.6})});
  z.defuzzifier.type = DefuzzifierType::kWeightedAverage;
  z.aggregation = SNorm::kNone;
  s.outputs.push_back(z);
  RuleBlock b;
  b.conjunction = TNorm::kMinimum;
  b.disjunction = SNorm::kMaximum;
  b.implication = TNorm::kNone;
  b.rules.push_back(R(And(P(0, 0), P(1, 0)), 0, 0));
  b.rules.push_back(R(Or(P(0, 1), P(1, 0)), 0, 1, 0.6));
  b.rules.push_back(R(And(P(0, 1), P(1, 1)), 0, 2));
  b.rules.push_back(R(P(0, 0), 1, 0));
  b.rules.push_back(R(P(1, 1, {Hedge::kVery}), 1, 1));
  b.rules.push_back(R(And(P(0, 1), P(1, 0)), 1, 2));
  s.blocks.push_back(b);
  m.systems.push_back(s);
  return m;
}

// Every shape type of the term-type table (terrafis/fis/term_types.h) with its example
// parameters: one input x_NAME on [0, 1] per type, whose term A (some with a height below 1)
// concludes its own triangle of the exact-centroid output y. A type added to the table is
// exported and compared with the engine through this model without further code. (The Tsukamoto
// inverses are exercised by the sugeno model and fuzzylite's examples: the exporter refuses some
// of them in single precision.)
inline Model EveryShape() {
  Model m;
  m.source_name = "every_shape";
  System s;
  s.name = "every_shape";
  std::vector<const TermTypeInfo*> shapes;
  for (const TermTypeInfo& info : TermTypes()) {
    if (!info.consequent) shapes.push_back(&info);
  }
  std::vector<Term> y_terms;
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    std::istringstream in(shapes[i]->example);
    std::vector<double> params;
    for (double v; in >> v;) params.push_back(v);
    s.inputs.push_back(V(std::string("x_") + shapes[i]->name, 0, 1,
                         {T("A", shapes[i]->type, params, i % 3 == 2 ? 0.8 : 1.0)}));
    const double c = static_cast<double>(i) / static_cast<double>(shapes.size() - 1);
    y_terms.push_back(T("T" + std::to_string(i), TermType::kTriangle, {c - 0.1, c, c + 0.1}));
  }
  Variable y = V("y", 0, 1, y_terms);
  y.defuzzifier.type = DefuzzifierType::kCentroid;
  y.defuzzifier.resolution = 0;
  s.outputs.push_back(y);
  RuleBlock b;
  b.conjunction = TNorm::kMinimum;
  b.disjunction = SNorm::kMaximum;
  b.implication = TNorm::kMinimum;
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    b.rules.push_back(R(P(static_cast<int>(i), 0), 0, static_cast<int>(i)));
  }
  s.blocks.push_back(b);
  m.systems.push_back(s);
  return m;
}

}  // namespace terrafis::fis::testing
