// One entry per membership-function type (TermType): its names in every format, its parameters,
// the facts the checker, the compiler, the tuner, the plots and the exporter need, its membership
// function and the C99 text of the exported evaluator core. Every reader, writer and check looks a
// type up here; adding a type is one enumerator in model.h and one entry in term_types.cpp
// (docs/design/adding-a-term-type.md).
#pragma once

#include <cstddef>
#include <span>
#include <string_view>

#include "terrafis/fis/model.h"

namespace terrafis::fis {

struct TermTypeInfo {
  TermType type;
  // The .rules keyword; also ToString(type) and the exported core's feature name.
  const char* name;
  // fuzzylite's class name, for FLL and FCL; null when fuzzylite has none (the shoulders, which
  // those formats get as ramps).
  const char* fuzzylite_class;
  // MATLAB's .fis name (fuzzylite's additions where MATLAB has none); null when there is none.
  const char* matlab_name;
  // The .fis parameter order as digits: model parameter i is .fis parameter matlab_order[i] ("10":
  // the two are swapped); "" for the model's own order.
  const char* matlab_order;
  // Parameter count; -1 for a variable count (discrete: x y pairs; linear: one per input + 1).
  int parameter_count;
  // The parameters' names as documented (rules/README.md), e.g. "a b c d".
  const char* parameter_names;
  // The parameters of a typical term on [0, 1], as .rules text: for documentation and for the
  // tests that run every type through the checker, the formats and the exported code.
  const char* example;
  // Every parameter is an x position (readers take a variable's range from them when a format
  // leaves it out); `ordered`: and they must not decrease (the checker warns, the tuner keeps them
  // in order).
  bool points;
  bool ordered;
  // The shape is piecewise linear between knots, so the exact (analytic) defuzzifiers apply. Its
  // knots are parameters 0, knot_stride, 2·knot_stride, … (at most knot_count of them; -1: all).
  bool piecewise_linear;
  int knot_stride;
  int knot_count;
  // Takagi–Sugeno consequents (constant, linear, function): evaluated in the system's context,
  // not as a shape of x; `membership` is null for them.
  bool consequent;
  // The membership at x of a shape with parameters p[0..n) scaled by height h; NaN in, NaN out.
  double (*membership)(const double* p, std::size_t n, double h, double x);
  // The same membership and its exact partial derivatives at x: d_params[0..n) with respect to
  // each parameter and *d_x with respect to x (one-sided at a kink, where the branch that the
  // value takes decides). Null for the shapes that are steps (rectangle, binary: derivatives zero
  // almost everywhere, the membership jumps) and for the consequents.
  double (*gradient)(const double* p, std::size_t n, double h, double x, double* d_params,
                     double* d_x);
  // fuzzylite's Term::tsukamoto where the type overrides it (the x at which the term reaches
  // degree w); null: the membership at w, as fuzzylite's base class does.
  double (*tsukamoto)(const double* p, std::size_t n, double h, double w, double minimum,
                      double maximum);
  // The exported C core (export_core.tfx): the statements of this type's case in tfx_membership
  // (q: the parameters, h: the height, x: not NaN; the locals `a` and `b` are there to use), text
  // starting with a blank on lines of their own, else on the case's line; whether they call the C
  // math library; and the statements of its case in tfx_tsukamoto (null: the membership at w).
  const char* c_membership;
  bool c_needs_math;
  const char* c_tsukamoto;
};

// Every type, in TermType order.
std::span<const TermTypeInfo> TermTypes();
// The entry of `type`.
const TermTypeInfo& TermTypeOf(TermType type);
// The type whose .rules name is `name` (case-sensitive), or null.
const TermTypeInfo* FindTermTypeByName(std::string_view name);
// The type whose fuzzylite class is `name` (case-insensitive, as fuzzylite's FLL reader), or null.
const TermTypeInfo* FindTermTypeByFuzzyliteClass(std::string_view name);
// The type whose MATLAB .fis name is `name` (case-insensitive), or null.
const TermTypeInfo* FindTermTypeByMatlabName(std::string_view name);

}  // namespace terrafis::fis
