// Internal building blocks of the evaluator: fuzzylite 6.0 comparison tolerance, norms, hedges,
// term shapes and Tsukamoto inverses, shared by Membership(), the compiler and the evaluator.
//
// Everything here is header-inline and allocation-free so that the evaluator's hot path can use it
// without virtual calls. The semantics follow fuzzylite 6.0 (Rada-Vilela 2017) exactly, including
// its 1e-6 comparison tolerance and its NaN-ignoring min/max.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "terrafis/fis/model.h"
#include "terrafis/fis/term_types.h"

namespace terrafis::fis::detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Scratch room for n values, on the stack when there are few (no allocation on per-row paths).
template <typename T, std::size_t kOnStack = 16>
class SmallArray {
 public:
  explicit SmallArray(std::size_t n) {
    if (n > kOnStack) {
      heap_.resize(n);
      data_ = heap_.data();
    }
  }
  SmallArray(const SmallArray&) = delete;
  SmallArray& operator=(const SmallArray&) = delete;
  T* data() { return data_; }
  T& operator[](std::size_t i) { return data_[i]; }

 private:
  T stack_[kOnStack];
  std::vector<T> heap_;
  T* data_ = stack_;
};
inline constexpr double kInf = std::numeric_limits<double>::infinity();
// fuzzylite's machine epsilon for comparisons (fuzzylite::_macheps).
inline constexpr double kMachEps = 1e-6;

inline bool IsNaN(double x) { return x != x; }
inline bool IsEq(double a, double b) {
  return a == b || std::abs(a - b) < kMachEps || (IsNaN(a) && IsNaN(b));
}
inline bool IsLt(double a, double b) { return !IsEq(a, b) && a < b; }
inline bool IsGt(double a, double b) { return !IsEq(a, b) && a > b; }
inline bool IsLE(double a, double b) { return IsEq(a, b) || a < b; }
inline bool IsGE(double a, double b) { return IsEq(a, b) || a > b; }
inline bool IsFinite(double x) { return !(IsNaN(x) || x == kInf || x == -kInf); }

// fuzzylite's Op::min/Op::max: a NaN operand is ignored.
inline double FlMin(double a, double b) { return a < b ? a : (IsNaN(b) ? a : b); }
inline double FlMax(double a, double b) { return a > b ? a : (IsNaN(b) ? a : b); }
inline double FlBound(double x, double lo, double hi) {
  if (x > hi) return hi;
  if (x < lo) return lo;
  return x;
}
template <typename T>
inline T FlScale(T x, T from_min, T from_max, T to_min, T to_max) {
  return (to_max - to_min) / (from_max - from_min) * (x - from_min) + to_min;
}

// A rule fires when its activation degree is greater than zero beyond the tolerance
// (fuzzylite's Rule::trigger uses Op::isGt(degree, 0.0)).
// For any double (NaN included) Op::isGt(d, 0) is exactly d >= 1e-6.
inline bool Fires(double degree) { return degree >= kMachEps; }

inline double ApplyTNorm(TNorm norm, double a, double b) {
  switch (norm) {
    case TNorm::kMinimum:
      return FlMin(a, b);
    case TNorm::kAlgebraicProduct:
      return a * b;
    case TNorm::kBoundedDifference:
      return FlMax(0.0, a + b - 1.0);
    case TNorm::kDrasticProduct:
      return IsEq(FlMax(a, b), 1.0) ? FlMin(a, b) : 0.0;
    case TNorm::kEinsteinProduct:
      return (a * b) / (2.0 - (a + b - a * b));
    case TNorm::kHamacherProduct:
      return IsEq(a + b, 0.0) ? 0.0 : (a * b) / (a + b - a * b);
    case TNorm::kNilpotentMinimum:
      return IsGt(a + b, 1.0) ? FlMin(a, b) : 0.0;
    case TNorm::kNone:
      break;
  }
  return kNaN;
}

inline double ApplySNorm(SNorm norm, double a, double b) {
  switch (norm) {
    case SNorm::kMaximum:
      return FlMax(a, b);
    case SNorm::kAlgebraicSum:
      return a + b - a * b;
    case SNorm::kBoundedSum:
      return FlMin(1.0, a + b);
    case SNorm::kDrasticSum:
      return IsEq(FlMin(a, b), 0.0) ? FlMax(a, b) : 1.0;
    case SNorm::kEinsteinSum:
      return (a + b) / (1.0 + a * b);
    case SNorm::kHamacherSum:
      return IsEq(a * b, 1.0) ? 1.0 : (a + b - 2.0 * a * b) / (1.0 - a * b);
    case SNorm::kNilpotentMaximum:
      return IsLt(a + b, 1.0) ? FlMax(a, b) : 1.0;
    case SNorm::kNormalizedSum:
      return (a + b) / FlMax(1.0, a + b);
    case SNorm::kUnboundedSum:
      return a + b;
    case SNorm::kNone:
      break;
  }
  return kNaN;
}

// The value of a scalar: itself for double; the value part of the derivative-carrying scalars
// (dual.h, gradient.cpp), which overload it with Sqrt.
inline double ValueOf(double x) { return x; }
inline double Sqrt(double x) { return std::sqrt(x); }

// A template over the scalar so that the derivatives (gradient.cpp) follow the same hedges.
template <typename T>
inline T ApplyHedge(Hedge hedge, const T& x) {
  switch (hedge) {
    case Hedge::kNot:
      return 1.0 - x;
    case Hedge::kVery:
      return x * x;
    case Hedge::kSomewhat:
      return Sqrt(x);
    case Hedge::kExtremely:
      return IsLE(ValueOf(x), 0.5) ? 2.0 * x * x : 1.0 - 2.0 * (1.0 - x) * (1.0 - x);
    case Hedge::kSeldom:
      return IsLE(ValueOf(x), 0.5) ? Sqrt(0.5 * x) : 1.0 - Sqrt(0.5 * (1.0 - x));
    case Hedge::kAny:
      return T(1.0);
  }
  return T(kNaN);
}

// fuzzylite's Trapezoid::membership (shoulders are trapezoids with infinite vertices), for x not
// NaN. fuzzylite's Op::isLt(x, a) is "not within 1e-6 and x < a", which for a non-NaN x is exactly
// a - x >= 1e-6 (and Op::isGt(x, d) is x - d >= 1e-6), so the tolerance costs one subtraction.
// A template over the scalar so that the term table's gradients (dual.h) run the same code.
template <typename T>
inline T TrapezoidShape(T a, T b, T c, T d, T x) {
  if (a - x >= kMachEps || x - d >= kMachEps) return T(0.0);
  if (b - x >= kMachEps) {  // isLt(x, b)
    if (a == -kInf) return T(1.0);
    const T r = (x - a) / (b - a);
    return r < 1.0 ? r : T(1.0);
  }
  if (!(x - c >= kMachEps)) return T(1.0);  // isLE(x, c)
  if (d - x >= kMachEps) {                  // isLt(x, d)
    if (d == kInf) return T(1.0);
    return (d - x) / (d - c);
  }
  if (d == kInf) return T(1.0);
  return T(0.0);
}

// fuzzylite's Ramp::membership times the height, for x not NaN.
// For x not NaN, IsLE(x, s) is x == s || x - s < 1e-6 (|x - s| < 1e-6 or x < s: a difference has
// the sign of x - s, and is NaN only for equal infinities, which x == s takes), and IsGE(x, e) is
// x == e || e - x < 1e-6; past IsEq(start, end), IsLt(start, end) is start < end. Written so, the
// comparisons cost half the instructions (hybrid/ObstacleAvoidance reads two ramps every row).
template <typename T>
inline T RampShape(T start, T end, T h, T x) {
  if (IsEq(start, end)) return h * 0.0;
  if (start < end) {
    if (x == start || x - start < kMachEps) return h * 0.0;  // IsLE(x, start)
    if (x == end || end - x < kMachEps) return h * 1.0;      // IsGE(x, end)
    return h * (x - start) / (end - start);
  }
  if (x == start || start - x < kMachEps) return h * 0.0;  // IsGE(x, start)
  if (x == end || x - end < kMachEps) return h * 1.0;      // IsLE(x, end)
  return h * (start - x) / (start - end);
}

// Membership of a shape term (every type except Constant, Linear and Function, which need the
// evaluation context) at x, parameters p[0..n). NaN in, NaN out. Parameter counts are checked by
// the compiler; Membership() checks them itself.
double ShapeMembership(TermType type, const double* p, std::size_t n, double height, double x);

// fuzzylite's Term::tsukamoto for the monotonic shapes it overrides (Ramp, Sigmoid, SShape, ZShape,
// Concave); every other shape returns its membership at `w`, as fuzzylite's Term::tsukamoto does.
double ShapeTsukamoto(TermType type, const double* p, std::size_t n, double height, double w,
                      double minimum, double maximum);

// Whether a shape is piecewise linear (so that the exact defuzzifiers apply), and its knots: the
// x positions where its linear pieces meet (appended to `out`, unsorted, may include infinities).
bool IsPiecewiseLinear(TermType type);
template <typename Sink>
void PiecewiseLinearKnots(TermType type, const double* p, std::size_t n, Sink&& sink) {
  const TermTypeInfo& info = TermTypeOf(type);
  if (!info.piecewise_linear) return;
  int taken = 0;
  for (std::size_t i = 0; i < n && (info.knot_count < 0 || taken < info.knot_count);
       i += static_cast<std::size_t>(info.knot_stride), ++taken) {
    sink(p[i]);
  }
}

}  // namespace terrafis::fis::detail
