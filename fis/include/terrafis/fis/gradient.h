// Exact derivatives of a model's outputs with respect to its term parameters, for gradient tuning.
//
// Mamdani outputs with the exact centroid (resolution 0; min or product implication, max
// aggregation) are differentiated in closed form: the aggregated set is a polyline whose corners
// (the terms' knots, the points where a clipped term meets its level, the crossings of two terms)
// move with the parameters, and area and moment are integrated piece by piece with the derivatives
// carried along (forward mode). Weighted-average and weighted-sum outputs (Takagi–Sugeno: constant
// and linear consequents, whose coefficients are parameters too) follow the quotient rule. Chained
// systems pass their outputs' derivatives on to the systems that read them.
//
// The derivative is that of the function the evaluator computes: where that function has a kink
// (a crossing of two pieces, a vertical side, a min or max whose arguments are equal, the 1e-6
// firing threshold) it is the derivative of the piece the value is on. Outputs that are NaN or take
// their `default` have zero derivatives.
//
// Not differentiable (Build() says which and where): rectangle and binary terms where their
// derivative is needed (steps: zero almost everywhere), function terms, Tsukamoto outputs, the
// bisector and the maxima defuzzifiers, sampled centroids (resolution N), outputs that lock their
// previous value, antecedents reading an output's activation, and operators other than min, prod
// and bounded_difference (conjunction; min and prod for implication) or max, probor and
// bounded_sum (disjunction); a
// Mamdani output must aggregate with max.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "terrafis/fis/model.h"

namespace terrafis::fis {

// One term parameter: model.systems[system].inputs (or .outputs)[variable].terms[term]
// .params[parameter].
struct ParameterRef {
  int system = -1;
  bool output = false;
  int variable = -1;
  int term = -1;
  int parameter = -1;
};

class Differentiator {
 public:
  Differentiator();
  ~Differentiator();
  Differentiator(Differentiator&&) noexcept;
  Differentiator& operator=(Differentiator&&) noexcept;

  // Prepares the derivatives of every output of `model` with respect to `parameters`. Returns
  // false and sets `why` (what has no derivative, and where) when the model uses something listed
  // above as not differentiable, or a reference is out of range.
  static bool Build(const Model& model, const std::vector<ParameterRef>& parameters,
                    Differentiator* differentiator, std::string* why);

  // Inputs and outputs in the order of the compiled Program (program.h).
  std::size_t num_inputs() const;
  std::size_t num_outputs() const;
  std::size_t num_parameters() const;

  // Takes the term parameters of `tuned`, which has the structure of the built model.
  void SetParameters(const Model& tuned);

  // One row: outputs[num_outputs()] (the evaluator's values, to rounding) and
  // jacobian[num_outputs() * num_parameters()], row-major: d output o / d parameter j.
  void Evaluate(const double* inputs, double* outputs, double* jacobian) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace terrafis::fis
