// Membership functions of every term type, with fuzzylite 6.0 semantics (its 1e-6 comparison
// tolerance, `height` scaling, and its Term::tsukamoto inverses of the monotonic shapes).
#include <algorithm>
#include <cmath>

#include "eval_internal.h"
#include "terrafis/fis/model.h"

namespace terrafis::fis {
namespace detail {
namespace {

double Triangle(double a, double b, double c, double x) {
  if (IsLt(x, a) || IsGt(x, c)) return 0.0;
  if (IsEq(x, b)) return 1.0;
  if (IsLt(x, b)) {
    if (a == -kInf) return 1.0;
    return (x - a) / (b - a);
  }
  if (c == kInf) return 1.0;
  return (c - x) / (c - b);
}

double SShape(double start, double end, double x) {
  if (IsLE(x, start)) return 0.0;
  if (IsLE(x, 0.5 * (start + end))) {
    const double t = (x - start) / (end - start);
    return 2.0 * t * t;
  }
  if (IsLt(x, end)) {
    const double t = (x - end) / (end - start);
    return 1.0 - 2.0 * t * t;
  }
  return 1.0;
}

double ZShape(double start, double end, double x) {
  if (IsLE(x, start)) return 1.0;
  if (IsLE(x, 0.5 * (start + end))) {
    const double t = (x - start) / (end - start);
    return 1.0 - 2.0 * t * t;
  }
  if (IsLt(x, end)) {
    const double t = (x - end) / (end - start);
    return 2.0 * t * t;
  }
  return 0.0;
}

double Discrete(const double* p, std::size_t n, double x) {
  const std::size_t count = n / 2;
  if (count == 0) return kNaN;
  const double* xs = p;  // stride 2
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
  if (lower == 0 || upper >= count) return kNaN;  // unsorted points
  const std::size_t left = lower - 1;
  return FlScale(x, xs[2 * left], xs[2 * upper], p[2 * left + 1], p[2 * upper + 1]);
}

}  // namespace

double ShapeMembership(TermType type, const double* p, std::size_t n, double h, double x) {
  if (IsNaN(x)) return kNaN;
  switch (type) {
    case TermType::kTrapezoid:
      return h * TrapezoidShape(p[0], p[1], p[2], p[3], x);
    case TermType::kTriangle:
      return h * Triangle(p[0], p[1], p[2], x);
    case TermType::kLeftShoulder:
      return h * TrapezoidShape(-kInf, -kInf, p[0], p[1], x);
    case TermType::kRightShoulder:
      return h * TrapezoidShape(p[0], p[1], kInf, kInf, x);
    case TermType::kRectangle:
      return (IsGE(x, p[0]) && IsLE(x, p[1])) ? h * 1.0 : h * 0.0;
    case TermType::kGaussian:
      return h * std::exp((-(x - p[0]) * (x - p[0])) / (2.0 * p[1] * p[1]));
    case TermType::kGaussianProduct: {
      double a = 1.0, b = 1.0;
      if (IsLt(x, p[0])) a = std::exp((-(x - p[0]) * (x - p[0])) / (2.0 * p[1] * p[1]));
      if (IsGt(x, p[2])) b = std::exp((-(x - p[2]) * (x - p[2])) / (2.0 * p[3] * p[3]));
      return h * a * b;
    }
    case TermType::kBell:
      return h * (1.0 / (1.0 + std::pow(std::abs((x - p[0]) / p[1]), 2.0 * p[2])));
    case TermType::kSigmoid:
      return h * 1.0 / (1.0 + std::exp(-p[1] * (x - p[0])));
    case TermType::kSigmoidDifference: {
      const double a = 1.0 / (1.0 + std::exp(-p[1] * (x - p[0])));
      const double b = 1.0 / (1.0 + std::exp(-p[2] * (x - p[3])));
      return h * std::abs(a - b);
    }
    case TermType::kSigmoidProduct: {
      const double a = 1.0 + std::exp(-p[1] * (x - p[0]));
      const double b = 1.0 + std::exp(-p[2] * (x - p[3]));
      return h * 1.0 / (a * b);
    }
    case TermType::kPiShape: {
      double s;
      if (IsLE(x, p[0])) {
        s = 0.0;
      } else if (IsLE(x, 0.5 * (p[0] + p[1]))) {
        const double t = (x - p[0]) / (p[1] - p[0]);
        s = 2.0 * t * t;
      } else if (IsLt(x, p[1])) {
        const double t = (x - p[1]) / (p[1] - p[0]);
        s = 1.0 - 2.0 * t * t;
      } else {
        s = 1.0;
      }
      double z;
      if (IsLE(x, p[2])) {
        z = 1.0;
      } else if (IsLE(x, 0.5 * (p[2] + p[3]))) {
        const double t = (x - p[2]) / (p[3] - p[2]);
        z = 1.0 - 2.0 * t * t;
      } else if (IsLt(x, p[3])) {
        const double t = (x - p[3]) / (p[3] - p[2]);
        z = 2.0 * t * t;
      } else {
        z = 0.0;
      }
      return h * s * z;
    }
    case TermType::kSShape:
      return h * SShape(p[0], p[1], x);
    case TermType::kZShape:
      return h * ZShape(p[0], p[1], x);
    case TermType::kRamp:
      return RampShape(p[0], p[1], h, x);
    case TermType::kCosine: {
      const double center = p[0], width = p[1];
      if (IsLt(x, center - 0.5 * width) || IsGt(x, center + 0.5 * width)) return h * 0.0;
      const double pi = 4.0 * std::atan(1.0);
      return h * (0.5 * (1.0 + std::cos(2.0 / width * pi * (x - center))));
    }
    case TermType::kConcave: {
      const double inflection = p[0], end = p[1];
      if (IsLE(inflection, end)) {
        if (IsLt(x, end)) return h * (end - inflection) / (2.0 * end - inflection - x);
      } else {
        if (IsGt(x, end)) return h * (inflection - end) / (inflection - 2.0 * end + x);
      }
      return h * 1.0;
    }
    case TermType::kSpike:
      return h * std::exp(-std::abs(10.0 / p[1] * (x - p[0])));
    case TermType::kBinary: {
      const double start = p[0], direction = p[1];
      if (direction > start && IsGE(x, start)) return h * 1.0;
      if (direction < start && IsLE(x, start)) return h * 1.0;
      return h * 0.0;
    }
    case TermType::kDiscrete:
      return h * Discrete(p, n, x);
    case TermType::kConstant:
    case TermType::kLinear:
    case TermType::kFunction:
      break;
  }
  return kNaN;
}

double ShapeTsukamoto(TermType type, const double* p, std::size_t n, double h, double w,
                      double minimum, double maximum) {
  switch (type) {
    case TermType::kRamp:
      return FlScale(w, 0.0, 1.0, p[0], p[1]);
    case TermType::kSigmoid: {
      const double slope = p[1], inflection = p[0];
      if (IsEq(w, 1.0)) return IsGE(slope, 0.0) ? maximum : minimum;
      if (IsEq(w, 0.0)) return IsGE(slope, 0.0) ? minimum : maximum;
      return inflection + (std::log(1.0 / w - 1.0) / -slope);
    }
    case TermType::kSShape: {
      const double diff = p[1] - p[0];
      const double a = p[0] + std::sqrt(0.5 * w * diff * diff);
      const double b = p[1] + std::sqrt(-0.5 * (w - 1.0) * diff * diff);
      return std::abs(w - ShapeMembership(type, p, n, h, a)) <
                     std::abs(w - ShapeMembership(type, p, n, h, b))
                 ? a
                 : b;
    }
    case TermType::kZShape: {
      const double diff = p[1] - p[0];
      const double a = p[0] + std::sqrt(-0.5 * (w - 1.0) * diff * diff);
      const double b = p[1] + std::sqrt(0.5 * w * diff * diff);
      return std::abs(w - ShapeMembership(type, p, n, h, a)) <
                     std::abs(w - ShapeMembership(type, p, n, h, b))
                 ? a
                 : b;
    }
    case TermType::kConcave: {
      // fuzzylite 6.0 inverts the membership of the degree itself; reproduced as is.
      const double i = p[0], e = p[1];
      return (i - e) / ShapeMembership(type, p, n, h, w) + 2.0 * e - i;
    }
    default:
      return ShapeMembership(type, p, n, h, w);
  }
}

bool IsPiecewiseLinear(TermType type) {
  switch (type) {
    case TermType::kTrapezoid:
    case TermType::kTriangle:
    case TermType::kLeftShoulder:
    case TermType::kRightShoulder:
    case TermType::kRectangle:
    case TermType::kRamp:
    case TermType::kBinary:
    case TermType::kDiscrete:
      return true;
    default:
      return false;
  }
}

}  // namespace detail

double Membership(const Term& term, double x) {
  const int required = ParameterCount(term.type);
  const std::size_t n = term.params.size();
  if (term.type == TermType::kConstant || term.type == TermType::kLinear ||
      term.type == TermType::kFunction) {
    return detail::kNaN;
  }
  if (required >= 0 && n < static_cast<std::size_t>(required)) return detail::kNaN;
  if (term.type == TermType::kDiscrete && n < 2) return detail::kNaN;
  return detail::ShapeMembership(term.type, term.params.data(), n, term.height, x);
}

}  // namespace terrafis::fis
