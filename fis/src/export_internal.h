// Internals shared by the exporters: the flat tables every export form is written from.
#pragma once

#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "terrafis/fis/diagnostic.h"
#include "terrafis/fis/model.h"

namespace terrafis::fis::detail {

// The evaluator core template (export_core.tfx, embedded at build time) as written, and with its
// @term_ lines expanded from the term-type table (term_types.cpp) and its @@ lines dropped: the
// text the exporters instantiate.
extern const char* const kExportCoreName;
extern const char* const kExportCoreText;
const std::string& CoreTemplate();

struct FlatTerm {
  int type = 0, first_param = 0, n_params = 0, tsk = 0;
  double height = 1.0;
};
struct FlatVar {
  double min = 0, max = 1;
  int slot = 0, clamp = 0, first_term = 0, n_terms = 0;
  int aggregation = 0, defuzzifier = 0, resolution = 0;
  double default_value = 0;
  int lock_previous = 0, first_nan_dep = 0, n_nan_deps = 0, first_act = 0, n_act = 0;
};
struct FlatRule {
  int antecedent = 0, first_consequent = 0, n_consequents = 0;
  double weight = 1.0;
};
struct FlatBlock {
  int conjunction = 0, disjunction = 0, implication = 0, first_rule = 0, n_rules = 0;
};
struct FlatSystem {
  int first_input = 0, n_inputs = 0, first_output = 0, n_outputs = 0, first_block = 0, n_blocks = 0;
};
struct FlatIo {
  std::string name;
  double min = 0, max = 1;
};

struct FlatProgram {
  std::vector<double> params;
  std::vector<FlatTerm> terms;
  std::vector<FlatVar> vars;
  std::vector<int> code;
  std::vector<FlatRule> rules;
  std::vector<FlatBlock> blocks;
  std::vector<FlatSystem> systems;
  std::vector<FlatIo> inputs, outputs;  // the program's inputs and outputs (program.h order)
  int n_slots = 0, n_acts = 0, stack_size = 1, formula_stack = 1;
  bool any_lock_previous = false;
  std::set<std::string> features;  // template sections the program needs
};

// Flattens a checked model; constructs that cannot be exported are reported as errors.
bool Flatten(const Model& model, FlatProgram* out, std::vector<Diagnostic>* diagnostics);

// The core template with only `features` kept and tfx_/TFX_ renamed to prefix_/PREFIX_.
std::string InstantiateCore(const std::set<std::string>& features, std::string_view prefix,
                            std::string_view real_type);

// Every feature the template knows (the runtime keeps them all).
std::set<std::string> AllCoreFeatures();

// The core with every feature and only the includes and macros it needs (no tables, no loader):
// what a test compiles on its own.
std::string CoreAloneText();

}  // namespace terrafis::fis::detail
