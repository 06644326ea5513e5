// The maxima criteria from the highest term's plateau (PlateauMaxima in fis/src/eval.cpp): on
// random systems of concave output terms (triangles, trapezoids, shoulders, rectangles, ramps;
// heights below 1; supports cut by the range; near-vertical and vertical sides; two or three terms
// overlapping), mean, smallest and largest of maximum must have the bits the general polyline walk
// gives, on rows with random levels, near-ties (levels a few 1e-6 apart, at and around the path's
// margin), equal levels (plateaus that touch), one active term, levels at and near a term's height,
// levels at and near the term's value at a knot of the output, and no rule firing.
//
// The walk is reached by the same compiled program with its MaximaPlateau data removed (a copy of
// the program data, installed in another Program).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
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

bool SameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b));
}

// A value of term t at a knot of the output, as the compiled pieces hold it (0 when t has none).
double KnotValue(std::mt19937_64& rng, const detail::ProgramData& pd, int t) {
  std::vector<double> values;
  for (const detail::CInterval& in : pd.intervals) {
    for (int p = in.piece_begin; p < in.piece_end; ++p) {
      const detail::CPiece& piece = pd.pieces[p];
      if (piece.local_term != t) continue;
      values.push_back(piece.alpha);
      values.push_back(piece.alpha + piece.beta * (in.x1 - in.x0));
    }
  }
  return values.empty() ? 0.0 : values[rng() % values.size()];
}

std::vector<double> RowLevels(std::mt19937_64& rng, int row, const std::vector<Term>& terms,
                              const detail::ProgramData& pd) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::size_t n = terms.size();
  std::vector<double> h(n, 0.0);
  const std::size_t top = rng() % n;
  // Offsets around the path's margin (4e-6) and band (3e-6) and the 1e-6 tolerance.
  static const double kOffsets[] = {0.0,   1e-7, -1e-7, 1e-6,   -1e-6,   2.9e-6, -2.9e-6, 3e-6,
                                    -3e-6, 4e-6, -4e-6, 4.1e-6, -4.1e-6, 1e-5,   -1e-5,   1e-3};
  const double off = kOffsets[rng() % (sizeof kOffsets / sizeof kOffsets[0])];
  for (std::size_t i = 0; i < n; ++i) h[i] = u(rng) < 0.3 ? 0.0 : 0.8 * u(rng);
  switch (row % 8) {
    case 0:  // no rule fires: the default
      std::fill(h.begin(), h.end(), 0.0);
      break;
    case 1:  // one term alone
      std::fill(h.begin(), h.end(), 0.0);
      h[top] = 0.05 + 0.95 * u(rng);
      break;
    case 2:  // at or near the term's height
      h[top] = terms[top].height + off;
      break;
    case 3:  // at or near the term's value at a knot
      h[top] = KnotValue(rng, pd, static_cast<int>(top)) + off;
      break;
    case 4: {  // near-ties and equal levels
      h[top] = 0.2 + 0.8 * u(rng);
      h[(top + 1) % n] = h[top] - off;
      break;
    }
    case 5:  // a clear highest term
      h[top] = 0.85 + 0.15 * u(rng);
      break;
    default:
      break;
  }
  for (double& x : h) x = std::clamp(x, 0.0, 1.0);
  return h;
}

TEST(EvalMaximaPlateau, EqualsTheGeneralWalk) {
  std::mt19937_64 rng(20261222);
  const DefuzzifierType kTypes[] = {DefuzzifierType::kMeanOfMaximum,
                                    DefuzzifierType::kSmallestOfMaximum,
                                    DefuzzifierType::kLargestOfMaximum};
  int compared = 0, programs = 0, finite = 0;
  for (int config = 0; config < 600; ++config) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double lo = -2.0 + 4.0 * u(rng);
    const double hi = lo + 0.5 + 20.0 * u(rng);
    const int n = 1 + static_cast<int>(rng() % 6);
    const int span = config % 4 == 3 ? 3 : 2;
    const std::vector<Term> terms =
        test_support::RandomConcaveTerms(rng, n, span, lo, hi, {9, 0.4});
    const DefuzzifierType type = kTypes[config % 3];
    CompileResult r = Compile(LevelModel(terms, lo, hi, type));
    ASSERT_TRUE(r.ok) << FormatAll(r.diagnostics);
    const Program& fast = r.program;
    programs += fast.data().maxima_plateaus[0].ok;
    const Program walk = test_support::ReferenceProgram(fast);
    Scratch sf(fast), sw(walk);
    for (int row = 0; row < 400; ++row) {
      const std::vector<double> h = RowLevels(rng, row, terms, fast.data());
      double y_fast = 0, y_walk = 0;
      Evaluate(fast, h.data(), &y_fast, sf);
      Evaluate(walk, h.data(), &y_walk, sw);
      EXPECT_TRUE(SameBits(y_fast, y_walk))
          << "config " << config << " row " << row << ": " << y_fast << " vs " << y_walk;
      if (row % 8 == 0) {
        EXPECT_EQ(y_fast, -7.5);  // nothing fired: the default
      }
      finite += std::isfinite(y_walk);
      ++compared;
    }
  }
  // Most random systems take the path (the others: terms cut into two parts by the range).
  EXPECT_GT(programs, 500);
  EXPECT_GT(finite, compared / 2);
}

// Neighbouring triangles that sum to 1 (a partition, as most rule files write them) at levels
// that sum to 1, as one input at full degree and the other between two terms give them: the lower
// term's clip point then falls on the higher term's side one rounding away from its level. Levels
// that sum to 1 + off move that point to h - off, across the 1e-6 tolerance of the walk's test
// (off a little below, at and a little above 1e-6); the path must keep the walk's bits there, with
// and without a third term active elsewhere.
TEST(EvalMaximaPlateau, NeighboursThatSumToOneEqualTheWalk) {
  std::mt19937_64 rng(1222);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const DefuzzifierType kTypes[] = {DefuzzifierType::kMeanOfMaximum,
                                    DefuzzifierType::kSmallestOfMaximum,
                                    DefuzzifierType::kLargestOfMaximum};
  static const double kOffsets[] = {0.0,   1e-7,  -1e-7,     9.99e-7,    -9.99e-7,
                                    1e-6,  -1e-6, 1.0001e-6, -1.0001e-6, 2e-6,
                                    -2e-6, 1e-5,  -1e-5,     1e-16,      -1e-16};
  int compared = 0;
  for (int config = 0; config < 300; ++config) {
    const int n = 3 + static_cast<int>(rng() % 4);
    const double lo = -1.0 - u(rng), hi = 1.0 + 3.0 * u(rng);
    std::vector<double> q(n);
    for (double& x : q) x = lo + (hi - lo) * u(rng);
    std::sort(q.begin(), q.end());
    std::vector<Term> terms;
    for (int i = 0; i < n; ++i) {
      const double a = i == 0 ? q[0] : q[i - 1], d = i == n - 1 ? q[n - 1] : q[i + 1];
      terms.push_back(MakeTerm("t" + std::to_string(i), TermType::kTriangle, {a, q[i], d}));
    }
    CompileResult r = Compile(LevelModel(terms, lo, hi, kTypes[config % 3]));
    ASSERT_TRUE(r.ok) << FormatAll(r.diagnostics);
    const Program& fast = r.program;
    ASSERT_TRUE(fast.data().maxima_plateaus[0].ok) << "config " << config;
    const Program walk = test_support::ReferenceProgram(fast);
    Scratch sf(fast), sw(walk);
    for (int row = 0; row < 200; ++row) {
      std::vector<double> h(n, 0.0);
      const int t = static_cast<int>(rng() % (n - 1));
      const int top = t + static_cast<int>(rng() % 2);
      const double level = 0.5 + 1e-4 + (0.5 - 2e-4) * u(rng);
      const double off = kOffsets[rng() % (sizeof kOffsets / sizeof kOffsets[0])];
      h[top] = level;
      h[top == t ? t + 1 : t] = 1.0 - level + off;
      if (n > 3 && row % 4 == 0) {  // a third term, away from the pair
        const int far = top + 2 < n ? n - 1 : 0;
        if (far != t && far != t + 1) h[far] = 0.1 * u(rng);
      }
      double y_fast = 0, y_walk = 0;
      Evaluate(fast, h.data(), &y_fast, sf);
      Evaluate(walk, h.data(), &y_walk, sw);
      ASSERT_TRUE(SameBits(y_fast, y_walk)) << "config " << config << " row " << row << ": "
                                            << y_fast << " vs " << y_walk << " (off " << off << ")";
      ++compared;
    }
  }
  EXPECT_EQ(compared, 300 * 200);
}

// The shipped max-criterion systems take the path, and on random rows (with NaN and out-of-range
// inputs) give the walk's bits.
TEST(EvalMaximaPlateau, ShippedSystemsEqualTheWalk) {
  std::mt19937_64 rng(7);
  for (const char* file :
       {"motion_scoring.rules", "motion_steering.rules", "motion_steering_avoid.rules"}) {
    const RulesFile f = ReadRulesFile(std::string(TERRAFIS_SOURCE_DIR) + "/rules/" + file);
    ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
    CompileResult r = Compile(f.model());
    ASSERT_TRUE(r.ok);
    const Program& fast = r.program;
    bool any = false;
    for (const detail::MaximaPlateau& mp : fast.data().maxima_plateaus) any |= mp.ok;
    EXPECT_TRUE(any) << file;
    const Program walk = test_support::ReferenceProgram(fast);
    const std::size_t ni = fast.num_inputs(), no = fast.num_outputs();
    Scratch sf(fast), sw(walk);
    std::vector<double> in(ni), yf(no), yw(no);
    for (int row = 0; row < 20000; ++row) {
      for (std::size_t i = 0; i < ni; ++i) {
        const VariableInfo& v = fast.inputs()[i];
        const int k = static_cast<int>(rng() % 40);
        // Inputs on a grid of the terms' breakpoints (ties, one active term) now and then.
        in[i] = k == 0   ? std::nan("")
                : k == 1 ? v.max + 1.0
                : k < 10 ? v.min + (v.max - v.min) * static_cast<double>(rng() % 41) / 40.0
                         : std::uniform_real_distribution<double>(v.min, v.max)(rng);
      }
      Evaluate(fast, in.data(), yf.data(), sf);
      Evaluate(walk, in.data(), yw.data(), sw);
      for (std::size_t o = 0; o < no; ++o) {
        ASSERT_TRUE(SameBits(yf[o], yw[o]))
            << file << " row " << row << " output " << o << ": " << yf[o] << " vs " << yw[o];
      }
    }
  }
}

// Evaluate() and EvaluateBatch() of a plain_maxima_row program (RunPlainMaximaRow) give the bits
// of the general Run(), which Explain() takes: on the shipped max-criterion files and on a system
// of two outputs that keeps its previous value, clamps and has a default, at random,
// out-of-range, infinite and NaN inputs, carrying State.
TEST(EvalMaximaPlateau, PlainMaximaRowEqualsTheGeneralRun) {
  const std::string kept =
      "system s {\n  defuzzifier mom exact\n"
      "  input a [0, 4] {\n    term lo triangle 0 1 2\n    term hi right_shoulder 1.5 3\n  }\n"
      "  input b [0, 1] {\n    term on trapezoid 0.2 0.4 0.6 0.8 height 0.9\n  }\n"
      "  output y [0, 2] {\n    clamp\n    term p rectangle -1 0.8\n"
      "    term q trapezoid 0.6 1 1.2 2.5 height 0.6\n    default previous or 2.5\n  }\n"
      "  output z [0, 2] {\n    defuzzifier lom exact\n"
      "    term r triangle 0 1 2\n    term s triangle 1 2 2\n    default 2.5\n  }\n"
      "  rules {\n    if a is lo and b is on then y is p\n    if a is hi then y is q\n"
      "    if b is on then z is r\n    if a is hi and b is on then z is s\n  }\n}\n";
  const std::vector<Model> models = test_support::ShippedModelsAnd(
      {"motion_scoring.rules", "motion_steering.rules", "motion_steering_avoid.rules"}, kept);
  ASSERT_FALSE(HasFailure());
  std::mt19937_64 rng(9);
  for (const Model& model : models) {
    CompileResult r = Compile(model);
    ASSERT_TRUE(r.ok) << FormatAll(r.diagnostics);
    const Program& p = r.program;
    ASSERT_TRUE(p.data().plain_maxima_row) << model.source_name;
    const std::size_t ni = p.num_inputs(), no = p.num_outputs();
    constexpr int kRows = 2000;
    Scratch scratch(p);
    State fast_state(p), batch_state(p), general_state(p);
    std::vector<double> in(ni * kRows), out(no), batch(no * kRows);
    for (std::size_t k = 0; k < in.size(); ++k) {
      const VariableInfo& v = p.inputs()[k % ni];
      const int kind = static_cast<int>(rng() % 12);
      in[k] = kind == 0   ? std::nan("")
              : kind == 1 ? -std::numeric_limits<double>::infinity()
              : kind == 2 ? v.max + 1.0
              : kind == 3 ? v.min + (v.max - v.min) * static_cast<double>(rng() % 21) / 20.0
                          : std::uniform_real_distribution<double>(v.min, v.max)(rng);
    }
    EvaluateBatch(p, in.data(), kRows, batch.data(), scratch, &batch_state);
    for (int row = 0; row < kRows; ++row) {
      Evaluate(p, in.data() + row * ni, out.data(), scratch, &fast_state);
      const Explanation e = Explain(p, in.data() + row * ni, &general_state);
      for (std::size_t o = 0; o < no; ++o) {
        ASSERT_TRUE(SameBits(out[o], e.outputs[o].value))
            << model.source_name << " row " << row << " output " << o << ": " << out[o] << " vs "
            << e.outputs[o].value;
        ASSERT_TRUE(SameBits(batch[row * no + o], out[o]))
            << model.source_name << " row " << row << " output " << o << " (batch)";
      }
    }
  }
}

// Rule tables (RuleGrid in fis/src/eval.cpp): the clip levels from the pairs of degrees above zero
// give the bits of the rule-by-rule levels (the same program with its RuleGrid data removed), on
// the shipped 5 x 5 tables, at random inputs, inputs on the terms' breakpoints, out of range and
// NaN; and a table with a rule missing or a weight is not a grid.
TEST(EvalRuleGrid, EqualsTheRuleLoop) {
  std::mt19937_64 rng(11);
  for (const char* file : {"motion_steering.rules", "motion_steering_avoid.rules"}) {
    const RulesFile f = ReadRulesFile(std::string(TERRAFIS_SOURCE_DIR) + "/rules/" + file);
    ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
    CompileResult r = Compile(f.model());
    ASSERT_TRUE(r.ok);
    const Program& grid = r.program;
    ASSERT_EQ(grid.data().rule_grids.size(), 1u);
    EXPECT_TRUE(grid.data().rule_grids[0].ok) << file;
    const Program loop = test_support::ReferenceProgram(grid);
    const std::size_t ni = grid.num_inputs(), no = grid.num_outputs();
    Scratch sg(grid), sl(loop);
    std::vector<double> in(ni), yg(no), yl(no);
    for (int row = 0; row < 50000; ++row) {
      for (std::size_t i = 0; i < ni; ++i) {
        const VariableInfo& v = grid.inputs()[i];
        const int k = static_cast<int>(rng() % 40);
        in[i] = k == 0   ? std::nan("")
                : k == 1 ? v.min - 1.0
                : k < 12 ? -0.3 + 0.6 * static_cast<double>(rng() % 61) / 60.0
                         : std::uniform_real_distribution<double>(v.min, v.max)(rng);
      }
      Evaluate(grid, in.data(), yg.data(), sg);
      Evaluate(loop, in.data(), yl.data(), sl);
      for (std::size_t o = 0; o < no; ++o) {
        ASSERT_TRUE(SameBits(yg[o], yl[o]))
            << file << " row " << row << " output " << o << ": " << yg[o] << " vs " << yl[o];
      }
    }
  }
  const RulesFile f =
      ReadRulesFile(std::string(TERRAFIS_SOURCE_DIR) + "/rules/motion_steering.rules");
  ASSERT_TRUE(f.ok());
  Model missing = f.model();
  missing.systems[0].blocks[0].rules.pop_back();
  CompileResult rm = Compile(missing);
  ASSERT_TRUE(rm.ok);
  EXPECT_FALSE(rm.program.data().rule_grids[0].ok);
  Model weighted = f.model();
  weighted.systems[0].blocks[0].rules[3].weight = 0.5;
  CompileResult rw = Compile(weighted);
  ASSERT_TRUE(rw.ok);
  EXPECT_FALSE(rw.program.data().rule_grids[0].ok);
}

}  // namespace
}  // namespace terrafis::fis
