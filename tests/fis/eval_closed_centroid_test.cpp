// The closed-form exact centroid (LevelCentroid in fis/src/eval_program.h): on random systems of
// concave output terms of every kind it takes (trapezoids, triangles, shoulders, rectangles,
// ramps; heights below 1; supports cut by the range; near-vertical and vertical sides) with at
// most two terms overlapping, it must give what the general interval walk gives for the same
// aggregated set, on rows with random clip levels, one active term, levels at and above a term's
// height, the 1e-6 firing threshold, and no rule firing (the default); and EvaluateBatch() (the
// lanes) must give the bits of Evaluate().
//
// The general walk is reached by the same system with two more output terms over the whole range
// that no rule names: they never fire, so the aggregated set is the same, but with them three or
// more terms overlap, which the closed form does not take. The test reads the compiled program to
// check which path each one takes, so that neither silently changes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "../../fis/src/eval_program.h"
#include "level_models.h"
#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"

namespace terrafis::fis {
namespace {

using test_support::LevelModel;
using test_support::MakeTerm;

// The two unused output terms over the whole range that send a system to the general walk.
std::vector<Term> GeneralWalkTerms(double lo, double hi) {
  return {MakeTerm("unused_a", TermType::kRectangle, {lo - 1, hi + 1}),
          MakeTerm("unused_b", TermType::kTriangle, {lo - 1, lo, hi + 1})};
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Clip levels of one row: random, some terms off, one term alone, levels at the 1e-6 threshold, at
// and above a term's height, none firing.
std::vector<double> RowLevels(std::mt19937_64& rng, int row, const std::vector<Term>& terms) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::size_t n = terms.size();
  std::vector<double> h(n, 0.0);
  switch (row % 6) {
    case 0:  // no rule fires: the default
      break;
    case 1:  // one term alone
      h[rng() % n] = 0.05 + 0.95 * u(rng);
      break;
    case 2:  // at or above a term's height, or at the firing threshold
      for (std::size_t i = 0; i < n; ++i) {
        const int k = static_cast<int>(rng() % 4);
        h[i] = k == 0 ? terms[i].height : k == 1 ? 1.0 : k == 2 ? 1e-6 : 1.5e-6;
      }
      break;
    default:
      for (std::size_t i = 0; i < n; ++i) h[i] = u(rng) < 0.3 ? 0.0 : u(rng);
  }
  return h;
}

TEST(EvalClosedCentroid, EqualsTheGeneralIntervalWalk) {
  std::mt19937_64 rng(20261222);
  int compared = 0, closed_programs = 0;
  for (int config = 0; config < 200; ++config) {
    const double lo = -2.0 + 4.0 * std::uniform_real_distribution<double>(0, 1)(rng);
    const double hi = lo + 0.5 + 20.0 * std::uniform_real_distribution<double>(0, 1)(rng);
    const int n = 1 + static_cast<int>(rng() % 6);
    const std::vector<Term> terms = test_support::RandomConcaveTerms(rng, n, 2, lo, hi);
    CompileResult closed = Compile(LevelModel(terms, lo, hi, DefuzzifierType::kCentroid));
    CompileResult general =
        Compile(LevelModel(terms, lo, hi, DefuzzifierType::kCentroid, GeneralWalkTerms(lo, hi)));
    ASSERT_TRUE(closed.ok && general.ok) << FormatAll(closed.diagnostics);
    ASSERT_FALSE(general.program.data().level_centroids[0].ok);
    // Every such system takes the closed form, unless the range leaves out every term.
    const bool in_range = !closed.program.data().pieces.empty();
    ASSERT_EQ(closed.program.data().level_centroids[0].ok, in_range) << "config " << config;
    closed_programs += in_range;
    Scratch sc(closed.program), sg(general.program);
    const int rows = 60;
    std::vector<double> in(static_cast<std::size_t>(rows) * n), single(rows);
    for (int row = 0; row < rows; ++row) {
      const std::vector<double> h = RowLevels(rng, row, terms);
      std::copy(h.begin(), h.end(), in.begin() + static_cast<std::ptrdiff_t>(row) * n);
      // The general program has the same inputs: the unused terms read none.
      double y_closed = 0, y_general = 0;
      Evaluate(closed.program, h.data(), &y_closed, sc);
      Evaluate(general.program, h.data(), &y_general, sg);
      single[row] = y_closed;
      if (std::isnan(y_general)) {
        EXPECT_TRUE(std::isnan(y_closed)) << "config " << config << " row " << row;
      } else {
        // Both integrate the same linear pieces exactly and differ by rounding only. The general
        // walk places a clip kink at x0 + (h - y0) / slope, rounded relative to x rather than to
        // h, so near the 1e-6 firing threshold its own error grows as 1 / h (two such rows checked
        // in exact rational arithmetic: the closed form was off by 8e-16 and 0, the walk by
        // 2.6e-11 and 2.1e-10); the closed form integrates over levels and has no such term.
        double h_min = 1.0;
        for (const double x : h) h_min = x >= 1e-6 ? std::min(h_min, x) : h_min;
        const double tolerance = 1e-12 * std::max(1.0, hi - lo) * std::max(1.0, 1e-3 / h_min);
        EXPECT_NEAR(y_closed, y_general, tolerance) << "config " << config << " row " << row;
      }
      if (row % 6 == 0) {
        EXPECT_EQ(y_closed, -7.5);  // nothing fired: the default
      }
      ++compared;
    }
    // The lanes (8 rows side by side) give the bits of one row at a time, which here runs
    // through RunPlainRow (ProgramData::plain_row).
    ASSERT_TRUE(closed.program.data().lanes);
    ASSERT_TRUE(closed.program.data().plain_row);
    std::vector<double> batch(rows);
    Scratch sb(closed.program);
    EvaluateBatch(closed.program, in.data(), rows, batch.data(), sb);
    for (int row = 0; row < rows; ++row) {
      ASSERT_TRUE(SameBits(batch[row], single[row]))
          << "config " << config << " row " << row << ": " << batch[row] << " vs " << single[row];
    }
  }
  EXPECT_GE(closed_programs, 180);
  EXPECT_EQ(compared, 200 * 60);
}

// Three terms over one point: the closed form does not take it (it would need the triple
// overlap), and the general walk gives the centroid.
TEST(EvalClosedCentroid, ThreeOverlappingTermsTakeTheGeneralWalk) {
  const std::vector<Term> terms{MakeTerm("a", TermType::kTriangle, {0, 2, 4}),
                                MakeTerm("b", TermType::kTriangle, {1, 3, 5}),
                                MakeTerm("c", TermType::kTriangle, {2, 4, 6})};
  CompileResult r = Compile(LevelModel(terms, 0, 6, DefuzzifierType::kCentroid));
  ASSERT_TRUE(r.ok);
  EXPECT_FALSE(r.program.data().level_centroids[0].ok);
  // All at level 1: a and c mirror each other about 3 and b is symmetric about it, so the set is.
  Scratch s(r.program);
  const double h[3] = {1, 1, 1};
  double y = 0;
  Evaluate(r.program, h, &y, s);
  EXPECT_NEAR(y, 3.0, 1e-12);
}

// Hand-computed: triangle 0 0 10 (falling) clipped at 0.5 alone, and with a rectangle 8 10 at
// level 0.25 overlapping it on [8, 10].
TEST(EvalClosedCentroid, HandComputedTriangleAndRectangle) {
  const std::vector<Term> terms{MakeTerm("t", TermType::kTriangle, {0, 0, 10}),
                                MakeTerm("r", TermType::kRectangle, {8, 10})};
  CompileResult r = Compile(LevelModel(terms, 0, 10, DefuzzifierType::kCentroid));
  ASSERT_TRUE(r.ok);
  ASSERT_TRUE(r.program.data().level_centroids[0].ok);
  Scratch s(r.program);
  double y = 0;
  const double only_triangle[2] = {0.5, 0};
  Evaluate(r.program, only_triangle, &y, s);
  EXPECT_NEAR(y, 35.0 / 9.0, 1e-12);  // as ExactOnAClippedFallingTriangle
  // Triangle at 0.5: plateau 0..5 (area 2.5, moment 6.25), ramp 5..10 (area 1.25, moment
  // 1.25 * (5 + 5/3)); the rectangle at 0.25 on 8..10 lies above the triangle (0.2 .. 0) there:
  // max adds (0.25 - (10 - x)/10) over 8..10, area 0.5 - 0.2 = 0.3, moment
  // integral_8^10 (0.25 - 1 + x/10) x dx = -0.75 * 18 + (1000 - 512) / 30.
  const double both[2] = {0.5, 0.25};
  Evaluate(r.program, both, &y, s);
  const double area = 2.5 + 1.25 + 0.3;
  const double moment = 6.25 + 1.25 * (5 + 5.0 / 3.0) + (-0.75 * 18 + 488.0 / 30.0);
  EXPECT_NEAR(y, moment / area, 1e-12);
}

// Evaluate() of a plain_row program (RunPlainRow) gives the bits of the general Run(), which
// Explain() takes: on the shipped traversability files and on a system whose output keeps its
// previous value and clamps, at random, out-of-range, infinite and NaN inputs, carrying State.
TEST(EvalClosedCentroid, PlainRowEqualsTheGeneralRun) {
  const std::string kept =
      "system s {\n  defuzzifier centroid exact\n"
      "  input a [0, 4] {\n    term lo triangle 0 1 2\n    term hi right_shoulder 1.5 3\n  }\n"
      "  input b [0, 1] {\n    term on trapezoid 0.2 0.4 0.6 0.8 height 0.9\n  }\n"
      "  output y [0, 2] {\n    clamp\n    term p rectangle -1 0.8\n"
      "    term q trapezoid 0.6 1 1.2 2.5 height 0.6\n    default previous or 2.5\n  }\n"
      "  output z [0, 2] {\n    clamp\n    term r triangle 0 1 2\n    default 2.5\n  }\n"
      "  rules {\n    if a is lo and b is on then y is p\n    if a is hi then y is q with 0.8\n"
      "    if b is on then z is r\n  }\n}\n";
  const std::vector<Model> models =
      test_support::ShippedModelsAnd({"traversability_table2.rules", "traversability.rules"}, kept);
  ASSERT_FALSE(HasFailure());
  std::mt19937_64 rng(5);
  for (const Model& model : models) {
    CompileResult r = Compile(model);
    ASSERT_TRUE(r.ok);
    const Program& p = r.program;
    ASSERT_TRUE(p.data().plain_row) << model.source_name;
    const std::size_t ni = p.num_inputs(), no = p.num_outputs();
    Scratch scratch(p);
    State fast_state(p), general_state(p);
    std::vector<double> in(ni), out(no);
    for (int row = 0; row < 400; ++row) {
      for (std::size_t i = 0; i < ni; ++i) {
        const VariableInfo& v = p.inputs()[i];
        const int k = static_cast<int>(rng() % 10);
        in[i] = k == 0   ? std::nan("")
                : k == 1 ? -std::numeric_limits<double>::infinity()
                : k == 2 ? v.max + 1.0
                         : std::uniform_real_distribution<double>(v.min, v.max)(rng);
      }
      Evaluate(p, in.data(), out.data(), scratch, &fast_state);
      const Explanation e = Explain(p, in.data(), &general_state);
      for (std::size_t o = 0; o < no; ++o) {
        ASSERT_TRUE(SameBits(out[o], e.outputs[o].value))
            << model.source_name << " row " << row << " output " << o << ": " << out[o] << " vs "
            << e.outputs[o].value;
      }
    }
  }
}

}  // namespace
}  // namespace terrafis::fis
