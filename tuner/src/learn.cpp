// Grid partition and Wang & Mendel's (1992) rule generation (see learn.h).
#include "terrafis/tuner/learn.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "learn_internal.h"
#include "terrafis/fis/model.h"

namespace terrafis::tuner {
namespace {

using detail::IsRulesName;
using detail::Number;
using detail::VariableText;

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
  std::vector<double> lo, hi;
  if (!detail::CheckLearnData(data, options.input_terms, options.output_terms, "terms", &lo, &hi,
                              error)) {
    return false;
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
  if (!detail::FinishLearned(text, options.system_name, data, rules_text, nullptr, error)) {
    return false;
  }
  if (summary) *summary = std::move(s);
  return true;
}

}  // namespace terrafis::tuner
