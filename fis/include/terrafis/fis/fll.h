// Reading fuzzylite's FLL format (fuzzylite 6.0) into the semantic model.
//
// One FLL file is one fuzzylite Engine: it becomes a Model with one System whose rule blocks keep
// their order. Term classes map to TermType (an extra trailing parameter is the term's height, as
// fuzzylite reads it), `Centroid 200` to resolution 200 (100 when not written, fuzzylite's
// default), `lock-range` to Variable::clamp, `lock-previous` to Variable::lock_previous; rules are
// parsed with fuzzylite's precedence (`and` binds tighter than `or`, both left-associative).
// Errors come as `file:line:col: error: message`; malformed input never crashes the reader.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "terrafis/fis/diagnostic.h"
#include "terrafis/fis/model.h"

namespace terrafis::fis {

struct FllReadResult {
  bool ok = false;  // no errors; `model` is complete
  Model model;
  std::vector<Diagnostic> diagnostics;
};

// `file_name` is used in messages and as Model::source_name.
FllReadResult ReadFll(std::string_view text, const std::string& file_name);

// fuzzylite 6.0 hedges a rule's conclusions cumulatively: Consequent::modify applies each
// conclusion's hedges to the one degree in place, so `then a is very X and b is Y` gives b the
// degree very(d) too. This holds for every format fuzzylite reads (FLL, FIS, FCL); the model gives
// each consequent its own hedges. Importers of fuzzylite-semantics text call
// AccumulateConsequentHedges on every rule (ReadFll does); writers call
// SeparateConsequentHedges on a copy and refuse the rule when it returns false (its hedges cannot
// be written so that fuzzylite evaluates them as the model does).
void AccumulateConsequentHedges(Rule& rule);
bool SeparateConsequentHedges(Rule& rule);

}  // namespace terrafis::fis
