// Flattens a checked Model into the constant tables that every export form is written from
// (generated C/C++ and the .tfp image share them, and the evaluator core in export_core.tfx walks
// them). Anything the core cannot evaluate exactly like the engine is reported here as an error.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <string>

#include "export_internal.h"
#include "formula.h"
#include "terrafis/fis/term_types.h"

namespace terrafis::fis::detail {
namespace {

// Opcodes, as in the core template.
enum { kOpEnd, kOpProp, kOpAct, kOpAnd, kOpOr, kOpNot };
enum { kFEnd, kFNum, kFVar, kFInput, kFX, kFFn1, kFFn2 };

bool IsPiecewiseLinear(TermType type) { return TermTypeOf(type).piecewise_linear; }

bool IsTskTerm(TermType type) { return TermTypeOf(type).consequent; }

class Flattener {
 public:
  Flattener(const Model& model, FlatProgram* out, std::vector<Diagnostic>* diagnostics)
      : model_(model), out_(*out), diagnostics_(*diagnostics) {}

  bool Run();

 private:
  void Error(SourcePos pos, const std::string& message) {
    Diagnostic d;
    d.severity = Severity::kError;
    d.file = model_.source_name;
    d.pos = pos;
    d.message = message;
    diagnostics_.push_back(std::move(d));
    ok_ = false;
  }
  int AddTerm(const Term& term, const System& system, bool single_system_inputs);
  void Expression(const struct Expression& e, const System& system, int depth,
                  std::set<int>* reads);
  bool Formula(const std::string& text, SourcePos pos, std::set<int>* reads);

  const Model& model_;
  FlatProgram& out_;
  std::vector<Diagnostic>& diagnostics_;
  bool ok_ = true;
  // Per system: flat var index of its inputs and outputs.
  std::vector<int> input_var_, output_var_;
  std::vector<int> term_base_;               // flat term index of each var's first term
  std::map<std::string, int> slot_by_name_;  // for formulas: the file's quantities
  int max_depth_ = 0;
  std::set<int>* act_refs_ = nullptr;  // outputs whose activation the current rule reads
  const System* current_ = nullptr;
};

// The engine's formula compiler (formula.h) parses Function terms, so that both read a formula the
// same way; its postfix program is re-encoded for the core. The engine's function codes are
// internal to it, so they are learnt once by compiling one probe formula per function.
struct FormulaCodes {
  std::map<int, int> unary, binary;  // engine function code → core function id
};

const FormulaCodes& EngineFormulaCodes() {
  static const FormulaCodes codes = [] {
    FormulaCodes c;
    static const char* const kUnary[] = {
        "-x",      "!x",      "acos(x)",  "asin(x)",  "atan(x)",  "ceil(x)",  "cos(x)",  "cosh(x)",
        "exp(x)",  "fabs(x)", "floor(x)", "log(x)",   "log10(x)", "round(x)", "sin(x)",  "sinh(x)",
        "sqrt(x)", "tan(x)",  "tanh(x)",  "log1p(x)", "acosh(x)", "asinh(x)", "atanh(x)"};
    static const char* const kBinary[] = {
        "x+x",     "x-x",     "x*x",      "x/x",      "x%x",        "x^x",
        "x and x", "x or x",  "gt(x,x)",  "ge(x,x)",  "eq(x,x)",    "neq(x,x)",
        "le(x,x)", "lt(x,x)", "min(x,x)", "max(x,x)", "atan2(x,x)", "fmod(x,x)"};
    const SlotResolver none = [](std::string_view) { return -1; };
    auto learn = [&](const char* text, int id, std::map<int, int>* into, FormulaOp::Code code) {
      Formula f;
      std::string error;
      std::size_t offset = 0;
      if (!CompileFormula(text, none, &f, &error, &offset)) return;
      for (const FormulaOp& op : f.ops) {
        if (op.code == code) into->emplace(op.function, id);
      }
    };
    for (int i = 0; i < 23; ++i) learn(kUnary[i], i, &c.unary, FormulaOp::kUnary);
    for (int i = 0; i < 18; ++i) learn(kBinary[i], i, &c.binary, FormulaOp::kBinary);
    return c;
  }();
  return codes;
}

bool Flattener::Formula(const std::string& text, SourcePos pos, std::set<int>* reads) {
  // Names: the system's own inputs (as it sees them), then any output, then any input; own
  // inputs are encoded past the slots.
  const int n_slots = out_.n_slots;
  const SlotResolver resolve = [&](std::string_view name) -> int {
    for (std::size_t i = 0; i < current_->inputs.size(); ++i) {
      if (current_->inputs[i].name == name) return n_slots + input_var_[i];
    }
    auto it = slot_by_name_.find(std::string(name));
    return it == slot_by_name_.end() ? -1 : it->second;
  };
  detail::Formula f;
  std::string error;
  std::size_t offset = 0;
  if (!CompileFormula(text, resolve, &f, &error, &offset)) {
    Error(pos, "in the formula \"" + text + "\": " + error);
    return false;
  }
  const FormulaCodes& codes = EngineFormulaCodes();
  for (const FormulaOp& op : f.ops) {
    switch (op.code) {
      case FormulaOp::kConst:
        out_.code.push_back(kFNum);
        out_.code.push_back(static_cast<int>(out_.params.size()));
        out_.params.push_back(op.value);
        break;
      case FormulaOp::kVar:
        if (op.slot >= n_slots) {
          out_.code.push_back(kFInput);
          out_.code.push_back(op.slot - n_slots);
        } else {
          out_.code.push_back(kFVar);
          out_.code.push_back(op.slot);
          reads->insert(op.slot);
        }
        break;
      case FormulaOp::kX:
        out_.code.push_back(kFX);
        out_.code.push_back(0);
        break;
      case FormulaOp::kUnary:
      case FormulaOp::kBinary: {
        const auto& table = op.code == FormulaOp::kUnary ? codes.unary : codes.binary;
        auto it = table.find(op.function);
        if (it == table.end()) {
          Error(pos, "the formula \"" + text + "\" uses a function the exporter cannot translate");
          return false;
        }
        out_.code.push_back(op.code == FormulaOp::kUnary ? kFFn1 : kFFn2);
        out_.code.push_back(it->second);
        break;
      }
    }
  }
  out_.code.push_back(kFEnd);
  out_.code.push_back(0);
  out_.formula_stack = std::max(out_.formula_stack, f.max_stack);
  return true;
}

int Flattener::AddTerm(const Term& term, const System& system, bool) {
  FlatTerm t;
  t.type = static_cast<int>(term.type);
  t.height = term.height;
  t.first_param = static_cast<int>(out_.params.size());
  out_.features.insert(ToString(term.type));
  if (term.type == TermType::kFunction) {
    // The formula's postfix program lives in code[]; its one parameter is the offset.
    out_.params.push_back(0.0);
    t.n_params = 1;
    int at = t.first_param;
    int offset = static_cast<int>(out_.code.size());
    std::set<int> reads;
    if (Formula(term.formula, term.pos, &reads)) out_.params[at] = offset;
    out_.features.insert("function");
  } else {
    int expected = ParameterCount(term.type);
    if (expected >= 0 && static_cast<int>(term.params.size()) != expected) {
      Error(term.pos, "term '" + term.name + "' has " + std::to_string(term.params.size()) +
                          " parameters, " + ToString(term.type) + " takes " +
                          std::to_string(expected));
    }
    if (term.type == TermType::kDiscrete && (term.params.size() < 2 || term.params.size() % 2))
      Error(term.pos, "discrete term '" + term.name + "' needs x y pairs");
    if (term.type == TermType::kLinear && term.params.size() < system.inputs.size())
      Error(term.pos, "linear term '" + term.name + "' needs one coefficient per input");
    out_.params.insert(out_.params.end(), term.params.begin(), term.params.end());
    t.n_params = static_cast<int>(term.params.size());
  }
  out_.terms.push_back(t);
  return static_cast<int>(out_.terms.size() - 1);
}

void Flattener::Expression(const struct Expression& e, const System& system, int depth,
                           std::set<int>* reads) {
  using Kind = fis::Expression::Kind;
  max_depth_ = std::max(max_depth_, depth + 1);
  switch (e.kind) {
    case Kind::kProposition: {
      std::vector<Hedge> hedges = e.hedges;
      int term = e.term;
      auto any = std::find(hedges.begin(), hedges.end(), Hedge::kAny);
      if (any != hedges.end()) {
        hedges.erase(any, hedges.end());
        term = -1;
      }
      int var = e.variable.output ? output_var_[e.variable.index] : input_var_[e.variable.index];
      const Variable& v =
          e.variable.output ? system.outputs[e.variable.index] : system.inputs[e.variable.index];
      if (!v.enabled) {
        // fuzzylite: a proposition on a disabled variable is 0, hedges and all.
        out_.code.insert(out_.code.end(), {kOpProp, var, -2, 0});
        return;
      }
      if (e.variable.output && term < 0) term = -1;
      out_.code.push_back(e.variable.output && term >= 0 ? kOpAct : kOpProp);
      out_.code.push_back(var);
      out_.code.push_back(term < 0 ? -1 : term_base_[var] + term);
      out_.code.push_back(static_cast<int>(hedges.size()));
      for (Hedge h : hedges) {
        out_.code.push_back(static_cast<int>(h));
        out_.features.insert(std::string("hedge_") + ToString(h));
      }
      if (e.variable.output && term >= 0) {
        out_.features.insert("act");
        act_refs_->insert(e.variable.index);
      } else if (term >= 0) {
        reads->insert(out_.vars[var].slot);
      }
      return;
    }
    case Kind::kAnd:
    case Kind::kOr:
      if (e.children.size() != 2) {
        Error(e.pos, "malformed rule expression");
        return;
      }
      Expression(e.children[0], system, depth, reads);
      Expression(e.children[1], system, depth + 1, reads);
      out_.code.push_back(e.kind == Kind::kAnd ? kOpAnd : kOpOr);
      return;
    case Kind::kNot:
      if (e.children.size() != 1) {
        Error(e.pos, "malformed rule expression");
        return;
      }
      Expression(e.children[0], system, depth, reads);
      out_.code.push_back(kOpNot);
      return;
  }
}

bool Flattener::Run() {
  // The program's inputs: every system input that no earlier system produces, by first appearance.
  std::map<std::string, int> external, produced;  // name → slot (produced: output index)
  std::vector<std::string> output_names;
  for (const System& s : model_.systems) {
    for (const Variable& v : s.inputs) {
      if (produced.count(v.name) || external.count(v.name)) continue;
      external[v.name] = static_cast<int>(out_.inputs.size());
      out_.inputs.push_back({v.name, v.min, v.max});
    }
    for (const Variable& v : s.outputs) {
      produced[v.name] = static_cast<int>(output_names.size());
      output_names.push_back(v.name);
    }
  }
  const int n_in = static_cast<int>(out_.inputs.size());
  out_.n_slots = n_in + static_cast<int>(output_names.size());
  for (auto& [name, slot] : external) slot_by_name_[name] = slot;
  for (auto& [name, index] : produced) slot_by_name_[name] = n_in + index;

  std::map<std::string, int> produced_so_far;
  int next_output = 0;
  for (const System& s : model_.systems) {
    FlatSystem fs;
    current_ = &s;
    input_var_.clear();
    output_var_.clear();
    fs.first_input = static_cast<int>(out_.vars.size());
    fs.n_inputs = static_cast<int>(s.inputs.size());
    for (const Variable& v : s.inputs) {
      FlatVar fv;
      fv.min = v.min;
      fv.max = v.max;
      fv.clamp = v.clamp ? 1 : 0;
      auto p = produced_so_far.find(v.name);
      fv.slot = p != produced_so_far.end() ? p->second : external.at(v.name);
      input_var_.push_back(static_cast<int>(out_.vars.size()));
      out_.vars.push_back(fv);
    }
    fs.first_output = static_cast<int>(out_.vars.size());
    fs.n_outputs = static_cast<int>(s.outputs.size());
    for (const Variable& v : s.outputs) {
      FlatVar fv;
      fv.min = v.min;
      fv.max = v.max;
      fv.clamp = v.clamp ? 1 : 0;
      fv.slot = n_in + next_output++;
      fv.aggregation = static_cast<int>(v.aggregation);
      fv.defuzzifier = static_cast<int>(v.defuzzifier.type);
      fv.resolution = v.defuzzifier.resolution;
      fv.default_value = v.default_value;
      fv.lock_previous = v.lock_previous ? 1 : 0;
      if (v.lock_previous) out_.any_lock_previous = true;
      if (!v.enabled) fv.defuzzifier = -1;  // evaluates to NaN
      if (!(v.min <= v.max) || !std::isfinite(v.min) || !std::isfinite(v.max))
        Error(v.pos, "output '" + v.name + "' needs a finite range");
      output_var_.push_back(static_cast<int>(out_.vars.size()));
      out_.outputs.push_back({v.name, v.min, v.max});
      out_.vars.push_back(fv);
    }
    // The formulas of this system see its own outputs too (fuzzylite reads their current value).
    // Terms, variable by variable.
    term_base_.resize(out_.vars.size());
    for (int k = 0; k < fs.n_inputs + fs.n_outputs; ++k) {
      int var = fs.first_input + k;
      const Variable& v = k < fs.n_inputs ? s.inputs[k] : s.outputs[k - fs.n_inputs];
      term_base_[var] = static_cast<int>(out_.terms.size());
      out_.vars[var].first_term = term_base_[var];
      out_.vars[var].n_terms = static_cast<int>(v.terms.size());
      for (const Term& t : v.terms) AddTerm(t, s, true);
    }

    // Rules.
    std::vector<std::set<int>> reads(s.outputs.size()), refs(s.outputs.size());
    std::vector<std::set<TNorm>> implications(s.outputs.size());
    std::vector<int> act_count(s.outputs.size(), 0);
    fs.first_block = static_cast<int>(out_.blocks.size());
    for (const RuleBlock& b : s.blocks) {
      if (!b.enabled) continue;
      FlatBlock fb;
      fb.conjunction = static_cast<int>(b.conjunction);
      fb.disjunction = static_cast<int>(b.disjunction);
      fb.implication = static_cast<int>(b.implication);
      fb.first_rule = static_cast<int>(out_.rules.size());
      out_.features.insert(std::string("tnorm_") + ToString(b.conjunction));
      out_.features.insert(std::string("snorm_") + ToString(b.disjunction));
      for (const Rule& r : b.rules) {
        FlatRule fr;
        fr.weight = r.weight;
        fr.antecedent = static_cast<int>(out_.code.size());
        std::set<int> rule_reads, rule_refs;
        act_refs_ = &rule_refs;
        max_depth_ = 0;
        Expression(r.antecedent, s, 0, &rule_reads);
        out_.code.push_back(kOpEnd);
        out_.stack_size = std::max(out_.stack_size, max_depth_);
        fr.first_consequent = static_cast<int>(out_.code.size());
        fr.n_consequents = 0;
        for (const Consequent& c : r.consequents) {
          if (c.output < 0 || c.output >= fs.n_outputs || c.term < 0 ||
              c.term >= static_cast<int>(s.outputs[c.output].terms.size())) {
            Error(c.pos, "malformed consequent");
            continue;
          }
          if (!s.outputs[c.output].enabled) continue;
          ++fr.n_consequents;
          int var = output_var_[c.output];
          out_.code.push_back(var);
          out_.code.push_back(term_base_[var] + c.term);
          out_.code.push_back(static_cast<int>(c.hedges.size()));
          for (Hedge h : c.hedges) {
            if (h == Hedge::kAny) Error(c.pos, "'any' cannot qualify a consequent");
            out_.code.push_back(static_cast<int>(h));
            out_.features.insert(std::string("hedge_") + ToString(h));
          }
          reads[c.output].insert(rule_reads.begin(), rule_reads.end());
          refs[c.output].insert(rule_refs.begin(), rule_refs.end());
          implications[c.output].insert(b.implication);
          ++act_count[c.output];
        }
        out_.rules.push_back(fr);
      }
      fb.n_rules = static_cast<int>(out_.rules.size()) - fb.first_rule;
      out_.blocks.push_back(fb);
    }
    fs.n_blocks = static_cast<int>(out_.blocks.size()) - fs.first_block;

    // Outputs: activation regions, defuzzifier checks, NaN dependencies.
    for (int k = 0; k < fs.n_outputs; ++k) {
      const Variable& v = s.outputs[k];
      FlatVar& fv = out_.vars[output_var_[k]];
      fv.first_act = out_.n_acts;
      fv.n_act = act_count[k];
      out_.n_acts += act_count[k];
      DefuzzifierType d = v.defuzzifier.type;
      bool weighted = d == DefuzzifierType::kWeightedAverage || d == DefuzzifierType::kWeightedSum;
      // The NaN rule: the inputs its rules read, through chained activations too.
      std::set<int> deps, seen;
      std::vector<int> todo{k};
      while (!todo.empty()) {
        int j = todo.back();
        todo.pop_back();
        if (!seen.insert(j).second) continue;
        deps.insert(reads[j].begin(), reads[j].end());
        todo.insert(todo.end(), refs[j].begin(), refs[j].end());
      }
      if (weighted) {
        out_.features.insert("weighted");
        bool all_tsk = std::all_of(v.terms.begin(), v.terms.end(),
                                   [](const Term& t) { return IsTskTerm(t.type); });
        bool tsk = v.defuzzifier.weighted == WeightedType::kTakagiSugeno ||
                   (v.defuzzifier.weighted == WeightedType::kAutomatic && all_tsk);
        for (int t = 0; t < fv.n_terms; ++t) {
          out_.terms[fv.first_term + t].tsk = tsk ? 1 : 0;
          const Term& term = v.terms[t];
          if (term.type == TermType::kLinear) {
            for (int i = 0; i < fs.n_inputs; ++i) deps.insert(out_.vars[fs.first_input + i].slot);
          }
        }
        if (!tsk) out_.features.insert("tsukamoto");
      } else {
        out_.features.insert("mamdani");
        if (act_count[k] > 0 && implications[k].count(TNorm::kNone))
          Error(v.pos, "output '" + v.name + "' is defuzzified by " + ToString(d) +
                           " but a rule block concluding it has no implication operator");
        if (v.aggregation == SNorm::kNone)
          Error(v.pos, "output '" + v.name + "' is defuzzified by " + ToString(d) +
                           " but has no aggregation operator");
        out_.features.insert(std::string("snorm_") + ToString(v.aggregation));
        for (const RuleBlock& b : s.blocks) {
          if (b.enabled) out_.features.insert(std::string("tnorm_") + ToString(b.implication));
        }
        if (v.defuzzifier.resolution < 0) {
          Error(v.pos, "output '" + v.name + "' has a negative defuzzifier resolution");
        } else if (v.defuzzifier.resolution == 0) {
          out_.features.insert("exact");
          for (const Term& t : v.terms) {
            if (!IsPiecewiseLinear(t.type)) {
              Error(t.pos, std::string("exact ") + ToString(d) + " of output '" + v.name +
                               "' needs piecewise-linear terms; '" + t.name + "' is " +
                               ToString(t.type) + " (use 'resolution N')");
            }
          }
          for (TNorm impl : implications[k]) {
            if (impl != TNorm::kMinimum && impl != TNorm::kAlgebraicProduct) {
              Error(v.pos, "exact defuzzification of output '" + v.name +
                               "' needs min or prod implication, not " + ToString(impl) +
                               "; give a resolution");
            }
          }
          bool sum = v.aggregation == SNorm::kUnboundedSum || v.aggregation == SNorm::kBoundedSum;
          if (!sum && !(v.aggregation == SNorm::kMaximum && implications[k].size() <= 1)) {
            Error(v.pos, "exact defuzzification of output '" + v.name +
                             "' needs max, bounded_sum or unbounded_sum aggregation (max with one "
                             "implication operator); give a resolution");
          }
        } else if (d == DefuzzifierType::kCentroid) {
          out_.features.insert("sampled_centroid");
        } else if (d == DefuzzifierType::kBisector) {
          out_.features.insert("sampled_bisector");
        } else {
          out_.features.insert("sampled_maxima");
        }
      }
      fv.first_nan_dep = static_cast<int>(out_.code.size());
      fv.n_nan_deps = static_cast<int>(deps.size());
      out_.code.insert(out_.code.end(), deps.begin(), deps.end());
    }
    for (int k = 0; k < fs.n_outputs; ++k)
      produced_so_far[s.outputs[k].name] = out_.vars[output_var_[k]].slot;
    out_.systems.push_back(fs);
  }
  if (out_.features.count("sampled_centroid") || out_.features.count("sampled_bisector") ||
      out_.features.count("sampled_maxima"))
    out_.features.insert("sampled");
  out_.n_acts = std::max(out_.n_acts, 1);
  return ok_;
}

}  // namespace

bool Flatten(const Model& model, FlatProgram* out, std::vector<Diagnostic>* diagnostics) {
  *out = FlatProgram();
  if (model.systems.empty()) {
    Diagnostic d;
    d.file = model.source_name;
    d.message = "nothing to export: the file has no system";
    diagnostics->push_back(d);
    return false;
  }
  return Flattener(model, out, diagnostics).Run();
}

}  // namespace terrafis::fis::detail
