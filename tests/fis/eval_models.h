// Small models built in code for the evaluator tests: Howard et al. (2001) Table 2 and the chained
// Table 1 -> Table 2 system, with round-numbered trapezoids so that results can be computed by
// hand.
#pragma once

#include <string>
#include <vector>

#include "terrafis/fis/model.h"

namespace terrafis::fis::testing {

inline Term Trap(const std::string& name, double a, double b, double c, double d) {
  Term t;
  t.name = name;
  t.type = TermType::kTrapezoid;
  t.params = {a, b, c, d};
  return t;
}

inline Variable Var(const std::string& name, double min, double max, std::vector<Term> terms) {
  Variable v;
  v.name = name;
  v.min = min;
  v.max = max;
  v.terms = std::move(terms);
  return v;
}

inline Expression Prop(int variable, int term, bool output = false) {
  Expression e;
  e.kind = Expression::Kind::kProposition;
  e.variable.index = variable;
  e.variable.output = output;
  e.term = term;
  return e;
}

inline Expression Join(Expression::Kind kind, Expression a, Expression b) {
  Expression e;
  e.kind = kind;
  e.children.push_back(std::move(a));
  e.children.push_back(std::move(b));
  return e;
}

inline Rule MakeRule(Expression antecedent, int output, int term, double weight = 1.0) {
  Rule r;
  r.antecedent = std::move(antecedent);
  Consequent c;
  c.output = output;
  c.term = term;
  r.consequents.push_back(c);
  r.weight = weight;
  return r;
}

// Table 2 of Howard et al. (2001): slope FLAT/SLOPED/STEEP x roughness SMOOTH/ROUGH/ROCKY ->
// traversability LOW/MEDIUM/HIGH on 0..10; normalised inputs on 0..1.
inline System Table2System(int resolution) {
  System s;
  s.name = "traversability";
  s.inputs.push_back(Var("slope", 0, 1,
                         {Trap("FLAT", 0, 0, 0.2, 0.4), Trap("SLOPED", 0.2, 0.4, 0.6, 0.8),
                          Trap("STEEP", 0.6, 0.8, 1, 1)}));
  s.inputs.push_back(Var("roughness", 0, 1,
                         {Trap("SMOOTH", 0, 0, 0.2, 0.4), Trap("ROUGH", 0.2, 0.4, 0.6, 0.8),
                          Trap("ROCKY", 0.6, 0.8, 1, 1)}));
  Variable out =
      Var("traversability", 0, 10,
          {Trap("LOW", 0, 0, 2, 4), Trap("MEDIUM", 2, 4, 6, 8), Trap("HIGH", 6, 8, 10, 10)});
  out.defuzzifier.type = DefuzzifierType::kCentroid;
  out.defuzzifier.resolution = resolution;
  s.outputs.push_back(out);
  RuleBlock block;
  block.name = "table2";
  // rows: slope; columns: roughness; cells: traversability term (LOW 0, MEDIUM 1, HIGH 2)
  const int table[3][3] = {{2, 1, 0}, {2, 1, 0}, {0, 0, 0}};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      block.rules.push_back(
          MakeRule(Join(Expression::Kind::kAnd, Prop(0, i), Prop(1, j)), 0, table[i][j]));
    }
  }
  s.blocks.push_back(block);
  return s;
}

inline Model Table2Model(int resolution) {
  Model m;
  m.source_name = "table2";
  m.systems.push_back(Table2System(resolution));
  return m;
}

// Table 1 of Howard et al. (2001) (rocks -> roughness) chained into Table 2 by the name
// `roughness`.
inline Model ChainedModel(int resolution) {
  System r;
  r.name = "roughness";
  r.inputs.push_back(
      Var("small_rocks", 0, 1, {Trap("FEW", 0, 0, 0.2, 0.5), Trap("MANY", 0.2, 0.5, 1, 1)}));
  r.inputs.push_back(
      Var("large_rocks", 0, 1, {Trap("FEW", 0, 0, 0.2, 0.5), Trap("MANY", 0.2, 0.5, 1, 1)}));
  r.inputs.push_back(
      Var("separation", 0, 1, {Trap("CLOSE", 0, 0, 0.3, 0.6), Trap("FAR", 0.3, 0.6, 1, 1)}));
  Variable out = Var("roughness", 0, 1,
                     {Trap("SMOOTH", 0, 0, 0.2, 0.4), Trap("ROUGH", 0.2, 0.4, 0.6, 0.8),
                      Trap("ROCKY", 0.6, 0.8, 1, 1)});
  out.defuzzifier.resolution = resolution;
  r.outputs.push_back(out);
  RuleBlock block;
  block.name = "table1";
  using K = Expression::Kind;
  block.rules.push_back(
      MakeRule(Join(K::kAnd, Prop(0, 0), Prop(1, 0)), 0, 0));  // FEW FEW -> SMOOTH
  block.rules.push_back(
      MakeRule(Join(K::kAnd, Prop(0, 1), Prop(1, 0)), 0, 1));  // MANY FEW -> ROUGH
  block.rules.push_back(
      MakeRule(Join(K::kAnd, Prop(1, 1), Prop(2, 1)), 0, 1));  // MANY FAR -> ROUGH
  block.rules.push_back(
      MakeRule(Join(K::kAnd, Prop(1, 1), Prop(2, 0)), 0, 2));  // MANY CLOSE -> ROCKY
  r.blocks.push_back(block);
  Model m;
  m.source_name = "chained";
  m.systems.push_back(r);
  System t = Table2System(resolution);
  t.inputs.erase(t.inputs.begin() + 1);  // roughness comes from the first system
  // Re-add roughness as input 1 with the same terms (it must stay at index 1 for the rules).
  t.inputs.push_back(Var("roughness", 0, 1,
                         {Trap("SMOOTH", 0, 0, 0.2, 0.4), Trap("ROUGH", 0.2, 0.4, 0.6, 0.8),
                          Trap("ROCKY", 0.6, 0.8, 1, 1)}));
  m.systems.push_back(t);
  return m;
}

}  // namespace terrafis::fis::testing
