// Membership of a term: the shapes of term_types.cpp behind the evaluator's and the model's entry
// points.
#include "eval_internal.h"
#include "terrafis/fis/model.h"
#include "terrafis/fis/term_types.h"

namespace terrafis::fis {
namespace detail {

double ShapeMembership(TermType type, const double* p, std::size_t n, double h, double x) {
  if (IsNaN(x)) return kNaN;
  const TermTypeInfo& info = TermTypeOf(type);
  return info.membership != nullptr ? info.membership(p, n, h, x) : kNaN;
}

double ShapeTsukamoto(TermType type, const double* p, std::size_t n, double h, double w,
                      double minimum, double maximum) {
  const TermTypeInfo& info = TermTypeOf(type);
  if (info.tsukamoto != nullptr) return info.tsukamoto(p, n, h, w, minimum, maximum);
  return ShapeMembership(type, p, n, h, w);
}

bool IsPiecewiseLinear(TermType type) { return TermTypeOf(type).piecewise_linear; }

}  // namespace detail

double Membership(const Term& term, double x) {
  const TermTypeInfo& info = TermTypeOf(term.type);
  const int required = info.parameter_count;
  const std::size_t n = term.params.size();
  if (info.consequent) return detail::kNaN;
  if (required >= 0 && n < static_cast<std::size_t>(required)) return detail::kNaN;
  if (term.type == TermType::kDiscrete && n < 2) return detail::kNaN;
  return detail::ShapeMembership(term.type, term.params.data(), n, term.height, x);
}

}  // namespace terrafis::fis
