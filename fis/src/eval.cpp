// The evaluator: Evaluate(), EvaluateBatch() and Explain() over a compiled ProgramData.
//
// One evaluation, per system in file order: clamp and copy the system's inputs, compute the
// membership degrees its rules read, run every enabled rule block in order (a rule fires when its
// weighted degree exceeds fuzzylite's 1e-6 tolerance; later rules see the activation degrees of
// earlier ones, fuzzylite's Aggregated::activationDegree), then defuzzify its outputs in order.
// No allocation, no exceptions, no virtual calls: the program is a set of flat arrays and the
// working memory is the caller's Scratch.
#include <algorithm>
#include <cmath>
#include <cstring>
#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "eval_internal.h"
#include "eval_program.h"
#include "formula.h"
#include "terrafis/fis/program.h"

namespace terrafis::fis {
namespace detail {
namespace {

// a > b ? a : b, and x >= t ? x : 0, as one max / compare-and-mask (the compiler makes the
// ternaries a compare and a move through integer registers, or a branch).
inline double SelectMax(double a, double b) {
#if defined(__SSE2__)
  return _mm_cvtsd_f64(_mm_max_sd(_mm_set_sd(a), _mm_set_sd(b)));
#else
  return a > b ? a : b;
#endif
}
inline double KeepIfAtLeast(double x, double t) {
#if defined(__SSE2__)
  const __m128d v = _mm_set_sd(x);
  return _mm_cvtsd_f64(_mm_and_pd(_mm_cmpge_sd(v, _mm_set_sd(t)), v));
#else
  return x >= t ? x : 0.0;
#endif
}

struct View {
  double* values;
  double* mu;
  double* stack;
  double* fstack;
  double* act;
  std::int32_t* fired;
  std::int32_t* count;
  Firing* firings;
  double* buffer;
  double* points;
};

// The two sums of direct_sums output o, Σ w z and Σ w: after the value slots, in their region
// (ProgramData::off_values), found from them where needed rather than kept in the View, which
// every evaluation builds.
inline double* Sums(const ProgramData& pd, double* values, int o) {
  return values + pd.num_slots + 2 * o;
}

// A rule that fires into a weighted output of constant terms (ProgramData's sums): the clip level
// of its term aggregated as Run()'s consequent loop does (max, the usual one, inline: ApplySNorm()
// is a call), and w·z and w added to the output's two sums, in rule order.
__attribute__((always_inline)) inline void AddConstantFiring(const ProgramData& pd, double* values,
                                                             double& level, SNorm aggregation,
                                                             int output, int constant_param,
                                                             double degree) {
  level = aggregation == SNorm::kMaximum ? FlMax(level, degree)
          : aggregation == SNorm::kNone  ? level + degree
                                         : ApplySNorm(aggregation, level, degree);
  double* sums = Sums(pd, values, output);
  sums[0] += degree * pd.params[constant_param];
  sums[1] += degree;
}

View MakeView(const ProgramData& pd, void* scratch) {
  char* base = static_cast<char*>(scratch);
  View v;
  v.values = reinterpret_cast<double*>(base + pd.off_values);
  v.mu = reinterpret_cast<double*>(base + pd.off_mu);
  v.stack = reinterpret_cast<double*>(base + pd.off_stack);
  v.fstack = reinterpret_cast<double*>(base + pd.off_fstack);
  v.act = reinterpret_cast<double*>(base + pd.off_act);
  v.fired = reinterpret_cast<std::int32_t*>(base + pd.off_fired);
  v.count = reinterpret_cast<std::int32_t*>(base + pd.off_count);
  v.firings = reinterpret_cast<Firing*>(base + pd.off_firings);
  v.buffer = reinterpret_cast<double*>(base + pd.off_buffer);
  v.points = reinterpret_cast<double*>(base + pd.off_points);
  return v;
}

// The value of any term at x: shapes by their membership, Constant by its value, Linear over the
// system's inputs (fuzzylite's Linear::membership), Function by its formula with `x` bound.
inline double TermValue(const ProgramData& pd, const CTerm& t, double x, const View& v) {
  const double* p = pd.params.data() + t.param_offset;
  switch (t.type) {
    case TermType::kTrapezoid:
      if (IsNaN(x)) return kNaN;
      return t.height * TrapezoidShape(p[0], p[1], p[2], p[3], x);
    case TermType::kRamp:  // inline: hybrid/ObstacleAvoidance reads ramps on every row
      if (IsNaN(x)) return kNaN;
      return RampShape(p[0], p[1], t.height, x);
    case TermType::kConstant:
      return p[0];
    case TermType::kLinear: {
      const CSystem& sys = pd.systems[t.system];
      const int inputs = sys.input_end - sys.input_begin;
      const int coefficients = t.param_count;
      double result = 0.0;
      for (int i = 0; i < inputs && i < coefficients; ++i) {
        result += p[i] * v.values[pd.system_inputs[sys.input_begin + i].local_slot];
      }
      if (coefficients > inputs) result += p[coefficients - 1];
      return result;
    }
    case TermType::kFunction: {
      const Formula& f = pd.formulas[t.formula];
      return EvaluateFormula(f.ops.data(), f.ops.size(), v.values, x, v.fstack);
    }
    default:
      return ShapeMembership(t.type, p, t.param_count, t.height, x);
  }
}

inline double RunOps(const COp* op, const COp* end, const double* mu, const double* act,
                     double* stack) {
  int top = -1;
  for (; op != end; ++op) {
    switch (op->code) {
      case COp::kLoadMu:
        stack[++top] = mu[op->index];
        break;
      case COp::kLoadZero:
        stack[++top] = 0.0;
        break;
      case COp::kLoadOne:
        stack[++top] = 1.0;
        break;
      case COp::kLoadAct:
        stack[++top] = act[op->index];
        break;
      case COp::kHedge:
        stack[top] = ApplyHedge(static_cast<Hedge>(op->sub), stack[top]);
        break;
      case COp::kAnd: {
        const double b = stack[top--];
        stack[top] = ApplyTNorm(static_cast<TNorm>(op->sub), stack[top], b);
        break;
      }
      case COp::kOr: {
        const double b = stack[top--];
        stack[top] = ApplySNorm(static_cast<SNorm>(op->sub), stack[top], b);
        break;
      }
      case COp::kNot:
        stack[top] = 1.0 - stack[top];
        break;
    }
  }
  return top >= 0 ? stack[0] : kNaN;
}

inline double Implication(TNorm implication, double mu, double degree) {
  if (implication == TNorm::kMinimum) return FlMin(mu, degree);
  if (implication == TNorm::kAlgebraicProduct) return mu * degree;
  return ApplyTNorm(implication, mu, degree);
}

// TrapezoidShape() without data-dependent branches, times the height, NaN for a NaN x: the same
// value for every x (infinite vertices included), computed with selects so that random inputs
// cost no mispredicted branches and loops over degrees or rows vectorise. One division: the rising
// or the falling side, whichever x is on (inf / inf, an infinite vertex, is NaN and reads as 1).
// `triangle` nonzero: fuzzylite's Triangle a b d (b == c), whose falling side reaches d itself.
inline double TrapezoidDegree(double a, double b, double c, double d, double height,
                              double triangle, double x) {
  const bool outside = (a - x >= kMachEps) | (x - d >= kMachEps);
  const bool rising = b - x >= kMachEps;                         // isLt(x, b)
  const bool core = !(x - c >= kMachEps);                        // isLE(x, c)
  const bool falling = (d - x >= kMachEps) | (triangle != 0.0);  // isLt(x, d)
  const double num = rising ? x - a : d - x;
  const double den = rising ? b - a : d - c;
  double r = num / den;
  r = r < 1.0 ? r : 1.0;
  const double tail = d == kInf ? 1.0 : 0.0;
  double m = falling ? r : tail;
  m = core ? 1.0 : m;
  m = rising ? r : m;
  m = outside ? 0.0 : m;
  return x != x ? kNaN : height * m;
}
// Degrees [begin, end) of a TrapezoidTable, side by side: one row's degrees are independent, so
// the select form vectorises across them (the values of the lanes, which use it across rows).
// Whole vectors: the table and the scratch degrees are padded (kTrapezoidPad), so the degrees
// past `end` are computed too, into the degrees of later systems (which compute theirs before
// reading them) or into the padding.
__attribute__((always_inline)) inline void TrapezoidDegreesLoop(
    const double* __restrict a, const double* __restrict b, const double* __restrict c,
    const double* __restrict d, const double* __restrict height, const double* __restrict triangle,
    const std::int32_t* __restrict slot, const double* __restrict values, double* __restrict mu,
    int n) {
  n = (n + kTrapezoidPad - 1) / kTrapezoidPad * kTrapezoidPad;
  for (int i = 0; i < n; ++i) {
    mu[i] = TrapezoidDegree(a[i], b[i], c[i], d[i], height[i], triangle[i], values[slot[i]]);
  }
}
__attribute__((target_clones("avx2", "default"))) void TrapezoidDegreesOf(
    const double* __restrict a, const double* __restrict b, const double* __restrict c,
    const double* __restrict d, const double* __restrict height, const double* __restrict triangle,
    const std::int32_t* __restrict slot, const double* __restrict values, double* __restrict mu,
    int n) {
  TrapezoidDegreesLoop(a, b, c, d, height, triangle, slot, values, mu, n);
}
inline void TrapezoidDegrees(const TrapezoidTable& tt, int begin, int end, const double* values,
                             double* mu) {
  TrapezoidDegreesOf(tt.a.data() + begin, tt.b.data() + begin, tt.c.data() + begin,
                     tt.d.data() + begin, tt.height.data() + begin, tt.triangle.data() + begin,
                     tt.slot.data() + begin, values, mu + begin, end - begin);
}

// RampShape() at x, NaN for a NaN x (TermValue()), for a ramp of finite ends that are not IsEq():
// then x == start implies x - start == 0 < 1e-6 (and the same at the end), so each end is one
// comparison. A falling ramp's differences are the rising form's negated (sign -1), which is
// exact; the sign of a zero difference (x at the start) is never read, that x being at the start.
inline double RampDegree(const CRamp& r, double x) {
  const double from_start = r.sign * (x - r.start), to_end = r.sign * (r.end - x);
  double m = r.height * from_start / r.span;
  m = to_end < kMachEps ? r.height : m;    // IsGE(x, end), falling IsLE
  m = from_start < kMachEps ? r.zero : m;  // IsLE(x, start), falling IsGE
  return x != x ? kNaN : m;
}
// Degrees [begin, end) of a ramp_mus system. A scalar loop over exactly these: systems of ramps
// have few (hybrid/ObstacleAvoidance: two), fewer than a vector loop's setup would cost.
inline void RampDegrees(const CRamp* ramps, int begin, int end, const double* values, double* mu) {
  for (int i = begin; i < end; ++i) mu[i] = RampDegree(ramps[i], values[ramps[i].slot]);
}

// The vectorisable inner loops of sampled Mamdani aggregation (max of clipped/scaled terms).
__attribute__((target_clones("avx2", "default"))) void AggregateMaxMin(double* y,
                                                                       const double* table,
                                                                       double clip, int n) {
  for (int i = 0; i < n; ++i) {
    const double m = table[i] < clip ? table[i] : clip;
    y[i] = y[i] < m ? m : y[i];
  }
}
__attribute__((target_clones("avx2", "default"))) void AggregateMaxProd(double* y,
                                                                        const double* table,
                                                                        double scale, int n) {
  for (int i = 0; i < n; ++i) {
    const double m = table[i] * scale;
    y[i] = y[i] < m ? m : y[i];
  }
}
// Σ y_i x_i and Σ y_i with four independent accumulators (no -ffast-math needed).
__attribute__((target_clones("avx2", "default"))) void CentroidSums(const double* y,
                                                                    const double* x, int n,
                                                                    double* sum_xy, double* sum_y) {
  double a0 = 0, a1 = 0, a2 = 0, a3 = 0, b0 = 0, b1 = 0, b2 = 0, b3 = 0;
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    a0 += y[i] * x[i];
    a1 += y[i + 1] * x[i + 1];
    a2 += y[i + 2] * x[i + 2];
    a3 += y[i + 3] * x[i + 3];
    b0 += y[i];
    b1 += y[i + 1];
    b2 += y[i + 2];
    b3 += y[i + 3];
  }
  for (; i < n; ++i) {
    a0 += y[i] * x[i];
    b0 += y[i];
  }
  *sum_xy = (a0 + a1) + (a2 + a3);
  *sum_y = (b0 + b1) + (b2 + b3);
}

// ----- sampled (resolution N) defuzzification, as fuzzylite 6 samples -----

// Calls f with a function object returning `norm` as a constant, so that a loop in f over
// ApplyTNorm()/ApplySNorm() has its dispatch folded away.
template <TNorm kNorm>
struct TNormConstant {
  constexpr TNorm operator()() const { return kNorm; }
};
template <SNorm kNorm>
struct SNormConstant {
  constexpr SNorm operator()() const { return kNorm; }
};
template <typename F>
void WithTNorm(TNorm norm, F&& f) {
  switch (norm) {
    case TNorm::kMinimum:
      return f(TNormConstant<TNorm::kMinimum>{});
    case TNorm::kAlgebraicProduct:
      return f(TNormConstant<TNorm::kAlgebraicProduct>{});
    case TNorm::kBoundedDifference:
      return f(TNormConstant<TNorm::kBoundedDifference>{});
    case TNorm::kDrasticProduct:
      return f(TNormConstant<TNorm::kDrasticProduct>{});
    case TNorm::kEinsteinProduct:
      return f(TNormConstant<TNorm::kEinsteinProduct>{});
    case TNorm::kHamacherProduct:
      return f(TNormConstant<TNorm::kHamacherProduct>{});
    case TNorm::kNilpotentMinimum:
      return f(TNormConstant<TNorm::kNilpotentMinimum>{});
    case TNorm::kNone:
      break;
  }
  return f(TNormConstant<TNorm::kNone>{});
}
template <typename F>
void WithSNorm(SNorm norm, F&& f) {
  switch (norm) {
    case SNorm::kMaximum:
      return f(SNormConstant<SNorm::kMaximum>{});
    case SNorm::kAlgebraicSum:
      return f(SNormConstant<SNorm::kAlgebraicSum>{});
    case SNorm::kBoundedSum:
      return f(SNormConstant<SNorm::kBoundedSum>{});
    case SNorm::kDrasticSum:
      return f(SNormConstant<SNorm::kDrasticSum>{});
    case SNorm::kEinsteinSum:
      return f(SNormConstant<SNorm::kEinsteinSum>{});
    case SNorm::kHamacherSum:
      return f(SNormConstant<SNorm::kHamacherSum>{});
    case SNorm::kNilpotentMaximum:
      return f(SNormConstant<SNorm::kNilpotentMaximum>{});
    case SNorm::kNormalizedSum:
      return f(SNormConstant<SNorm::kNormalizedSum>{});
    case SNorm::kUnboundedSum:
      return f(SNormConstant<SNorm::kUnboundedSum>{});
    case SNorm::kNone:
      break;
  }
  return f(SNormConstant<SNorm::kNone>{});
}

void AggregateSampled(const ProgramData& pd, const COutput& co, const View& v) {
  const int n = co.resolution;
  double* y = v.buffer;
  std::fill(y, y + n, 0.0);
  const double* xs = pd.samples.data() + co.sample_offset;
  const double* tables = pd.tables.data() + co.table_offset;
  if (co.merged && !co.dynamic_terms) {
    const int terms = co.term_end - co.term_begin;
    for (int t = 0; t < terms; ++t) {
      const double a = v.act[co.term_begin + t];
      if (!(a > 0.0)) continue;  // a zero clip level adds nothing to a max
      if (co.merged_implication == TNorm::kMinimum)
        AggregateMaxMin(y, tables + t * n, a, n);
      else
        AggregateMaxProd(y, tables + t * n, a, n);
    }
    return;
  }
  const int count = v.count[&co - pd.out.data()];
  const Firing* firings = v.firings + co.firing_offset;
  double* activated = v.buffer + n;  // the activated term's samples
  for (int f = 0; f < count; ++f) {
    const Firing& firing = firings[f];
    const CTerm& term = pd.terms[pd.out_terms[co.term_begin + firing.local_term]];
    const bool dynamic = term.type == TermType::kLinear || term.type == TermType::kFunction;
    const double* mu = tables + firing.local_term * n;
    if (dynamic) {
      for (int i = 0; i < n; ++i) activated[i] = TermValue(pd, term, xs[i], v);
      mu = activated;
    }
    // Implication(t, mu, degree) is ApplyTNorm(t, mu, degree) for every t: one loop per norm
    // rather than a dispatch per sample.
    WithTNorm(firing.implication, [&](auto t) {
      for (int i = 0; i < n; ++i) activated[i] = ApplyTNorm(t(), mu[i], firing.degree);
    });
    WithSNorm(co.aggregation, [&](auto s) {
      for (int i = 0; i < n; ++i) y[i] = ApplySNorm(s(), y[i], activated[i]);
    });
  }
}

double DefuzzifySampled(const ProgramData& pd, const COutput& co, const View& v) {
  const double minimum = co.min, maximum = co.max;
  if (!IsFinite(minimum + maximum)) return kNaN;
  AggregateSampled(pd, co, v);
  const int n = co.resolution;
  const double* y = v.buffer;
  const double* xs = pd.samples.data() + co.sample_offset;
  switch (co.defuzzifier) {
    case DefuzzifierType::kCentroid: {
      double sxy, sy;
      CentroidSums(y, xs, n, &sxy, &sy);
      return sxy / sy;
    }
    case DefuzzifierType::kBisector: {
      const double dx = (maximum - minimum) / n;
      int counter = n, left = 0, right = 0;
      double left_area = 0, right_area = 0, x_left = minimum, x_right = maximum;
      while (counter-- > 0) {
        if (IsLE(left_area, right_area)) {
          x_left = minimum + (left + 0.5) * dx;
          left_area += y[left];
          ++left;
        } else {
          x_right = maximum - (right + 0.5) * dx;
          right_area += y[n - 1 - right];
          ++right;
        }
      }
      return (left_area * x_right + right_area * x_left) / (left_area + right_area);
    }
    case DefuzzifierType::kMeanOfMaximum: {
      double ymax = -1.0, xsmallest = minimum, xlargest = maximum;
      bool same_plateau = false;
      for (int i = 0; i < n; ++i) {
        if (IsGt(y[i], ymax)) {
          ymax = y[i];
          xsmallest = xs[i];
          xlargest = xs[i];
          same_plateau = true;
        } else if (same_plateau && IsEq(y[i], ymax)) {
          xlargest = xs[i];
        } else if (IsLt(y[i], ymax)) {
          same_plateau = false;
        }
      }
      return 0.5 * (xlargest + xsmallest);
    }
    case DefuzzifierType::kSmallestOfMaximum: {
      double ymax = -1.0, xsmallest = minimum;
      for (int i = 0; i < n; ++i) {
        if (IsGt(y[i], ymax)) {
          xsmallest = xs[i];
          ymax = y[i];
        }
      }
      return xsmallest;
    }
    case DefuzzifierType::kLargestOfMaximum: {
      double ymax = -1.0, xlargest = maximum;
      for (int i = 0; i < n; ++i) {
        if (IsGE(y[i], ymax)) {
          ymax = y[i];
          xlargest = xs[i];
        }
      }
      return xlargest;
    }
    default:
      return kNaN;
  }
}

// ----- exact defuzzification: the aggregated set as a polyline -----

struct Line {
  double y0, slope;  // y = y0 + slope * (x - x0) on the interval
};

inline void AddCandidate(double* cand, int* n, double x, double x0, double x1) {
  if (x > x0 && x < x1) cand[(*n)++] = x;
}
inline void Intersect(const Line& a, const Line& b, double x0, double x1, double* cand, int* n) {
  if (a.slope == b.slope) return;
  AddCandidate(cand, n, x0 + (b.y0 - a.y0) / (a.slope - b.slope), x0, x1);
}
inline void SortSmall(double* a, int n) {
  for (int i = 1; i < n; ++i) {
    const double key = a[i];
    int j = i - 1;
    while (j >= 0 && a[j] > key) {
      a[j + 1] = a[j];
      --j;
    }
    a[j + 1] = key;
  }
}

struct ActivePiece {
  double y0, slope, degree;
  TNorm implication;
};
// kImpl: the implication of every piece when the caller knows it (merged outputs have one):
// kClip (min), kScale (prod), or kPerPiece (read each piece's).
enum ImplicationKind { kPerPiece, kClip, kScale };
template <int kImpl>
inline bool Clips(const ActivePiece& p) {
  if constexpr (kImpl == kClip) return true;
  if constexpr (kImpl == kScale) return false;
  return p.implication == TNorm::kMinimum;
}
template <int kImpl>
inline double PieceValue(const ActivePiece& p, double x, double x0) {
  const double mu = p.y0 + p.slope * (x - x0);
  return Clips<kImpl>(p) ? (mu < p.degree ? mu : p.degree) : mu * p.degree;
}

// The segments of the aggregated set on one static interval `in`, from its `active` pieces (each
// a line with its degree and implication): see ForEachSegment. `cand` has room for 512 points.
template <bool kSum, int kImpl, bool kSkipZero, typename Segment>
void IntervalSegments(const CInterval& in, const ActivePiece* local_pieces, int active,
                      bool bounded, double* cand, Segment& segment) {
  constexpr bool sum = kSum;
  if (active == 0) {
    if constexpr (!kSkipZero) segment(in.x0, 0.0, in.x1, 0.0);
    return;
  }
  if (active == 1) {
    // One term: its line, clipped (min) or scaled (prod); at most one kink.
    const ActivePiece& p = local_pieces[0];
    const double y0 = p.y0, y1 = p.y0 + p.slope * (in.x1 - in.x0);
    double g0, g1;
    if (Clips<kImpl>(p)) {
      g0 = y0 < p.degree ? y0 : p.degree;
      g1 = y1 < p.degree ? y1 : p.degree;
      if ((y0 - p.degree) * (y1 - p.degree) < 0.0) {
        const double xc = in.x0 + (p.degree - y0) / p.slope;
        if (xc > in.x0 && xc < in.x1) {
          segment(in.x0, g0, xc, p.degree);
          segment(xc, p.degree, in.x1, g1);
          return;
        }
      }
    } else {
      g0 = y0 * p.degree;
      g1 = y1 * p.degree;
    }
    if (bounded) {
      g0 = g0 > 1.0 ? 1.0 : g0;
      g1 = g1 > 1.0 ? 1.0 : g1;
    }
    segment(in.x0, g0, in.x1, g1);
    return;
  }
  if constexpr (!sum) {
    if (active == 2) {
      // Two terms: between their kinks both are linear, and their max has at most one more
      // kink where they cross.
      const ActivePiece& pa = local_pieces[0];
      const ActivePiece& pb = local_pieces[1];
      double ks[4];
      int nk = 0;
      ks[nk++] = in.x0;
      if (Clips<kImpl>(pa) && pa.slope != 0.0) {
        AddCandidate(ks, &nk, in.x0 + (pa.degree - pa.y0) / pa.slope, in.x0, in.x1);
      }
      if (Clips<kImpl>(pb) && pb.slope != 0.0) {
        AddCandidate(ks, &nk, in.x0 + (pb.degree - pb.y0) / pb.slope, in.x0, in.x1);
      }
      if (nk == 3 && ks[2] < ks[1]) std::swap(ks[1], ks[2]);
      ks[nk++] = in.x1;
      double xl = ks[0];
      double al = PieceValue<kImpl>(pa, xl, in.x0), bl = PieceValue<kImpl>(pb, xl, in.x0);
      for (int c = 1; c < nk; ++c) {
        const double xr = ks[c];
        const double ar = PieceValue<kImpl>(pa, xr, in.x0), br = PieceValue<kImpl>(pb, xr, in.x0);
        const double dl = al - bl, dr = ar - br;
        const double gl = al > bl ? al : bl, gr = ar > br ? ar : br;
        if (dl * dr < 0.0) {
          const double t = dl / (dl - dr);
          const double xm = xl + t * (xr - xl);
          const double ym = al + t * (ar - al);
          segment(xl, gl, xm, ym);
          segment(xm, ym, xr, gr);
        } else {
          segment(xl, gl, xr, gr);
        }
        xl = xr;
        al = ar;
        bl = br;
      }
      return;
    }
  }
  // The unbounded aggregate at x (sum or max of the active pieces).
  auto raw = [&](double x) {
    double g = 0.0;
    if constexpr (sum) {
      for (int j = 0; j < active; ++j) g += PieceValue<kImpl>(local_pieces[j], x, in.x0);
    } else {
      for (int j = 0; j < active; ++j) {
        const double f = PieceValue<kImpl>(local_pieces[j], x, in.x0);
        g = g < f ? f : g;
      }
    }
    return g;
  };
  if (in.flat) {
    double g = raw(in.x0);
    if (bounded && g > 1.0) g = 1.0;
    segment(in.x0, g, in.x1, g);
    return;
  }
  int n = 0;
  cand[n++] = in.x0;
  for (int j = 0; j < active; ++j) {
    const ActivePiece& p = local_pieces[j];
    if (Clips<kImpl>(p) && p.slope != 0.0) {
      AddCandidate(cand, &n, in.x0 + (p.degree - p.y0) / p.slope, in.x0, in.x1);
    }
  }
  if constexpr (!sum) {
    for (int j = 0; j < active && n < 500; ++j) {
      const ActivePiece& a = local_pieces[j];
      const bool clip_a = Clips<kImpl>(a);
      const Line la = clip_a ? Line{a.y0, a.slope} : Line{a.y0 * a.degree, a.slope * a.degree};
      for (int i = j + 1; i < active && n < 500; ++i) {
        const ActivePiece& b = local_pieces[i];
        const bool clip_b = Clips<kImpl>(b);
        const Line lb = clip_b ? Line{b.y0, b.slope} : Line{b.y0 * b.degree, b.slope * b.degree};
        Intersect(la, lb, in.x0, in.x1, cand, &n);
        if (clip_b) Intersect(la, Line{b.degree, 0.0}, in.x0, in.x1, cand, &n);
        if (clip_a) Intersect(Line{a.degree, 0.0}, lb, in.x0, in.x1, cand, &n);
      }
    }
  }
  cand[n++] = in.x1;
  SortSmall(cand + 1, n - 2);
  double xa = cand[0], ga = raw(xa);
  for (int c = 1; c < n; ++c) {
    const double xb = cand[c], gb = raw(xb);
    if (bounded && (ga - 1.0) * (gb - 1.0) < 0.0) {
      // The sum crosses 1 inside the segment: split there.
      const double xm = xa + (1.0 - ga) / (gb - ga) * (xb - xa);
      segment(xa, ga > 1.0 ? 1.0 : ga, xm, 1.0);
      segment(xm, 1.0, xb, gb > 1.0 ? 1.0 : gb);
    } else if (bounded) {
      segment(xa, ga > 1.0 ? 1.0 : ga, xb, gb > 1.0 ? 1.0 : gb);
    } else {
      segment(xa, ga, xb, gb);
    }
    xa = xb;
    ga = gb;
  }
}

// Walks the aggregated set of an exact output from left to right as linear segments
// segment(xa, ya, xb, yb). Within one interval between the output's static knots every active term
// is one line; the set is linear between the interval ends, the clip crossings and (for max) the
// pairwise crossings of the lines, so those are the segment ends.
// kSkipZero: the caller ignores zero-height segments (the centroid: they add exactly zero).
template <bool kSum, int kImpl, bool kSkipZero, typename Segment>
void ForEachSegment(const ProgramData& pd, const COutput& co, const View& v, Segment& segment) {
  constexpr int kLocal = 64;
  ActivePiece local_pieces[kLocal];
  double cand[512];  // 2 + pieces + 3 * pairs, capped below
  constexpr bool sum = kSum;
  const bool bounded = co.aggregation == SNorm::kBoundedSum;
  const int output_index = static_cast<int>(&co - pd.out.data());
  const Firing* firings = v.firings + co.firing_offset;
  const int firing_count = v.count[output_index];
  const CInterval* const intervals = pd.intervals.data();
  const CPiece* const pieces = pd.pieces.data();
  const double* const act = v.act + co.term_begin;
  const TNorm merged_implication = co.merged_implication;
  // Terms that contribute (merged: clip level above zero), to skip intervals none of them covers.
  std::uint64_t active_terms = ~std::uint64_t{0};
  if constexpr (!sum) {
    const int terms = co.term_end - co.term_begin;
    if (terms <= 64) {
      active_terms = 0;
      for (int t = 0; t < terms; ++t) {
        if (act[t] > 0.0) active_terms |= std::uint64_t{1} << t;
      }
    }
  }
  for (int k = co.interval_begin; k < co.interval_end; ++k) {
    const CInterval& in = intervals[k];
    if (!(in.term_mask & active_terms)) {
      if constexpr (!kSkipZero) segment(in.x0, 0.0, in.x1, 0.0);
      continue;
    }
    int active = 0;
    const int piece_end = std::min(in.piece_end, in.piece_begin + kLocal);
    for (int p = in.piece_begin; p < piece_end; ++p) {
      const CPiece& piece = pieces[p];
      if constexpr (!sum) {
        const double a = act[piece.local_term];
        if (a > 0.0) {
          ActivePiece& ap = local_pieces[active++];
          ap.y0 = piece.alpha;
          ap.slope = piece.beta;
          ap.degree = a;
          ap.implication = merged_implication;
        }
      } else {
        for (int f = 0; f < firing_count && active < kLocal; ++f) {
          if (firings[f].local_term == piece.local_term && firings[f].degree > 0.0) {
            local_pieces[active++] = {piece.alpha, piece.beta, firings[f].degree,
                                      firings[f].implication};
          }
        }
      }
    }
    IntervalSegments<kSum, kImpl, kSkipZero>(in, local_pieces, active, bounded, cand, segment);
  }
}

template <bool kSkipZero = false, typename Segment>
void Segments(const ProgramData& pd, const COutput& co, const View& v, Segment&& segment) {
  if (!co.merged)
    ForEachSegment<true, kPerPiece, kSkipZero>(pd, co, v, segment);
  else if (co.merged_implication == TNorm::kMinimum)
    ForEachSegment<false, kClip, kSkipZero>(pd, co, v, segment);
  else
    ForEachSegment<false, kScale, kSkipZero>(pd, co, v, segment);
}

// ----- exact centroid of merged max outputs: straight-line code shared by Run() and the lanes
// -----
//
// Twice the area and six times the moment about `origin` of the aggregated set, interval by
// interval. Intervals with one or two pieces (the usual case: neighbouring terms overlap pairwise)
// take code whose decisions are selects, not branches, so that random inputs cost no
// mispredictions and rows can be evaluated side by side with the very same operations. It adds
// the segments IntervalSegments() would (plus zero-width ones, which add exactly zero).

// What segment (xa, ya)-(xb, yb) adds to twice the area and six times the moment; a zero width
// adds exactly zero.
inline void SegmentSums(double origin, double xa, double ya, double xb, double yb, double& area2,
                        double& moment6) {
  const double w = xb - xa;
  xa -= origin;
  xb -= origin;
  area2 = w * (ya + yb);
  moment6 = w * (xa * (2.0 * ya + yb) + xb * (ya + 2.0 * yb));
}
// Adds segment (xa, ya)-(xb, yb).
inline void AddSegment(double origin, double xa, double ya, double xb, double yb, double& area2,
                       double& moment6) {
  double a, m;
  SegmentSums(origin, xa, ya, xb, yb, a, m);
  area2 += a;
  moment6 += m;
}
// Where SingleSegments() and PairSegments() put their segments: added into running sums.
struct Accumulate {
  double& area2;
  double& moment6;
  void operator()(double origin, double xa, double ya, double xb, double yb) {
    AddSegment(origin, xa, ya, xb, yb, area2, moment6);
  }
};

// The max of two lines from (xl; al, bl) to (xr; ar, br) as segments: one, or two split where
// they cross (selects, no branches: a zero-width second segment adds exactly zero).
template <typename Sink>
__attribute__((always_inline)) inline void MaxOfTwoLines(double origin, double xl, double al,
                                                         double bl, double xr, double ar, double br,
                                                         Sink&& add) {
  const double dl = al - bl, dr = ar - br;
  const double gl = al > bl ? al : bl, gr = ar > br ? ar : br;
  const bool cross = dl * dr < 0.0;
  const double t = dl / (dl - dr);
  const double xm = cross ? xl + t * (xr - xl) : xr;
  const double ym = cross ? al + t * (ar - al) : gr;
  add(origin, xl, gl, xm, ym);
  add(origin, xm, ym, xr, gr);
}

// One piece y = y0 + slope (x - x0) on [x0, x1] at clip level (scale) h; nothing when h <= 0.
template <int kImpl, typename Sink>
inline void SingleSegments(double origin, double x0, double x1, double y0, double slope, double h,
                           Sink&& add) {
  const bool on = h > 0.0;
  const double y1 = y0 + slope * (x1 - x0);
  if constexpr (kImpl == kClip) {
    const double g0 = y0 < h ? y0 : h, g1 = y1 < h ? y1 : h;
    const double xc = x0 + (h - y0) / slope;
    const bool split = ((y0 - h) * (y1 - h) < 0.0) & (xc > x0) & (xc < x1);
    const double xm = on ? (split ? xc : x1) : x0, gm = split ? h : g1;
    add(origin, x0, g0, xm, gm);
    add(origin, xm, gm, on ? x1 : x0, g1);
  } else {
    add(origin, x0, y0 * h, on ? x1 : x0, y1 * h);
  }
}
// An interval's sums are added up on their own, then into the running totals: the totals wait on
// one addition per interval rather than one per segment, and one row can compute its intervals
// side by side (RowCentroidOf) and add them in order with the same bits.
template <int kImpl>
inline void SingleSums(double origin, double x0, double x1, double y0, double slope, double h,
                       double& area2, double& moment6) {
  double a = 0.0, m = 0.0;
  SingleSegments<kImpl>(origin, x0, x1, y0, slope, h, Accumulate{a, m});
  area2 += a;
  moment6 += m;
}

// Two pieces (alpha, beta) at levels ha, hb on [x0, x1]. A piece at level <= 0 is replaced by
// the other one (the max of a piece with itself is the piece); none: nothing (zero widths).
template <int kImpl, typename Sink>
inline void PairSegments(double origin, double x0, double x1, double alpha_a, double beta_a,
                         double ha, double alpha_b, double beta_b, double hb, Sink&& add) {
  const bool a_on = ha > 0.0, b_on = hb > 0.0;
  const ActivePiece a{a_on ? alpha_a : alpha_b, a_on ? beta_a : beta_b, a_on ? ha : hb,
                      TNorm::kMinimum};
  const ActivePiece b{b_on ? alpha_b : alpha_a, b_on ? beta_b : beta_a, b_on ? hb : ha,
                      TNorm::kMinimum};
  const double xe = a_on | b_on ? x1 : x0;
  // Kinks strictly inside the interval (where a line meets its clip level), else at x0 (a
  // zero-width sub-interval).
  double k1 = x0, k2 = x0;
  if constexpr (kImpl == kClip) {
    const double ka = x0 + (a.degree - a.y0) / a.slope;
    const double kb = x0 + (b.degree - b.y0) / b.slope;
    const double ka_in = (a.slope != 0.0) & (ka > x0) & (ka < xe) ? ka : x0;
    const double kb_in = (b.slope != 0.0) & (kb > x0) & (kb < xe) ? kb : x0;
    k1 = ka_in < kb_in ? ka_in : kb_in;
    k2 = ka_in < kb_in ? kb_in : ka_in;
  }
  // Between the kinks both are linear; their max has at most one more kink, where they cross.
  const double ks[4] = {x0, k1, k2, xe};
  double xl = x0;
  double al = PieceValue<kImpl>(a, xl, x0), bl = PieceValue<kImpl>(b, xl, x0);
  for (int c = kImpl == kClip ? 1 : 3; c < 4; ++c) {
    const double xr = ks[c];
    const double ar = PieceValue<kImpl>(a, xr, x0), br = PieceValue<kImpl>(b, xr, x0);
    MaxOfTwoLines(origin, xl, al, bl, xr, ar, br, add);
    xl = xr;
    al = ar;
    bl = br;
  }
}
template <int kImpl>
inline void PairSums(double origin, double x0, double x1, double alpha_a, double beta_a, double ha,
                     double alpha_b, double beta_b, double hb, double& area2, double& moment6) {
  double a = 0.0, m = 0.0;
  PairSegments<kImpl>(origin, x0, x1, alpha_a, beta_a, ha, alpha_b, beta_b, hb, Accumulate{a, m});
  area2 += a;
  moment6 += m;
}

template <int kImpl>
void MergedCentroidSums(const ProgramData& pd, const COutput& co, const View& v, double origin,
                        double* area2_out, double* moment6_out) {
  const CInterval* const intervals = pd.intervals.data();
  const CPiece* const pieces = pd.pieces.data();
  const double* const act = v.act + co.term_begin;
  double area2 = 0.0, moment6 = 0.0;
  for (int k = co.interval_begin; k < co.interval_end; ++k) {
    const CInterval& in = intervals[k];
    const int count = in.piece_end - in.piece_begin;
    if (count == 0) continue;
    // An interval whose pieces are all off adds only zero-width segments (exact zeros): one row
    // skips it, the lanes cannot.
    if (count == 1) {
      const CPiece& p = pieces[in.piece_begin];
      const double h = act[p.local_term];
      if (h > 0.0) SingleSums<kImpl>(origin, in.x0, in.x1, p.alpha, p.beta, h, area2, moment6);
      continue;
    }
    if (count == 2) {
      const CPiece& pa = pieces[in.piece_begin];
      const CPiece& pb = pieces[in.piece_begin + 1];
      const double ha = act[pa.local_term], hb = act[pb.local_term];
      if (ha > 0.0 || hb > 0.0) {
        PairSums<kImpl>(origin, in.x0, in.x1, pa.alpha, pa.beta, ha, pb.alpha, pb.beta, hb, area2,
                        moment6);
      }
      continue;
    }
    // Three or more pieces: the general interval walk.
    ActivePiece local_pieces[64];
    double cand[512];
    int active = 0;
    const int piece_end = std::min(in.piece_end, in.piece_begin + 64);
    for (int p = in.piece_begin; p < piece_end; ++p) {
      const double h = act[pieces[p].local_term];
      if (h > 0.0) {
        local_pieces[active++] = {pieces[p].alpha, pieces[p].beta, h, co.merged_implication};
      }
    }
    const auto add = [&](double xa, double ya, double xb, double yb) {
      AddSegment(origin, xa, ya, xb, yb, area2, moment6);
    };
    IntervalSegments<false, kImpl, true>(in, local_pieces, active, false, cand, add);
  }
  *area2_out = area2;
  *moment6_out = moment6;
}

// ScaleCentroid: what MergedCentroidSums<kScale>() adds for the same intervals, with the pieces'
// values at the interval ends read rather than computed (the same values): SingleSums() and
// PairSums() with PieceValue() at x0 and x1 = xe (an interval is added only when a piece is on).
// Inlined: a call here cost RunDirectRow 46 instructions per row (hybrid/ObstacleAvoidance).
__attribute__((always_inline)) inline void ScaleCentroidSums(const ScaleCentroid& sc,
                                                             const double* act, double origin,
                                                             double* area2_out,
                                                             double* moment6_out) {
  double area2 = 0.0, moment6 = 0.0;
  for (const ScaleInterval& in : sc.intervals) {
    double a = 0.0, m = 0.0;
    Accumulate add{a, m};
    const double ha = act[in.term_a];
    if (in.term_b < 0) {
      if (!(ha > 0.0)) continue;
      add(origin, in.x0, in.a0 * ha, in.x1, in.a1 * ha);
    } else {
      const double hb = act[in.term_b];
      const bool a_on = ha > 0.0, b_on = hb > 0.0;
      if (!(a_on || b_on)) continue;
      // A piece that is off is replaced by the other one (PairSegments()).
      const double da = a_on ? ha : hb, db = b_on ? hb : ha;
      const double al = (a_on ? in.a0 : in.b0) * da, ar = (a_on ? in.a1 : in.b1) * da;
      const double bl = (b_on ? in.b0 : in.a0) * db, br = (b_on ? in.b1 : in.a1) * db;
      MaxOfTwoLines(origin, in.x0, al, bl, in.x1, ar, br, add);
    }
    area2 += a;
    moment6 += m;
  }
  *area2_out = area2;
  *moment6_out = moment6;
}

// RowCentroid: the intervals of one row side by side, in one call. Each interval's sums are
// stored apart, then added up in the order MergedCentroidSums() adds them (intervals with every
// piece off add zero-width segments, exact zeros), so the sums have the same bits. The arrays are
// padded to whole vectors; the padding's sums are computed and never read.
template <int kImpl>
__attribute__((always_inline)) inline void RowCentroidOf(const RowCentroid& rc,
                                                         const double* __restrict act,
                                                         double origin, double* area2_out,
                                                         double* moment6_out) {
  const int ns = static_cast<int>(rc.single_x0.size()) / kRowCentroidPad * kRowCentroidPad;
  const int np = static_cast<int>(rc.pair_x0.size()) / kRowCentroidPad * kRowCentroidPad;
  // Per interval: the singles' sums, then the pairs'.
  double area[2 * kRowCentroidMax], moment[2 * kRowCentroidMax];
  double hs[kRowCentroidMax], ha[kRowCentroidMax], hb[kRowCentroidMax];
  for (int j = 0; j < ns; ++j) hs[j] = act[rc.single_term[j]];
  for (int j = 0; j < np; ++j) {
    ha[j] = act[rc.pair_term_a[j]];
    hb[j] = act[rc.pair_term_b[j]];
  }
  {
    const double* __restrict x0 = rc.single_x0.data();
    const double* __restrict x1 = rc.single_x1.data();
    const double* __restrict alpha = rc.single_alpha.data();
    const double* __restrict beta = rc.single_beta.data();
    double* __restrict a2 = area;
    double* __restrict m6 = moment;
#pragma GCC ivdep  // the arrays do not overlap
    for (int j = 0; j < ns; ++j) {
      double a = 0.0, m = 0.0;
      SingleSegments<kImpl>(origin, x0[j], x1[j], alpha[j], beta[j], hs[j], Accumulate{a, m});
      a2[j] = a;
      m6[j] = m;
    }
  }
  {
    const double* __restrict x0 = rc.pair_x0.data();
    const double* __restrict x1 = rc.pair_x1.data();
    const double* __restrict alpha_a = rc.pair_alpha_a.data();
    const double* __restrict beta_a = rc.pair_beta_a.data();
    const double* __restrict alpha_b = rc.pair_alpha_b.data();
    const double* __restrict beta_b = rc.pair_beta_b.data();
    double* __restrict a2 = area + ns;
    double* __restrict m6 = moment + ns;
#pragma GCC ivdep  // the arrays do not overlap
    for (int j = 0; j < np; ++j) {
      double a = 0.0, m = 0.0;
      PairSegments<kImpl>(origin, x0[j], x1[j], alpha_a[j], beta_a[j], ha[j], alpha_b[j], beta_b[j],
                          hb[j], Accumulate{a, m});
      a2[j] = a;
      m6[j] = m;
    }
  }
  double area2 = 0.0, moment6 = 0.0;
  for (const std::int32_t i : rc.sum_index) {
    area2 += area[i];
    moment6 += moment[i];
  }
  *area2_out = area2;
  *moment6_out = moment6;
}
__attribute__((target_clones("avx2", "default"))) void RowCentroidClip(const RowCentroid& rc,
                                                                       const double* act,
                                                                       double origin, double* area2,
                                                                       double* moment6) {
  RowCentroidOf<kClip>(rc, act, origin, area2, moment6);
}
__attribute__((target_clones("avx2", "default"))) void RowCentroidScale(
    const RowCentroid& rc, const double* act, double origin, double* area2, double* moment6) {
  RowCentroidOf<kScale>(rc, act, origin, area2, moment6);
}

// ----- the closed-form exact centroid (LevelCentroid, eval_program.h) -----

// What level segment (y0, span, w0, w1, m0, m1, m2) adds at clip level h: t = clamp(h - y0, 0,
// span), area t (w0 + t w1), moment t (m0 + t (m1 + t m2)). Shared by one row and the lanes.
inline void LevelSums(double h, double y0, double span, double w0, double w1, double m0, double m1,
                      double m2, double& area, double& moment) {
  double t = h - y0;
  t = t < span ? t : span;
  t = t > 0.0 ? t : 0.0;
  area = t * (w0 + t * w1);
  moment = t * (m0 + t * (m1 + t * m2));
}
// The clip level a segment reads: that of its term, or the lower of its pair's.
inline double LevelOf(double ha, double hb) { return ha < hb ? ha : hb; }

// One row: segment by segment, added in segment order as the lanes add them, so that the bits
// equal the lanes'. Scalar: an output has a handful of segments (Table 2: five), fewer than the
// gathers and the padding of a vector loop would cost.
inline void LevelCentroidSums(const LevelCentroid& lc, const double* act, double* area_out,
                              double* moment_out) {
  const std::int32_t* ta = lc.term_a.data();
  const std::int32_t* tb = lc.term_b.data();
  const double *y0 = lc.y0.data(), *span = lc.span.data(), *w0 = lc.w0.data(), *w1 = lc.w1.data(),
               *m0 = lc.m0.data(), *m1 = lc.m1.data(), *m2 = lc.m2.data();
  double area = 0.0, moment = 0.0;
  for (int j = 0; j < lc.count; ++j) {
    double a, m;
    LevelSums(LevelOf(act[ta[j]], act[tb[j]]), y0[j], span[j], w0[j], w1[j], m0[j], m1[j], m2[j], a,
              m);
    area += a;
    moment += m;
  }
  *area_out = area;
  *moment_out = moment;
}
// The centroid from the closed form's sums (one row and the lanes alike).
inline double LevelCentroidValue(double origin, double area, double moment) {
  return origin + moment / area;
}

// ----- the maxima criteria from the highest term's plateau (MaximaPlateau, eval_program.h) -----
//
// With min implication and max aggregation, when one term's clip level h is above every other's by
// more than kPlateauMargin, the walk's points within IsEq() of its highest point are exactly that
// term's points at level h (its clip points and its knots above h): the other terms' points are
// at most their own levels, and crossings lie at or below them. So the first and last of them
// follow from this term's pieces alone, computed with the walk's own expressions. That holds only
// when no point the walk makes on this term's sides lies within kPlateauBand of h (a knot, or the
// kink of the one other term sharing its interval): then which points are within 1e-6 of the
// highest one cannot depend on rounding. Anything else (ties, three terms in one interval, a level
// near the term's top, NaN, nothing fired) returns false: the walk decides.
constexpr double kPlateauMargin = 4e-6, kPlateauBand = 3e-6;
bool ClippedPlateau(const ProgramData& pd, const COutput& co, const MaximaPlateau& mp,
                    const double* act, int top, double h, double* result);

// The highest term's points (clipped at h or not) where no other term is active in the same
// interval are made by the walk's one-piece code (IntervalSegments): (x0, min(y0, h)), the clip
// point (xc, h) where the line crosses h, (x1, min(y1, h)). When every point of the highest term
// that shares an interval with another term, and every point of the other terms, is below the
// highest of those one-piece points by more than 1e-6 (with room for rounding), the walk's highest
// point is that one, exactly, and its points within IsEq() are among them: the walk's scan is then
// repeated on them alone (a point that shares an interval breaks a run).
bool AloneMaxima(const ProgramData& pd, const COutput& co, const MaximaPlateau& mp,
                 const double* act, int top, double h, double second, double* result) {
  constexpr int kMaxPoints = 128;
  double px[kMaxPoints], py[kMaxPoints];
  bool alone[kMaxPoints];
  int n = 0;
  double ymax = -1.0, shared_max = -1.0;
  for (int j = mp.begin[top]; j < mp.end[top]; ++j) {
    if (n + 4 > kMaxPoints) return false;
    const CInterval& in = pd.intervals[mp.interval[j]];
    const CPiece& piece = pd.pieces[mp.piece[j]];
    const double y0 = piece.alpha, slope = piece.beta;
    const double y1 = y0 + slope * (in.x1 - in.x0);
    const CPiece* other = nullptr;
    for (int p = in.piece_begin; p < in.piece_end; ++p) {
      if (p == mp.piece[j] || !(act[pd.pieces[p].local_term] > 0.0)) continue;
      if (other != nullptr) return false;  // three terms: the general interval walk
      other = &pd.pieces[p];
    }
    const double g0 = y0 < h ? y0 : h, g1 = y1 < h ? y1 : h;
    if (other == nullptr) {
      px[n] = in.x0;
      py[n] = g0;
      alone[n++] = true;
      if ((y0 - h) * (y1 - h) < 0.0) {
        const double xc = in.x0 + (h - y0) / slope;
        if (xc > in.x0 && xc < in.x1) {
          px[n] = xc;
          py[n] = h;
          alone[n++] = true;
        }
      }
      px[n] = in.x1;
      py[n] = g1;
      alone[n++] = true;
      ymax = std::max({ymax, g0, g1, py[n - 2]});
      continue;
    }
    // Shared with one other term: the highest value this term takes at the walk's points here.
    double g = std::max(g0, g1);
    if (slope != 0.0) {
      const double xc = in.x0 + (h - y0) / slope;
      if (xc > in.x0 && xc < in.x1) {
        const double m = y0 + slope * (xc - in.x0);
        g = std::max(g, m < h ? m : h);
      }
    }
    if (other->beta != 0.0) {
      const double kb = in.x0 + (act[other->local_term] - other->alpha) / other->beta;
      if (kb > in.x0 && kb < in.x1) {
        const double m = y0 + slope * (kb - in.x0);
        g = std::max(g, m < h ? m : h);
      }
    }
    shared_max = std::max(shared_max, g);
    px[n] = in.x0;
    py[n] = -1.0;
    alone[n++] = false;
  }
  // The other terms' points (their levels bound them; crossings lie at or below them) and this
  // term's shared points stay out of the 1e-6 band of ymax, with room for rounding.
  constexpr double kRoom = 1e-9;
  if (!(ymax > 0.0) || !(second < ymax - kMachEps - kPlateauMargin) ||
      !(shared_max < ymax - kMachEps - kRoom))
    return false;
  int first = -1, last = -1, end = -1;
  bool in_run = false;
  for (int i = 0; i < n; ++i) {
    if (alone[i] && IsEq(py[i], ymax)) {
      if (first < 0) {
        first = i;
        in_run = true;
      }
      if (in_run) end = i;
      last = i;
    } else {
      in_run = false;
    }
  }
  if (first < 0) return false;
  *result = co.defuzzifier == DefuzzifierType::kSmallestOfMaximum  ? px[first]
            : co.defuzzifier == DefuzzifierType::kLargestOfMaximum ? px[last]
                                                                   : 0.5 * (px[first] + px[end]);
  return true;
}

bool PlateauMaxima(const ProgramData& pd, const COutput& co, const MaximaPlateau& mp,
                   const double* act, double* result) {
  const int terms = co.term_end - co.term_begin;
  int top = -1;
  double h = 0.0, second = 0.0;
  for (int t = 0; t < terms; ++t) {
    const double a = act[t];
    if (!(a == a)) return false;
    if (a > h) {
      second = h;
      h = a;
      top = t;
    } else if (a > second) {
      second = a;
    }
  }
  if (top < 0 || !(h > second + kPlateauMargin)) return false;
  // Alone and unclipped (every row that fires one rule at full degree): AloneMaxima()'s answer,
  // which then does not depend on h, computed once (MaximaAloneValue()).
  if (second == 0.0 && h >= mp.peak[top] && !IsNaN(mp.alone[top])) {
    *result = mp.alone[top];
    return true;
  }
  if (!(h < mp.peak[top] - kPlateauMargin) || !ClippedPlateau(pd, co, mp, act, top, h, result))
    return AloneMaxima(pd, co, mp, act, top, h, second, result);
  return true;
}

bool ClippedPlateau(const ProgramData& pd, const COutput& co, const MaximaPlateau& mp,
                    const double* act, int top, double h, double* result) {
  double first = 0.0, last = 0.0;
  bool any = false;
  const auto mark = [&](double x) {
    first = any ? std::min(first, x) : x;
    last = any ? std::max(last, x) : x;
    any = true;
  };
  for (int j = mp.begin[top]; j < mp.end[top]; ++j) {
    const CInterval& in = pd.intervals[mp.interval[j]];
    const CPiece& piece = pd.pieces[mp.piece[j]];
    const double y0 = piece.alpha, slope = piece.beta;
    const double y1 = y0 + slope * (in.x1 - in.x0);
    if (std::abs(y0 - h) < kPlateauBand || std::abs(y1 - h) < kPlateauBand) return false;
    const CPiece* other = nullptr;
    for (int p = in.piece_begin; p < in.piece_end; ++p) {
      if (p == mp.piece[j] || !(act[pd.pieces[p].local_term] > 0.0)) continue;
      if (other != nullptr) return false;  // three terms: the general interval walk
      other = &pd.pieces[p];
    }
    if (y0 >= h) mark(in.x0);
    // This term's clip point, where the walk puts it (IntervalSegments).
    const bool crosses = (y0 < h) != (y1 < h);
    if (slope != 0.0) {
      const double xc = in.x0 + (h - y0) / slope;
      if ((xc > in.x0 && xc < in.x1) != crosses) return false;
      if (crosses) mark(xc);
    } else if (crosses) {
      return false;
    }
    // The other term's clip point: a point of the walk on this term's line.
    if (other != nullptr && other->beta != 0.0) {
      const double kb = in.x0 + (act[other->local_term] - other->alpha) / other->beta;
      if (kb > in.x0 && kb < in.x1) {
        // The walk's point there is min(m, h) (the other term stays below h by more than the
        // margin), computed as the walk computes it, and it is a maximum by the walk's own test
        // against its highest point, which is h: some knot of this term lies above h, and every
        // point is at most its term's level. Two clipped neighbours whose sides and levels sum to
        // 1 put the other term's clip point on this one's, one rounding away from h.
        const double m = y0 + slope * (kb - in.x0);
        if (IsEq(m < h ? m : h, h)) mark(kb);
      }
    }
    if (y1 >= h) mark(in.x1);
  }
  if (!any) return false;
  // The walk's own formulas (DefuzzifyExact): one unbroken run from first to last.
  *result = co.defuzzifier == DefuzzifierType::kSmallestOfMaximum  ? first
            : co.defuzzifier == DefuzzifierType::kLargestOfMaximum ? last
                                                                   : 0.5 * (first + last);
  return true;
}

// Bisector and the maxima criteria from the aggregated set walked as a polyline (the general exact
// path, after the closed forms).
double DefuzzifyPolyline(const ProgramData& pd, const COutput& co, const View& v);

double DefuzzifyExact(const ProgramData& pd, const COutput& co, const View& v) {
  const double origin = co.min;  // moments about the range start, for accuracy
  if (co.defuzzifier == DefuzzifierType::kCentroid) {
    // Twice the area and six times the moment: the constant factors are applied once at the end
    // rather than per segment (a division per segment is what the integration would wait on).
    double area2 = 0.0, moment6 = 0.0;
    if (co.merged) {
      const LevelCentroid& lc = pd.level_centroids[&co - pd.out.data()];
      if (lc.ok) {
        double area, moment;
        LevelCentroidSums(lc, v.act + co.term_begin, &area, &moment);
        return LevelCentroidValue(origin, area, moment);
      }
      const std::size_t o = &co - pd.out.data();
      const RowCentroid& rc = pd.row_centroids[o];
      if (rc.ok && co.merged_implication == TNorm::kMinimum)
        RowCentroidClip(rc, v.act + co.term_begin, origin, &area2, &moment6);
      else if (rc.ok)
        RowCentroidScale(rc, v.act + co.term_begin, origin, &area2, &moment6);
      else if (co.merged_implication == TNorm::kMinimum)
        MergedCentroidSums<kClip>(pd, co, v, origin, &area2, &moment6);
      else if (o < pd.scale_centroids.size() && pd.scale_centroids[o].ok)  // product, no rc
        ScaleCentroidSums(pd.scale_centroids[o], v.act + co.term_begin, origin, &area2, &moment6);
      else
        MergedCentroidSums<kScale>(pd, co, v, origin, &area2, &moment6);
      return origin + (moment6 / 6.0) / (0.5 * area2);
    }
    Segments<true>(pd, co, v, [&](double xa, double ya, double xb, double yb) {
      // Zero-width and zero-height segments add exactly zero: no branch needed.
      const double w = xb - xa;
      xa -= origin;
      xb -= origin;
      area2 += w * (ya + yb);
      moment6 += w * (xa * (2.0 * ya + yb) + xb * (ya + 2.0 * yb));
    });
    return origin + (moment6 / 6.0) / (0.5 * area2);
  }
  if (const std::size_t o = &co - pd.out.data(); o < pd.maxima_plateaus.size()) {
    const MaximaPlateau& mp = pd.maxima_plateaus[o];
    double value;
    if (mp.ok && PlateauMaxima(pd, co, mp, v.act + co.term_begin, &value)) return value;
  }
  return DefuzzifyPolyline(pd, co, v);
}

double DefuzzifyPolyline(const ProgramData& pd, const COutput& co, const View& v) {
  // The other defuzzifiers read the set as a polyline of points.
  double* p = v.points;
  int n = 0;
  double area = 0.0;
  // The maxima criteria need the highest point, the bisector the area; both are kept on the way
  // rather than in another pass, without a branch per segment (adding 0.0 changes no sum).
  double ymax = -1.0;
  Segments(pd, co, v, [&](double xa, double ya, double xb, double yb) {
    p[2 * n] = xa;
    p[2 * n + 1] = ya;
    p[2 * n + 2] = xb;
    p[2 * n + 3] = yb;
    n += 2;
    ymax = SelectMax(ya, SelectMax(yb, ymax));
    const double piece = 0.5 * (xb - xa) * (ya + yb);
    area += xb > xa ? piece : 0.0;
  });
  switch (co.defuzzifier) {
    case DefuzzifierType::kBisector: {
      if (!(area > 0.0)) return kNaN;
      double remaining = 0.5 * area;
      for (int i = 0; i + 1 < n; i += 2) {
        const double xa = p[2 * i], ya = p[2 * i + 1];
        const double xb = p[2 * i + 2], yb = p[2 * i + 3];
        const double w = xb - xa;
        if (!(w > 0.0)) continue;
        const double piece = 0.5 * w * (ya + yb);
        if (piece < remaining) {
          remaining -= piece;
          continue;
        }
        // Solve ya*s + (yb-ya)/(2w) s^2 = remaining for s in [0, w].
        const double k = (yb - ya) / w;
        const double disc = std::max(0.0, ya * ya + 2.0 * k * remaining);
        const double s =
            (ya + std::sqrt(disc)) > 0.0 ? 2.0 * remaining / (ya + std::sqrt(disc)) : 0.0;
        return xa + std::min(std::max(s, 0.0), w);
      }
      return co.max;
    }
    case DefuzzifierType::kMeanOfMaximum:
    case DefuzzifierType::kSmallestOfMaximum:
    case DefuzzifierType::kLargestOfMaximum: {
      int first = -1, last = -1;
      for (int i = 0; i < n; ++i) {
        if (IsEq(p[2 * i + 1], ymax)) {
          if (first < 0) first = i;
          last = i;
        }
      }
      if (first < 0) return kNaN;
      if (co.defuzzifier == DefuzzifierType::kSmallestOfMaximum) return p[2 * first];
      if (co.defuzzifier == DefuzzifierType::kLargestOfMaximum) return p[2 * last];
      // Mean of the first maximal plateau (fuzzylite's MeanOfMaximum keeps the first one).
      int end = first;
      while (end + 1 < n && IsEq(p[2 * (end + 1) + 1], ymax)) ++end;
      return 0.5 * (p[2 * first] + p[2 * end]);
    }
    default:
      return kNaN;
  }
}

double DefuzzifyWeighted(const ProgramData& pd, const COutput& co, const View& v) {
  const int output_index = static_cast<int>(&co - pd.out.data());
  const int count = v.count[output_index];
  const Firing* firings = v.firings + co.firing_offset;
  double sum = 0.0, weights = 0.0;
  if (co.direct_sums) {  // added up as the rules fired
    sum = Sums(pd, v.values, output_index)[0];
    weights = Sums(pd, v.values, output_index)[1];
    return co.defuzzifier == DefuzzifierType::kWeightedAverage ? sum / weights : sum;
  }
  if (co.constant_terms) {  // the usual Takagi-Sugeno output: z is the constant (as TermValue)
    for (int f = 0; f < count; ++f) {
      const double w = firings[f].degree;
      const double z =
          pd.params[pd.terms[pd.out_terms[co.term_begin + firings[f].local_term]].param_offset];
      sum += w * z;
      weights += w;
    }
    return co.defuzzifier == DefuzzifierType::kWeightedAverage ? sum / weights : sum;
  }
  for (int f = 0; f < count; ++f) {
    const double w = firings[f].degree;
    const CTerm& term = pd.terms[pd.out_terms[co.term_begin + firings[f].local_term]];
    double z;
    if (co.tsukamoto && term.type != TermType::kConstant && term.type != TermType::kLinear &&
        term.type != TermType::kFunction) {
      z = ShapeTsukamoto(term.type, pd.params.data() + term.param_offset, term.param_count,
                         term.height, w, co.min, co.max);
    } else {
      z = TermValue(pd, term, w, v);
    }
    sum += w * z;
    weights += w;
  }
  return co.defuzzifier == DefuzzifierType::kWeightedAverage ? sum / weights : sum;
}

// ----- lanes: kLanes rows side by side (ProgramData::lanes) -----
//
// Every quantity of one row has kLanes copies, one per row, and each step is a loop over the
// rows that the compiler vectorises. Per row the operations are exactly those of Run() (the same
// inline functions, in the same order), so a row gives the same bits either way. Rows past `n`
// (a short last block) repeat row 0 and are dropped.
struct Lanes {
  double* values;  // [slot][kLanes]
  double* mu;      // [mu][kLanes]
  double* act;     // [output term][kLanes]
  double* fired;   // [output][kLanes]: 1 when a rule fired
  double* result;  // [output][kLanes]: the defuzzified value
};

template <int kImpl>
__attribute__((always_inline)) inline void LanesCentroid(const ProgramData& pd, const COutput& co,
                                                         const Lanes& l, double* result) {
  const double origin = co.min;
  const double* act = l.act + static_cast<std::size_t>(co.term_begin) * kLanes;
  const LevelCentroid& lc = pd.level_centroids[&co - pd.out.data()];
  if (lc.ok) {
    double area[kLanes] = {}, moment[kLanes] = {};
    for (int j = 0; j < lc.count; ++j) {
      const double* ha = act + lc.term_a[j] * kLanes;
      const double* hb = act + lc.term_b[j] * kLanes;
      const double y0 = lc.y0[j], span = lc.span[j], w0 = lc.w0[j], w1 = lc.w1[j], m0 = lc.m0[j],
                   m1 = lc.m1[j], m2 = lc.m2[j];
      for (int r = 0; r < kLanes; ++r) {
        double a, m;
        LevelSums(LevelOf(ha[r], hb[r]), y0, span, w0, w1, m0, m1, m2, a, m);
        area[r] += a;
        moment[r] += m;
      }
    }
    for (int r = 0; r < kLanes; ++r) result[r] = LevelCentroidValue(origin, area[r], moment[r]);
    return;
  }
  double area2[kLanes] = {}, moment6[kLanes] = {};
  for (int k = co.interval_begin; k < co.interval_end; ++k) {
    const CInterval& in = pd.intervals[k];
    const int count = in.piece_end - in.piece_begin;
    if (count == 1) {
      const CPiece& p = pd.pieces[in.piece_begin];
      const double* h = act + p.local_term * kLanes;
      for (int r = 0; r < kLanes; ++r) {
        SingleSums<kImpl>(origin, in.x0, in.x1, p.alpha, p.beta, h[r], area2[r], moment6[r]);
      }
    } else if (count == 2) {
      const CPiece& pa = pd.pieces[in.piece_begin];
      const CPiece& pb = pd.pieces[in.piece_begin + 1];
      const double* ha = act + pa.local_term * kLanes;
      const double* hb = act + pb.local_term * kLanes;
      for (int r = 0; r < kLanes; ++r) {
        PairSums<kImpl>(origin, in.x0, in.x1, pa.alpha, pa.beta, ha[r], pb.alpha, pb.beta, hb[r],
                        area2[r], moment6[r]);
      }
    }
  }
  for (int r = 0; r < kLanes; ++r) result[r] = origin + (moment6[r] / 6.0) / (0.5 * area2[r]);
}

__attribute__((target_clones("avx2", "default"))) void RunLanes(const ProgramData& pd,
                                                                const Lanes& l,
                                                                const double* inputs, int n,
                                                                double* outputs, State* state) {
  const std::size_t ni = pd.inputs.size(), no = pd.outputs.size();
  for (std::size_t i = 0; i < ni; ++i) {
    for (int r = 0; r < kLanes; ++r) l.values[i * kLanes + r] = inputs[(r < n ? r : 0) * ni + i];
  }
  double* previous = state ? state->previous().data() : nullptr;
  const TrapezoidTable& tt = pd.trapezoids;
  for (const CSystem& sys : pd.systems) {
    for (int i = sys.input_begin; i < sys.input_end; ++i) {
      const CInput& in = pd.system_inputs[i];
      const double* x = l.values + static_cast<std::size_t>(in.source_slot) * kLanes;
      double* y = l.values + static_cast<std::size_t>(in.local_slot) * kLanes;
      for (int r = 0; r < kLanes; ++r) y[r] = in.clamp ? FlBound(x[r], in.min, in.max) : x[r];
    }
    for (int m = sys.mu_begin; m < sys.mu_end; ++m) {
      const double* x = l.values + static_cast<std::size_t>(tt.slot[m]) * kLanes;
      double* mu = l.mu + static_cast<std::size_t>(m) * kLanes;
      const double a = tt.a[m], b = tt.b[m], c = tt.c[m], d = tt.d[m], h = tt.height[m],
                   tri = tt.triangle[m];
      for (int r = 0; r < kLanes; ++r) mu[r] = TrapezoidDegree(a, b, c, d, h, tri, x[r]);
    }
    for (int o = sys.output_begin; o < sys.output_end; ++o) {
      const COutput& co = pd.out[o];
      std::fill(l.act + static_cast<std::size_t>(co.term_begin) * kLanes,
                l.act + static_cast<std::size_t>(co.term_end) * kLanes, 0.0);
      std::fill(l.fired + o * kLanes, l.fired + (o + 1) * kLanes, 0.0);
    }
    for (int rule = sys.rule_begin; rule < sys.rule_end; ++rule) {
      const CPlainRule& pr = pd.plain_rules[rule];
      const double* ma = l.mu + static_cast<std::size_t>(pr.mu_a) * kLanes;
      const double* mb = l.mu + static_cast<std::size_t>(pr.mu_b) * kLanes;
      double* act = l.act + static_cast<std::size_t>(pr.act) * kLanes;
      double* fired = l.fired + static_cast<std::size_t>(pr.output) * kLanes;
      for (int r = 0; r < kLanes; ++r) {
        const double degree = pr.weight * FlMin(ma[r], mb[r]);
        const bool fires = Fires(degree);
        const double d = fires ? degree : 0.0;
        act[r] = d > act[r] ? d : act[r];
        fired[r] = fires ? 1.0 : fired[r];
      }
    }
    for (int o = sys.output_begin; o < sys.output_end; ++o) {
      const COutput& co = pd.out[o];
      double* result = l.result + static_cast<std::size_t>(o) * kLanes;
      if (co.merged_implication == TNorm::kMinimum)
        LanesCentroid<kClip>(pd, co, l, result);
      else
        LanesCentroid<kScale>(pd, co, l, result);
      // What Run() does after defuzzifying, row by row in order (the previous value carries).
      double* y = l.values + static_cast<std::size_t>(co.slot) * kLanes;
      for (int r = 0; r < kLanes; ++r) {
        bool nan_input = false;
        for (int d = co.dep_begin; d < co.dep_end; ++d) {
          nan_input |= IsNaN(l.values[static_cast<std::size_t>(pd.deps[d]) * kLanes + r]);
        }
        double value;
        if (nan_input) {
          value = kNaN;
        } else {
          value = l.fired[o * kLanes + r] != 0.0 ? result[r] : kNaN;
          if (IsNaN(value)) {  // as in Run(): no rule fired, or no area
            value = (co.lock_previous && previous && r < n && !IsNaN(previous[o]))
                        ? previous[o]
                        : co.default_value;
          }
          if (co.clamp) value = FlBound(value, co.min, co.max);
          if (co.lock_previous && previous && r < n && IsFinite(value)) previous[o] = value;
        }
        y[r] = value;
        if (r < n) outputs[r * no + o] = value;
      }
    }
  }
}

// The clip levels act[t_begin, t_end) of a plain_rules system, each the max over its rules
// (ProgramData::plain_by_term) of the weighted min of two degrees, kept when it fires: a level is
// M >= 1e-6 ? M : 0 with M the max of 0 and the rules' degrees, which is the max of the degrees
// that fire (or 0). Returns whether any level is above 0, i.e. whether any rule fired. A NaN
// degree (from a NaN input) may count here where Run()'s rule-by-rule loop ignores it; the outputs
// that read it are NaN by the NaN rule either way.
__attribute__((always_inline)) inline bool PlainLevelsLoop(
    const CPlainRule* __restrict rules, const std::int32_t* __restrict term_begin, int t_begin,
    int t_end, const double* __restrict mu, double* __restrict act) {
  bool any = false;
  for (int t = t_begin; t < t_end; ++t) {
#if defined(__SSE2__)
    // The same operations as below (minsd is a < b ? a : b, maxsd SelectMax()), kept in vector
    // registers from the loads on: scalars would be moved in and out of them (zeroing the upper
    // lane) around each max, four instructions more per rule.
    __m128d mv = _mm_setzero_pd();
    for (int r = term_begin[t]; r < term_begin[t + 1]; ++r) {
      const CPlainRule& rule = rules[r];
      const __m128d x =
          _mm_mul_sd(_mm_min_sd(_mm_load_sd(mu + rule.mu_a), _mm_load_sd(mu + rule.mu_b)),
                     _mm_load_sd(&rule.weight));
      mv = _mm_max_sd(x, mv);
    }
    const double m = _mm_cvtsd_f64(mv);
#else
    double m = 0.0;
    for (int r = term_begin[t]; r < term_begin[t + 1]; ++r) {
      const CPlainRule& rule = rules[r];
      const double ma = mu[rule.mu_a], mb = mu[rule.mu_b];
      m = SelectMax(rule.weight * (ma < mb ? ma : mb), m);
    }
#endif
    const double level = KeepIfAtLeast(m, kMachEps);
    act[t] = level;
    any |= level > 0.0;
  }
  return any;
}
__attribute__((target_clones("avx2", "default"))) bool PlainLevels(
    const CPlainRule* __restrict rules, const std::int32_t* __restrict term_begin, int t_begin,
    int t_end, const double* __restrict mu, double* __restrict act) {
  return PlainLevelsLoop(rules, term_begin, t_begin, t_end, mu, act);
}

// The clip levels of a RuleGrid system (output terms [t_begin, t_end)): what PlainLevels()
// computes, from the pairs of degrees above zero only. A pair with a degree at or below zero adds
// min(...) <= 0 to a max that starts at 0, and min and max are exact, so the levels are the same;
// with a NaN degree (where PlainLevels() and minsd/maxsd order the operands) it returns false and
// PlainLevels() decides.
bool GridLevels(const RuleGrid& g, int t_begin, int t_end, const double* __restrict mu,
                double* __restrict act, bool* any_out) {
  std::int32_t ia[64], ib[64];
  double va[64], vb[64];
  int na = 0, nb = 0;
  const int wa = static_cast<int>(g.a_mus.size()), wb = static_cast<int>(g.b_mus.size());
  for (int i = 0; i < wa; ++i) {
    const double m = mu[g.a_mus[i]];
    if (IsNaN(m)) return false;
    if (m > 0.0) {
      ia[na] = i;
      va[na++] = m;
    }
  }
  for (int j = 0; j < wb; ++j) {
    const double m = mu[g.b_mus[j]];
    if (IsNaN(m)) return false;
    if (m > 0.0) {
      ib[nb] = j;
      vb[nb++] = m;
    }
  }
  for (int t = t_begin; t < t_end; ++t) act[t] = 0.0;
  for (int i = 0; i < na; ++i) {
    const double ma = va[i];
    const std::int32_t* row = g.act.data() + static_cast<std::size_t>(ia[i]) * wb;
    for (int j = 0; j < nb; ++j) {
      const double mb = vb[j];
      const double x = ma < mb ? ma : mb;
      double& level = act[row[ib[j]]];
      level = SelectMax(x, level);
    }
  }
  bool any = false;
  for (int t = t_begin; t < t_end; ++t) {
    const double level = KeepIfAtLeast(act[t], kMachEps);
    act[t] = level;
    any |= level > 0.0;
  }
  *any_out = any;
  return true;
}

// A system's trapezoid-family degrees, inline (in the row functions, which are compiled per CPU
// target, the loop takes that target's vectors).
__attribute__((always_inline)) inline void SystemTrapezoidDegrees(const TrapezoidTable& tt,
                                                                  const CSystem& sys,
                                                                  const double* values,
                                                                  double* mu) {
  const int b = sys.mu_begin;
  TrapezoidDegreesLoop(tt.a.data() + b, tt.b.data() + b, tt.c.data() + b, tt.d.data() + b,
                       tt.height.data() + b, tt.triangle.data() + b, tt.slot.data() + b, values,
                       mu + b, sys.mu_end - b);
}

// Steps of one row that Run() and the row functions share (inline, so each keeps its own code):
// the row's inputs into their slots, the output slots NaN until computed; returns whether any
// input is NaN (otherwise no output whose deps are all external inputs is NaN).
__attribute__((always_inline)) inline bool LoadRowInputs(const ProgramData& pd, double* values,
                                                         const double* inputs) {
  const std::size_t num_inputs = pd.inputs.size();
  const std::size_t num_outputs = pd.outputs.size();
  bool any_nan_input = false;
  for (std::size_t i = 0; i < num_inputs; ++i) {
    values[i] = inputs[i];
    any_nan_input |= IsNaN(inputs[i]);
  }
  for (std::size_t o = 0; o < num_outputs; ++o) values[num_inputs + o] = kNaN;
  return any_nan_input;
}
// A system's inputs, read from their source slots (an input or an earlier output), clamped.
__attribute__((always_inline)) inline void LoadSystemInputs(const ProgramData& pd,
                                                            const CSystem& sys, double* values) {
  for (int i = sys.input_begin; i < sys.input_end; ++i) {
    const CInput& in = pd.system_inputs[i];
    const double x = values[in.source_slot];
    values[in.local_slot] = in.clamp ? FlBound(x, in.min, in.max) : x;
  }
}
// The NaN rule: NaN in any value output co depends on makes it NaN.
__attribute__((always_inline)) inline bool HasNaNInput(const ProgramData& pd, const COutput& co,
                                                       const double* values, bool any_nan_input) {
  bool nan_input = false;
  if (any_nan_input || !co.external_deps) {
    for (int d = co.dep_begin; d < co.dep_end; ++d) nan_input |= IsNaN(values[pd.deps[d]]);
  }
  return nan_input;
}
// Output o's value from its defuzzified one: where no rule fired or the set has no value (NaN),
// what the output declares for that (rules/README.md, `default`); clamped; kept as the previous
// value where the output locks it.
__attribute__((always_inline)) inline double FinishOutput(const COutput& co, int o, double value,
                                                          double* previous) {
  if (IsNaN(value)) {
    value = (co.lock_previous && previous && !IsNaN(previous[o])) ? previous[o] : co.default_value;
  }
  if (co.clamp) value = FlBound(value, co.min, co.max);
  if (co.lock_previous && previous && IsFinite(value)) previous[o] = value;
  return value;
}

// One row of a ProgramData::plain_row program: what Run() does for it (the same inline steps in
// the same order, so the same bits, and those of the lanes), in one function, without Run()'s
// dispatch on rule, term, defuzzifier and output kinds, which such programs never take.
__attribute__((target_clones("avx2", "default"))) void RunPlainRow(const ProgramData& pd,
                                                                   void* scratch,
                                                                   const double* inputs,
                                                                   double* outputs, State* state) {
  char* base = static_cast<char*>(scratch);
  double* __restrict values = reinterpret_cast<double*>(base + pd.off_values);
  double* __restrict mu = reinterpret_cast<double*>(base + pd.off_mu);
  double* __restrict act = reinterpret_cast<double*>(base + pd.off_act);
  std::int32_t* __restrict fired = reinterpret_cast<std::int32_t*>(base + pd.off_fired);
  const bool any_nan_input = LoadRowInputs(pd, values, inputs);
  double* previous = state ? state->previous().data() : nullptr;
  const TrapezoidTable& tt = pd.trapezoids;
  for (const CSystem& sys : pd.systems) {
    LoadSystemInputs(pd, sys, values);
    SystemTrapezoidDegrees(tt, sys, values, mu);
    for (int o = sys.output_begin; o < sys.output_end; ++o) {
      const COutput& co = pd.out[o];
      fired[o] = PlainLevelsLoop(pd.plain_by_term.data(), pd.plain_term_begin.data(), co.term_begin,
                                 co.term_end, mu, act);
    }
    for (int o = sys.output_begin; o < sys.output_end; ++o) {
      const COutput& co = pd.out[o];
      double value = kNaN;
      if (!HasNaNInput(pd, co, values, any_nan_input)) {
        if (fired[o]) {
          double area, moment;
          LevelCentroidSums(pd.level_centroids[o], act + co.term_begin, &area, &moment);
          value = LevelCentroidValue(co.min, area, moment);
        }
        value = FinishOutput(co, o, value, previous);
      }
      values[co.slot] = value;
      outputs[o] = value;
    }
  }
}

// One row of a ProgramData::plain_maxima_row program: what Run() does for it (the same steps in
// the same order, so the same bits), without Run()'s dispatch on rule, term and output kinds,
// which such programs never take.
__attribute__((target_clones("avx2", "default"))) void RunPlainMaximaRow(
    const ProgramData& pd, void* scratch, const double* inputs, double* outputs, State* state) {
  const View v = MakeView(pd, scratch);
  const bool any_nan_input = LoadRowInputs(pd, v.values, inputs);
  double* previous = state ? state->previous().data() : nullptr;
  const TrapezoidTable& tt = pd.trapezoids;
  for (const CSystem& sys : pd.systems) {
    LoadSystemInputs(pd, sys, v.values);
    SystemTrapezoidDegrees(tt, sys, v.values, v.mu);
    const std::size_t system_index = &sys - pd.systems.data();
    bool grid_any = false;
    if (system_index < pd.rule_grids.size() && pd.rule_grids[system_index].ok &&
        GridLevels(pd.rule_grids[system_index], pd.out[sys.output_begin].term_begin,
                   pd.out[sys.output_begin].term_end, v.mu, v.act, &grid_any)) {
      v.fired[sys.output_begin] = grid_any;
    } else {
      for (int o = sys.output_begin; o < sys.output_end; ++o) {
        const COutput& co = pd.out[o];
        v.fired[o] = PlainLevelsLoop(pd.plain_by_term.data(), pd.plain_term_begin.data(),
                                     co.term_begin, co.term_end, v.mu, v.act);
      }
    }
    for (int o = sys.output_begin; o < sys.output_end; ++o) {
      const COutput& co = pd.out[o];
      v.count[o] = 0;
      double value = kNaN;
      if (!HasNaNInput(pd, co, v.values, any_nan_input)) {
        if (v.fired[o]) {
          const bool plateau =
              static_cast<std::size_t>(o) < pd.maxima_plateaus.size() && pd.maxima_plateaus[o].ok &&
              PlateauMaxima(pd, co, pd.maxima_plateaus[o], v.act + co.term_begin, &value);
          if (!plateau) value = DefuzzifyPolyline(pd, co, v);
        }
        value = FinishOutput(co, o, value, previous);
      }
      v.values[co.slot] = value;
      outputs[o] = value;
    }
  }
}

// One row of a ProgramData::direct_row program: what Run() does for it (the same steps in the same
// order, so the same bits), without its dispatch on term, rule, consequent and output kinds.
__attribute__((target_clones("avx2", "default"))) void RunDirectRow(const ProgramData& pd,
                                                                    void* scratch,
                                                                    const double* inputs,
                                                                    double* outputs, State* state) {
  const View v = MakeView(pd, scratch);
  const bool any_nan_input = LoadRowInputs(pd, v.values, inputs);
  double* previous = state ? state->previous().data() : nullptr;
  const TrapezoidTable& tt = pd.trapezoids;
  for (const CSystem& sys : pd.systems) {
    LoadSystemInputs(pd, sys, v.values);
    if (sys.trapezoid_mus) {
      SystemTrapezoidDegrees(tt, sys, v.values, v.mu);
    } else {
      RampDegrees(pd.ramps.data(), sys.mu_begin, sys.mu_end, v.values, v.mu);
    }
    const std::size_t system_index = &sys - pd.systems.data();
    bool grid_any = false;
    if (sys.plain_rules && system_index < pd.rule_grids.size() && pd.rule_grids[system_index].ok &&
        GridLevels(pd.rule_grids[system_index], pd.out[sys.output_begin].term_begin,
                   pd.out[sys.output_begin].term_end, v.mu, v.act, &grid_any)) {
      v.fired[sys.output_begin] = grid_any;
    } else if (sys.plain_rules) {
      for (int o = sys.output_begin; o < sys.output_end; ++o) {
        const COutput& co = pd.out[o];
        v.fired[o] = PlainLevelsLoop(pd.plain_by_term.data(), pd.plain_term_begin.data(),
                                     co.term_begin, co.term_end, v.mu, v.act);
      }
    } else if (sys.output_end > sys.output_begin) {
      std::fill(v.act + pd.out[sys.output_begin].term_begin,
                v.act + pd.out[sys.output_end - 1].term_end, 0.0);
      for (int o = sys.output_begin; o < sys.output_end; ++o) {
        v.fired[o] = 0;
        Sums(pd, v.values, o)[0] = 0.0;
        Sums(pd, v.values, o)[1] = 0.0;
      }
      // Rule by rule, in order, as Run(): the sums depend on the order.
      for (int r = sys.rule_begin; r < sys.rule_end; ++r) {
        const CDirectRule& rule = pd.direct_rules[r];
        const double ma = v.mu[rule.mu_a], mb = v.mu[rule.mu_b];
        const double b_or_a = IsNaN(mb) ? ma : mb;  // FlMin(ma, mb) without a branch
        const double degree = rule.weight * (ma < b_or_a ? ma : b_or_a);
        const bool fires = Fires(degree);
        double& a = v.act[rule.act];
        if (rule.constant_param < 0) {
          const double d = degree * static_cast<double>(fires);
          a = d > a ? d : a;
          v.fired[rule.output] |= static_cast<std::int32_t>(fires);
          continue;
        }
        if (!fires) continue;
        AddConstantFiring(pd, v.values, a, rule.aggregation, rule.output, rule.constant_param,
                          degree);
        v.fired[rule.output] = 1;
      }
    }
    for (int o = sys.output_begin; o < sys.output_end; ++o) {
      const COutput& co = pd.out[o];
      double value = kNaN;
      if (!HasNaNInput(pd, co, v.values, any_nan_input)) {
        if (v.fired[o]) {
          if (co.weighted) {
            const double sum = Sums(pd, v.values, o)[0], weights = Sums(pd, v.values, o)[1];
            value = co.defuzzifier == DefuzzifierType::kWeightedAverage ? sum / weights : sum;
          } else if (static_cast<std::size_t>(o) < pd.scale_centroids.size() &&
                     pd.scale_centroids[o].ok) {
            double area2, moment6;
            ScaleCentroidSums(pd.scale_centroids[o], v.act + co.term_begin, co.min, &area2,
                              &moment6);
            value = co.min + (moment6 / 6.0) / (0.5 * area2);
          } else {
            value = DefuzzifyExact(pd, co, v);
          }
        }
        value = FinishOutput(co, o, value, previous);
      }
      v.values[co.slot] = value;
      outputs[o] = value;
    }
  }
}

struct NoRecorder {
  static constexpr bool kRecords = false;
  void Rule(int, double) {}
};
struct RuleRecorder {
  static constexpr bool kRecords = true;
  std::vector<double>* degrees;
  void Rule(int rule, double degree) { (*degrees)[rule] = degree; }
};

template <typename Recorder>
void Run(const ProgramData& pd, const View& v, const double* inputs, double* outputs, State* state,
         Recorder& recorder) noexcept {
  const std::size_t num_inputs = pd.inputs.size();
  const std::size_t num_outputs = pd.outputs.size();
  bool any_nan_input = false;  // then no output whose deps are all external inputs is NaN
  for (std::size_t i = 0; i < num_inputs; ++i) {
    v.values[i] = inputs[i];
    any_nan_input |= IsNaN(inputs[i]);
  }
  for (std::size_t o = 0; o < num_outputs; ++o) v.values[num_inputs + o] = kNaN;
  double* previous = state ? state->previous().data() : nullptr;
  const CTerm* terms = pd.terms.data();

  for (const CSystem& sys : pd.systems) {
    for (int i = sys.input_begin; i < sys.input_end; ++i) {
      const CInput& in = pd.system_inputs[i];
      const double x = v.values[in.source_slot];
      v.values[in.local_slot] = in.clamp ? FlBound(x, in.min, in.max) : x;
    }
    if (sys.trapezoid_mus) {
      TrapezoidDegrees(pd.trapezoids, sys.mu_begin, sys.mu_end, v.values, v.mu);
    } else if (sys.ramp_mus) {
      RampDegrees(pd.ramps.data(), sys.mu_begin, sys.mu_end, v.values, v.mu);
    } else {
      for (int m = sys.mu_begin; m < sys.mu_end; ++m) {
        const CMu& mu = pd.mus[m];
        v.mu[m] = TermValue(pd, terms[mu.term], v.values[mu.slot], v);
      }
    }
    const std::size_t system_index = &sys - pd.systems.data();
    bool grid_any = false;
    if (!Recorder::kRecords && sys.plain_rules && system_index < pd.rule_grids.size() &&
        pd.rule_grids[system_index].ok &&
        GridLevels(pd.rule_grids[system_index], pd.out[sys.output_begin].term_begin,
                   pd.out[sys.output_begin].term_end, v.mu, v.act, &grid_any)) {
      v.fired[sys.output_begin] = grid_any;
      v.count[sys.output_begin] = 0;
    } else if (!Recorder::kRecords && sys.plain_rules) {
      for (int o = sys.output_begin; o < sys.output_end; ++o) {
        const COutput& co = pd.out[o];
        v.fired[o] = PlainLevels(pd.plain_by_term.data(), pd.plain_term_begin.data(), co.term_begin,
                                 co.term_end, v.mu, v.act);
        v.count[o] = 0;
      }
    } else if (sys.output_end > sys.output_begin) {
      // A system's output terms are contiguous: one fill rather than one per output.
      std::fill(v.act + pd.out[sys.output_begin].term_begin,
                v.act + pd.out[sys.output_end - 1].term_end, 0.0);
      for (int o = sys.output_begin; o < sys.output_end; ++o) {
        v.fired[o] = 0;
        v.count[o] = 0;
        if (pd.out[o].direct_sums) {
          Sums(pd, v.values, o)[0] = 0.0;
          Sums(pd, v.values, o)[1] = 0.0;
        }
      }
    }
    if (Recorder::kRecords && sys.plain_rules) {
      // min of two degrees, max into the term's clip level: selects, no branches.
      const CPlainRule* plain = pd.plain_rules.data();
      const double* __restrict mu = v.mu;
      double* __restrict act = v.act;
      std::int32_t* __restrict fired = v.fired;
      for (int r = sys.rule_begin; r < sys.rule_end; ++r) {
        const CPlainRule& rule = plain[r];
        // FlMin(a, b), in the form that compiles to a min instruction rather than a branch.
        const double ma = mu[rule.mu_a], mb = mu[rule.mu_b];
        const double b_or_a = IsNaN(mb) ? ma : mb;
        const double degree = rule.weight * (ma < b_or_a ? ma : b_or_a);
        recorder.Rule(r, degree);
        const bool fires = Fires(degree);
        // degree or 0 (clip levels are >= 0: 0 changes nothing; a NaN degree does not fire and
        // gives NaN here, which the max below ignores as it ignores 0), as a product rather than a
        // select, which the compiler would make a branch on random inputs.
        const double d = degree * static_cast<double>(fires);
        double& a = act[rule.act];
        a = d > a ? d : a;
        fired[rule.output] |= static_cast<std::int32_t>(fires);
      }
    }
    for (int r = sys.plain_rules ? sys.rule_end : sys.rule_begin; r < sys.rule_end; ++r) {
      const CRule& rule = pd.rules[r];
      double antecedent;
      switch (rule.fast) {
        case CRule::kSingle:
          antecedent = v.mu[rule.mu_a];
          break;
        case CRule::kMinOfTwo: {
          const double ma = v.mu[rule.mu_a], mb = v.mu[rule.mu_b];
          const double b_or_a = IsNaN(mb) ? ma : mb;  // FlMin(ma, mb) without a branch
          antecedent = ma < b_or_a ? ma : b_or_a;
          break;
        }
        case CRule::kMaxOfTwo: {
          const double ma = v.mu[rule.mu_a], mb = v.mu[rule.mu_b];
          const double b_or_a = IsNaN(mb) ? ma : mb;  // FlMax(ma, mb) without a branch
          antecedent = ma > b_or_a ? ma : b_or_a;
          break;
        }
        case CRule::kProdOfTwo:
          antecedent = v.mu[rule.mu_a] * v.mu[rule.mu_b];
          break;
        case CRule::kSumOfTwo:
          antecedent = ApplySNorm(SNorm::kAlgebraicSum, v.mu[rule.mu_a], v.mu[rule.mu_b]);
          break;
        default:
          antecedent = RunOps(pd.ops.data() + rule.op_begin, pd.ops.data() + rule.op_end, v.mu,
                              v.act, v.stack);
      }
      const double degree = rule.weight * antecedent;
      recorder.Rule(r, degree);
      const bool fires = Fires(degree);
      if (rule.plain_act >= 0) {  // one unhedged consequent on a merged max output
        // FlMax(a, degree) when it fires, without a branch on whether it does: as in the plain
        // rules, a degree that does not fire becomes 0 or NaN, which the max ignores.
        double& a = v.act[rule.plain_act];
        const double d = degree * static_cast<double>(fires);
        a = d > a ? d : a;
        v.fired[rule.plain_output] |= static_cast<std::int32_t>(fires);
        continue;
      }
      if (!fires) continue;
      if (rule.direct_sum) {  // what the consequent loop below does for it
        const CConsequent& cons = pd.consequents[rule.consequent_begin];
        AddConstantFiring(pd, v.values, v.act[cons.out_term], pd.out[cons.output].aggregation,
                          cons.output, cons.constant_param, degree);
        v.fired[cons.output] = 1;
        continue;
      }
      for (int c = rule.consequent_begin; c < rule.consequent_end; ++c) {
        const CConsequent& cons = pd.consequents[c];
        if (cons.plain_max) {
          double& a = v.act[cons.out_term];
          a = FlMax(a, degree);
          v.fired[cons.output] = 1;
          continue;
        }
        double d = degree;
        for (int h = cons.hedge_end - 1; h >= cons.hedge_begin; --h) {
          d = ApplyHedge(static_cast<Hedge>(pd.hedges[h]), d);
        }
        const COutput& co = pd.out[cons.output];
        double& a = v.act[cons.out_term];
        a = co.aggregation == SNorm::kNone ? a + d : ApplySNorm(co.aggregation, a, d);
        v.fired[cons.output] = 1;
        if (co.direct_sums) {
          double* sums = Sums(pd, v.values, cons.output);
          sums[0] += d * pd.params[cons.constant_param];
          sums[1] += d;
        } else if (!co.merged) {
          v.firings[co.firing_offset + v.count[cons.output]++] =
              Firing{cons.local_term, cons.implication, d};
        }
      }
    }
    for (int o = sys.output_begin; o < sys.output_end; ++o) {
      const COutput& co = pd.out[o];
      double value;
      bool nan_input = false;
      if (any_nan_input || !co.external_deps) {
        for (int d = co.dep_begin; d < co.dep_end; ++d) nan_input |= IsNaN(v.values[pd.deps[d]]);
      }
      if (!co.enabled) {
        value = kNaN;
      } else if (nan_input) {
        value = kNaN;  // the NaN rule: NaN in, NaN out
      } else {
        value = kNaN;
        if (v.fired[o]) {
          value = co.weighted          ? DefuzzifyWeighted(pd, co, v)
                  : co.resolution == 0 ? DefuzzifyExact(pd, co, v)
                                       : DefuzzifySampled(pd, co, v);
        }
        // No rule fired, or the fired set cannot be defuzzified (no area: the centroid is 0/0):
        // what the output declares for that (rules/README.md, `default`).
        if (IsNaN(value)) {
          value = (co.lock_previous && previous && !IsNaN(previous[o])) ? previous[o]
                                                                        : co.default_value;
        }
        if (co.clamp) value = FlBound(value, co.min, co.max);
        if (co.lock_previous && previous && IsFinite(value)) previous[o] = value;
      }
      v.values[co.slot] = value;
      outputs[o] = value;
    }
  }
}

}  // namespace

// With no other term active, AloneMaxima() reads act[] only as "above zero" and h only through
// min(y, h) and the crossings of h by the term's pieces; at or above the term's peak every knot
// value y is at most h, so min(y, h) = y and nothing crosses: the answer is the same for every
// such h, and this computes it at h = peak.
double MaximaAloneValue(const ProgramData& pd, const COutput& co, const MaximaPlateau& mp, int t) {
  const int terms = co.term_end - co.term_begin;
  std::vector<double> act(static_cast<std::size_t>(terms), 0.0);
  act[t] = 1.0;
  double value;
  if (!AloneMaxima(pd, co, mp, act.data(), t, mp.peak[t], 0.0, &value)) return kNaN;
  return value;
}

double AggregatedMembership(const ProgramData& pd, int output, const void* scratch, double x) {
  const View v = MakeView(pd, const_cast<void*>(scratch));
  const COutput& co = pd.out[output];
  if (co.weighted || !v.fired[output]) return 0.0;
  double y = 0.0;
  if (co.merged) {
    for (int t = co.term_begin; t < co.term_end; ++t) {
      const double a = v.act[t];
      if (!(a > 0.0)) continue;
      const double mu = TermValue(pd, pd.terms[pd.out_terms[t]], x, v);
      y = FlMax(y, Implication(co.merged_implication, mu, a));
    }
    return y;
  }
  const Firing* firings = v.firings + co.firing_offset;
  for (int f = 0; f < v.count[output]; ++f) {
    const CTerm& term = pd.terms[pd.out_terms[co.term_begin + firings[f].local_term]];
    y = ApplySNorm(
        co.aggregation, y,
        Implication(firings[f].implication, TermValue(pd, term, x, v), firings[f].degree));
  }
  return y;
}

// One row, through the function made for the program's form (ProgramData's plain_row,
// plain_maxima_row, direct_row), or the general Run().
__attribute__((always_inline)) inline void RunRow(const ProgramData& pd, void* scratch,
                                                  const double* inputs, double* outputs,
                                                  State* state) noexcept {
  if (pd.plain_row) return RunPlainRow(pd, scratch, inputs, outputs, state);
  if (pd.plain_maxima_row) return RunPlainMaximaRow(pd, scratch, inputs, outputs, state);
  if (pd.direct_row) return RunDirectRow(pd, scratch, inputs, outputs, state);
  NoRecorder recorder;
  Run(pd, MakeView(pd, scratch), inputs, outputs, state, recorder);
}

}  // namespace detail

void Evaluate(const Program& program, const double* inputs, double* outputs, Scratch& scratch,
              State* state) noexcept {
  detail::RunRow(program.data(), scratch.data(), inputs, outputs, state);
}

void EvaluateBatch(const Program& program, const double* inputs, std::size_t rows, double* outputs,
                   Scratch& scratch, State* state) noexcept {
  const detail::ProgramData& pd = program.data();
  const std::size_t ni = pd.inputs.size(), no = pd.outputs.size();
  std::size_t r = 0;
  if (pd.lanes) {
    double* base = reinterpret_cast<double*>(static_cast<char*>(scratch.data()) + pd.off_lanes);
    const std::size_t L = detail::kLanes;
    detail::Lanes l;
    l.values = base;
    l.mu = l.values + L * pd.num_slots;
    l.act = l.mu + L * pd.mus.size();
    l.fired = l.act + L * pd.out_terms.size();
    l.result = l.fired + L * pd.out.size();
    for (; r + L <= rows; r += L) {
      detail::RunLanes(pd, l, inputs + r * ni, static_cast<int>(L), outputs + r * no, state);
    }
  }
  // The rest as Evaluate() runs them (the same bits as the lanes and as Run()).
  for (; r < rows; ++r) {
    detail::RunRow(pd, scratch.data(), inputs + r * ni, outputs + r * no, state);
  }
}

Explanation Explain(const Program& program, const double* inputs, State* state) {
  const detail::ProgramData& pd = program.data();
  Scratch scratch(program);
  std::vector<double> outputs(pd.outputs.size());
  std::vector<double> degrees(pd.rules.size(), 0.0);
  detail::RuleRecorder recorder{&degrees};
  const detail::View v = detail::MakeView(pd, scratch.data());
  detail::Run(pd, v, inputs, outputs.data(), state, recorder);

  Explanation e;
  const Model& model = pd.model;
  int global_output = 0;
  for (std::size_t s = 0; s < model.systems.size(); ++s) {
    const System& system = model.systems[s];
    const detail::CSystem& cs = pd.systems[s];
    for (std::size_t i = 0; i < system.inputs.size(); ++i) {
      const Variable& var = system.inputs[i];
      Explanation::InputDegrees in;
      in.system = system.name;
      in.variable = var.name;
      in.value = v.values[pd.system_inputs[cs.input_begin + i].local_slot];
      for (const Term& t : var.terms) {
        double mu;
        if (t.type == TermType::kConstant || t.type == TermType::kLinear ||
            t.type == TermType::kFunction) {
          mu = detail::kNaN;  // consequent-only types have no membership of their own
        } else {
          mu = Membership(t, in.value);
        }
        in.degrees.emplace_back(t.name, mu);
      }
      e.inputs.push_back(std::move(in));
    }
    int rule = cs.rule_begin;
    for (const RuleBlock& block : system.blocks) {
      if (!block.enabled) continue;
      for (const Rule& r : block.rules) {
        if (rule >= cs.rule_end) break;
        Explanation::FiredRule fr;
        fr.system = system.name;
        fr.block = block.name;
        fr.text = r.text;
        fr.degree = degrees[rule++];
        e.rules.push_back(std::move(fr));
      }
    }
    for (std::size_t o = 0; o < system.outputs.size(); ++o, ++global_output) {
      const Variable& var = system.outputs[o];
      const detail::COutput& co = pd.out[global_output];
      Explanation::OutputSet os;
      os.system = system.name;
      os.variable = var.name;
      os.value = outputs[global_output];
      os.no_rule_fired = !v.fired[global_output];
      for (std::size_t t = 0; t < var.terms.size(); ++t) {
        os.activations.emplace_back(var.terms[t].name, v.act[co.term_begin + t]);
      }
      if (!co.weighted && v.fired[global_output]) {
        const int n = co.resolution > 0 ? co.resolution : 200;
        const double dx = (co.max - co.min) / n;
        for (int i = 0; i < n; ++i) {
          const double x = co.min + (i + 0.5) * dx;
          os.samples.emplace_back(
              x, detail::AggregatedMembership(pd, global_output, scratch.data(), x));
        }
      }
      e.outputs.push_back(std::move(os));
    }
  }
  return e;
}

}  // namespace terrafis::fis
