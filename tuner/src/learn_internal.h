// Internal: what the learners of learn.h share: the data's checks and ranges, .rules names and
// numbers, a variable's text, and the RMSE of a written system on the data.
#pragma once

#include <string>
#include <vector>

#include "terrafis/fis/model.h"
#include "terrafis/tuner/learn.h"

namespace terrafis::tuner::detail {

bool IsRulesName(const std::string& name);
std::string Number(double v);

// Checks `data` (inputs named, .rules names, rows as wide as the names, finite values, every
// variable with a spread and at least `min_distinct` distinct values) and gives each variable's
// range: lo[v], hi[v] for the inputs v < k, then the output at k. False with `error` otherwise;
// `terms_word` names what needs the distinct values in that message ("terms", "clusters").
bool CheckLearnData(const LearnData& data, int min_distinct_inputs, int min_distinct_output,
                    const std::string& terms_word, std::vector<double>* lo, std::vector<double>* hi,
                    std::string* error);

// "  input NAME [lo, hi] {\n    term T type p… tune\n  }\n" (`kind`: "input" or "output").
std::string VariableText(const char* kind, const std::string& name, double lo, double hi,
                         const std::vector<fis::Term>& terms);

// Parses `text` and puts it in the formatter's layout; false with `error` when it does not read
// back (an internal error) or `rmse` (if given) cannot be measured: the root mean square error of
// its output on `data`.
bool FinishLearned(const std::string& text, const std::string& name, const LearnData& data,
                   std::string* formatted, double* rmse, std::string* error);

}  // namespace terrafis::tuner::detail
