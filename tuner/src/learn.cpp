// Grid partition and Wang & Mendel's (1992) rule generation (see learn.h).
#include "terrafis/tuner/learn.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "terrafis/fis/model.h"
#include "terrafis/fis/rules.h"

namespace terrafis::tuner {
namespace {

std::string Number(double v) { return fis::FormatNumber(v); }

bool IsRulesName(const std::string& name) {
  if (name.empty() || !(std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_'))
    return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

std::vector<std::string> TermNames(int n) {
  if (n == 2) return {"LOW", "HIGH"};
  if (n == 3) return {"LOW", "MEDIUM", "HIGH"};
  if (n == 5) return {"VERY_LOW", "LOW", "MEDIUM", "HIGH", "VERY_HIGH"};
  std::vector<std::string> names;
  for (int i = 1; i <= n; ++i) {
    std::string name = "T";  // appended piecewise: `"T" + string&&` trips GCC 12's -Wrestrict
    name += std::to_string(i);
    names.push_back(std::move(name));
  }
  return names;
}

// The N evenly spaced terms of a variable on [lo, hi]: a left shoulder, triangles, a right
// shoulder, each peaking at its centre.
std::vector<fis::Term> GridTerms(double lo, double hi, int n) {
  const std::vector<std::string> names = TermNames(n);
  std::vector<double> c(n);
  for (int i = 0; i < n; ++i) c[i] = i == n - 1 ? hi : lo + (hi - lo) * i / (n - 1);
  std::vector<fis::Term> terms(n);
  for (int i = 0; i < n; ++i) {
    fis::Term& t = terms[i];
    t.name = names[i];
    t.tune = true;
    if (i == 0) {
      t.type = fis::TermType::kLeftShoulder;
      t.params = {c[0], c[1]};
    } else if (i == n - 1) {
      t.type = fis::TermType::kRightShoulder;
      t.params = {c[n - 2], c[n - 1]};
    } else {
      t.type = fis::TermType::kTriangle;
      t.params = {c[i - 1], c[i], c[i + 1]};
    }
  }
  return terms;
}

// The term of highest membership at x (the first of equals) and that membership.
int BestTerm(const std::vector<fis::Term>& terms, double x, double* degree) {
  int best = 0;
  *degree = -1;
  for (std::size_t t = 0; t < terms.size(); ++t) {
    const double mu = fis::Membership(terms[t], x);
    if (mu > *degree) {
      *degree = mu;
      best = static_cast<int>(t);
    }
  }
  return best;
}

std::string VariableText(const char* kind, const std::string& name, double lo, double hi,
                         const std::vector<fis::Term>& terms) {
  std::string out =
      std::string("  ") + kind + " " + name + " [" + Number(lo) + ", " + Number(hi) + "] {\n";
  for (const fis::Term& t : terms) {
    out += "    term " + t.name + " " + fis::ToString(t.type);
    for (double p : t.params) {
      out += ' ';  // appended piecewise: `" " + string&&` trips GCC 12's -Wrestrict
      out += Number(p);
    }
    out += " tune\n";
  }
  return out + "  }\n";
}

}  // namespace

bool GridLearnOptions::IsValid(std::string* why) const {
  if (input_terms < 2 || output_terms < 2) {
    if (why) *why = "a grid needs at least 2 terms per input and on the output";
    return false;
  }
  if (input_terms > 26 || output_terms > 26) {
    if (why) *why = "at most 26 terms per variable";
    return false;
  }
  if (!IsRulesName(system_name)) {
    if (why) *why = "system name '" + system_name + "' is not a .rules name";
    return false;
  }
  return true;
}

std::string LearnSummary::BriefReport() const {
  return std::to_string(samples) + " samples, " + std::to_string(rules) + " rules in " +
         std::to_string(rules) + " of " + std::to_string(cells) + " grid cells, " +
         std::to_string(conflicts) + " conflicting samples resolved by degree";
}

bool LearnGridPartition(const LearnData& data, const GridLearnOptions& options,
                        std::string* rules_text, LearnSummary* summary, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  std::string why;
  if (!options.IsValid(&why)) return fail(why);
  const std::size_t k = data.input_names.size();
  if (k == 0) return fail("no inputs named");
  if (data.inputs.empty()) return fail("no samples");
  if (data.inputs.size() != data.targets.size()) return fail("as many targets as rows are needed");
  std::set<std::string> names;
  for (const std::string& n : data.input_names) {
    if (!IsRulesName(n)) return fail("input name '" + n + "' is not a .rules name");
    if (!names.insert(n).second) return fail("input '" + n + "' is named twice");
  }
  if (!IsRulesName(data.output_name)) {
    return fail("output name '" + data.output_name + "' is not a .rules name");
  }
  if (names.count(data.output_name)) {
    return fail("'" + data.output_name + "' is both an input and the output");
  }
  // Ranges and the number of distinct values, per variable (k inputs, then the output).
  std::vector<double> lo(k + 1, INFINITY), hi(k + 1, -INFINITY);
  std::vector<std::set<double>> distinct(k + 1);
  for (std::size_t i = 0; i < data.inputs.size(); ++i) {
    if (data.inputs[i].size() != k) {
      return fail("row " + std::to_string(i + 1) + " has " + std::to_string(data.inputs[i].size()) +
                  " inputs, expected " + std::to_string(k));
    }
    for (std::size_t v = 0; v <= k; ++v) {
      const double x = v < k ? data.inputs[i][v] : data.targets[i];
      if (!std::isfinite(x)) {
        return fail("row " + std::to_string(i + 1) + ": " +
                    (v < k ? data.input_names[v] : data.output_name) + " is not a finite number");
      }
      lo[v] = std::min(lo[v], x);
      hi[v] = std::max(hi[v], x);
      distinct[v].insert(x);
    }
  }
  for (std::size_t v = 0; v <= k; ++v) {
    const std::string& name = v < k ? data.input_names[v] : data.output_name;
    const int terms = v < k ? options.input_terms : options.output_terms;
    if (!(lo[v] < hi[v])) return fail(name + " takes one value only: no range to partition");
    if (static_cast<int>(distinct[v].size()) < terms) {
      return fail(std::to_string(terms) + " terms are too many for " + name + ": it takes " +
                  std::to_string(distinct[v].size()) + " distinct values in the data");
    }
  }
  std::vector<std::vector<fis::Term>> grid;
  for (std::size_t v = 0; v < k; ++v) grid.push_back(GridTerms(lo[v], hi[v], options.input_terms));
  const std::vector<fis::Term> out_terms = GridTerms(lo[k], hi[k], options.output_terms);

  // Wang–Mendel: each sample proposes the rule of its best terms, of degree the product of its
  // memberships in them; a cell keeps the proposal of highest degree.
  LearnSummary s;
  s.samples = static_cast<int>(data.inputs.size());
  s.cells = 1;
  for (std::size_t v = 0; v < k; ++v) s.cells *= options.input_terms;
  std::map<std::vector<int>, LearnedRule> cells;
  for (std::size_t i = 0; i < data.inputs.size(); ++i) {
    LearnedRule rule;
    rule.degree = 1.0;
    for (std::size_t v = 0; v < k; ++v) {
      double mu = 0;
      rule.antecedent.push_back(BestTerm(grid[v], data.inputs[i][v], &mu));
      rule.degree *= mu;
    }
    double mu = 0;
    rule.consequent = BestTerm(out_terms, data.targets[i], &mu);
    rule.degree *= mu;
    auto [it, inserted] = cells.emplace(rule.antecedent, rule);
    if (inserted) continue;
    if (it->second.consequent != rule.consequent) ++s.conflicts;
    if (rule.degree > it->second.degree) it->second = rule;
  }
  for (const auto& [antecedent, rule] : cells) s.learned.push_back(rule);
  s.rules = static_cast<int>(s.learned.size());

  std::string text = "# Learned by `terrafis learn` from " + std::to_string(s.samples) +
                     " samples: a grid of " + std::to_string(options.input_terms) +
                     " terms per input and " + std::to_string(options.output_terms) +
                     " on the output, one rule per cell with data (Wang & Mendel 1992).\n";
  text += "system " + options.system_name + " {\n  defuzzifier centroid exact\n";
  for (std::size_t v = 0; v < k; ++v) {
    text += VariableText("input", data.input_names[v], lo[v], hi[v], grid[v]);
  }
  text += VariableText("output", data.output_name, lo[k], hi[k], out_terms);
  text += "  table {\n   ";
  for (const std::string& n : data.input_names) {
    text += ' ';
    text += n;
  }
  text += " -> " + data.output_name + "\n";
  for (const LearnedRule& rule : s.learned) {
    text += "   ";
    for (std::size_t v = 0; v < k; ++v) {
      text += ' ';
      text += grid[v][rule.antecedent[v]].name;
    }
    text += " -> " + out_terms[rule.consequent].name + "\n";
  }
  text += "  }\n}\n";
  // In the formatter's layout (columns aligned), as `terrafis fmt` would write it.
  const fis::RulesFile file = fis::ParseRules(text, options.system_name + ".rules");
  if (!file.ok()) return fail("internal: the learned system does not read back");
  if (rules_text) *rules_text = file.Format();
  if (summary) *summary = std::move(s);
  return true;
}

}  // namespace terrafis::tuner
