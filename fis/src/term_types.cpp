// The table of membership-function types (see term_types.h): every type's names, parameters,
// facts, membership function (fuzzylite 6.0 semantics: its 1e-6 comparison tolerance, `height`
// scaling, its Term::tsukamoto inverses of the monotonic shapes) and exported C text, in one
// entry each.
#include "terrafis/fis/term_types.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <vector>

#include "dual.h"
#include "eval_internal.h"

namespace terrafis::fis {
namespace {

using detail::Abs;
using detail::Cos;
using detail::Dual;
using detail::Exp;
using detail::FlScale;
using detail::IsEq;
using detail::IsGE;
using detail::IsGt;
using detail::IsLE;
using detail::IsLt;
using detail::kInf;
using detail::kNaN;
using detail::Pow;
using detail::Sqrt;

// Every shape is a template over its scalar: on double it is the membership, on Dual (dual.h) it
// also carries the exact derivative along one direction, for Gradient() below.
template <typename T>
T TriangleShape(T a, T b, T c, T x) {
  if (IsLt(x, a) || IsGt(x, c)) return T(0.0);
  if (IsEq(x, b)) return T(1.0);
  if (IsLt(x, b)) {
    if (a == -kInf) return T(1.0);
    return (x - a) / (b - a);
  }
  if (c == kInf) return T(1.0);
  return (c - x) / (c - b);
}

template <typename T>
T SShapeOf(T start, T end, T x) {
  if (IsLE(x, start)) return T(0.0);
  if (IsLE(x, 0.5 * (start + end))) {
    const T t = (x - start) / (end - start);
    return 2.0 * t * t;
  }
  if (IsLt(x, end)) {
    const T t = (x - end) / (end - start);
    return 1.0 - 2.0 * t * t;
  }
  return T(1.0);
}

template <typename T>
T ZShapeOf(T start, T end, T x) {
  if (IsLE(x, start)) return T(1.0);
  if (IsLE(x, 0.5 * (start + end))) {
    const T t = (x - start) / (end - start);
    return 1.0 - 2.0 * t * t;
  }
  if (IsLt(x, end)) {
    const T t = (x - end) / (end - start);
    return 2.0 * t * t;
  }
  return T(0.0);
}

template <typename T>
T DiscreteShape(const T* p, std::size_t n, T x) {
  const std::size_t count = n / 2;
  if (count == 0) return T(kNaN);
  const T* xs = p;  // stride 2
  if (IsLE(x, xs[0])) return p[1];
  if (IsGE(x, xs[2 * (count - 1)])) return p[2 * (count - 1) + 1];
  // First point with x_i >= x (std::lower_bound over the pairs).
  std::size_t lo = 0, hi = count;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (xs[2 * mid] < x)
      lo = mid + 1;
    else
      hi = mid;
  }
  const std::size_t lower = lo;
  if (lower < count && IsEq(x, xs[2 * lower])) return p[2 * lower + 1];
  // First point with x_i > x (std::upper_bound).
  lo = 0;
  hi = count;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (!(x < xs[2 * mid]))
      lo = mid + 1;
    else
      hi = mid;
  }
  const std::size_t upper = lo;
  if (lower == 0 || upper >= count) return T(kNaN);  // unsorted points
  const std::size_t left = lower - 1;
  return FlScale(x, xs[2 * left], xs[2 * upper], p[2 * left + 1], p[2 * upper + 1]);
}

// --- Membership functions, one per type (NaN x is handled by the caller) ----------------------

template <typename T>
T Trapezoid(const T* p, std::size_t, T h, T x) {
  return h * detail::TrapezoidShape<T>(p[0], p[1], p[2], p[3], x);
}
template <typename T>
T TriangleMf(const T* p, std::size_t, T h, T x) {
  return h * TriangleShape<T>(p[0], p[1], p[2], x);
}
template <typename T>
T LeftShoulder(const T* p, std::size_t, T h, T x) {
  return h * detail::TrapezoidShape<T>(-kInf, -kInf, p[0], p[1], x);
}
template <typename T>
T RightShoulder(const T* p, std::size_t, T h, T x) {
  return h * detail::TrapezoidShape<T>(p[0], p[1], kInf, kInf, x);
}
double Rectangle(const double* p, std::size_t, double h, double x) {
  return (IsGE(x, p[0]) && IsLE(x, p[1])) ? h * 1.0 : h * 0.0;
}
template <typename T>
T Gaussian(const T* p, std::size_t, T h, T x) {
  return h * Exp((-(x - p[0]) * (x - p[0])) / (2.0 * p[1] * p[1]));
}
template <typename T>
T GaussianProduct(const T* p, std::size_t, T h, T x) {
  T a = 1.0, b = 1.0;
  if (IsLt(x, p[0])) a = Exp((-(x - p[0]) * (x - p[0])) / (2.0 * p[1] * p[1]));
  if (IsGt(x, p[2])) b = Exp((-(x - p[2]) * (x - p[2])) / (2.0 * p[3] * p[3]));
  return h * a * b;
}
template <typename T>
T Bell(const T* p, std::size_t, T h, T x) {
  return h * (1.0 / (1.0 + Pow(Abs((x - p[0]) / p[1]), 2.0 * p[2])));
}
template <typename T>
T Sigmoid(const T* p, std::size_t, T h, T x) {
  return h * 1.0 / (1.0 + Exp(-p[1] * (x - p[0])));
}
template <typename T>
T SigmoidDifference(const T* p, std::size_t, T h, T x) {
  const T a = 1.0 / (1.0 + Exp(-p[1] * (x - p[0])));
  const T b = 1.0 / (1.0 + Exp(-p[2] * (x - p[3])));
  return h * Abs(a - b);
}
template <typename T>
T SigmoidProduct(const T* p, std::size_t, T h, T x) {
  const T a = 1.0 + Exp(-p[1] * (x - p[0]));
  const T b = 1.0 + Exp(-p[2] * (x - p[3]));
  return h * 1.0 / (a * b);
}
template <typename T>
T PiShape(const T* p, std::size_t, T h, T x) {
  return h * SShapeOf<T>(p[0], p[1], x) * ZShapeOf<T>(p[2], p[3], x);
}
template <typename T>
T SShapeMf(const T* p, std::size_t, T h, T x) {
  return h * SShapeOf<T>(p[0], p[1], x);
}
template <typename T>
T ZShapeMf(const T* p, std::size_t, T h, T x) {
  return h * ZShapeOf<T>(p[0], p[1], x);
}
template <typename T>
T Ramp(const T* p, std::size_t, T h, T x) {
  return detail::RampShape<T>(p[0], p[1], h, x);
}
template <typename T>
T Cosine(const T* p, std::size_t, T h, T x) {
  const T center = p[0], width = p[1];
  if (IsLt(x, center - 0.5 * width) || IsGt(x, center + 0.5 * width)) return h * 0.0;
  const double pi = 4.0 * std::atan(1.0);
  return h * (0.5 * (1.0 + Cos(2.0 / width * pi * (x - center))));
}
template <typename T>
T Concave(const T* p, std::size_t, T h, T x) {
  const T inflection = p[0], end = p[1];
  if (IsLE(inflection, end)) {
    if (IsLt(x, end)) return h * (end - inflection) / (2.0 * end - inflection - x);
  } else {
    if (IsGt(x, end)) return h * (inflection - end) / (inflection - 2.0 * end + x);
  }
  return h * 1.0;
}
template <typename T>
T Spike(const T* p, std::size_t, T h, T x) {
  return h * Exp(-Abs(10.0 / p[1] * (x - p[0])));
}
double Binary(const double* p, std::size_t, double h, double x) {
  const double start = p[0], direction = p[1];
  if (direction > start && IsGE(x, start)) return h * 1.0;
  if (direction < start && IsLE(x, start)) return h * 1.0;
  return h * 0.0;
}
template <typename T>
T DiscreteMf(const T* p, std::size_t n, T h, T x) {
  return h * DiscreteShape<T>(p, n, x);
}

template <typename T>
T SemiEllipse(const T* p, std::size_t, T h, T x) {
  if (IsLt(x, p[0]) || IsGt(x, p[1])) return h * 0.0;
  const T radius = 0.5 * (p[1] - p[0]);
  if (!(radius > 0.0)) return h * 1.0;  // a point, and x within the tolerance of it
  const T u = (x - (p[0] + radius)) / radius;
  const T rest = 1.0 - u * u;
  return h * Sqrt(rest > 0.0 ? rest : T(0.0));
}

// The exact partial derivatives of a shape (TermTypeInfo::gradient): the shape run on dual
// numbers once per parameter and once along x.
template <Dual (*Shape)(const Dual*, std::size_t, Dual, Dual)>
double Gradient(const double* p, std::size_t n, double h, double x, double* d_params, double* d_x) {
  detail::SmallArray<Dual> q(n);
  for (std::size_t i = 0; i < n; ++i) q[i] = Dual(p[i]);
  for (std::size_t i = 0; i < n; ++i) {
    q[i].d = 1.0;
    d_params[i] = Shape(q.data(), n, Dual(h), Dual(x)).d;
    q[i].d = 0.0;
  }
  const Dual y = Shape(q.data(), n, Dual(h), Dual(x, 1.0));
  *d_x = y.d;
  return y.v;
}

// --- fuzzylite's Term::tsukamoto overrides ---------------------------------------------------

double RampTsukamoto(const double* p, std::size_t, double, double w, double, double) {
  return FlScale(w, 0.0, 1.0, p[0], p[1]);
}
double SigmoidTsukamoto(const double* p, std::size_t, double, double w, double minimum,
                        double maximum) {
  const double slope = p[1], inflection = p[0];
  if (IsEq(w, 1.0)) return IsGE(slope, 0.0) ? maximum : minimum;
  if (IsEq(w, 0.0)) return IsGE(slope, 0.0) ? minimum : maximum;
  return inflection + (std::log(1.0 / w - 1.0) / -slope);
}
double SShapeTsukamoto(const double* p, std::size_t n, double h, double w, double, double) {
  const double diff = p[1] - p[0];
  const double a = p[0] + std::sqrt(0.5 * w * diff * diff);
  const double b = p[1] + std::sqrt(-0.5 * (w - 1.0) * diff * diff);
  return std::abs(w - SShapeMf(p, n, h, a)) < std::abs(w - SShapeMf(p, n, h, b)) ? a : b;
}
double ZShapeTsukamoto(const double* p, std::size_t n, double h, double w, double, double) {
  const double diff = p[1] - p[0];
  const double a = p[0] + std::sqrt(-0.5 * (w - 1.0) * diff * diff);
  const double b = p[1] + std::sqrt(0.5 * w * diff * diff);
  return std::abs(w - ZShapeMf(p, n, h, a)) < std::abs(w - ZShapeMf(p, n, h, b)) ? a : b;
}
double ConcaveTsukamoto(const double* p, std::size_t n, double h, double w, double, double) {
  // fuzzylite 6.0 inverts the membership of the degree itself; reproduced as is.
  const double i = p[0], e = p[1];
  return (i - e) / Concave(p, n, h, w) + 2.0 * e - i;
}

// --- The table ---------------------------------------------------------------------------------
// Fields: type, .rules name, fuzzylite class, MATLAB name, MATLAB order, parameter count and names,
// example, points, ordered, piecewise linear with its knots, consequent, membership, Tsukamoto
// inverse, C membership statements, C math, C Tsukamoto statements (term_types.h says what each
// means).

// clang-format off
constexpr TermTypeInfo kTermTypes[] = {
    {TermType::kTrapezoid, "trapezoid", "Trapezoid", "trapmf", "", 4, "a b c d", "0.1 0.3 0.6 0.9",
     /*points=*/true, /*ordered=*/true, /*piecewise_linear=*/true, /*knot_stride=*/1, /*knot_count=*/-1,
     /*consequent=*/false, Trapezoid<double>, Gradient<Trapezoid<Dual>>, nullptr,
     R"C(return h * tfx_trapezoid(q[0], q[1], q[2], q[3], x);)C",
     /*c_needs_math=*/false,
     nullptr},
    {TermType::kTriangle, "triangle", "Triangle", "trimf", "", 3, "a b c", "0.2 0.5 0.8",
     /*points=*/true, /*ordered=*/true, /*piecewise_linear=*/true, /*knot_stride=*/1, /*knot_count=*/-1,
     /*consequent=*/false, TriangleMf<double>, Gradient<TriangleMf<Dual>>, nullptr,
     R"C(      if (tfx_lt(x, q[0]) || tfx_gt(x, q[2])) return h * TFX_K(0.0);
      if (tfx_eq(x, q[1])) return h * TFX_K(1.0);
      if (tfx_lt(x, q[1])) {
        if (q[0] == -TFX_INF) return h * TFX_K(1.0);
        return h * ((x - q[0]) / (q[1] - q[0]));
      }
      if (q[2] == TFX_INF) return h * TFX_K(1.0);
      return h * ((q[2] - x) / (q[2] - q[1]));)C",
     /*c_needs_math=*/false,
     nullptr},
    {TermType::kLeftShoulder, "left_shoulder", nullptr, nullptr, "", 2, "a b", "0.3 0.6",
     /*points=*/true, /*ordered=*/true, /*piecewise_linear=*/true, /*knot_stride=*/1, /*knot_count=*/-1,
     /*consequent=*/false, LeftShoulder<double>, Gradient<LeftShoulder<Dual>>, nullptr,
     R"C(return h * tfx_trapezoid(-TFX_INF, -TFX_INF, q[0], q[1], x);)C",
     /*c_needs_math=*/false,
     nullptr},
    {TermType::kRightShoulder, "right_shoulder", nullptr, nullptr, "", 2, "a b", "0.4 0.7",
     /*points=*/true, /*ordered=*/true, /*piecewise_linear=*/true, /*knot_stride=*/1, /*knot_count=*/-1,
     /*consequent=*/false, RightShoulder<double>, Gradient<RightShoulder<Dual>>, nullptr,
     R"C(return h * tfx_trapezoid(q[0], q[1], TFX_INF, TFX_INF, x);)C",
     /*c_needs_math=*/false,
     nullptr},
    {TermType::kRectangle, "rectangle", "Rectangle", "rectmf", "", 2, "start end", "0.3 0.6",
     /*points=*/true, /*ordered=*/true, /*piecewise_linear=*/true, /*knot_stride=*/1, /*knot_count=*/-1,
     /*consequent=*/false, Rectangle, nullptr, nullptr,
     R"C(      return (tfx_ge(x, q[0]) && tfx_le(x, q[1])) ? h * TFX_K(1.0) : h * TFX_K(0.0);)C",
     /*c_needs_math=*/false,
     nullptr},
    {TermType::kGaussian, "gaussian", "Gaussian", "gaussmf", "10", 2, "mean sigma", "0.5 0.15",
     /*points=*/false, /*ordered=*/false, /*piecewise_linear=*/false, /*knot_stride=*/1, /*knot_count=*/0,
     /*consequent=*/false, Gaussian<double>, Gradient<Gaussian<Dual>>, nullptr,
     R"C(      return h * TFX_EXP((-(x - q[0]) * (x - q[0])) / (TFX_K(2.0) * q[1] * q[1]));)C",
     /*c_needs_math=*/true,
     nullptr},
    {TermType::kGaussianProduct, "gaussian_product", "GaussianProduct", "gauss2mf", "1032", 4, "meanA sigmaA meanB sigmaB", "0.3 0.1 0.6 0.15",
     /*points=*/false, /*ordered=*/false, /*piecewise_linear=*/false, /*knot_stride=*/1, /*knot_count=*/0,
     /*consequent=*/false, GaussianProduct<double>, Gradient<GaussianProduct<Dual>>, nullptr,
     R"C(      a = TFX_K(1.0);
      b = TFX_K(1.0);
      if (tfx_lt(x, q[0])) a = TFX_EXP((-(x - q[0]) * (x - q[0])) / (TFX_K(2.0) * q[1] * q[1]));
      if (tfx_gt(x, q[2])) b = TFX_EXP((-(x - q[2]) * (x - q[2])) / (TFX_K(2.0) * q[3] * q[3]));
      return h * a * b;)C",
     /*c_needs_math=*/true,
     nullptr},
    {TermType::kBell, "bell", "Bell", "gbellmf", "201", 3, "center width slope", "0.5 0.2 3",
     /*points=*/false, /*ordered=*/false, /*piecewise_linear=*/false, /*knot_stride=*/1, /*knot_count=*/0,
     /*consequent=*/false, Bell<double>, Gradient<Bell<Dual>>, nullptr,
     R"C(      return h * (TFX_K(1.0) / (TFX_K(1.0) + TFX_POW(tfx_abs((x - q[0]) / q[1]), TFX_K(2.0) * q[2])));)C",
     /*c_needs_math=*/true,
     nullptr},
    {TermType::kSigmoid, "sigmoid", "Sigmoid", "sigmf", "10", 2, "inflection slope", "0.5 12",
     /*points=*/false, /*ordered=*/false, /*piecewise_linear=*/false, /*knot_stride=*/1, /*knot_count=*/0,
     /*consequent=*/false, Sigmoid<double>, Gradient<Sigmoid<Dual>>, SigmoidTsukamoto,
     R"C(      return h * TFX_K(1.0) / (TFX_K(1.0) + TFX_EXP(-q[1] * (x - q[0])));)C",
     /*c_needs_math=*/true,
     R"C(      if (tfx_eq(w, TFX_K(1.0))) return tfx_ge(q[1], TFX_K(0.0)) ? max : min;
      if (tfx_eq(w, TFX_K(0.0))) return tfx_ge(q[1], TFX_K(0.0)) ? min : max;
      return q[0] + TFX_LOG(TFX_K(1.0) / w - TFX_K(1.0)) / -q[1];)C"},
    {TermType::kSigmoidDifference, "sigmoid_difference", "SigmoidDifference", "dsigmf", "1023", 4, "left rising falling right", "0.3 14 12 0.7",
     /*points=*/false, /*ordered=*/false, /*piecewise_linear=*/false, /*knot_stride=*/1, /*knot_count=*/0,
     /*consequent=*/false, SigmoidDifference<double>, Gradient<SigmoidDifference<Dual>>, nullptr,
     R"C(      a = TFX_K(1.0) / (TFX_K(1.0) + TFX_EXP(-q[1] * (x - q[0])));
      b = TFX_K(1.0) / (TFX_K(1.0) + TFX_EXP(-q[2] * (x - q[3])));
      return h * tfx_abs(a - b);)C",
     /*c_needs_math=*/true,
     nullptr},
    {TermType::kSigmoidProduct, "sigmoid_product", "SigmoidProduct", "psigmf", "1023", 4, "left rising falling right", "0.3 14 -12 0.7",
     /*points=*/false, /*ordered=*/false, /*piecewise_linear=*/false, /*knot_stride=*/1, /*knot_count=*/0,
     /*consequent=*/false, SigmoidProduct<double>, Gradient<SigmoidProduct<Dual>>, nullptr,
     R"C(      a = TFX_K(1.0) + TFX_EXP(-q[1] * (x - q[0]));
      b = TFX_K(1.0) + TFX_EXP(-q[2] * (x - q[3]));
      return h * TFX_K(1.0) / (a * b);)C",
     /*c_needs_math=*/true,
     nullptr},
    {TermType::kPiShape, "pi_shape", "PiShape", "pimf", "", 4, "bottomLeft topLeft topRight bottomRight", "0.1 0.4 0.6 0.9",
     /*points=*/true, /*ordered=*/true, /*piecewise_linear=*/false, /*knot_stride=*/1, /*knot_count=*/0,
     /*consequent=*/false, PiShape<double>, Gradient<PiShape<Dual>>, nullptr,
     R"C(      return h * tfx_sshape(q[0], q[1], x) * tfx_zshape(q[2], q[3], x);)C",
     /*c_needs_math=*/false,
     nullptr},
    {TermType::kSShape, "s_shape", "SShape", "smf", "", 2, "start end", "0.2 0.7",
     /*points=*/true, /*ordered=*/true, /*piecewise_linear=*/false, /*knot_stride=*/1, /*knot_count=*/0,
     /*consequent=*/false, SShapeMf<double>, Gradient<SShapeMf<Dual>>, SShapeTsukamoto,
     R"C(return h * tfx_sshape(q[0], q[1], x);)C",
     /*c_needs_math=*/false,
     R"C(      d = q[1] - q[0];
      a = q[0] + TFX_SQRT(TFX_K(0.5) * w * d * d);
      b = q[1] + TFX_SQRT(-TFX_K(0.5) * (w - TFX_K(1.0)) * d * d);
      if (tfx_abs(w - tfx_membership(p, t, a, sys, slot)) < tfx_abs(w - tfx_membership(p, t, b, sys, slot)))
        return a;
      return b;)C"},
    {TermType::kZShape, "z_shape", "ZShape", "zmf", "", 2, "start end", "0.3 0.8",
     /*points=*/true, /*ordered=*/true, /*piecewise_linear=*/false, /*knot_stride=*/1, /*knot_count=*/0,
     /*consequent=*/false, ZShapeMf<double>, Gradient<ZShapeMf<Dual>>, ZShapeTsukamoto,
     R"C(return h * tfx_zshape(q[0], q[1], x);)C",
     /*c_needs_math=*/false,
     R"C(      d = q[1] - q[0];
      a = q[0] + TFX_SQRT(-TFX_K(0.5) * (w - TFX_K(1.0)) * d * d);
      b = q[1] + TFX_SQRT(TFX_K(0.5) * w * d * d);
      if (tfx_abs(w - tfx_membership(p, t, a, sys, slot)) < tfx_abs(w - tfx_membership(p, t, b, sys, slot)))
        return a;
      return b;)C"},
    {TermType::kRamp, "ramp", "Ramp", "rampmf", "", 2, "start end", "0.2 0.8",
     /*points=*/true, /*ordered=*/false, /*piecewise_linear=*/true, /*knot_stride=*/1, /*knot_count=*/-1,
     /*consequent=*/false, Ramp<double>, Gradient<Ramp<Dual>>, RampTsukamoto,
     R"C(      if (tfx_eq(q[0], q[1])) return h * TFX_K(0.0);
      if (tfx_lt(q[0], q[1])) {
        if (tfx_le(x, q[0])) return h * TFX_K(0.0);
        if (tfx_ge(x, q[1])) return h * TFX_K(1.0);
        return h * (x - q[0]) / (q[1] - q[0]);
      }
      if (tfx_ge(x, q[0])) return h * TFX_K(0.0);
      if (tfx_le(x, q[1])) return h * TFX_K(1.0);
      return h * (q[0] - x) / (q[0] - q[1]);)C",
     /*c_needs_math=*/false,
     R"C(return tfx_scale(w, TFX_K(0.0), TFX_K(1.0), q[0], q[1]);)C"},
    {TermType::kCosine, "cosine", "Cosine", "cosinemf", "", 2, "center width", "0.5 0.6",
     /*points=*/false, /*ordered=*/false, /*piecewise_linear=*/false, /*knot_stride=*/1, /*knot_count=*/0,
     /*consequent=*/false, Cosine<double>, Gradient<Cosine<Dual>>, nullptr,
     R"C(      if (tfx_lt(x, q[0] - TFX_K(0.5) * q[1]) || tfx_gt(x, q[0] + TFX_K(0.5) * q[1]))
        return h * TFX_K(0.0);
      return h * (TFX_K(0.5) * (TFX_K(1.0) + TFX_COS(TFX_K(2.0) / q[1] *
                                                     TFX_K(3.14159265358979323846) * (x - q[0]))));)C",
     /*c_needs_math=*/true,
     nullptr},
    {TermType::kConcave, "concave", "Concave", "concavemf", "", 2, "inflection end", "0.4 0.8",
     /*points=*/false, /*ordered=*/false, /*piecewise_linear=*/false, /*knot_stride=*/1, /*knot_count=*/0,
     /*consequent=*/false, Concave<double>, Gradient<Concave<Dual>>, ConcaveTsukamoto,
     R"C(      if (tfx_le(q[0], q[1])) {
        if (tfx_lt(x, q[1])) return h * (q[1] - q[0]) / (TFX_K(2.0) * q[1] - q[0] - x);
      } else {
        if (tfx_gt(x, q[1])) return h * (q[0] - q[1]) / (q[0] - TFX_K(2.0) * q[1] + x);
      }
      return h * TFX_K(1.0);)C",
     /*c_needs_math=*/false,
     R"C(/* fuzzylite 6's inverse, membership of the degree included */
      return (q[0] - q[1]) / tfx_membership(p, t, w, sys, slot) + TFX_K(2.0) * q[1] - q[0];)C"},
    {TermType::kSpike, "spike", "Spike", "spikemf", "", 2, "center width", "0.5 0.4",
     /*points=*/false, /*ordered=*/false, /*piecewise_linear=*/false, /*knot_stride=*/1, /*knot_count=*/0,
     /*consequent=*/false, Spike<double>, Gradient<Spike<Dual>>, nullptr,
     R"C(      return h * TFX_EXP(-tfx_abs(TFX_K(10.0) / q[1] * (x - q[0])));)C",
     /*c_needs_math=*/true,
     nullptr},
    {TermType::kBinary, "binary", "Binary", "binarymf", "", 2, "start direction", "0.5 1",
     /*points=*/false, /*ordered=*/false, /*piecewise_linear=*/true, /*knot_stride=*/1, /*knot_count=*/1,
     /*consequent=*/false, Binary, nullptr, nullptr,
     R"C(      if (q[1] > q[0] && tfx_ge(x, q[0])) return h * TFX_K(1.0);
      if (q[1] < q[0] && tfx_le(x, q[0])) return h * TFX_K(1.0);
      return h * TFX_K(0.0);)C",
     /*c_needs_math=*/false,
     nullptr},
    {TermType::kDiscrete, "discrete", "Discrete", "discretemf", "", -1, "x1 y1 x2 y2 ...", "0 0 0.3 1 0.6 0.4 1 0",
     /*points=*/false, /*ordered=*/false, /*piecewise_linear=*/true, /*knot_stride=*/2, /*knot_count=*/-1,
     /*consequent=*/false, DiscreteMf<double>, Gradient<DiscreteMf<Dual>>, nullptr,
     R"C(return h * tfx_discrete(q, t->n_params, x);)C",
     /*c_needs_math=*/false,
     nullptr},
    {TermType::kConstant, "constant", "Constant", "constant", "", 1, "value", "0.5",
     /*points=*/false, /*ordered=*/false, /*piecewise_linear=*/false, /*knot_stride=*/1, /*knot_count=*/0,
     /*consequent=*/true, nullptr, nullptr, nullptr,
     nullptr,
     /*c_needs_math=*/false,
     nullptr},
    {TermType::kLinear, "linear", "Linear", "linear", "", -1, "c1 ... cn k", "",
     /*points=*/false, /*ordered=*/false, /*piecewise_linear=*/false, /*knot_stride=*/1, /*knot_count=*/0,
     /*consequent=*/true, nullptr, nullptr, nullptr,
     nullptr,
     /*c_needs_math=*/false,
     nullptr},
    {TermType::kFunction, "function", "Function", "function", "", 0, "(formula)", "",
     /*points=*/false, /*ordered=*/false, /*piecewise_linear=*/false, /*knot_stride=*/1, /*knot_count=*/0,
     /*consequent=*/true, nullptr, nullptr, nullptr,
     nullptr,
     /*c_needs_math=*/false,
     nullptr},
    {TermType::kSemiEllipse, "semi_ellipse", nullptr, nullptr, "", 2, "start end", "0.2 0.8",
     /*points=*/true, /*ordered=*/true, /*piecewise_linear=*/false, /*knot_stride=*/1, /*knot_count=*/0,
     /*consequent=*/false, SemiEllipse<double>, Gradient<SemiEllipse<Dual>>, nullptr,
     R"C(      if (tfx_lt(x, q[0]) || tfx_gt(x, q[1])) return h * TFX_K(0.0);
      a = TFX_K(0.5) * (q[1] - q[0]);
      if (!(a > TFX_K(0.0))) return h * TFX_K(1.0);
      b = (x - (q[0] + a)) / a;
      b = TFX_K(1.0) - b * b;
      return h * TFX_SQRT(b > TFX_K(0.0) ? b : TFX_K(0.0));)C",
     /*c_needs_math=*/true,
     nullptr},
};
// clang-format on

constexpr std::size_t kTermTypeCount = sizeof(kTermTypes) / sizeof(kTermTypes[0]);

// The table is indexed by TermType: entry i must describe type i.
constexpr bool InTermTypeOrder() {
  for (std::size_t i = 0; i < kTermTypeCount; ++i) {
    if (static_cast<std::size_t>(kTermTypes[i].type) != i) return false;
  }
  return true;
}
static_assert(InTermTypeOrder(), "kTermTypes must list every TermType in enumerator order");
static_assert(kTermTypeCount == static_cast<std::size_t>(TermType::kSemiEllipse) + 1,
              "every TermType needs an entry in kTermTypes");

bool EqualsIgnoringCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

}  // namespace

std::span<const TermTypeInfo> TermTypes() { return {kTermTypes, kTermTypeCount}; }

const TermTypeInfo& TermTypeOf(TermType type) { return kTermTypes[static_cast<std::size_t>(type)]; }

const TermTypeInfo* FindTermTypeByName(std::string_view name) {
  for (const TermTypeInfo& info : kTermTypes) {
    if (name == info.name) return &info;
  }
  return nullptr;
}

const TermTypeInfo* FindTermTypeByFuzzyliteClass(std::string_view name) {
  for (const TermTypeInfo& info : kTermTypes) {
    if (info.fuzzylite_class != nullptr && EqualsIgnoringCase(name, info.fuzzylite_class))
      return &info;
  }
  return nullptr;
}

const TermTypeInfo* FindTermTypeByMatlabName(std::string_view name) {
  for (const TermTypeInfo& info : kTermTypes) {
    if (info.matlab_name != nullptr && EqualsIgnoringCase(name, info.matlab_name)) return &info;
  }
  return nullptr;
}

}  // namespace terrafis::fis
