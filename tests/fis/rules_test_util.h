// Helpers shared by the .rules language tests: parsing with a fixed name, diagnostics as text and
// a structural comparison of models (everything that affects evaluation; positions, spans and
// rule texts are left out).
#pragma once

#include <cmath>
#include <string>
#include <string_view>

#include "terrafis/fis/rules.h"

namespace terrafis::fis::testing {

inline RulesFile Parse(std::string_view text) { return ParseRules(text, "t.rules"); }

// Every diagnostic's header line ("t.rules:3:5: error: …"), one per line.
inline std::string Headers(const RulesFile& file) {
  std::string out;
  for (const Diagnostic& d : file.diagnostics()) {
    if (!out.empty()) out += '\n';
    out += d.Header();
  }
  return out;
}

inline bool SameNumber(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

// The first difference between two models, or "" when they evaluate alike.
inline std::string ModelDifference(const Model& a, const Model& b);

namespace detail_test {

inline std::string Diff(const std::string& where, const std::string& what) {
  return where + ": " + what;
}

inline std::string ExpressionDifference(const Expression& a, const Expression& b,
                                        const std::string& where) {
  if (a.kind != b.kind) return Diff(where, "expression kind");
  if (a.kind == Expression::Kind::kProposition) {
    if (!(a.variable == b.variable)) return Diff(where, "variable");
    if (a.hedges != b.hedges) return Diff(where, "hedges");
    if (a.term != b.term) return Diff(where, "term");
    return {};
  }
  if (a.children.size() != b.children.size()) return Diff(where, "children");
  for (std::size_t i = 0; i < a.children.size(); ++i) {
    std::string d =
        ExpressionDifference(a.children[i], b.children[i], where + "." + std::to_string(i));
    if (!d.empty()) return d;
  }
  return {};
}

inline std::string VariableDifference(const Variable& a, const Variable& b,
                                      const std::string& where) {
  if (a.name != b.name) return Diff(where, "name " + a.name + " vs " + b.name);
  if (a.description != b.description) return Diff(where, "description");
  if (!SameNumber(a.min, b.min) || !SameNumber(a.max, b.max)) return Diff(where, "range");
  if (a.enabled != b.enabled || a.clamp != b.clamp || a.tune != b.tune) return Diff(where, "flags");
  if (a.aggregation != b.aggregation) return Diff(where, "aggregation");
  if (a.defuzzifier.type != b.defuzzifier.type ||
      a.defuzzifier.resolution != b.defuzzifier.resolution ||
      a.defuzzifier.weighted != b.defuzzifier.weighted) {
    return Diff(where, "defuzzifier");
  }
  if (!SameNumber(a.default_value, b.default_value) || a.lock_previous != b.lock_previous) {
    return Diff(where, "default");
  }
  if (a.terms.size() != b.terms.size()) return Diff(where, "term count");
  for (std::size_t t = 0; t < a.terms.size(); ++t) {
    const Term& x = a.terms[t];
    const Term& y = b.terms[t];
    const std::string w = where + ".term " + x.name;
    if (x.name != y.name || x.type != y.type || x.formula != y.formula || x.tune != y.tune ||
        !SameNumber(x.height, y.height) || x.params.size() != y.params.size()) {
      return Diff(w, "differs");
    }
    for (std::size_t p = 0; p < x.params.size(); ++p) {
      if (!SameNumber(x.params[p], y.params[p])) return Diff(w, "parameter " + std::to_string(p));
    }
  }
  return {};
}

}  // namespace detail_test

inline std::string ModelDifference(const Model& a, const Model& b) {
  using detail_test::Diff;
  if (a.systems.size() != b.systems.size()) return "system count";
  for (std::size_t s = 0; s < a.systems.size(); ++s) {
    const System& x = a.systems[s];
    const System& y = b.systems[s];
    const std::string where = "system " + x.name;
    if (x.name != y.name || x.description != y.description || x.type != y.type) {
      return Diff(where, "header");
    }
    if (x.inputs.size() != y.inputs.size() || x.outputs.size() != y.outputs.size()) {
      return Diff(where, "variable count");
    }
    for (std::size_t v = 0; v < x.inputs.size(); ++v) {
      std::string d = detail_test::VariableDifference(x.inputs[v], y.inputs[v], where + ".input");
      if (!d.empty()) return d;
    }
    for (std::size_t v = 0; v < x.outputs.size(); ++v) {
      std::string d =
          detail_test::VariableDifference(x.outputs[v], y.outputs[v], where + ".output");
      if (!d.empty()) return d;
    }
    if (x.blocks.size() != y.blocks.size()) return Diff(where, "block count");
    for (std::size_t k = 0; k < x.blocks.size(); ++k) {
      const RuleBlock& p = x.blocks[k];
      const RuleBlock& q = y.blocks[k];
      const std::string w = where + ".block " + std::to_string(k);
      if (p.name != q.name || p.description != q.description || p.enabled != q.enabled ||
          p.conjunction != q.conjunction || p.disjunction != q.disjunction ||
          p.implication != q.implication || p.rules.size() != q.rules.size()) {
        return Diff(w, "header");
      }
      for (std::size_t r = 0; r < p.rules.size(); ++r) {
        const Rule& m = p.rules[r];
        const Rule& n = q.rules[r];
        const std::string wr = w + ".rule " + std::to_string(r);
        if (!SameNumber(m.weight, n.weight)) return Diff(wr, "weight");
        std::string d = detail_test::ExpressionDifference(m.antecedent, n.antecedent, wr);
        if (!d.empty()) return d;
        if (m.consequents.size() != n.consequents.size()) return Diff(wr, "consequent count");
        for (std::size_t c = 0; c < m.consequents.size(); ++c) {
          if (m.consequents[c].output != n.consequents[c].output ||
              m.consequents[c].term != n.consequents[c].term ||
              m.consequents[c].hedges != n.consequents[c].hedges) {
            return Diff(wr, "consequent " + std::to_string(c));
          }
        }
      }
    }
  }
  return {};
}

}  // namespace terrafis::fis::testing
