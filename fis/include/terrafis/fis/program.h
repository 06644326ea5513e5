// The compiled, immutable form of a model and its evaluator.
//
// Compile() flattens every system of a model into contiguous arrays (no virtual calls on the hot
// path). A Program is immutable and shared between threads; each thread evaluates with its own
// Scratch (and, for outputs that keep their previous value, its own State). Evaluate() allocates
// nothing and never throws.
//
// Inputs are the file's external inputs (those not produced by an earlier system), in order of
// first appearance; outputs are every output variable of every system, in file order.
//
// NaN rule: an output is NaN when any input its rules read (directly or through a chained system)
// is NaN; other outputs are unaffected. Out-of-range inputs are evaluated as the membership
// functions say, unless the variable is marked `clamp`.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "terrafis/fis/diagnostic.h"
#include "terrafis/fis/model.h"

namespace terrafis::fis {

namespace detail {
struct ProgramData;
}

struct VariableInfo {
  std::string name;
  double min = 0.0;
  double max = 1.0;
};

class Program {
 public:
  Program();
  std::size_t num_inputs() const;
  std::size_t num_outputs() const;
  const std::vector<VariableInfo>& inputs() const;
  const std::vector<VariableInfo>& outputs() const;
  int FindInput(const std::string& name) const;   // -1 when absent
  int FindOutput(const std::string& name) const;  // -1 when absent
  const Model& model() const;                     // the model it was compiled from

  const detail::ProgramData& data() const { return *data_; }

 private:
  friend struct detail::ProgramData;
  std::shared_ptr<const detail::ProgramData> data_;
};

// Compiles a checked model. Constructs that cannot be compiled are reported in `diagnostics` and
// give std::nullopt-like empty result (ok == false).
struct CompileResult {
  bool ok = false;
  Program program;
  std::vector<Diagnostic> diagnostics;
};
CompileResult Compile(const Model& model);

// How to compile. The default is the fast program; `fast_paths = false` compiles the plain
// reference program every fast path must equal bit for bit: rows go through the general row loop
// only (no one-row functions for plain, maxima or direct programs, no lanes), ramps are evaluated
// as terms (no ramp tables), weighted outputs sum over the consequents (no direct sums), and the
// scale-centroid, maxima-plateau and rule-grid shortcuts are not built. It stays the reference
// program through UpdateTermParameters(). For tests and for checking a suspected fast-path bug.
struct CompileOptions {
  bool fast_paths = true;
  bool IsValid(std::string* why) const;
};
CompileResult Compile(const Model& model, const CompileOptions& options);

// Gives a compiled program the term parameters (Term::params and Term::height) of `tuned` without
// recompiling it: what depends on them (the sampled membership tables of `resolution N` outputs,
// the intervals and linear pieces of exact ones) is refreshed, everything else is kept, so the
// result evaluates exactly like Compile(tuned).program. For a tuner, which evaluates thousands of
// parameter sets of one model.
//
// `tuned` must be program.model() with only term parameters changed: same systems, variables and
// terms, same term types, parameter counts and formulas (checked); its rules, operators, ranges
// and names are not read (the program keeps its own). Returns false and leaves the program as it
// was when the term layout differs or the parameters are ones Compile() rejects; compile `tuned`
// afresh then.
//
// Copy-on-write: a Program shares its compiled data with its copies; when the data is shared, the
// update first makes `program` a private copy, so copies held elsewhere (other threads evaluating
// them) keep their parameters. Scratch and State objects made for `program` stay valid. As with
// any object, `program` itself must not be evaluated by another thread while it is updated.
bool UpdateTermParameters(Program& program, const Model& tuned);

// Per-thread working memory of an evaluation; sized once for a program.
class Scratch {
 public:
  explicit Scratch(const Program& program);
  ~Scratch();
  Scratch(Scratch&&) noexcept;
  Scratch& operator=(Scratch&&) noexcept;
  void* data() { return buffer_; }

 private:
  void* buffer_ = nullptr;
  std::size_t size_ = 0;
};

// Caller-owned state of outputs that return their previous value when no rule fired.
class State {
 public:
  explicit State(const Program& program);
  void Reset();
  std::span<double> previous() { return previous_; }

 private:
  std::vector<double> previous_;
};

// One row: inputs[num_inputs()] → outputs[num_outputs()]. `state` may be null when no output
// locks its previous value (then such outputs behave as if there were no previous value).
void Evaluate(const Program& program, const double* inputs, double* outputs, Scratch& scratch,
              State* state = nullptr) noexcept;

// Many rows, row-major: inputs[rows][num_inputs()], outputs[rows][num_outputs()]; rows are
// evaluated in order (state carries from one row to the next).
void EvaluateBatch(const Program& program, const double* inputs, std::size_t rows, double* outputs,
                   Scratch& scratch, State* state = nullptr) noexcept;

// What happened in one evaluation, for `terrafis eval --explain`: not on the hot path.
struct Explanation {
  struct InputDegrees {
    std::string system, variable;
    double value;
    std::vector<std::pair<std::string, double>> degrees;  // term → membership
  };
  struct FiredRule {
    std::string system, block, text;
    double degree;  // activation degree after weight
  };
  struct OutputSet {
    std::string system, variable;
    std::vector<std::pair<std::string, double>> activations;  // term → aggregated activation
    std::vector<std::pair<double, double>> samples;           // (x, aggregated membership)
    double value;
    bool no_rule_fired;
  };
  std::vector<InputDegrees> inputs;
  std::vector<FiredRule> rules;
  std::vector<OutputSet> outputs;
};
Explanation Explain(const Program& program, const double* inputs, State* state = nullptr);

}  // namespace terrafis::fis
