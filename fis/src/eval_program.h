// The flat, immutable representation of a compiled model (detail::ProgramData) and the layout of
// the per-thread scratch memory. Compile() (program.cpp) fills it; the evaluator (eval.cpp) reads
// it. Everything the hot path touches is in contiguous vectors of small structs, addressed by
// index.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "formula.h"
#include "terrafis/fis/model.h"
#include "terrafis/fis/program.h"

namespace terrafis::fis::detail {

// A term of any variable. Shape terms read params[param_offset, +param_count) of
// ProgramData::params; Constant reads params[param_offset]; Linear reads its coefficients there and
// the values of its system's inputs; Function runs formulas[formula].
struct CTerm {
  TermType type = TermType::kTrapezoid;
  std::int32_t param_offset = 0;
  std::int32_t param_count = 0;
  std::int32_t formula = -1;
  std::int32_t system = 0;
  double height = 1.0;
};

// An input variable of one system. Its value lives in `local_slot`: the value of `source_slot`
// (an external input or an earlier system's output), clamped to [min, max] if `clamp`.
struct CInput {
  std::int32_t source_slot = 0;
  std::int32_t local_slot = 0;
  bool clamp = false;
  bool enabled = true;
  double min = 0.0, max = 1.0;
};

// One membership degree to compute before the rules run: term `term` at the value of `slot`.
struct CMu {
  std::int32_t term = 0;
  std::int32_t slot = 0;
};

// Rule antecedents are compiled to a postfix program over a small stack.
struct COp {
  enum Code : std::uint8_t { kLoadMu, kLoadZero, kLoadOne, kLoadAct, kHedge, kAnd, kOr, kNot };
  Code code = kLoadZero;
  std::uint8_t sub = 0;    // kHedge: Hedge; kAnd: TNorm; kOr: SNorm
  std::int32_t index = 0;  // kLoadMu: mu index; kLoadAct: output-term index
};

struct CConsequent {
  std::int32_t output = 0;    // global output index
  std::int32_t out_term = 0;  // global output-term index (into act[] and out_terms)
  std::int32_t local_term = 0;
  std::int32_t hedge_begin = 0, hedge_end = 0;  // into ProgramData::hedges, applied last to first
  TNorm implication = TNorm::kMinimum;
  bool plain_max = false;  // no hedges, merged max output: act = max(act, degree) is all it takes
  // On a COutput::direct_sums output: ProgramData::params index of the term's value, z.
  std::int32_t constant_param = -1;
};

struct CRule {
  // Common antecedents skip the postfix program: a single membership degree, or the min,
  // product, max or algebraic sum of two.
  enum Fast : std::uint8_t { kGeneral, kSingle, kMinOfTwo, kProdOfTwo, kMaxOfTwo, kSumOfTwo };
  Fast fast = kGeneral;
  std::int32_t mu_a = 0, mu_b = 0;
  // One unhedged consequent on a merged max output: firing is act[plain_act] max= degree.
  std::int32_t plain_act = -1, plain_output = -1;
  // One unhedged consequent on a COutput::direct_sums output (consequent_begin): firing adds to
  // its sums.
  bool direct_sum = false;
  std::int32_t op_begin = 0, op_end = 0;
  std::int32_t consequent_begin = 0, consequent_end = 0;
  double weight = 1.0;
};

// A rule of a CSystem::plain_rules system: act[act] max= weight * min(mu[mu_a], mu[mu_b]) when
// that fires (a single membership degree has mu_b == mu_a), and output `output` has fired.
struct CPlainRule {
  std::int32_t mu_a = 0, mu_b = 0, act = 0, output = 0;
  double weight = 1.0;
};

// A rule of a ProgramData::direct_row program (indexed like rules): its degree is
// weight * min(mu[mu_a], mu[mu_b]) (mu_b == mu_a: a single degree), as Run() computes it, and it
// has one unhedged consequent, output term `act` of output `output`: on a merged max output
// (constant_param -1) act max= degree when it fires; on a COutput::direct_sums output act is
// aggregated with `aggregation` and the sums take degree * params[constant_param] and degree.
struct CDirectRule {
  std::int32_t mu_a = 0, mu_b = 0, act = 0, output = 0, constant_param = -1;
  SNorm aggregation = SNorm::kMaximum;
  double weight = 1.0;
};

// The membership degrees of CSystem::trapezoid_mus systems as trapezoids a b c d in flat arrays
// indexed like ProgramData::mus (structure of arrays, so that their loop vectorises), with the
// value slot each reads. Shoulders are trapezoids with infinite vertices; a triangle a b c is
// a b b c with `triangle` 1 (its falling side has no 1e-6 tail at c, fuzzylite's Triangle).
// Derived from ProgramData::params (refreshed with them).
// The arrays (and the scratch degrees) have kTrapezoidPad entries more than there are degrees, so
// that one row computes them in whole vectors.
struct TrapezoidTable {
  std::vector<double> a, b, c, d, height, triangle;
  std::vector<std::int32_t> slot;
};
inline constexpr int kTrapezoidPad = 4;

// A membership degree of a CSystem::ramp_mus system: fuzzylite's Ramp start end times the height,
// at the value of `slot`, with what RampShape() decides from the ends alone fixed here: `sign` 1
// for a rising ramp (start < end), -1 for a falling one; `span` end - start or start - end, its
// divisor; `zero` height * 0.0, its value at and beyond the start. Such systems' ramps have finite
// ends that are not IsEq() (RampShape() is then two comparisons and a division). Derived from
// ProgramData::params (refreshed with them).
struct CRamp {
  double start = 0.0, end = 0.0, height = 0.0, zero = 0.0, sign = 1.0, span = 1.0;
  std::int32_t slot = 0;
};

// Rows evaluated side by side by EvaluateBatch() when ProgramData::lanes (see eval.cpp).
inline constexpr int kLanes = 8;

struct CBlock {
  std::int32_t rule_begin = 0, rule_end = 0;
};

// A linear piece of one output term on one interval between the output's static knots:
// membership = alpha + beta * x there (used by the exact defuzzifiers).
struct CPiece {
  std::int32_t local_term = 0;
  double alpha = 0.0, beta = 0.0;
};
struct CInterval {
  double x0 = 0.0, x1 = 0.0;
  std::int32_t piece_begin = 0, piece_end = 0;
  bool flat = true;                             // every piece has beta == 0
  std::uint64_t term_mask = ~std::uint64_t{0};  // bit t: local term t has a piece here (t < 64)
};

// A rule's contribution to an output: the activated term, its degree and its implication.
struct Firing {
  std::int32_t local_term;
  TNorm implication;
  double degree;
};

// One row's exact centroid of a merged max output whose intervals hold at most two pieces each:
// the one-piece and the two-piece intervals as flat arrays, so that one row computes them side by
// side (as the lanes compute rows side by side), then adds their segments up in interval order.
// Derived from the intervals (rebuilt with them).
struct RowCentroid {
  bool ok = false;  // the output has this form
  std::vector<double> single_x0, single_x1, single_alpha, single_beta;
  std::vector<std::int32_t> single_term;  // local term of the piece
  std::vector<double> pair_x0, pair_x1, pair_alpha_a, pair_beta_a, pair_alpha_b, pair_beta_b;
  std::vector<std::int32_t> pair_term_a, pair_term_b;
  std::vector<std::int32_t> order;  // the intervals in order: single j as j, pair j as ~j
  // The sums of the singles' intervals (single j at j) then the pairs' (pair j at singles + j):
  // the order to add them in.
  std::vector<std::int32_t> sum_index;
};
// At most this many one-piece (and two-piece) intervals per RowCentroid (stack buffers); the
// arrays are padded to a multiple of kRowCentroidPad.
inline constexpr int kRowCentroidMax = 64;
inline constexpr int kRowCentroidPad = 4;

// One row's exact centroid of a merged max output with product implication whose intervals hold at
// most two pieces each and that RowCentroid does not take (fewer than three intervals), interval
// by interval as MergedCentroidSums() adds them. With product implication a piece's membership at
// an interval's ends does not depend on the row (only its scale does), so it is computed here as
// the walk computes it: for one piece, alpha (a0) and alpha + beta (x1 - x0) (a1); for two, each
// piece's alpha + beta (x - x0) at x0 (a0, b0) and x1 (a1, b1). Derived from the intervals (rebuilt
// with them).
struct ScaleInterval {
  double x0 = 0.0, x1 = 0.0;
  std::int32_t term_a = 0, term_b = -1;  // local terms; term_b -1: one piece
  double a0 = 0.0, a1 = 0.0, b0 = 0.0, b1 = 0.0;
};
struct ScaleCentroid {
  bool ok = false;
  std::vector<ScaleInterval> intervals;  // those with pieces, in order
};

// One row's exact centroid of a merged output with min implication and max aggregation in closed
// form, where every term is concave on its support (trapezoids, triangles, shoulders, rectangles,
// ramps, clipped to the range) and at most two terms are above zero at any x. Then
//   max(a, b) = a + b - min(a, b),
// so the aggregated area and moment are those of each clipped term min(h_i, mu_i) less those of
// min(H, g_ij) for every overlapping pair, H = min(h_i, h_j) and g_ij = min(mu_i, mu_j) (concave as
// well). For a concave f whose level set {f >= y} is [L(y), R(y)], min(H, f) has area
// integral_0^H (R - L) dy and moment integral_0^H (R^2 - L^2) / 2 dy; L and R are linear in y
// between the levels of f's knots, so both are short polynomials in H per level segment, fixed at
// Compile() time. A segment [y0, y0 + span] of a term (term_a == term_b) or of a pair adds, with
// t = clamp(min(h_a, h_b) - y0, 0, span),
//   area t (w0 + t w1) and moment (about the output's minimum) t (m0 + t (m1 + t m2)),
// pairs with the sign folded into the coefficients. An inactive term (h = 0) adds exact zeros.
// No branch depends on the row; one row and the lanes add the same segments in the same order,
// with the same bits. Derived from the intervals (rebuilt with them).
struct LevelCentroid {
  bool ok = false;
  int count = 0;                             // segments
  std::vector<std::int32_t> term_a, term_b;  // local terms
  std::vector<double> y0, span, w0, w1, m0, m1, m2;
};

// The maxima criteria (mean, smallest, largest of maximum) of an exact merged min/max output whose
// terms are each one concave function (MaximaPlateau in eval.cpp): per local term, its pieces in x
// order (pieces[begin[t]..end[t])) and its highest computed knot value; and per term the criterion
// when that term alone is active at a level at or above its peak (the walk's answer then depends
// on nothing else: MaximaAloneValue() in eval.cpp), NaN where the walk decides.
struct MaximaPlateau {
  bool ok = false;
  std::vector<std::int32_t> begin, end;  // per local term
  std::vector<std::int32_t> interval, piece;
  std::vector<double> peak;   // per local term
  std::vector<double> alone;  // per local term
};

struct COutput {
  std::int32_t system = 0;
  std::int32_t slot = 0;
  double min = 0.0, max = 1.0;
  bool clamp = false;
  bool enabled = true;
  double default_value = 0.0;
  bool lock_previous = false;
  DefuzzifierType defuzzifier = DefuzzifierType::kCentroid;
  int resolution = 100;
  bool weighted = false;
  bool tsukamoto = false;       // weighted: use Term::tsukamoto rather than the term's value
  bool constant_terms = false;  // weighted, every term a Constant: z is its value
  // constant_terms: each firing adds w z and w to the output's two sums (scratch, after the value
  // slots) as its rule fires, rather than to the firing list that DefuzzifyWeighted() would add up
  // in the same order: the same additions in the same order, so the same bits.
  bool direct_sums = false;
  SNorm aggregation = SNorm::kMaximum;
  // Max aggregation with one min/prod implication: the rules of each term merge exactly into one
  // clip level (act[term]), so aggregation needs no per-firing list.
  bool merged = false;
  TNorm merged_implication = TNorm::kMinimum;
  bool dynamic_terms = false;  // some term depends on the inputs (Linear/Function): no table
  std::int32_t term_begin = 0, term_end = 0;  // global output-term range (act[] and out_terms)
  std::int32_t firing_offset = 0, firing_capacity = 0;
  std::int32_t dep_begin = 0, dep_end = 0;  // value slots whose NaN makes this output NaN
  bool external_deps = false;      // every dep is an external input's slot (read unchanged)
  std::int32_t table_offset = 0;   // sampled: terms x resolution memberships
  std::int32_t sample_offset = 0;  // sampled: the resolution sample positions
  std::int32_t interval_begin = 0, interval_end = 0;  // exact: static intervals
  std::int32_t polyline_capacity = 0;                 // exact: points of the aggregated set
};

// A plain_rules system with one output whose rules are min(mu_a, mu_b), weight 1, over every pair
// of a degree mu_a of one input (the mus a_mus) and a degree mu_b of another (b_mus), each pair
// once (a rule table): a row reads only the pairs of degrees above zero (GridLevels in eval.cpp).
// act[i * b_mus.size() + j] is the clip level that pair (a_mus[i], b_mus[j]) raises.
struct RuleGrid {
  bool ok = false;
  std::vector<std::int32_t> a_mus, b_mus, act;
};

struct CSystem {
  // every membership its rules read is a trapezoid, triangle or shoulder (TrapezoidTable)
  bool trapezoid_mus = false;
  // every membership its rules read is a ramp of finite, distinct ends (CRamp; depends on
  // the parameters, decided again when they change)
  bool ramp_mus = false;
  // Every rule is a single membership degree or the min of two, with one unhedged consequent on
  // a merged max output: the rules run from ProgramData::plain_rules without any dispatch.
  bool plain_rules = false;
  std::int32_t input_begin = 0, input_end = 0;
  std::int32_t mu_begin = 0, mu_end = 0;
  std::int32_t block_begin = 0, block_end = 0;
  std::int32_t output_begin = 0, output_end = 0;
  std::int32_t rule_begin = 0, rule_end = 0;
};

struct ProgramData {
  Model model;
  std::vector<VariableInfo> inputs, outputs;

  std::vector<double> params;
  std::vector<CTerm> terms;
  std::vector<Formula> formulas;
  std::vector<CInput> system_inputs;
  std::vector<CMu> mus;
  std::vector<COp> ops;
  std::vector<std::uint8_t> hedges;
  std::vector<CConsequent> consequents;
  std::vector<CRule> rules;
  std::vector<CPlainRule> plain_rules;  // indexed like rules; used by plain_rules systems
  // The same rules grouped by the clip level they raise (a max does not depend on the order of
  // its operands), so that one row computes each level as one max over its rules: rules of output
  // term t are plain_by_term[plain_term_begin[t], plain_term_begin[t + 1]).
  std::vector<CPlainRule> plain_by_term;
  std::vector<std::int32_t> plain_term_begin;
  std::vector<RuleGrid> rule_grids;       // per system
  std::vector<CDirectRule> direct_rules;  // indexed like rules; used by direct_row programs
  TrapezoidTable trapezoids;
  std::vector<CRamp> ramps;  // indexed like mus; set for the mus of ramp_mus systems
  std::vector<CBlock> blocks;
  std::vector<COutput> out;
  std::vector<std::int32_t> out_terms;  // output-term index -> CTerm index
  std::vector<std::int32_t> deps;
  std::vector<double> tables;   // sampled memberships
  std::vector<double> samples;  // sample positions
  std::vector<CInterval> intervals;
  std::vector<CPiece> pieces;
  std::vector<CSystem> systems;
  std::vector<RowCentroid> row_centroids;      // per output
  std::vector<ScaleCentroid> scale_centroids;  // per output
  std::vector<LevelCentroid> level_centroids;  // per output
  std::vector<MaximaPlateau> maxima_plateaus;  // per output
  // For Explain(): rule index -> (system, block) and the system/variable of each mu.
  std::vector<std::int32_t> rule_block;
  std::vector<std::int32_t> block_system;

  // Every system has trapezoid_mus and plain_rules, and every output is an enabled exact centroid
  // of a merged output with at most two pieces per interval: rows can be evaluated kLanes at a
  // time, in lockstep (the same operations per row, so results equal a row-by-row evaluation).
  bool lanes = false;
  // lanes, and every output has its closed-form centroid (LevelCentroid): Evaluate() runs one
  // row through one function made for that form (RunPlainRow in eval.cpp).
  bool plain_row = false;
  // Every system has trapezoid_mus and plain_rules, and every output has MaximaPlateau data:
  // Evaluate() runs one row through RunPlainMaximaRow (eval.cpp).
  bool plain_maxima_row = false;
  // Neither of those, every system has trapezoid_mus or ramp_mus, every rule is a CDirectRule,
  // and every output is an enabled exact centroid of a merged max output or a direct_sums weighted
  // output: Evaluate() runs one row through RunDirectRow (eval.cpp). Depends on ramp_mus, so it is
  // decided again when the parameters change.
  bool direct_row = false;
  // Compiled with CompileOptions::fast_paths = false: StripFastPaths() after every (re)build.
  bool reference = false;

  std::size_t num_slots = 0;
  int max_stack = 1;
  int max_formula_stack = 1;
  int max_resolution = 0;

  // Scratch layout, in bytes from the (64-byte aligned) start.
  std::size_t off_values = 0, off_mu = 0, off_stack = 0, off_fstack = 0, off_act = 0, off_fired = 0,
              off_count = 0, off_firings = 0, off_buffer = 0, off_points = 0, off_lanes = 0,
              scratch_size = 0;

  static void Install(Program& program, std::shared_ptr<const ProgramData> data) {
    program.data_ = std::move(data);
  }
  // Write access for UpdateTermParameters(), copy-on-write: data that other Program objects share
  // (possibly evaluating on other threads) is first copied, so they keep what they had. Every
  // ProgramData is created non-const (make_shared<ProgramData>), so the const_cast is sound.
  static ProgramData& Mutable(Program& program) {
    if (program.data_.use_count() != 1) {
      program.data_ = std::make_shared<ProgramData>(*program.data_);
    }
    return const_cast<ProgramData&>(*program.data_);
  }
};

// The maxima criterion of output co when its local term t alone is active, at a level at or above
// mp.peak[t] (MaximaPlateau::alone), or NaN where the polyline walk must decide.
double MaximaAloneValue(const ProgramData& pd, const COutput& co, const MaximaPlateau& mp, int t);

// Aggregated membership of an output at x from the current scratch contents (for Explain()).
double AggregatedMembership(const ProgramData& pd, int output, const void* scratch, double x);

}  // namespace terrafis::fis::detail
