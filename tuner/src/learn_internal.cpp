// What the learners share (see learn_internal.h).
#include "learn_internal.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"

namespace terrafis::tuner::detail {

std::string Number(double v) { return fis::FormatNumber(v); }

bool IsRulesName(const std::string& name) {
  if (name.empty() || !(std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_'))
    return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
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

bool CheckLearnData(const LearnData& data, int min_distinct_inputs, int min_distinct_output,
                    const std::string& terms_word, std::vector<double>* lo_out,
                    std::vector<double>* hi_out, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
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
    const int needed = v < k ? min_distinct_inputs : min_distinct_output;
    if (!(lo[v] < hi[v])) return fail(name + " takes one value only: no range to partition");
    if (static_cast<int>(distinct[v].size()) < needed) {
      return fail(std::to_string(needed) + " " + terms_word + " are too many for " + name +
                  ": it takes " + std::to_string(distinct[v].size()) +
                  " distinct values in the data");
    }
  }
  *lo_out = std::move(lo);
  *hi_out = std::move(hi);
  return true;
}

bool FinishLearned(const std::string& text, const std::string& name, const LearnData& data,
                   std::string* formatted, double* rmse, std::string* error) {
  const fis::RulesFile file = fis::ParseRules(text, name + ".rules");
  if (!file.ok()) {
    if (error) {
      *error =
          "internal: the learned system does not read back: " + file.diagnostics().front().Header();
    }
    return false;
  }
  if (rmse != nullptr) {
    const fis::CompileResult compiled = fis::Compile(file.model());
    if (!compiled.ok) {
      if (error) *error = "internal: the learned system does not compile";
      return false;
    }
    fis::Scratch scratch(compiled.program);
    std::vector<double> out(compiled.program.num_outputs());
    double sum = 0.0;
    for (std::size_t i = 0; i < data.inputs.size(); ++i) {
      fis::Evaluate(compiled.program, data.inputs[i].data(), out.data(), scratch);
      const double e = out[0] - data.targets[i];
      sum += e * e;
    }
    *rmse = std::sqrt(sum / static_cast<double>(data.inputs.size()));
  }
  // In the formatter's layout (columns aligned), as `terrafis fmt` would write it.
  if (formatted) *formatted = file.Format();
  return true;
}

}  // namespace terrafis::tuner::detail
