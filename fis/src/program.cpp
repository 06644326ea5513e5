// Compile(): flattens a model into a ProgramData (see eval_program.h); Program, Scratch and State.
//
// What the compiler decides once so that evaluation does not have to:
//  - chaining by name: which value slot every system input reads;
//  - which (input, term) membership degrees the rules need;
//  - rule antecedents as a postfix program;
//  - per output: how it aggregates (merged clip levels for max + min/prod, per-rule firings
//    otherwise), the membership table of its terms at the sample points of `resolution N`
//    (they do not depend on the inputs), or, for `exact`, the linear pieces of its terms between
//    their knots;
//  - which value slots an output depends on (the NaN rule).
#include "terrafis/fis/program.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <new>
#include <set>
#include <string>

#include "eval_internal.h"
#include "eval_program.h"
#include "formula.h"

namespace terrafis::fis {
namespace detail {
namespace {

constexpr int kMaxExpressionDepth = 2000;

std::size_t AlignUp(std::size_t n) { return (n + 63) & ~std::size_t{63}; }

// What depends on term parameters is computed by the functions below, shared by the compiler and
// UpdateTermParameters() so that an updated program is exactly a freshly compiled one.

// Whether a term's membership can change from one evaluation to the next.
bool IsDynamicTerm(const ProgramData& pd, const CTerm& t) {
  if (t.type == TermType::kLinear) return true;
  if (t.type == TermType::kFunction) return t.formula < 0 || !pd.formulas[t.formula].slots.empty();
  return false;
}

double StaticTermValue(const ProgramData& pd, const CTerm& t, double x) {
  const double* p = pd.params.data() + t.param_offset;
  if (t.type == TermType::kConstant) return p[0];
  if (t.type == TermType::kFunction) {
    std::vector<double> stack(pd.formulas[t.formula].max_stack + 1);
    const Formula& f = pd.formulas[t.formula];
    return EvaluateFormula(f.ops.data(), f.ops.size(), nullptr, x, stack.data());
  }
  return ShapeMembership(t.type, p, t.param_count, t.height, x);
}

// The sampled memberships of one output term (local index `local_term`) of a `resolution N`
// output, in place in ProgramData::tables; dynamic terms are evaluated per row instead (zeros).
void FillTable(ProgramData& pd, const COutput& co, int local_term) {
  const int n = co.resolution;
  const CTerm& term = pd.terms[pd.out_terms[co.term_begin + local_term]];
  double* table = pd.tables.data() + co.table_offset + static_cast<std::size_t>(local_term) * n;
  const bool dynamic = IsDynamicTerm(pd, term);
  for (int i = 0; i < n; ++i) {
    table[i] = dynamic ? 0.0 : StaticTermValue(pd, term, pd.samples[co.sample_offset + i]);
  }
}

int CountFirings(const ProgramData& pd, const COutput& co, int local_term) {
  int n = 0;
  const int global = co.term_begin + local_term;
  for (const CConsequent& c : pd.consequents) {
    if (c.out_term == global) ++n;
  }
  return n;
}

// The static intervals of an exact output (between the knots of its terms) and the linear piece of
// every term on each, appended to `intervals` and `pieces`; sets co's interval range and polyline
// capacity (the points the non-centroid exact defuzzifiers write; the centroid needs none).
void BuildIntervals(const ProgramData& pd, COutput& co, std::vector<CInterval>* intervals,
                    std::vector<CPiece>* pieces) {
  std::vector<double> knots{co.min, co.max};
  for (int t = co.term_begin; t < co.term_end; ++t) {
    const CTerm& term = pd.terms[pd.out_terms[t]];
    PiecewiseLinearKnots(term.type, pd.params.data() + term.param_offset, term.param_count,
                         [&](double k) {
                           if (std::isfinite(k) && k > co.min && k < co.max) knots.push_back(k);
                         });
  }
  std::sort(knots.begin(), knots.end());
  knots.erase(std::unique(knots.begin(), knots.end()), knots.end());
  co.interval_begin = static_cast<int>(intervals->size());
  int capacity = 0;
  for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
    CInterval in;
    in.x0 = knots[k];
    in.x1 = knots[k + 1];
    in.piece_begin = static_cast<int>(pieces->size());
    if (co.term_end - co.term_begin <= 64) in.term_mask = 0;
    const double xa = in.x0 + (in.x1 - in.x0) / 3.0;
    const double xb = in.x0 + 2.0 * (in.x1 - in.x0) / 3.0;
    int per_term_firings = 0;
    for (int t = co.term_begin; t < co.term_end; ++t) {
      const CTerm& term = pd.terms[pd.out_terms[t]];
      const double ya = StaticTermValue(pd, term, xa);
      const double yb = StaticTermValue(pd, term, xb);
      if (ya == 0.0 && yb == 0.0) continue;
      CPiece piece;
      piece.local_term = t - co.term_begin;
      piece.beta = (yb - ya) / (xb - xa);
      piece.alpha = ya - piece.beta * (xa - in.x0);  // value at x0
      if (piece.beta != 0.0) in.flat = false;
      if (co.term_end - co.term_begin <= 64) {
        in.term_mask |= std::uint64_t{1} << piece.local_term;
      }
      pieces->push_back(piece);
      if (!co.merged) per_term_firings += CountFirings(pd, co, piece.local_term);
    }
    in.piece_end = static_cast<int>(pieces->size());
    const int p = in.piece_end - in.piece_begin;
    // Two points per segment; segments end at candidates (and, bounded, at crossings of 1).
    capacity += 2 * (co.merged ? 2 + p + 3 * p * (p - 1) / 2 : 2 * (2 + per_term_firings));
    intervals->push_back(in);
  }
  co.interval_end = static_cast<int>(intervals->size());
  // Room for any parameters of these terms (at most one interval more than knots, every term on
  // each), so that new term parameters never outgrow a compiled scratch layout; an output whose
  // worst case is unreasonably large gets room for its current parameters only.
  const long terms = co.term_end - co.term_begin;
  long knot_count = 0;
  for (int t = co.term_begin; t < co.term_end; ++t) {
    const CTerm& term = pd.terms[pd.out_terms[t]];
    PiecewiseLinearKnots(term.type, pd.params.data() + term.param_offset, term.param_count,
                         [&](double) { ++knot_count; });
  }
  const long firings = co.firing_capacity;
  const long worst = (knot_count + 1) * 2 *
                     (co.merged ? 2 + terms + 3 * terms * (terms - 1) / 2 : 2 * (2 + firings));
  constexpr long kMaxWorstCasePoints = 1 << 16;
  if (worst <= kMaxWorstCasePoints) capacity = std::max(capacity, static_cast<int>(worst));
  co.polyline_capacity = co.defuzzifier == DefuzzifierType::kCentroid ? 0 : capacity;
}

// Terms whose membership TrapezoidTable holds exactly (see eval_program.h).
bool IsTrapezoidFamily(const CTerm& t) {
  switch (t.type) {
    case TermType::kTrapezoid:
      return t.param_count == 4;
    case TermType::kTriangle:
      return t.param_count == 3;
    case TermType::kLeftShoulder:
    case TermType::kRightShoulder:
      return t.param_count == 2;
    default:
      return false;
  }
}

// Whether rows can be evaluated in lanes (ProgramData::lanes); depends on the intervals, so it is
// decided again when they are rebuilt.
bool LanesApply(const ProgramData& pd) {
  for (const CSystem& sys : pd.systems) {
    if (!sys.trapezoid_mus || !sys.plain_rules) return false;
  }
  for (const COutput& co : pd.out) {
    if (!co.enabled || co.weighted || !co.merged || co.resolution != 0 || co.dynamic_terms ||
        co.defuzzifier != DefuzzifierType::kCentroid || co.aggregation != SNorm::kMaximum)
      return false;
    for (int k = co.interval_begin; k < co.interval_end; ++k) {
      if (pd.intervals[k].piece_end - pd.intervals[k].piece_begin > 2) return false;
    }
  }
  return !pd.systems.empty();
}

// The flat form of the exact centroid outputs one row evaluates side by side (RowCentroid), from
// the intervals: built by the compiler and refreshed with the intervals.
void BuildRowCentroids(ProgramData& pd) {
  pd.row_centroids.assign(pd.out.size(), RowCentroid{});
  for (std::size_t o = 0; o < pd.out.size(); ++o) {
    const COutput& co = pd.out[o];
    if (!co.enabled || co.weighted || !co.merged || co.resolution != 0 || co.dynamic_terms ||
        co.defuzzifier != DefuzzifierType::kCentroid || co.aggregation != SNorm::kMaximum)
      continue;
    RowCentroid rc;
    rc.ok = true;
    for (int k = co.interval_begin; k < co.interval_end && rc.ok; ++k) {
      const CInterval& in = pd.intervals[k];
      const CPiece* p = pd.pieces.data() + in.piece_begin;
      switch (in.piece_end - in.piece_begin) {
        case 0:
          break;  // adds nothing
        case 1:
          rc.order.push_back(static_cast<std::int32_t>(rc.single_x0.size()));
          rc.single_x0.push_back(in.x0);
          rc.single_x1.push_back(in.x1);
          rc.single_alpha.push_back(p[0].alpha);
          rc.single_beta.push_back(p[0].beta);
          rc.single_term.push_back(p[0].local_term);
          break;
        case 2:
          rc.order.push_back(~static_cast<std::int32_t>(rc.pair_x0.size()));
          rc.pair_x0.push_back(in.x0);
          rc.pair_x1.push_back(in.x1);
          rc.pair_alpha_a.push_back(p[0].alpha);
          rc.pair_beta_a.push_back(p[0].beta);
          rc.pair_term_a.push_back(p[0].local_term);
          rc.pair_alpha_b.push_back(p[1].alpha);
          rc.pair_beta_b.push_back(p[1].beta);
          rc.pair_term_b.push_back(p[1].local_term);
          break;
        default:
          rc.ok = false;
      }
    }
    // Padded to whole vectors (the padding's sums are computed and never read).
    const auto pad = [](auto& vec) {
      vec.resize((vec.size() + kRowCentroidPad - 1) / kRowCentroidPad * kRowCentroidPad);
    };
    for (auto* vec :
         {&rc.single_x0, &rc.single_x1, &rc.single_alpha, &rc.single_beta, &rc.pair_x0, &rc.pair_x1,
          &rc.pair_alpha_a, &rc.pair_beta_a, &rc.pair_alpha_b, &rc.pair_beta_b}) {
      pad(*vec);
    }
    for (auto* vec : {&rc.single_term, &rc.pair_term_a, &rc.pair_term_b}) pad(*vec);
    const int ns = static_cast<int>(rc.single_x0.size()), np = static_cast<int>(rc.pair_x0.size());
    if (ns > kRowCentroidMax || np > kRowCentroidMax) rc.ok = false;
    // With one or two intervals, walking them in order costs less than the side-by-side setup.
    if (rc.order.size() < 3) rc.ok = false;
    // Where each interval's sums are (the singles', then the pairs'), in the order they are added.
    for (const std::int32_t e : rc.order) rc.sum_index.push_back(e >= 0 ? e : ns + ~e);
    if (rc.ok) pd.row_centroids[o] = std::move(rc);
  }
}

// The exact centroids of merged product-implication outputs that RowCentroid does not take
// (ScaleCentroid), from the intervals: built by the compiler and refreshed with the intervals.
void BuildScaleCentroids(ProgramData& pd) {
  pd.scale_centroids.assign(pd.out.size(), ScaleCentroid{});
  for (std::size_t o = 0; o < pd.out.size(); ++o) {
    const COutput& co = pd.out[o];
    if (!co.enabled || co.weighted || !co.merged || co.resolution != 0 || co.dynamic_terms ||
        co.defuzzifier != DefuzzifierType::kCentroid || co.aggregation != SNorm::kMaximum ||
        co.merged_implication != TNorm::kAlgebraicProduct || pd.row_centroids[o].ok)
      continue;
    ScaleCentroid sc;
    sc.ok = true;
    for (int k = co.interval_begin; k < co.interval_end && sc.ok; ++k) {
      const CInterval& in = pd.intervals[k];
      const CPiece* p = pd.pieces.data() + in.piece_begin;
      ScaleInterval si;
      si.x0 = in.x0;
      si.x1 = in.x1;
      switch (in.piece_end - in.piece_begin) {
        case 0:
          continue;  // adds nothing
        case 1:      // SingleSegments(): y0 and y0 + slope (x1 - x0)
          si.term_a = p[0].local_term;
          si.a0 = p[0].alpha;
          si.a1 = p[0].alpha + p[0].beta * (in.x1 - in.x0);
          break;
        case 2:  // PairSegments(): PieceValue() at x0 and x1
          si.term_a = p[0].local_term;
          si.term_b = p[1].local_term;
          si.a0 = p[0].alpha + p[0].beta * (in.x0 - in.x0);
          si.a1 = p[0].alpha + p[0].beta * (in.x1 - in.x0);
          si.b0 = p[1].alpha + p[1].beta * (in.x0 - in.x0);
          si.b1 = p[1].alpha + p[1].beta * (in.x1 - in.x0);
          break;
        default:
          sc.ok = false;
      }
      sc.intervals.push_back(si);
    }
    if (sc.ok) pd.scale_centroids[o] = std::move(sc);
  }
}

// ----- LevelCentroid (eval_program.h): the closed-form exact centroid -----

// A linear piece of a function on [x0, x1] (x from the output's minimum), f0 at x0, f1 at x1.
struct LinearPiece {
  double x0, x1, f0, f1;
};

// Whether pieces (in x order) form one concave function on their union: contiguous, continuous
// from one piece to the next and with non-increasing slopes, up to rounding of the sampled pieces
// (jumps are allowed only at the two ends, the vertical sides of a rectangle or of a term cut by
// the range).
bool IsConcave(const std::vector<LinearPiece>& f) {
  double top = 0.0;
  for (const LinearPiece& p : f) top = std::max({top, std::abs(p.f0), std::abs(p.f1)});
  const double tol = 1e-9 * std::max(top, 1.0);
  for (std::size_t k = 0; k + 1 < f.size(); ++k) {
    const LinearPiece &a = f[k], &b = f[k + 1];
    if (a.x1 != b.x0 || std::abs(a.f1 - b.f0) > tol) return false;
    // Compared as rises over the same run, so that steep sides need no relative slope tolerance.
    const double wa = a.x1 - a.x0, wb = b.x1 - b.x0;
    if ((b.f1 - b.f0) * wa > (a.f1 - a.f0) * wb + tol * (wa + wb)) return false;
  }
  return true;
}

// The least and the greatest x where f >= y, for 0 < y <= max f (f concave).
double LevelLeft(const std::vector<LinearPiece>& f, double y) {
  for (const LinearPiece& p : f) {
    if (p.f0 >= y) return p.x0;
    if (p.f1 >= y) return p.x0 + (y - p.f0) * (p.x1 - p.x0) / (p.f1 - p.f0);
  }
  return kNaN;
}
double LevelRight(const std::vector<LinearPiece>& f, double y) {
  for (auto it = f.rbegin(); it != f.rend(); ++it) {
    const LinearPiece& p = *it;
    if (p.f1 >= y) return p.x1;
    if (p.f0 >= y) return p.x1 - (y - p.f1) * (p.x1 - p.x0) / (p.f0 - p.f1);
  }
  return kNaN;
}

// Appends the level segments of concave f (LevelCentroid), times `sign`, read at the clip level
// min(h[term_a], h[term_b]). False when f is not concave or a coefficient is not finite.
bool AppendLevelSegments(const std::vector<LinearPiece>& f, double sign, int term_a, int term_b,
                         LevelCentroid& lc) {
  if (f.empty()) return true;
  if (!IsConcave(f)) return false;
  // Between consecutive levels of f's piece ends, L and R are linear in y.
  std::vector<double> levels{0.0};
  for (const LinearPiece& p : f) {
    levels.push_back(std::max(p.f0, 0.0));
    levels.push_back(std::max(p.f1, 0.0));
  }
  std::sort(levels.begin(), levels.end());
  // Levels a rounding apart (two piece ends of the same knot) are one: a segment between them
  // would have no inner levels to read L and R at.
  const double merge = 1e-12 * std::max(levels.back(), 1.0);
  std::size_t kept = 1;
  for (std::size_t k = 1; k < levels.size(); ++k) {
    if (levels[k] > levels[kept - 1] + merge) levels[kept++] = levels[k];
  }
  // The top level stays exact: a clip level at or above it takes the whole function.
  if (levels.back() > levels[kept - 1]) levels[kept - 1] = levels.back();
  levels.resize(kept);
  for (std::size_t k = 0; k + 1 < levels.size(); ++k) {
    const double ya = levels[k], yb = levels[k + 1], span = yb - ya;
    // L and R at two inner levels (not at the ends, where a vertical side makes them jump), then
    // extended to the segment's start.
    const double y1 = ya + span / 3.0, y2 = ya + 2.0 * span / 3.0;
    const double l1 = LevelLeft(f, y1), l2 = LevelLeft(f, y2);
    const double r1 = LevelRight(f, y1), r2 = LevelRight(f, y2);
    const double ls = (l2 - l1) / (y2 - y1), rs = (r2 - r1) / (y2 - y1);
    const double l0 = l1 - ls * (y1 - ya), r0 = r1 - rs * (y1 - ya);
    // Width W0 + W1 t and sum S0 + S1 t of the ends at level ya + t: area t (W0 + t W1 / 2),
    // moment integral_0^t (W0 + W1 s)(S0 + S1 s) / 2 ds.
    const double W0 = r0 - l0, W1 = rs - ls, S0 = r0 + l0, S1 = rs + ls;
    const double c[5] = {sign * W0, sign * 0.5 * W1, sign * 0.5 * W0 * S0,
                         sign * 0.25 * (W0 * S1 + W1 * S0), sign * W1 * S1 / 6.0};
    for (const double v : c) {
      if (!std::isfinite(v)) return false;
    }
    lc.term_a.push_back(term_a);
    lc.term_b.push_back(term_b);
    lc.y0.push_back(ya);
    lc.span.push_back(span);
    lc.w0.push_back(c[0]);
    lc.w1.push_back(c[1]);
    lc.m0.push_back(c[2]);
    lc.m1.push_back(c[3]);
    lc.m2.push_back(c[4]);
  }
  return true;
}

bool LevelCentroidApplies(const COutput& co) {
  return co.enabled && !co.weighted && co.merged && co.merged_implication == TNorm::kMinimum &&
         co.resolution == 0 && !co.dynamic_terms && co.defuzzifier == DefuzzifierType::kCentroid &&
         co.aggregation == SNorm::kMaximum && co.term_end - co.term_begin <= 64;
}

LevelCentroid BuildLevelCentroid(const ProgramData& pd, const COutput& co) {
  LevelCentroid lc;
  const int terms = co.term_end - co.term_begin;
  const double origin = co.min;
  std::vector<std::vector<LinearPiece>> term_pieces(terms);
  std::map<std::pair<int, int>, std::vector<LinearPiece>> pair_pieces;
  for (int k = co.interval_begin; k < co.interval_end; ++k) {
    const CInterval& in = pd.intervals[k];
    const int count = in.piece_end - in.piece_begin;
    if (count > 2) return lc;  // three terms overlap: inclusion-exclusion would need triples
    const double x0 = in.x0 - origin, x1 = in.x1 - origin;
    LinearPiece lp[2];
    for (int i = 0; i < count; ++i) {
      const CPiece& p = pd.pieces[in.piece_begin + i];
      lp[i] = {x0, x1, p.alpha, p.alpha + p.beta * (in.x1 - in.x0)};
      std::vector<LinearPiece>& f = term_pieces[p.local_term];
      if (!f.empty() && f.back().x1 != x0) return lc;  // zero between two parts: not concave
      f.push_back(lp[i]);
    }
    if (count == 2) {
      int a = pd.pieces[in.piece_begin].local_term, b = pd.pieces[in.piece_begin + 1].local_term;
      const LinearPiece pa = a < b ? lp[0] : lp[1], pb = a < b ? lp[1] : lp[0];
      std::vector<LinearPiece>& g = pair_pieces[{std::min(a, b), std::max(a, b)}];
      if (!g.empty() && g.back().x1 != x0) return lc;
      // min of two lines: at most one crossing inside.
      const double d0 = pa.f0 - pb.f0, d1 = pa.f1 - pb.f1;
      if (d0 * d1 < 0.0) {
        const double s = d0 / (d0 - d1);
        const double xc = x0 + s * (x1 - x0);
        const double yc = pa.f0 + s * (pa.f1 - pa.f0);
        if (xc > x0 && xc < x1) {
          g.push_back({x0, xc, std::min(pa.f0, pb.f0), yc});
          g.push_back({xc, x1, yc, std::min(pa.f1, pb.f1)});
          continue;
        }
      }
      g.push_back({x0, x1, std::min(pa.f0, pb.f0), std::min(pa.f1, pb.f1)});
    }
  }
  for (int t = 0; t < terms; ++t) {
    if (!AppendLevelSegments(term_pieces[t], 1.0, t, t, lc)) return LevelCentroid{};
  }
  for (const auto& [pair, g] : pair_pieces) {
    if (!AppendLevelSegments(g, -1.0, pair.first, pair.second, lc)) return LevelCentroid{};
  }
  lc.count = static_cast<int>(lc.y0.size());
  if (lc.count == 0) return LevelCentroid{};
  lc.ok = true;
  return lc;
}

// MaximaPlateau (eval_program.h): the same conditions as LevelCentroid but a maxima criterion,
// and each term one concave function over contiguous intervals.
bool MaximaPlateauApplies(const COutput& co) {
  return co.enabled && !co.weighted && co.merged && co.merged_implication == TNorm::kMinimum &&
         co.resolution == 0 && !co.dynamic_terms && co.aggregation == SNorm::kMaximum &&
         (co.defuzzifier == DefuzzifierType::kMeanOfMaximum ||
          co.defuzzifier == DefuzzifierType::kSmallestOfMaximum ||
          co.defuzzifier == DefuzzifierType::kLargestOfMaximum) &&
         co.term_end - co.term_begin <= 64;
}

MaximaPlateau BuildMaximaPlateau(const ProgramData& pd, const COutput& co) {
  const int terms = co.term_end - co.term_begin;
  std::vector<std::vector<std::pair<int, int>>> at(terms);  // (interval, piece) per term
  std::vector<std::vector<LinearPiece>> f(terms);
  MaximaPlateau mp;
  mp.peak.assign(terms, 0.0);
  for (int k = co.interval_begin; k < co.interval_end; ++k) {
    const CInterval& in = pd.intervals[k];
    for (int p = in.piece_begin; p < in.piece_end; ++p) {
      const CPiece& piece = pd.pieces[p];
      const int t = piece.local_term;
      if (t < 0 || t >= terms) return MaximaPlateau{};
      if (!f[t].empty() && f[t].back().x1 != in.x0 - co.min) return MaximaPlateau{};
      // The knot values as the walk computes them.
      const double y0 = piece.alpha, y1 = piece.alpha + piece.beta * (in.x1 - in.x0);
      f[t].push_back({in.x0 - co.min, in.x1 - co.min, y0, y1});
      at[t].push_back({k, p});
      mp.peak[t] = std::max({mp.peak[t], y0, y1});
    }
  }
  for (int t = 0; t < terms; ++t) {
    if (!IsConcave(f[t])) return MaximaPlateau{};
    mp.begin.push_back(static_cast<std::int32_t>(mp.interval.size()));
    for (const auto& [k, p] : at[t]) {
      mp.interval.push_back(k);
      mp.piece.push_back(p);
    }
    mp.end.push_back(static_cast<std::int32_t>(mp.interval.size()));
  }
  mp.ok = true;
  for (int t = 0; t < terms; ++t) mp.alone.push_back(MaximaAloneValue(pd, co, mp, t));
  return mp;
}

// Built by the compiler and refreshed with the intervals (after LanesApply()).
void BuildLevelCentroids(ProgramData& pd) {
  pd.level_centroids.assign(pd.out.size(), LevelCentroid{});
  pd.maxima_plateaus.assign(pd.out.size(), MaximaPlateau{});
  pd.plain_row = pd.lanes;
  pd.plain_maxima_row = !pd.out.empty();
  for (const CSystem& sys : pd.systems) pd.plain_maxima_row &= sys.trapezoid_mus && sys.plain_rules;
  for (std::size_t o = 0; o < pd.out.size(); ++o) {
    if (LevelCentroidApplies(pd.out[o])) pd.level_centroids[o] = BuildLevelCentroid(pd, pd.out[o]);
    if (MaximaPlateauApplies(pd.out[o])) pd.maxima_plateaus[o] = BuildMaximaPlateau(pd, pd.out[o]);
    pd.plain_row &= pd.level_centroids[o].ok;
    pd.plain_maxima_row &= pd.maxima_plateaus[o].ok;
  }
}

// The flat trapezoid table of the membership degrees (eval_program.h), from pd.params: built by
// the compiler and refreshed by UpdateTermParameters().
void FillTrapezoidTable(ProgramData& pd) {
  TrapezoidTable& t = pd.trapezoids;
  const std::size_t n = pd.mus.size();
  const std::size_t padded = n + kTrapezoidPad;  // whole vectors (TrapezoidTable)
  t.a.assign(padded, 0.0);
  t.b.assign(padded, 0.0);
  t.c.assign(padded, 0.0);
  t.d.assign(padded, 0.0);
  t.height.assign(padded, 0.0);
  t.triangle.assign(padded, 0.0);
  t.slot.assign(padded, 0);
  for (std::size_t m = 0; m < n; ++m) {
    const CTerm& term = pd.terms[pd.mus[m].term];
    t.slot[m] = pd.mus[m].slot;
    if (!IsTrapezoidFamily(term)) continue;
    const double* p = pd.params.data() + term.param_offset;
    double v[4];
    switch (term.type) {
      case TermType::kTriangle:
        v[0] = p[0], v[1] = p[1], v[2] = p[1], v[3] = p[2];
        t.triangle[m] = 1.0;
        break;
      case TermType::kLeftShoulder:
        v[0] = -kInf, v[1] = -kInf, v[2] = p[0], v[3] = p[1];
        break;
      case TermType::kRightShoulder:
        v[0] = p[0], v[1] = p[1], v[2] = kInf, v[3] = kInf;
        break;
      default:
        v[0] = p[0], v[1] = p[1], v[2] = p[2], v[3] = p[3];
    }
    t.a[m] = v[0];
    t.b[m] = v[1];
    t.c[m] = v[2];
    t.d[m] = v[3];
    t.height[m] = term.height;
  }
}

// The ramps of the membership degrees (CRamp, eval_program.h) and which systems read only such
// ramps, from pd.params: built with the trapezoid table.
void FillRamps(ProgramData& pd) {
  pd.ramps.assign(pd.mus.size(), CRamp{});
  for (CSystem& sys : pd.systems) {
    sys.ramp_mus = sys.mu_end > sys.mu_begin;
    for (int m = sys.mu_begin; m < sys.mu_end; ++m) {
      const CTerm& term = pd.terms[pd.mus[m].term];
      if (term.type != TermType::kRamp || term.param_count != 2) {
        sys.ramp_mus = false;
        continue;
      }
      const double start = pd.params[term.param_offset], end = pd.params[term.param_offset + 1];
      if (!IsFinite(start) || !IsFinite(end) || IsEq(start, end)) sys.ramp_mus = false;
      const bool rising = start < end;
      CRamp& r = pd.ramps[m];
      r.start = start;
      r.end = end;
      r.height = term.height;
      r.zero = term.height * 0.0;
      r.sign = rising ? 1.0 : -1.0;
      r.span = rising ? end - start : start - end;
      r.slot = pd.mus[m].slot;
    }
  }
}

// The trapezoid and ramp tables, from pd.params.
void FillDegreeTables(ProgramData& pd) {
  FillTrapezoidTable(pd);
  FillRamps(pd);
}

// RuleGrid (eval_program.h): the rules as a table over the degrees of two inputs, or not ok.
RuleGrid BuildRuleGrid(const ProgramData& pd, const CSystem& sys) {
  RuleGrid g;
  if (!sys.plain_rules || sys.output_end - sys.output_begin != 1 || sys.rule_end <= sys.rule_begin)
    return g;
  const CPlainRule& r0 = pd.plain_rules[sys.rule_begin];
  if (r0.mu_a == r0.mu_b) return g;
  const std::int32_t slot_a = pd.mus[r0.mu_a].slot, slot_b = pd.mus[r0.mu_b].slot;
  if (slot_a == slot_b) return g;
  std::vector<std::int32_t> as, bs;
  for (int r = sys.rule_begin; r < sys.rule_end; ++r) {
    const CPlainRule& rule = pd.plain_rules[r];
    std::int32_t a = rule.mu_a, b = rule.mu_b;
    if (pd.mus[a].slot == slot_b) std::swap(a, b);
    if (rule.weight != 1.0 || pd.mus[a].slot != slot_a || pd.mus[b].slot != slot_b) return g;
    as.push_back(a);
    bs.push_back(b);
  }
  std::sort(as.begin(), as.end());
  as.erase(std::unique(as.begin(), as.end()), as.end());
  std::sort(bs.begin(), bs.end());
  bs.erase(std::unique(bs.begin(), bs.end()), bs.end());
  const std::size_t na = as.size(), nb = bs.size();
  if (na > 64 || nb > 64 || na * nb != static_cast<std::size_t>(sys.rule_end - sys.rule_begin))
    return g;
  // Below 16 rules the rule-by-rule levels cost less than finding the pairs above zero
  // (motion_scoring's 3 x 3 table: 1049 instructions per row rule by rule, 1096 as a grid).
  if (na * nb < 16) return g;
  g.act.assign(na * nb, -1);
  for (int r = sys.rule_begin; r < sys.rule_end; ++r) {
    const CPlainRule& rule = pd.plain_rules[r];
    std::int32_t a = rule.mu_a, b = rule.mu_b;
    if (pd.mus[a].slot == slot_b) std::swap(a, b);
    const std::size_t i = std::lower_bound(as.begin(), as.end(), a) - as.begin();
    const std::size_t j = std::lower_bound(bs.begin(), bs.end(), b) - bs.begin();
    std::int32_t& cell = g.act[i * nb + j];
    if (cell >= 0) return RuleGrid{};  // a pair twice
    cell = rule.act;
  }
  g.a_mus = std::move(as);
  g.b_mus = std::move(bs);
  g.ok = true;
  return g;
}

// The rules of systems whose every rule is a plain min-of-two (or single degree) into a merged
// max output, in the flat form the evaluator's fast rule loop reads.
void BuildPlainRules(ProgramData& pd) {
  pd.plain_rules.assign(pd.rules.size(), CPlainRule{});
  for (CSystem& sys : pd.systems) {
    sys.plain_rules = true;
    for (int r = sys.rule_begin; r < sys.rule_end; ++r) {
      const CRule& rule = pd.rules[r];
      CPlainRule& plain = pd.plain_rules[r];
      if (rule.plain_act < 0 || (rule.fast != CRule::kSingle && rule.fast != CRule::kMinOfTwo)) {
        sys.plain_rules = false;
        continue;
      }
      plain.mu_a = rule.mu_a;
      plain.mu_b = rule.fast == CRule::kSingle ? rule.mu_a : rule.mu_b;
      plain.act = rule.plain_act;
      plain.output = rule.plain_output;
      plain.weight = rule.weight;
    }
  }
  // Grouped by output term (a counting sort, stable).
  const std::size_t terms = pd.out_terms.size();
  pd.plain_term_begin.assign(terms + 1, 0);
  for (const CSystem& sys : pd.systems) {
    if (!sys.plain_rules) continue;
    for (int r = sys.rule_begin; r < sys.rule_end; ++r)
      ++pd.plain_term_begin[pd.plain_rules[r].act + 1];
  }
  for (std::size_t t = 0; t < terms; ++t) pd.plain_term_begin[t + 1] += pd.plain_term_begin[t];
  pd.plain_by_term.assign(static_cast<std::size_t>(pd.plain_term_begin[terms]), CPlainRule{});
  std::vector<std::int32_t> next(pd.plain_term_begin.begin(), pd.plain_term_begin.end() - 1);
  for (const CSystem& sys : pd.systems) {
    if (!sys.plain_rules) continue;
    for (int r = sys.rule_begin; r < sys.rule_end; ++r) {
      pd.plain_by_term[next[pd.plain_rules[r].act]++] = pd.plain_rules[r];
    }
  }
  pd.rule_grids.assign(pd.systems.size(), RuleGrid{});
  for (std::size_t s = 0; s < pd.systems.size(); ++s) {
    pd.rule_grids[s] = BuildRuleGrid(pd, pd.systems[s]);
  }
}

// The rules of ProgramData::direct_row programs (CDirectRule) and whether the program is one.
// After BuildLevelCentroids() (plain_row, plain_maxima_row) and FillDegreeTables() (ramp_mus).
void BuildDirectRules(ProgramData& pd) {
  pd.direct_rules.assign(pd.rules.size(), CDirectRule{});
  bool direct = !pd.systems.empty() && !pd.plain_row && !pd.plain_maxima_row;
  for (const CSystem& sys : pd.systems) direct &= sys.trapezoid_mus || sys.ramp_mus;
  for (const COutput& co : pd.out) {
    direct &= co.enabled && ((co.weighted && co.direct_sums) ||
                             (co.merged && co.resolution == 0 && !co.dynamic_terms &&
                              co.defuzzifier == DefuzzifierType::kCentroid));
  }
  for (std::size_t r = 0; r < pd.rules.size() && direct; ++r) {
    const CRule& rule = pd.rules[r];
    if ((rule.fast != CRule::kSingle && rule.fast != CRule::kMinOfTwo) ||
        (rule.plain_act < 0 && !rule.direct_sum)) {
      direct = false;
      break;
    }
    CDirectRule& d = pd.direct_rules[r];
    d.mu_a = rule.mu_a;
    d.mu_b = rule.fast == CRule::kSingle ? rule.mu_a : rule.mu_b;
    d.weight = rule.weight;
    if (rule.plain_act >= 0) {
      d.act = rule.plain_act;
      d.output = rule.plain_output;
    } else {
      const CConsequent& cons = pd.consequents[rule.consequent_begin];
      d.act = cons.out_term;
      d.output = cons.output;
      d.constant_param = cons.constant_param;
      d.aggregation = pd.out[cons.output].aggregation;
    }
  }
  pd.direct_row = direct;
  if (!direct) pd.direct_rules.clear();
}

// The plain reference program of CompileOptions::fast_paths = false: every fast path's data and
// switches removed, so that rows evaluate by the general paths they stand for.
void StripFastPaths(ProgramData& pd) {
  pd.lanes = false;
  pd.plain_row = false;
  pd.plain_maxima_row = false;
  pd.direct_row = false;
  pd.direct_rules.clear();
  for (CSystem& sys : pd.systems) sys.ramp_mus = false;
  pd.ramps.clear();
  for (COutput& co : pd.out) co.direct_sums = false;
  for (CRule& rule : pd.rules) rule.direct_sum = false;
  pd.scale_centroids.clear();
  pd.maxima_plateaus.clear();
  pd.rule_grids.clear();
}

class Compiler {
 public:
  Compiler(const Model& model, const CompileOptions& options) : model_(model), options_(options) {}

  CompileResult Run() {
    auto pd = std::make_shared<ProgramData>();
    pd_ = pd.get();
    pd_->model = model_;
    if (model_.systems.empty()) Error(SourcePos{}, "the model has no system");
    if (!has_errors_) AssignSlots();
    for (std::size_t s = 0; s < model_.systems.size() && !has_errors_; ++s) CompileSystem(s);
    CompileResult result;
    if (!has_errors_) {
      FillDegreeTables(*pd_);
      BuildPlainRules(*pd_);
      pd_->lanes = LanesApply(*pd_);
      BuildRowCentroids(*pd_);
      BuildScaleCentroids(*pd_);
      BuildLevelCentroids(*pd_);
      BuildDirectRules(*pd_);
      Layout();
      pd_->reference = !options_.fast_paths;
      if (pd_->reference) StripFastPaths(*pd_);
      ProgramData::Install(result.program, std::move(pd));
      result.ok = true;
    }
    result.diagnostics = std::move(diagnostics_);
    return result;
  }

 private:
  void Error(SourcePos pos, std::string message) {
    Diagnostic d;
    d.severity = Severity::kError;
    d.file = model_.source_name;
    d.pos = pos;
    d.message = std::move(message);
    diagnostics_.push_back(std::move(d));
    has_errors_ = true;
  }

  // External inputs (deduplicated by name, in order of first appearance) and outputs.
  void AssignSlots() {
    std::map<std::string, int> ext, outs;
    for (const System& system : model_.systems) {
      for (const Variable& v : system.inputs) {
        if (outs.count(v.name) || ext.count(v.name)) continue;
        ext[v.name] = static_cast<int>(pd_->inputs.size());
        pd_->inputs.push_back(VariableInfo{v.name, v.min, v.max});
      }
      for (const Variable& v : system.outputs) {
        if (outs.count(v.name)) {
          Error(v.pos, "output '" + v.name + "' of system '" + system.name +
                           "' is already an output of an earlier system");
          continue;
        }
        if (ext.count(v.name) || system.FindInput(v.name) >= 0) {
          Error(v.pos,
                "output '" + v.name + "' of system '" + system.name + "' has the name of an input");
          continue;
        }
        outs[v.name] = static_cast<int>(pd_->outputs.size());
        pd_->outputs.push_back(VariableInfo{v.name, v.min, v.max});
      }
    }
    ext_index_ = std::move(ext);
    out_index_ = std::move(outs);
    num_ext_ = static_cast<int>(pd_->inputs.size());
    next_slot_ = num_ext_ + static_cast<int>(pd_->outputs.size());
  }
  int OutputSlot(int global_output) const { return num_ext_ + global_output; }

  int AddTerm(const Term& term, int system, const SlotResolver& resolve) {
    CTerm ct;
    ct.type = term.type;
    ct.system = system;
    ct.height = term.height;
    ct.param_offset = static_cast<int>(pd_->params.size());
    ct.param_count = static_cast<int>(term.params.size());
    const int required = ParameterCount(term.type);
    const std::size_t n = term.params.size();
    if (term.type == TermType::kDiscrete) {
      if (n < 2 || n % 2 != 0) {
        Error(term.pos, "discrete term '" + term.name + "' needs pairs of x y values");
      } else {
        for (std::size_t i = 2; i < n; i += 2) {
          if (term.params[i] < term.params[i - 2]) {
            Error(term.pos, "discrete term '" + term.name + "' has x values out of order");
            break;
          }
        }
      }
    } else if (term.type == TermType::kFunction) {
      Formula formula;
      std::string error;
      std::size_t offset = 0;
      if (!CompileFormula(term.formula, resolve, &formula, &error, &offset)) {
        Error(term.pos, "in the formula of term '" + term.name + "': " + error);
      } else {
        ct.formula = static_cast<int>(pd_->formulas.size());
        pd_->max_formula_stack = std::max(pd_->max_formula_stack, formula.max_stack);
        pd_->formulas.push_back(std::move(formula));
      }
    } else if (required >= 0 && n != static_cast<std::size_t>(required)) {
      Error(term.pos, std::string(ToString(term.type)) + " term '" + term.name + "' takes " +
                          std::to_string(required) + " parameter" + (required == 1 ? "" : "s") +
                          ", not " + std::to_string(n));
    }
    pd_->params.insert(pd_->params.end(), term.params.begin(), term.params.end());
    pd_->terms.push_back(ct);
    return static_cast<int>(pd_->terms.size()) - 1;
  }

  bool IsDynamic(const CTerm& t) const { return IsDynamicTerm(*pd_, t); }

  struct SystemContext {
    int index = 0;
    const System* system = nullptr;
    int input_base = 0;             // index of the system's first CInput
    std::vector<int> input_terms;   // CTerm index of the first term of each input
    std::vector<int> output_terms;  // global output-term index of the first term of each output
    std::map<std::pair<int, int>, int> mu_index;  // (input, term) -> mu
    std::vector<std::set<int>> direct_deps;       // per output: slots
    std::vector<std::set<int>> output_refs;       // per output: outputs whose activation it reads
  };

  void CompileSystem(std::size_t s) {
    const System& system = model_.systems[s];
    SystemContext ctx;
    ctx.index = static_cast<int>(s);
    ctx.system = &system;
    CSystem cs;
    cs.input_begin = static_cast<int>(pd_->system_inputs.size());
    ctx.input_base = cs.input_begin;
    for (const Variable& v : system.inputs) {
      CInput in;
      auto o = out_index_.find(v.name);
      // Chaining: an input named like an earlier system's output reads its crisp value.
      if (o != out_index_.end() && FindOutputSystem(o->second) < static_cast<int>(s)) {
        in.source_slot = OutputSlot(o->second);
      } else {
        in.source_slot = ext_index_.at(v.name);
      }
      in.local_slot = next_slot_++;
      in.clamp = v.clamp;
      in.enabled = v.enabled;
      in.min = v.min;
      in.max = v.max;
      if (v.clamp && !(v.min <= v.max)) Error(v.pos, "input '" + v.name + "' has an empty range");
      pd_->system_inputs.push_back(in);
    }
    cs.input_end = static_cast<int>(pd_->system_inputs.size());

    // Formula names: the system's own inputs (as it sees them), then any output, then any input.
    const SlotResolver resolve = [this, &system, &cs](std::string_view name) -> int {
      for (std::size_t i = 0; i < system.inputs.size(); ++i) {
        if (system.inputs[i].name == name) return pd_->system_inputs[cs.input_begin + i].local_slot;
      }
      auto o = out_index_.find(std::string(name));
      if (o != out_index_.end()) return OutputSlot(o->second);
      auto e = ext_index_.find(std::string(name));
      if (e != ext_index_.end()) return e->second;
      return -1;
    };

    for (const Variable& v : system.inputs) {
      ctx.input_terms.push_back(static_cast<int>(pd_->terms.size()));
      for (const Term& t : v.terms) AddTerm(t, ctx.index, resolve);
    }
    for (const Variable& v : system.outputs) {
      ctx.output_terms.push_back(static_cast<int>(pd_->out_terms.size()));
      for (const Term& t : v.terms) pd_->out_terms.push_back(AddTerm(t, ctx.index, resolve));
    }
    ctx.direct_deps.resize(system.outputs.size());
    ctx.output_refs.resize(system.outputs.size());

    cs.mu_begin = static_cast<int>(pd_->mus.size());
    cs.block_begin = static_cast<int>(pd_->blocks.size());
    cs.rule_begin = static_cast<int>(pd_->rules.size());
    const int first_consequent = static_cast<int>(pd_->consequents.size());
    std::vector<int> firing_counts(system.outputs.size(), 0);
    std::vector<std::set<TNorm>> implications(system.outputs.size());
    for (const RuleBlock& block : system.blocks) {
      CBlock cb;
      cb.rule_begin = static_cast<int>(pd_->rules.size());
      if (block.enabled) {
        for (const Rule& rule : block.rules) {
          CompileRule(ctx, block, rule, &firing_counts, &implications);
        }
      }
      cb.rule_end = static_cast<int>(pd_->rules.size());
      pd_->block_system.push_back(ctx.index);
      pd_->blocks.push_back(cb);
    }
    cs.block_end = static_cast<int>(pd_->blocks.size());
    cs.rule_end = static_cast<int>(pd_->rules.size());
    cs.mu_end = static_cast<int>(pd_->mus.size());

    cs.output_begin = static_cast<int>(pd_->out.size());
    for (std::size_t o = 0; o < system.outputs.size(); ++o) {
      CompileOutput(ctx, o, firing_counts[o], implications[o]);
    }
    cs.output_end = static_cast<int>(pd_->out.size());
    // An output that failed to compile was not appended; the consequents below would index past
    // pd_->out, and the program is discarded anyway.
    if (has_errors_) return;
    for (int c = first_consequent; c < static_cast<int>(pd_->consequents.size()); ++c) {
      CConsequent& cc = pd_->consequents[c];
      const COutput& co = pd_->out[cc.output];
      cc.plain_max = cc.hedge_begin == cc.hedge_end && co.merged;
      if (co.direct_sums) cc.constant_param = pd_->terms[pd_->out_terms[cc.out_term]].param_offset;
    }
    for (int r = cs.rule_begin; r < cs.rule_end; ++r) {
      CRule& cr = pd_->rules[r];
      if (cr.consequent_end - cr.consequent_begin != 1) continue;
      const CConsequent& cc = pd_->consequents[cr.consequent_begin];
      if (cc.plain_max) {
        cr.plain_act = cc.out_term;
        cr.plain_output = cc.output;
      }
      cr.direct_sum = cc.hedge_begin == cc.hedge_end && pd_->out[cc.output].direct_sums;
    }
    cs.trapezoid_mus = true;
    for (int m = cs.mu_begin; m < cs.mu_end; ++m) {
      if (!IsTrapezoidFamily(pd_->terms[pd_->mus[m].term])) cs.trapezoid_mus = false;
    }
    pd_->systems.push_back(cs);
  }

  int FindOutputSystem(int global_output) const {
    int g = 0;
    for (std::size_t s = 0; s < model_.systems.size(); ++s) {
      g += static_cast<int>(model_.systems[s].outputs.size());
      if (global_output < g) return static_cast<int>(s);
    }
    return static_cast<int>(model_.systems.size());
  }

  void CompileRule(SystemContext& ctx, const RuleBlock& block, const Rule& rule,
                   std::vector<int>* firing_counts, std::vector<std::set<TNorm>>* implications) {
    const System& system = *ctx.system;
    CRule cr;
    cr.weight = rule.weight;
    cr.op_begin = static_cast<int>(pd_->ops.size());
    std::set<int> deps;
    std::set<int> refs;
    int depth = 0, max_depth = 0;
    if (!CompileExpression(ctx, block, rule, rule.antecedent, 0, &deps, &refs, &depth,
                           &max_depth)) {
      return;
    }
    cr.op_end = static_cast<int>(pd_->ops.size());
    pd_->max_stack = std::max(pd_->max_stack, max_depth);
    ClassifyRule(&cr);
    cr.consequent_begin = static_cast<int>(pd_->consequents.size());
    if (rule.consequents.empty()) Error(rule.pos, "rule has no consequent");
    for (const Consequent& c : rule.consequents) {
      if (c.output < 0 || c.output >= static_cast<int>(system.outputs.size())) {
        Error(c.pos, "consequent refers to an output that does not exist");
        continue;
      }
      const Variable& var = system.outputs[c.output];
      if (c.term < 0 || c.term >= static_cast<int>(var.terms.size())) {
        Error(c.pos, "consequent refers to a term that output '" + var.name + "' does not have");
        continue;
      }
      if (!var.enabled) continue;
      CConsequent cc;
      cc.output = out_index_.at(var.name);
      cc.local_term = c.term;
      cc.out_term = ctx.output_terms[c.output] + c.term;
      cc.implication = block.implication;
      cc.hedge_begin = static_cast<int>(pd_->hedges.size());
      for (Hedge h : c.hedges) pd_->hedges.push_back(static_cast<std::uint8_t>(h));
      cc.hedge_end = static_cast<int>(pd_->hedges.size());
      pd_->consequents.push_back(cc);
      (*firing_counts)[c.output]++;
      (*implications)[c.output].insert(block.implication);
      ctx.direct_deps[c.output].insert(deps.begin(), deps.end());
      ctx.output_refs[c.output].insert(refs.begin(), refs.end());
    }
    cr.consequent_end = static_cast<int>(pd_->consequents.size());
    pd_->rule_block.push_back(static_cast<int>(pd_->blocks.size()));
    pd_->rules.push_back(cr);
  }

  static void ClassifyRule(CRule* r, const std::vector<COp>& ops) {
    const int n = r->op_end - r->op_begin;
    const COp* op = ops.data() + r->op_begin;
    if (n == 1 && op[0].code == COp::kLoadMu) {
      r->fast = CRule::kSingle;
      r->mu_a = op[0].index;
    } else if (n == 3 && op[0].code == COp::kLoadMu && op[1].code == COp::kLoadMu &&
               op[2].code == COp::kAnd) {
      const TNorm t = static_cast<TNorm>(op[2].sub);
      if (t == TNorm::kMinimum || t == TNorm::kAlgebraicProduct) {
        r->fast = t == TNorm::kMinimum ? CRule::kMinOfTwo : CRule::kProdOfTwo;
        r->mu_a = op[0].index;
        r->mu_b = op[1].index;
      }
    } else if (n == 3 && op[0].code == COp::kLoadMu && op[1].code == COp::kLoadMu &&
               op[2].code == COp::kOr &&
               (static_cast<SNorm>(op[2].sub) == SNorm::kMaximum ||
                static_cast<SNorm>(op[2].sub) == SNorm::kAlgebraicSum)) {
      r->fast =
          static_cast<SNorm>(op[2].sub) == SNorm::kMaximum ? CRule::kMaxOfTwo : CRule::kSumOfTwo;
      r->mu_a = op[0].index;
      r->mu_b = op[1].index;
    }
  }
  void ClassifyRule(CRule* r) const { ClassifyRule(r, pd_->ops); }

  void Push(COp op, int delta, int* depth, int* max_depth) {
    pd_->ops.push_back(op);
    *depth += delta;
    *max_depth = std::max(*max_depth, *depth);
  }

  bool CompileExpression(SystemContext& ctx, const RuleBlock& block, const Rule& rule,
                         const Expression& e, int level, std::set<int>* deps, std::set<int>* refs,
                         int* depth, int* max_depth) {
    const System& system = *ctx.system;
    if (level > kMaxExpressionDepth) {
      Error(rule.pos, "rule antecedent is nested too deeply");
      return false;
    }
    const SourcePos pos = e.pos.line ? e.pos : rule.pos;
    switch (e.kind) {
      case Expression::Kind::kProposition: {
        const bool is_output = e.variable.output;
        const auto& vars = is_output ? system.outputs : system.inputs;
        if (e.variable.index < 0 || e.variable.index >= static_cast<int>(vars.size())) {
          Error(pos, "proposition refers to a variable that does not exist");
          return false;
        }
        const Variable& var = vars[e.variable.index];
        std::vector<Hedge> hedges = e.hedges;
        bool any = e.term < 0;
        if (!hedges.empty() && hedges.back() == Hedge::kAny) {
          any = true;
          hedges.pop_back();
        }
        for (Hedge h : hedges) {
          if (h == Hedge::kAny) {
            Error(pos, "'any' must be the last hedge of a proposition");
            return false;
          }
        }
        if (!any && e.term >= static_cast<int>(var.terms.size())) {
          Error(pos, "proposition refers to a term that variable '" + var.name + "' does not have");
          return false;
        }
        COp load;
        if (!var.enabled) {
          // fuzzylite: a proposition on a disabled variable is 0, hedges and all.
          load.code = COp::kLoadZero;
          Push(load, 1, depth, max_depth);
          return true;
        }
        if (any) {
          load.code = COp::kLoadOne;
        } else if (is_output) {
          load.code = COp::kLoadAct;
          load.index = ctx.output_terms[e.variable.index] + e.term;
          refs->insert(e.variable.index);
        } else {
          const auto key = std::make_pair(e.variable.index, e.term);
          auto it = ctx.mu_index.find(key);
          if (it == ctx.mu_index.end()) {
            CMu mu;
            mu.term = ctx.input_terms[e.variable.index] + e.term;
            mu.slot = pd_->system_inputs[ctx.input_base + e.variable.index].local_slot;
            it = ctx.mu_index.emplace(key, static_cast<int>(pd_->mus.size())).first;
            pd_->mus.push_back(mu);
          }
          load.code = COp::kLoadMu;
          load.index = it->second;
          deps->insert(pd_->system_inputs[ctx.input_base + e.variable.index].local_slot);
        }
        Push(load, 1, depth, max_depth);
        for (auto h = hedges.rbegin(); h != hedges.rend(); ++h) {
          COp op;
          op.code = COp::kHedge;
          op.sub = static_cast<std::uint8_t>(*h);
          Push(op, 0, depth, max_depth);
        }
        return true;
      }
      case Expression::Kind::kAnd:
      case Expression::Kind::kOr: {
        if (e.children.size() != 2) {
          Error(pos, "malformed rule antecedent");
          return false;
        }
        const bool is_and = e.kind == Expression::Kind::kAnd;
        if (is_and && block.conjunction == TNorm::kNone) {
          Error(pos, "rule uses 'and' but rule block '" + block.name + "' has no conjunction");
          return false;
        }
        if (!is_and && block.disjunction == SNorm::kNone) {
          Error(pos, "rule uses 'or' but rule block '" + block.name + "' has no disjunction");
          return false;
        }
        for (const Expression& child : e.children) {
          if (!CompileExpression(ctx, block, rule, child, level + 1, deps, refs, depth, max_depth))
            return false;
        }
        COp op;
        op.code = is_and ? COp::kAnd : COp::kOr;
        op.sub = is_and ? static_cast<std::uint8_t>(block.conjunction)
                        : static_cast<std::uint8_t>(block.disjunction);
        Push(op, -1, depth, max_depth);
        return true;
      }
      case Expression::Kind::kNot: {
        if (e.children.size() != 1) {
          Error(pos, "malformed rule antecedent");
          return false;
        }
        if (!CompileExpression(ctx, block, rule, e.children[0], level + 1, deps, refs, depth,
                               max_depth))
          return false;
        COp op;
        op.code = COp::kNot;
        Push(op, 0, depth, max_depth);
        return true;
      }
    }
    return false;
  }

  void CompileOutput(SystemContext& ctx, std::size_t o, int firing_count,
                     const std::set<TNorm>& implications) {
    const System& system = *ctx.system;
    const Variable& var = system.outputs[o];
    COutput co;
    co.system = ctx.index;
    const int global = out_index_.at(var.name);
    co.slot = OutputSlot(global);
    co.min = var.min;
    co.max = var.max;
    co.clamp = var.clamp;
    co.enabled = var.enabled;
    co.default_value = var.default_value;
    co.lock_previous = var.lock_previous;
    co.defuzzifier = var.defuzzifier.type;
    co.resolution = var.defuzzifier.resolution;
    co.aggregation = var.aggregation;
    co.term_begin = ctx.output_terms[o];
    co.term_end = co.term_begin + static_cast<int>(var.terms.size());
    co.firing_capacity = firing_count;
    if (!(var.min <= var.max) || !std::isfinite(var.min) || !std::isfinite(var.max)) {
      Error(var.pos, "output '" + var.name + "' needs a finite range");
      return;
    }
    if (var.terms.empty()) Error(var.pos, "output '" + var.name + "' has no terms");
    for (int t = co.term_begin; t < co.term_end; ++t) {
      if (IsDynamic(pd_->terms[pd_->out_terms[t]])) co.dynamic_terms = true;
    }

    // Dependencies (the NaN rule): the inputs its rules read, through chained activations too.
    std::set<int> deps;
    std::set<int> seen;
    std::vector<int> todo{static_cast<int>(o)};
    while (!todo.empty()) {
      const int k = todo.back();
      todo.pop_back();
      if (!seen.insert(k).second) continue;
      deps.insert(ctx.direct_deps[k].begin(), ctx.direct_deps[k].end());
      for (int r : ctx.output_refs[k]) todo.push_back(r);
    }
    for (int t = co.term_begin; t < co.term_end; ++t) {
      if (pd_->terms[pd_->out_terms[t]].type == TermType::kLinear) {
        for (std::size_t i = 0; i < system.inputs.size(); ++i) {
          deps.insert(pd_->system_inputs[ctx.input_base + i].local_slot);
        }
      }
    }
    co.dep_begin = static_cast<int>(pd_->deps.size());
    pd_->deps.insert(pd_->deps.end(), deps.begin(), deps.end());
    co.dep_end = static_cast<int>(pd_->deps.size());
    // A system input's slot copies (or clamps) its source, so it is NaN exactly when its source
    // is; a source that is an external input makes the dep external.
    co.external_deps = true;
    for (int d = co.dep_begin; d < co.dep_end; ++d) {
      const int slot = pd_->deps[d];
      bool external = slot >= 0 && slot < static_cast<int>(pd_->inputs.size());
      for (const CInput& in : pd_->system_inputs) {
        if (in.local_slot == slot && in.source_slot >= 0 &&
            in.source_slot < static_cast<int>(pd_->inputs.size()))
          external = true;
      }
      co.external_deps &= external;
    }

    const DefuzzifierType type = var.defuzzifier.type;
    co.weighted =
        type == DefuzzifierType::kWeightedAverage || type == DefuzzifierType::kWeightedSum;
    if (co.weighted) {
      WeightedType wt = var.defuzzifier.weighted;
      if (wt == WeightedType::kAutomatic) {
        wt = WeightedType::kTakagiSugeno;
        for (const Term& t : var.terms) {
          if (t.type != TermType::kConstant && t.type != TermType::kLinear &&
              t.type != TermType::kFunction)
            wt = WeightedType::kTsukamoto;
        }
      }
      co.tsukamoto = wt == WeightedType::kTsukamoto;
      co.constant_terms = !var.terms.empty();
      for (const Term& t : var.terms) co.constant_terms &= t.type == TermType::kConstant;
      co.direct_sums = co.constant_terms;
    } else {
      if (firing_count > 0 && implications.count(TNorm::kNone)) {
        Error(var.pos, "output '" + var.name + "' is defuzzified by " + ToString(type) +
                           " but a rule block concluding it has no implication operator");
      }
      if (var.aggregation == SNorm::kNone) {
        Error(var.pos, "output '" + var.name + "' is defuzzified by " + ToString(type) +
                           " but has no aggregation operator");
      }
      co.merged = var.aggregation == SNorm::kMaximum && implications.size() <= 1 &&
                  (implications.empty() || *implications.begin() == TNorm::kMinimum ||
                   *implications.begin() == TNorm::kAlgebraicProduct);
      if (co.merged && !implications.empty()) co.merged_implication = *implications.begin();
      if (co.resolution < 0) {
        Error(var.pos, "output '" + var.name + "' has a negative resolution");
      } else if (co.resolution == 0) {
        CompileExact(co, var, implications);
      } else {
        CompileSampled(co);
      }
    }
    co.firing_offset = firing_total_;
    firing_total_ += co.firing_capacity;
    pd_->out.push_back(co);
  }

  void CompileSampled(COutput& co) {
    const int n = co.resolution;
    pd_->max_resolution = std::max(pd_->max_resolution, n);
    co.sample_offset = static_cast<int>(pd_->samples.size());
    const double dx = (co.max - co.min) / n;
    for (int i = 0; i < n; ++i) pd_->samples.push_back(co.min + (i + 0.5) * dx);
    co.table_offset = static_cast<int>(pd_->tables.size());
    const int terms = co.term_end - co.term_begin;
    pd_->tables.resize(pd_->tables.size() + static_cast<std::size_t>(terms) * n);
    for (int t = 0; t < terms; ++t) FillTable(*pd_, co, t);
  }

  void CompileExact(COutput& co, const Variable& var, const std::set<TNorm>& implications) {
    for (const Term& t : var.terms) {
      if (!IsPiecewiseLinear(t.type)) {
        Error(t.pos, "exact " + std::string(ToString(co.defuzzifier)) + " needs piecewise-linear " +
                         "terms, but term '" + t.name + "' of output '" + var.name + "' is " +
                         ToString(t.type) + "; give a resolution");
        return;
      }
    }
    for (TNorm impl : implications) {
      if (impl != TNorm::kMinimum && impl != TNorm::kAlgebraicProduct) {
        Error(var.pos, "exact defuzzification of output '" + var.name +
                           "' needs min or prod implication, not " + ToString(impl) +
                           "; give a resolution");
        return;
      }
    }
    const bool sum =
        var.aggregation == SNorm::kUnboundedSum || var.aggregation == SNorm::kBoundedSum;
    if (!co.merged && !sum) {
      Error(var.pos, "exact defuzzification of output '" + var.name +
                         "' needs max, bounded_sum or unbounded_sum aggregation (max with one "
                         "implication operator); give a resolution");
      return;
    }
    BuildIntervals(*pd_, co, &pd_->intervals, &pd_->pieces);
    max_polyline_ = std::max(max_polyline_, co.polyline_capacity);
  }

  void Layout() {
    pd_->num_slots = static_cast<std::size_t>(next_slot_);
    std::size_t off = 0;
    auto take = [&](std::size_t bytes) {
      const std::size_t at = off;
      off = AlignUp(off + std::max<std::size_t>(bytes, 8));
      return at;
    };
    // The value slots, then two sums per output (Sums() in eval.cpp).
    pd_->off_values = take(sizeof(double) * (pd_->num_slots + 2 * pd_->out.size()));
    pd_->off_mu = take(sizeof(double) * (pd_->mus.size() + kTrapezoidPad));
    pd_->off_stack = take(sizeof(double) * (pd_->max_stack + 1));
    pd_->off_fstack = take(sizeof(double) * (pd_->max_formula_stack + 1));
    pd_->off_act = take(sizeof(double) * pd_->out_terms.size());
    pd_->off_fired = take(sizeof(std::int32_t) * pd_->out.size());
    pd_->off_count = take(sizeof(std::int32_t) * pd_->out.size());
    pd_->off_firings = take(sizeof(Firing) * static_cast<std::size_t>(firing_total_));
    // Sampled outputs: the aggregated set and one activated term.
    pd_->off_buffer = take(sizeof(double) * 2 * static_cast<std::size_t>(pd_->max_resolution));
    pd_->off_points = take(sizeof(double) * 2 * static_cast<std::size_t>(max_polyline_));
    // Lanes: values, degrees, clip levels, fired flags and defuzzified values of kLanes rows.
    pd_->off_lanes =
        take(sizeof(double) * kLanes *
             (pd_->num_slots + pd_->mus.size() + pd_->out_terms.size() + 2 * pd_->out.size()));
    pd_->scratch_size = off;
  }

  const Model& model_;
  const CompileOptions options_;
  ProgramData* pd_ = nullptr;
  std::vector<Diagnostic> diagnostics_;
  bool has_errors_ = false;
  std::map<std::string, int> ext_index_, out_index_;
  int num_ext_ = 0;
  int next_slot_ = 0;
  int firing_total_ = 0;
  int max_polyline_ = 0;
};

}  // namespace
}  // namespace detail

Program::Program() : data_(std::make_shared<detail::ProgramData>()) {}
std::size_t Program::num_inputs() const { return data_->inputs.size(); }
std::size_t Program::num_outputs() const { return data_->outputs.size(); }
const std::vector<VariableInfo>& Program::inputs() const { return data_->inputs; }
const std::vector<VariableInfo>& Program::outputs() const { return data_->outputs; }
int Program::FindInput(const std::string& name) const {
  for (std::size_t i = 0; i < data_->inputs.size(); ++i) {
    if (data_->inputs[i].name == name) return static_cast<int>(i);
  }
  return -1;
}
int Program::FindOutput(const std::string& name) const {
  for (std::size_t i = 0; i < data_->outputs.size(); ++i) {
    if (data_->outputs[i].name == name) return static_cast<int>(i);
  }
  return -1;
}
const Model& Program::model() const { return data_->model; }

bool CompileOptions::IsValid(std::string* why) const {
  (void)why;  // every combination is valid
  return true;
}

CompileResult Compile(const Model& model) { return Compile(model, CompileOptions()); }

CompileResult Compile(const Model& model, const CompileOptions& options) {
  return detail::Compiler(model, options).Run();
}

namespace detail {
namespace {

bool SameBits(const double* a, const double* b, std::size_t n) {
  return n == 0 || std::memcmp(a, b, n * sizeof(double)) == 0;
}

// Whether `tuned` has the term layout `pd` was compiled for, and parameters Compile() accepts.
bool SameTermLayout(const ProgramData& pd, const Model& tuned) {
  const Model& model = pd.model;
  if (tuned.systems.size() != model.systems.size()) return false;
  auto same_variables = [](const std::vector<Variable>& a, const std::vector<Variable>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t v = 0; v < a.size(); ++v) {
      if (a[v].terms.size() != b[v].terms.size()) return false;
      for (std::size_t t = 0; t < a[v].terms.size(); ++t) {
        const Term& x = a[v].terms[t];
        const Term& y = b[v].terms[t];
        if (x.type != y.type || x.params.size() != y.params.size()) return false;
        if (x.type == TermType::kFunction && x.formula != y.formula) return false;
        if (x.type == TermType::kDiscrete) {
          for (std::size_t i = 2; i < y.params.size(); i += 2) {
            if (y.params[i] < y.params[i - 2]) return false;  // Compile() rejects it
          }
        }
      }
    }
    return true;
  };
  for (std::size_t s = 0; s < model.systems.size(); ++s) {
    if (!same_variables(model.systems[s].inputs, tuned.systems[s].inputs) ||
        !same_variables(model.systems[s].outputs, tuned.systems[s].outputs))
      return false;
  }
  return true;
}

// Copies the parameters and heights of `source`'s terms into pd.params/pd.terms (compiled term
// order: per system, its inputs' terms then its outputs' terms) and refreshes the membership
// tables of the sampled output terms that changed. Returns whether an exact output's term changed
// (its intervals must be rebuilt).
bool CopyTermParameters(ProgramData& pd, const Model& source) {
  bool exact_changed = false;
  std::size_t k = 0;
  int global_output = 0;
  for (const System& system : source.systems) {
    for (const Variable& v : system.inputs) {
      for (const Term& t : v.terms) {
        CTerm& ct = pd.terms[k++];
        std::copy(t.params.begin(), t.params.end(), pd.params.begin() + ct.param_offset);
        ct.height = t.height;
      }
    }
    for (const Variable& v : system.outputs) {
      const COutput& co = pd.out[global_output++];
      for (std::size_t j = 0; j < v.terms.size(); ++j) {
        const Term& t = v.terms[j];
        CTerm& ct = pd.terms[k++];
        double* p = pd.params.data() + ct.param_offset;
        if (SameBits(p, t.params.data(), t.params.size()) && ct.height == t.height) continue;
        std::copy(t.params.begin(), t.params.end(), p);
        ct.height = t.height;
        if (co.weighted) continue;  // weighted defuzzifiers read the parameters directly
        if (co.resolution > 0) {
          FillTable(pd, co, static_cast<int>(j));
        } else {
          exact_changed = true;
        }
      }
    }
  }
  return exact_changed;
}

}  // namespace
}  // namespace detail

bool UpdateTermParameters(Program& program, const Model& tuned) {
  using detail::ProgramData;
  if (!detail::SameTermLayout(program.data(), tuned)) return false;
  ProgramData& pd = ProgramData::Mutable(program);
  const bool exact_changed = detail::CopyTermParameters(pd, tuned);
  detail::FillDegreeTables(pd);
  if (exact_changed) {
    std::vector<detail::CInterval> intervals;
    std::vector<detail::CPiece> pieces;
    intervals.reserve(pd.intervals.size());
    pieces.reserve(pd.pieces.size());
    std::vector<detail::COutput> out = pd.out;
    std::size_t needed = 0;
    for (detail::COutput& co : out) {
      if (co.weighted || co.resolution != 0) continue;
      detail::BuildIntervals(pd, co, &intervals, &pieces);
      needed =
          std::max(needed, 2 * sizeof(double) * static_cast<std::size_t>(co.polyline_capacity));
    }
    // The scratch layout is fixed at compile time (Scratch objects made for the program stay
    // valid); tuned terms needing a longer polyline than it has room for need a fresh Compile().
    if (needed > pd.scratch_size - pd.off_points) {
      detail::CopyTermParameters(pd, pd.model);
      detail::FillDegreeTables(pd);
      return false;
    }
    pd.intervals = std::move(intervals);
    pd.pieces = std::move(pieces);
    pd.out = std::move(out);
    pd.lanes = detail::LanesApply(pd);
    detail::BuildRowCentroids(pd);
    detail::BuildScaleCentroids(pd);
    detail::BuildLevelCentroids(pd);
  }
  detail::BuildDirectRules(pd);  // ramp_mus may have changed
  if (pd.reference) detail::StripFastPaths(pd);
  // The program's model records the parameters it now evaluates.
  for (std::size_t s = 0; s < tuned.systems.size(); ++s) {
    System& system = pd.model.systems[s];
    auto copy = [](std::vector<Variable>& to, const std::vector<Variable>& from) {
      for (std::size_t v = 0; v < from.size(); ++v) {
        for (std::size_t t = 0; t < from[v].terms.size(); ++t) {
          Term& term = to[v].terms[t];
          std::copy(from[v].terms[t].params.begin(), from[v].terms[t].params.end(),
                    term.params.begin());
          term.height = from[v].terms[t].height;
        }
      }
    };
    copy(system.inputs, tuned.systems[s].inputs);
    copy(system.outputs, tuned.systems[s].outputs);
  }
  return true;
}

Scratch::Scratch(const Program& program) : size_(program.data().scratch_size) {
  buffer_ = ::operator new (size_ ? size_ : 64, std::align_val_t{64});
  std::memset(buffer_, 0, size_ ? size_ : 64);
}
Scratch::~Scratch() {
  if (buffer_) ::operator delete (buffer_, std::align_val_t{64});
}
Scratch::Scratch(Scratch&& other) noexcept : buffer_(other.buffer_), size_(other.size_) {
  other.buffer_ = nullptr;
  other.size_ = 0;
}
Scratch& Scratch::operator=(Scratch&& other) noexcept {
  if (this != &other) {
    if (buffer_) ::operator delete (buffer_, std::align_val_t{64});
    buffer_ = other.buffer_;
    size_ = other.size_;
    other.buffer_ = nullptr;
    other.size_ = 0;
  }
  return *this;
}

State::State(const Program& program)
    : previous_(program.num_outputs(), std::numeric_limits<double>::quiet_NaN()) {}
void State::Reset() {
  std::fill(previous_.begin(), previous_.end(), std::numeric_limits<double>::quiet_NaN());
}

}  // namespace terrafis::fis
