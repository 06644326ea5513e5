// Internal: dual numbers (a value and its derivative along one direction), so that each membership
// function of the term table is written once, as a template over its scalar, and gives both its
// value (on double) and its exact partial derivatives (on Dual, term_types.cpp's Gradient()).
//
// Comparisons compare values only: a shape takes the branch the value takes, and its derivative is
// that branch's (one-sided at a kink, where the shape is not differentiable anyway).
#pragma once

#include <cmath>

#include "eval_internal.h"

namespace terrafis::fis::detail {

struct Dual {
  double v = 0.0;  // the value
  double d = 0.0;  // its derivative along the seeded direction
  Dual() = default;
  Dual(double value) : v(value) {}  // NOLINT: constants mix freely with duals
  Dual(double value, double derivative) : v(value), d(derivative) {}
};

inline Dual operator-(const Dual& a) { return {-a.v, -a.d}; }
inline Dual operator+(const Dual& a, const Dual& b) { return {a.v + b.v, a.d + b.d}; }
inline Dual operator-(const Dual& a, const Dual& b) { return {a.v - b.v, a.d - b.d}; }
inline Dual operator*(const Dual& a, const Dual& b) { return {a.v * b.v, a.d * b.v + a.v * b.d}; }
inline Dual operator/(const Dual& a, const Dual& b) {
  const double q = a.v / b.v;
  return {q, (a.d - q * b.d) / b.v};
}
inline Dual operator+(const Dual& a, double b) { return {a.v + b, a.d}; }
inline Dual operator+(double a, const Dual& b) { return {a + b.v, b.d}; }
inline Dual operator-(const Dual& a, double b) { return {a.v - b, a.d}; }
inline Dual operator-(double a, const Dual& b) { return {a - b.v, -b.d}; }
inline Dual operator*(const Dual& a, double b) { return {a.v * b, a.d * b}; }
inline Dual operator*(double a, const Dual& b) { return {a * b.v, a * b.d}; }
inline Dual operator/(const Dual& a, double b) { return {a.v / b, a.d / b}; }
inline Dual operator/(double a, const Dual& b) { return Dual(a) / b; }

inline double ValueOf(const Dual& x) { return x.v; }

// Comparisons on values, for every mix of Dual and double.
#define TERRAFIS_DUAL_COMPARISON(op)                                           \
  inline bool operator op(const Dual& a, const Dual& b) { return a.v op b.v; } \
  inline bool operator op(const Dual& a, double b) { return a.v op b; }        \
  inline bool operator op(double a, const Dual& b) { return a op b.v; }
TERRAFIS_DUAL_COMPARISON(<)
TERRAFIS_DUAL_COMPARISON(>)
TERRAFIS_DUAL_COMPARISON(<=)
TERRAFIS_DUAL_COMPARISON(>=)
TERRAFIS_DUAL_COMPARISON(==)
TERRAFIS_DUAL_COMPARISON(!=)
#undef TERRAFIS_DUAL_COMPARISON

// fuzzylite's tolerant comparisons, on values.
inline bool IsNaN(const Dual& x) { return IsNaN(x.v); }
inline bool IsEq(const Dual& a, const Dual& b) { return IsEq(a.v, b.v); }
inline bool IsLt(const Dual& a, const Dual& b) { return IsLt(a.v, b.v); }
inline bool IsGt(const Dual& a, const Dual& b) { return IsGt(a.v, b.v); }
inline bool IsLE(const Dual& a, const Dual& b) { return IsLE(a.v, b.v); }
inline bool IsGE(const Dual& a, const Dual& b) { return IsGE(a.v, b.v); }

// The functions the shapes use, on both scalars (the double ones are the standard library's; Sqrt
// and ValueOf on double are in eval_internal.h).
inline double Exp(double x) { return std::exp(x); }
inline double Abs(double x) { return std::abs(x); }
inline double Cos(double x) { return std::cos(x); }
inline double Pow(double x, double y) { return std::pow(x, y); }
inline Dual Exp(const Dual& x) {
  const double e = std::exp(x.v);
  return {e, e * x.d};
}
// At 0 the derivative is infinite; 0 is returned there (a kink of the shapes that take roots).
inline Dual Sqrt(const Dual& x) {
  const double r = std::sqrt(x.v);
  return {r, r > 0.0 ? x.d / (2.0 * r) : 0.0};
}
inline Dual Abs(const Dual& x) { return x.v < 0.0 ? -x : x; }
inline Dual Cos(const Dual& x) { return {std::cos(x.v), -std::sin(x.v) * x.d}; }
// x^y for x >= 0 (the generalized bell); at x = 0 the derivative along x is taken as 0 (exact for
// y > 1, a kink otherwise).
inline Dual Pow(const Dual& x, const Dual& y) {
  const double p = std::pow(x.v, y.v);
  if (!(x.v > 0.0)) return {p, 0.0};
  return {p, p * (y.d * std::log(x.v) + y.v * x.d / x.v)};
}

}  // namespace terrafis::fis::detail
