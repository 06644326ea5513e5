// Exact derivatives of a model's outputs with respect to term parameters (see gradient.h): the
// model is evaluated on jets (a value and its derivatives with respect to a chunk of kChunk
// parameters), one pass per chunk, with the evaluator's semantics (eval.cpp) for everything that
// has a derivative.
#include "terrafis/fis/gradient.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "eval_internal.h"
#include "terrafis/fis/program.h"
#include "terrafis/fis/term_types.h"

namespace terrafis::fis {
namespace {

using detail::ApplyHedge;
using detail::FlBound;
using detail::IsLE;
using detail::IsNaN;
using detail::kMachEps;
using detail::kNaN;

constexpr int kChunk = 8;

// A value and its derivatives with respect to the parameters of the current chunk.
struct Jet {
  double v = 0.0;
  double d[kChunk] = {};
  Jet() = default;
  Jet(double value) : v(value) {}  // NOLINT: a constant mixes freely with jets
};

Jet Constant(double value) { return Jet(value); }
double ValueOf(const Jet& x) { return x.v; }

Jet operator+(const Jet& a, const Jet& b) {
  Jet r;
  r.v = a.v + b.v;
  for (int k = 0; k < kChunk; ++k) r.d[k] = a.d[k] + b.d[k];
  return r;
}
Jet operator-(const Jet& a, const Jet& b) {
  Jet r;
  r.v = a.v - b.v;
  for (int k = 0; k < kChunk; ++k) r.d[k] = a.d[k] - b.d[k];
  return r;
}
Jet operator*(const Jet& a, const Jet& b) {
  Jet r;
  r.v = a.v * b.v;
  for (int k = 0; k < kChunk; ++k) r.d[k] = a.d[k] * b.v + a.v * b.d[k];
  return r;
}
Jet operator/(const Jet& a, const Jet& b) {
  Jet r;
  r.v = a.v / b.v;
  for (int k = 0; k < kChunk; ++k) r.d[k] = (a.d[k] - r.v * b.d[k]) / b.v;
  return r;
}
Jet operator*(const Jet& a, double s) {
  Jet r;
  r.v = a.v * s;
  for (int k = 0; k < kChunk; ++k) r.d[k] = a.d[k] * s;
  return r;
}
Jet operator*(double s, const Jet& a) { return a * s; }
Jet operator+(const Jet& a, double s) {
  Jet r = a;
  r.v += s;
  return r;
}
Jet operator-(double s, const Jet& a) {
  Jet r;
  r.v = s - a.v;
  for (int k = 0; k < kChunk; ++k) r.d[k] = -a.d[k];
  return r;
}
Jet Sqrt(const Jet& a) {
  Jet r;
  r.v = std::sqrt(a.v);
  const double f = r.v > 0.0 ? 0.5 / r.v : 0.0;  // a kink at 0
  for (int k = 0; k < kChunk; ++k) r.d[k] = a.d[k] * f;
  return r;
}
// fuzzylite's NaN-ignoring min and max (FlMin, FlMax), on values.
Jet JetMin(const Jet& a, const Jet& b) { return a.v < b.v ? a : (IsNaN(b.v) ? a : b); }
Jet JetMax(const Jet& a, const Jet& b) { return a.v > b.v ? a : (IsNaN(b.v) ? a : b); }

// The chunk of parameters a pass differentiates: [first, first + count).
struct Chunk {
  int first = 0;
  int count = 0;
  int Slot(int parameter) const {
    return parameter >= first && parameter < first + count ? parameter - first : -1;
  }
};

bool IsDifferentiableTNorm(TNorm norm) {
  return norm == TNorm::kMinimum || norm == TNorm::kAlgebraicProduct ||
         norm == TNorm::kBoundedDifference;
}
bool IsDifferentiableSNorm(SNorm norm) {
  return norm == SNorm::kMaximum || norm == SNorm::kAlgebraicSum || norm == SNorm::kBoundedSum;
}

Jet ApplyTNorm(TNorm norm, const Jet& a, const Jet& b) {
  switch (norm) {
    case TNorm::kMinimum:
      return JetMin(a, b);
    case TNorm::kAlgebraicProduct:
      return a * b;
    case TNorm::kBoundedDifference:
      return JetMax(Constant(0.0), a + b + (-1.0));
    default:
      return Constant(kNaN);  // refused by Build()
  }
}
Jet ApplySNorm(SNorm norm, const Jet& a, const Jet& b) {
  switch (norm) {
    case SNorm::kMaximum:
      return JetMax(a, b);
    case SNorm::kAlgebraicSum:
      return a + b - a * b;
    case SNorm::kBoundedSum:
      return JetMin(Constant(1.0), a + b);
    default:
      return Constant(kNaN);  // refused by Build()
  }
}

bool IsWeighted(const Variable& output) {
  return output.defuzzifier.type == DefuzzifierType::kWeightedAverage ||
         output.defuzzifier.type == DefuzzifierType::kWeightedSum;
}

// A line c0 + c1 ξ over an interval of the output (ξ: x relative to the output's minimum).
struct Line {
  Jet c0, c1;
  double At(double xi) const { return c0.v + c1.v * xi; }
};

// One clipped term of a Mamdani output: term `term` activated to `level` through `implication`.
struct ClippedTerm {
  int term = -1;
  TNorm implication = TNorm::kMinimum;
  Jet level;
};

}  // namespace

struct Differentiator::Impl {
  Model model;
  std::size_t num_inputs = 0, num_outputs = 0, num_parameters = 0;

  // Per system: where each input comes from (>= 0: an external input; < 0: -1 - the global index
  // of an earlier output), per variable and term the parameter index of each parameter (-1: not
  // differentiated), the global index of its first output and per output the inputs it reads.
  struct SystemPlan {
    std::vector<int> input_source;
    std::vector<std::vector<std::vector<int>>> input_refs, output_refs;
    int output_base = 0;
    std::vector<std::vector<int>> output_deps;
  };
  std::vector<SystemPlan> plans;

  void Run(const double* inputs, const Chunk& chunk, std::vector<Jet>* outputs) const;
  Jet Membership(const Term& term, const std::vector<int>& refs, const Jet& x,
                 const Chunk& chunk) const;
  Jet Parameter(const Term& term, const std::vector<int>& refs, int i, const Chunk& chunk) const;
  Jet Antecedent(const System& system, const RuleBlock& block, const Expression& e,
                 const std::vector<std::vector<Jet>>& mu) const;
  Jet Centroid(const Variable& output, const std::vector<std::vector<int>>& refs,
               const std::vector<ClippedTerm>& activations, const Chunk& chunk) const;
  Jet Weighted(const System& system, const Variable& output,
               const std::vector<std::vector<int>>& refs,
               const std::vector<std::pair<int, Jet>>& firings, const std::vector<Jet>& x,
               const Chunk& chunk) const;
};

Differentiator::Differentiator() = default;
Differentiator::~Differentiator() = default;
Differentiator::Differentiator(Differentiator&&) noexcept = default;
Differentiator& Differentiator::operator=(Differentiator&&) noexcept = default;

std::size_t Differentiator::num_inputs() const { return impl_->num_inputs; }
std::size_t Differentiator::num_outputs() const { return impl_->num_outputs; }
std::size_t Differentiator::num_parameters() const { return impl_->num_parameters; }

namespace {

std::string Where(const System& system, const Variable& variable, const Term* term) {
  std::string where = "'" + system.name + "." + variable.name;
  if (term != nullptr) where += "." + term->name;
  return where + "'";
}

bool HasRefs(const std::vector<int>& refs) {
  return std::any_of(refs.begin(), refs.end(), [](int r) { return r >= 0; });
}

// The operators an expression uses, and whether it reads an output's activation.
bool CheckExpression(const System& system, const RuleBlock& block, const Expression& e,
                     std::string* why) {
  switch (e.kind) {
    case Expression::Kind::kProposition:
      if (e.variable.output) {
        *why = "rule block '" + block.name + "' of system '" + system.name +
               "' reads an output's activation in an antecedent, which has no derivative";
        return false;
      }
      return true;
    case Expression::Kind::kAnd:
      if (!IsDifferentiableTNorm(block.conjunction)) {
        *why = std::string("conjunction '") + ToString(block.conjunction) + "' of rule block '" +
               block.name + "' (system '" + system.name +
               "') has no derivative here: use min, prod or bounded_difference";
        return false;
      }
      break;
    case Expression::Kind::kOr:
      if (!IsDifferentiableSNorm(block.disjunction)) {
        *why = std::string("disjunction '") + ToString(block.disjunction) + "' of rule block '" +
               block.name + "' (system '" + system.name +
               "') has no derivative here: use max, probor or bounded_sum";
        return false;
      }
      break;
    case Expression::Kind::kNot:
      break;
  }
  for (const Expression& child : e.children) {
    if (!CheckExpression(system, block, child, why)) return false;
  }
  return true;
}

void CollectInputs(const Expression& e, std::set<int>* inputs) {
  if (e.kind == Expression::Kind::kProposition) {
    if (!e.variable.output) inputs->insert(e.variable.index);
    return;
  }
  for (const Expression& child : e.children) CollectInputs(child, inputs);
}

bool CheckOutput(const System& system, const Variable& output,
                 const std::vector<std::vector<int>>& refs, std::string* why) {
  const std::string where = Where(system, output, nullptr);
  if (output.lock_previous) {
    *why = "output " + where + " locks its previous value, which has no derivative";
    return false;
  }
  if (IsWeighted(output)) {
    for (std::size_t t = 0; t < output.terms.size(); ++t) {
      const Term& term = output.terms[t];
      if (term.type != TermType::kConstant && term.type != TermType::kLinear) {
        *why = "term " + Where(system, output, &term) + " is a " + ToString(term.type) +
               ": weighted outputs have derivatives with constant and linear terms only";
        return false;
      }
    }
    return true;
  }
  if (output.defuzzifier.type != DefuzzifierType::kCentroid || output.defuzzifier.resolution != 0) {
    *why = "output " + where + " is defuzzified by " +
           (output.defuzzifier.type == DefuzzifierType::kCentroid
                ? std::string("a sampled centroid (resolution ") +
                      std::to_string(output.defuzzifier.resolution) + ")"
                : std::string(ToString(output.defuzzifier.type))) +
           ": derivatives need the exact centroid (resolution 0) or a weighted defuzzifier";
    return false;
  }
  if (output.aggregation != SNorm::kMaximum) {
    *why = "output " + where + " aggregates with '" + ToString(output.aggregation) +
           "': derivatives of the exact centroid need max";
    return false;
  }
  for (std::size_t t = 0; t < output.terms.size(); ++t) {
    const Term& term = output.terms[t];
    const TermTypeInfo& info = TermTypeOf(term.type);
    if (!info.piecewise_linear) {
      *why = "term " + Where(system, output, &term) + " is a " + ToString(term.type) +
             ": the exact centroid needs piecewise-linear output terms";
      return false;
    }
    if (HasRefs(refs[t]) && info.gradient == nullptr) {
      *why = "term " + Where(system, output, &term) + " is a " + ToString(term.type) +
             ", a step, which has no derivative";
      return false;
    }
  }
  return true;
}

}  // namespace

bool Differentiator::Build(const Model& model, const std::vector<ParameterRef>& parameters,
                           Differentiator* differentiator, std::string* why) {
  auto impl = std::make_unique<Impl>();
  impl->model = model;
  const CompileResult compiled = Compile(model);
  if (!compiled.ok) {
    *why = "the system does not compile";
    if (!compiled.diagnostics.empty()) *why += ": " + compiled.diagnostics.front().Header();
    return false;
  }
  const Program& program = compiled.program;
  impl->num_inputs = program.num_inputs();
  impl->num_outputs = program.num_outputs();
  impl->num_parameters = parameters.size();

  impl->plans.resize(model.systems.size());
  for (std::size_t s = 0; s < model.systems.size(); ++s) {
    const System& system = model.systems[s];
    Impl::SystemPlan& plan = impl->plans[s];
    plan.input_refs.resize(system.inputs.size());
    plan.output_refs.resize(system.outputs.size());
    for (std::size_t v = 0; v < system.inputs.size(); ++v) {
      for (const Term& term : system.inputs[v].terms) {
        plan.input_refs[v].emplace_back(term.params.size(), -1);
      }
    }
    for (std::size_t v = 0; v < system.outputs.size(); ++v) {
      for (const Term& term : system.outputs[v].terms) {
        plan.output_refs[v].emplace_back(term.params.size(), -1);
      }
    }
  }
  for (std::size_t j = 0; j < parameters.size(); ++j) {
    const ParameterRef& p = parameters[j];
    const bool ok_system = p.system >= 0 && p.system < static_cast<int>(model.systems.size());
    const std::vector<Variable>* variables = nullptr;
    if (ok_system) {
      variables = p.output ? &model.systems[p.system].outputs : &model.systems[p.system].inputs;
    }
    if (!ok_system || p.variable < 0 || p.variable >= static_cast<int>(variables->size()) ||
        p.term < 0 || p.term >= static_cast<int>((*variables)[p.variable].terms.size()) ||
        p.parameter < 0 ||
        p.parameter >= static_cast<int>((*variables)[p.variable].terms[p.term].params.size())) {
      *why = "parameter " + std::to_string(j) + " refers to no term parameter of the model";
      return false;
    }
    auto& refs = p.output ? impl->plans[p.system].output_refs : impl->plans[p.system].input_refs;
    refs[p.variable][p.term][p.parameter] = static_cast<int>(j);
  }

  // Where inputs come from: a name produced by an earlier system is that output (the chaining).
  std::map<std::string, int> produced;  // output name -> global output index
  int output_base = 0;
  for (std::size_t s = 0; s < model.systems.size(); ++s) {
    const System& system = model.systems[s];
    Impl::SystemPlan& plan = impl->plans[s];
    plan.output_base = output_base;
    for (std::size_t v = 0; v < system.inputs.size(); ++v) {
      const Variable& input = system.inputs[v];
      const auto it = produced.find(input.name);
      if (it != produced.end()) {
        plan.input_source.push_back(-1 - it->second);
        // Its value carries derivatives: every term of it needs its own.
        for (const Term& term : input.terms) {
          if (TermTypeOf(term.type).gradient == nullptr) {
            *why = "term " + Where(system, input, &term) + " is a " + ToString(term.type) +
                   " on an input chained from an earlier system's output: it has no derivative";
            return false;
          }
        }
      } else {
        const int index = program.FindInput(input.name);
        if (index < 0) {
          *why = "input '" + input.name + "' is not an input of the compiled system";
          return false;
        }
        plan.input_source.push_back(index);
      }
      for (std::size_t t = 0; t < input.terms.size(); ++t) {
        const Term& term = input.terms[t];
        if (HasRefs(plan.input_refs[v][t]) && TermTypeOf(term.type).gradient == nullptr) {
          *why = "term " + Where(system, input, &term) + " is a " + ToString(term.type) +
                 (TermTypeOf(term.type).consequent ? ", which has no derivative as an input term"
                                                   : ", a step, which has no derivative");
          return false;
        }
      }
    }
    plan.output_deps.resize(system.outputs.size());
    std::vector<std::set<int>> deps(system.outputs.size());
    for (const RuleBlock& block : system.blocks) {
      if (!block.enabled) continue;
      for (const Rule& rule : block.rules) {
        if (!CheckExpression(system, block, rule.antecedent, why)) return false;
        std::set<int> read;
        CollectInputs(rule.antecedent, &read);
        for (const Consequent& c : rule.consequents) {
          if (c.output < 0 || c.output >= static_cast<int>(system.outputs.size())) continue;
          deps[c.output].insert(read.begin(), read.end());
          if (!IsWeighted(system.outputs[c.output]) && block.implication != TNorm::kMinimum &&
              block.implication != TNorm::kAlgebraicProduct) {
            *why = std::string("implication '") + ToString(block.implication) +
                   "' of rule block '" + block.name + "' (system '" + system.name +
                   "') has no derivative here: use min or prod";
            return false;
          }
        }
      }
    }
    for (std::size_t o = 0; o < system.outputs.size(); ++o) {
      const Variable& output = system.outputs[o];
      if (output.enabled && !CheckOutput(system, output, plan.output_refs[o], why)) return false;
      for (const Term& term : output.terms) {
        if (term.type == TermType::kLinear) {
          for (std::size_t i = 0; i < system.inputs.size(); ++i)
            deps[o].insert(static_cast<int>(i));
        }
      }
      plan.output_deps[o].assign(deps[o].begin(), deps[o].end());
      produced[output.name] = output_base + static_cast<int>(o);
    }
    output_base += static_cast<int>(system.outputs.size());
  }
  if (output_base != static_cast<int>(impl->num_outputs)) {
    *why = "the model's outputs do not match its compiled program";
    return false;
  }
  differentiator->impl_ = std::move(impl);
  return true;
}

void Differentiator::SetParameters(const Model& tuned) {
  Model& model = impl_->model;
  for (std::size_t s = 0; s < model.systems.size() && s < tuned.systems.size(); ++s) {
    for (int kind = 0; kind < 2; ++kind) {
      auto& to = kind ? model.systems[s].outputs : model.systems[s].inputs;
      const auto& from = kind ? tuned.systems[s].outputs : tuned.systems[s].inputs;
      for (std::size_t v = 0; v < to.size() && v < from.size(); ++v) {
        for (std::size_t t = 0; t < to[v].terms.size() && t < from[v].terms.size(); ++t) {
          Term& term = to[v].terms[t];
          const Term& source = from[v].terms[t];
          if (source.params.size() == term.params.size()) term.params = source.params;
          term.height = source.height;
        }
      }
    }
  }
}

void Differentiator::Evaluate(const double* inputs, double* outputs, double* jacobian) const {
  const Impl& m = *impl_;
  const int parameters = static_cast<int>(m.num_parameters);
  std::vector<Jet> values(m.num_outputs);
  for (int first = 0; first == 0 || first < parameters; first += kChunk) {
    const Chunk chunk{first, std::min(kChunk, parameters - first)};
    m.Run(inputs, chunk, &values);
    for (std::size_t o = 0; o < m.num_outputs; ++o) {
      outputs[o] = values[o].v;
      for (int k = 0; k < chunk.count; ++k) {
        jacobian[o * m.num_parameters + static_cast<std::size_t>(first + k)] = values[o].d[k];
      }
    }
  }
}

Jet Differentiator::Impl::Parameter(const Term& term, const std::vector<int>& refs, int i,
                                    const Chunk& chunk) const {
  Jet p = Constant(term.params[i]);
  const int slot = chunk.Slot(refs[i]);
  if (slot >= 0) p.d[slot] = 1.0;
  return p;
}

Jet Differentiator::Impl::Membership(const Term& term, const std::vector<int>& refs, const Jet& x,
                                     const Chunk& chunk) const {
  if (IsNaN(x.v)) return Constant(kNaN);
  const TermTypeInfo& info = TermTypeOf(term.type);
  const std::size_t n = term.params.size();
  if (info.gradient == nullptr) {  // Build() made sure that no derivative is needed
    return Constant(info.membership(term.params.data(), n, term.height, x.v));
  }
  detail::SmallArray<double> d_params(n);
  double d_x = 0.0;
  Jet y = Constant(info.gradient(term.params.data(), n, term.height, x.v, d_params.data(), &d_x));
  for (int k = 0; k < kChunk; ++k) y.d[k] = d_x * x.d[k];
  for (std::size_t i = 0; i < n; ++i) {
    const int slot = chunk.Slot(refs[i]);
    if (slot >= 0) y.d[slot] += d_params[i];
  }
  return y;
}

Jet Differentiator::Impl::Antecedent(const System& system, const RuleBlock& block,
                                     const Expression& e,
                                     const std::vector<std::vector<Jet>>& mu) const {
  switch (e.kind) {
    case Expression::Kind::kProposition: {
      const Variable& variable = system.inputs[e.variable.index];
      if (!variable.enabled) return Constant(0.0);  // fuzzylite: 0, hedges and all
      std::vector<Hedge> hedges = e.hedges;
      bool any = e.term < 0;
      if (!hedges.empty() && hedges.back() == Hedge::kAny) {
        any = true;
        hedges.pop_back();
      }
      Jet value = any ? Constant(1.0) : mu[e.variable.index][e.term];
      for (auto h = hedges.rbegin(); h != hedges.rend(); ++h) value = ApplyHedge(*h, value);
      return value;
    }
    case Expression::Kind::kAnd:
      return ApplyTNorm(block.conjunction, Antecedent(system, block, e.children[0], mu),
                        Antecedent(system, block, e.children[1], mu));
    case Expression::Kind::kOr:
      return ApplySNorm(block.disjunction, Antecedent(system, block, e.children[0], mu),
                        Antecedent(system, block, e.children[1], mu));
    case Expression::Kind::kNot:
      return 1.0 - Antecedent(system, block, e.children[0], mu);
  }
  return Constant(kNaN);
}

void Differentiator::Impl::Run(const double* inputs, const Chunk& chunk,
                               std::vector<Jet>* outputs) const {
  std::vector<Jet>& out = *outputs;
  for (std::size_t s = 0; s < model.systems.size(); ++s) {
    const System& system = model.systems[s];
    const SystemPlan& plan = plans[s];
    std::vector<Jet> x(system.inputs.size());
    std::vector<std::vector<Jet>> mu(system.inputs.size());
    for (std::size_t i = 0; i < system.inputs.size(); ++i) {
      const Variable& input = system.inputs[i];
      const int source = plan.input_source[i];
      x[i] = source >= 0 ? Constant(inputs[source]) : out[static_cast<std::size_t>(-1 - source)];
      if (input.clamp && (x[i].v < input.min || x[i].v > input.max)) {
        x[i] = Constant(FlBound(x[i].v, input.min, input.max));
      }
      for (std::size_t t = 0; t < input.terms.size(); ++t) {
        mu[i].push_back(Membership(input.terms[t], plan.input_refs[i][t], x[i], chunk));
      }
    }

    std::vector<std::vector<ClippedTerm>> activations(system.outputs.size());
    std::vector<std::vector<std::pair<int, Jet>>> firings(system.outputs.size());
    std::vector<bool> fired(system.outputs.size(), false);
    for (const RuleBlock& block : system.blocks) {
      if (!block.enabled) continue;
      for (const Rule& rule : block.rules) {
        const Jet degree = rule.weight * Antecedent(system, block, rule.antecedent, mu);
        if (!detail::Fires(degree.v)) continue;
        for (const Consequent& c : rule.consequents) {
          if (c.output < 0 || !system.outputs[c.output].enabled) continue;
          Jet d = degree;
          for (auto h = c.hedges.rbegin(); h != c.hedges.rend(); ++h) d = ApplyHedge(*h, d);
          fired[c.output] = true;
          if (IsWeighted(system.outputs[c.output])) {
            firings[c.output].emplace_back(c.term, d);
            continue;
          }
          // Max aggregation: a term clipped by several rules through one implication is clipped
          // by the largest degree.
          std::vector<ClippedTerm>& list = activations[c.output];
          auto it = std::find_if(list.begin(), list.end(), [&](const ClippedTerm& a) {
            return a.term == c.term && a.implication == block.implication;
          });
          if (it == list.end()) {
            list.push_back({c.term, block.implication, d});
          } else {
            it->level = JetMax(it->level, d);
          }
        }
      }
    }

    for (std::size_t o = 0; o < system.outputs.size(); ++o) {
      const Variable& output = system.outputs[o];
      Jet value = Constant(kNaN);
      bool nan_input = false;
      for (int i : plan.output_deps[o]) nan_input |= IsNaN(x[i].v);
      if (output.enabled && !nan_input) {
        if (fired[o]) {
          value = IsWeighted(output)
                      ? Weighted(system, output, plan.output_refs[o], firings[o], x, chunk)
                      : Centroid(output, plan.output_refs[o], activations[o], chunk);
        }
        if (IsNaN(value.v)) value = Constant(output.default_value);
        if (output.clamp && (value.v < output.min || value.v > output.max)) {
          value = Constant(FlBound(value.v, output.min, output.max));
        }
      }
      out[static_cast<std::size_t>(plan.output_base) + o] = value;
    }
  }
}

Jet Differentiator::Impl::Weighted(const System& system, const Variable& output,
                                   const std::vector<std::vector<int>>& refs,
                                   const std::vector<std::pair<int, Jet>>& firings,
                                   const std::vector<Jet>& x, const Chunk& chunk) const {
  Jet sum = Constant(0.0), weights = Constant(0.0);
  for (const auto& [t, w] : firings) {
    const Term& term = output.terms[t];
    Jet z = Constant(0.0);
    if (term.type == TermType::kConstant) {
      z = Parameter(term, refs[t], 0, chunk);
    } else {  // linear: c · (the system's inputs) + k
      const int inputs = static_cast<int>(system.inputs.size());
      const int coefficients = static_cast<int>(term.params.size());
      for (int i = 0; i < inputs && i < coefficients; ++i) {
        z = z + Parameter(term, refs[t], i, chunk) * x[i];
      }
      if (coefficients > inputs) z = z + Parameter(term, refs[t], coefficients - 1, chunk);
    }
    sum = sum + w * z;
    weights = weights + w;
  }
  return output.defuzzifier.type == DefuzzifierType::kWeightedAverage ? sum / weights : sum;
}

Jet Differentiator::Impl::Centroid(const Variable& output,
                                   const std::vector<std::vector<int>>& refs,
                                   const std::vector<ClippedTerm>& activations,
                                   const Chunk& chunk) const {
  const double lo = output.min, hi = output.max;
  // The corners that do not depend on the levels: the range and the knots of the fired terms,
  // relative to the output's minimum (ξ = x - lo) for accuracy.
  std::vector<Jet> knots{Constant(0.0), Constant(hi - lo)};
  std::set<int> terms;
  for (const ClippedTerm& a : activations) terms.insert(a.term);
  for (int t : terms) {
    const Term& term = output.terms[t];
    const TermTypeInfo& info = TermTypeOf(term.type);
    int taken = 0;
    for (std::size_t i = 0;
         i < term.params.size() && (info.knot_count < 0 || taken < info.knot_count);
         i += static_cast<std::size_t>(info.knot_stride), ++taken) {
      const double k = term.params[i];
      if (!(std::isfinite(k) && k > lo && k < hi)) continue;
      Jet knot = Parameter(term, refs[t], static_cast<int>(i), chunk);
      knot.v -= lo;
      knots.push_back(knot);
    }
  }
  std::sort(knots.begin(), knots.end(), [](const Jet& a, const Jet& b) { return a.v < b.v; });

  Jet area = Constant(0.0), moment = Constant(0.0);
  // ∫ (c0 + c1 ξ) dξ and ∫ ξ (c0 + c1 ξ) dξ over [s0, s1].
  auto integrate = [&](const Line& line, const Jet& s0, const Jet& s1) {
    const Jet s0_2 = s0 * s0, s1_2 = s1 * s1;
    const Jet d1 = s1 - s0, d2 = s1_2 - s0_2, d3 = s1_2 * s1 - s0_2 * s0;
    area = area + line.c0 * d1 + line.c1 * d2 * 0.5;
    moment = moment + line.c0 * d2 * 0.5 + line.c1 * d3 * (1.0 / 3.0);
  };

  struct Piece {
    Line term;   // the term's own line on the interval
    Line level;  // min implication: its level as a line; product: unused
    bool clipped = false;
    double Value(double xi) const {
      return clipped ? std::min(term.At(xi), level.At(xi)) : term.At(xi);
    }
    const Line& Active(double xi) const {
      return clipped && level.At(xi) < term.At(xi) ? level : term;
    }
  };
  std::vector<Piece> pieces;
  std::vector<const Line*> lines;
  std::vector<Jet> splits;
  for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
    const Jet& x0 = knots[k];
    const Jet& x1 = knots[k + 1];
    if (!(x1.v > x0.v)) continue;
    // Each term is linear between knots: its line from two interior points, as the compiler
    // builds it (program.cpp, BuildIntervals).
    const double xa = x0.v + (x1.v - x0.v) / 3.0;
    const double xb = x0.v + 2.0 * (x1.v - x0.v) / 3.0;
    pieces.clear();
    for (const ClippedTerm& a : activations) {
      const Term& term = output.terms[a.term];
      const Jet ya = Membership(term, refs[a.term], Constant(lo + xa), chunk);
      const Jet yb = Membership(term, refs[a.term], Constant(lo + xb), chunk);
      if (ya.v == 0.0 && yb.v == 0.0) continue;
      Piece piece;
      piece.term.c1 = (yb - ya) * (1.0 / (xb - xa));
      piece.term.c0 = ya - piece.term.c1 * xa;
      if (a.implication == TNorm::kMinimum) {
        piece.clipped = true;
        piece.level.c0 = a.level;
      } else {  // product
        piece.term.c0 = piece.term.c0 * a.level;
        piece.term.c1 = piece.term.c1 * a.level;
      }
      pieces.push_back(piece);
    }
    if (pieces.empty()) continue;
    // The envelope's corners inside the interval: where any two of the lines cross.
    lines.clear();
    for (const Piece& p : pieces) {
      lines.push_back(&p.term);
      if (p.clipped) lines.push_back(&p.level);
    }
    splits.assign({x0, x1});
    for (std::size_t i = 0; i < lines.size(); ++i) {
      for (std::size_t j = i + 1; j < lines.size(); ++j) {
        const Line& p = *lines[i];
        const Line& q = *lines[j];
        if (p.c1.v == q.c1.v) continue;
        const Jet xi = (q.c0 - p.c0) / (p.c1 - q.c1);
        if (xi.v > x0.v && xi.v < x1.v) splits.push_back(xi);
      }
    }
    std::sort(splits.begin() + 2, splits.end(),
              [](const Jet& a, const Jet& b) { return a.v < b.v; });
    std::rotate(splits.begin() + 1, splits.begin() + 2, splits.end());  // x1 last
    for (std::size_t i = 0; i + 1 < splits.size(); ++i) {
      const Jet& s0 = splits[i];
      const Jet& s1 = splits[i + 1];
      if (!(s1.v > s0.v)) continue;
      const double mid = 0.5 * (s0.v + s1.v);
      const Piece* top = nullptr;
      double best = 0.0;
      for (const Piece& p : pieces) {
        const double y = p.Value(mid);
        if (y > best) {
          best = y;
          top = &p;
        }
      }
      if (top != nullptr) integrate(top->Active(mid), s0, s1);
    }
  }
  if (!(area.v > 0.0)) return Constant(kNaN);
  Jet value = moment / area;
  value.v += lo;
  return value;
}

}  // namespace terrafis::fis
