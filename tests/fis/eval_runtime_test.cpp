// Runtime behaviour of the evaluator: batch equals row by row, threads share one program, NaN and
// out-of-range inputs, clamping, what an output returns when no rule fired (default, previous
// value kept in the caller's State), and the content of Explain().
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <thread>

#include "eval_models.h"
#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"

namespace terrafis::fis {
namespace {

using testing::ChainedModel;
using testing::Table2Model;

Program CompileOk(const Model& m) {
  CompileResult r = Compile(m);
  EXPECT_TRUE(r.ok) << FormatAll(r.diagnostics);
  return r.program;
}

std::vector<double> RandomRows(std::size_t rows, std::size_t columns, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.1, 1.1);  // some rows outside the ranges
  std::vector<double> v(rows * columns);
  for (double& x : v) x = u(rng);
  return v;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(EvalRuntime, BatchEqualsSingleRows) {
  for (int resolution : {0, 100}) {
    const Program p = CompileOk(ChainedModel(resolution));
    const std::size_t rows = 500;
    const std::vector<double> in = RandomRows(rows, p.num_inputs(), 7);
    std::vector<double> batch(rows * p.num_outputs()), single(p.num_outputs());
    Scratch scratch(p);
    EvaluateBatch(p, in.data(), rows, batch.data(), scratch);
    Scratch other(p);
    for (std::size_t r = 0; r < rows; ++r) {
      Evaluate(p, in.data() + r * p.num_inputs(), single.data(), other);
      for (std::size_t o = 0; o < p.num_outputs(); ++o) {
        ASSERT_TRUE(SameBits(single[o], batch[r * p.num_outputs() + o])) << "row " << r;
      }
    }
  }
}

// EvaluateBatch() evaluates eligible programs 8 rows at a time (vectorised); every row must still
// give the bits of Evaluate(): the shipped traversability files, and triangles and shoulders
// (whose degrees the batch path computes as trapezoids), at random inputs, at every vertex and
// 1e-6 around it, NaN, infinities and out-of-range values, with a row count that leaves a short
// last block, and an output that keeps its previous value (State carries from row to row).
TEST(EvalRuntime, BatchOfLanesEqualsSingleRowsBitForBit) {
  const std::string shapes =
      "system s {\n  defuzzifier centroid exact\n"
      "  input a [0, 10] {\n    term L left_shoulder 2 4\n    term M triangle 3 5 7\n"
      "    term H right_shoulder 6 8\n    term T trapezoid 1 2 2 9 height 0.8\n  }\n"
      "  input b [0, 10] {\n    term L triangle 0 0 5\n    term H triangle 5 10 10\n  }\n"
      "  output y [0, 1] {\n    term A triangle 0 0.2 0.5\n    term B trapezoid 0.3 0.5 0.6 0.9\n"
      "    term C triangle 0.6 1 1\n    default previous or 0.25\n  }\n"
      "  rules {\n    if a is L and b is L then y is A\n    if a is M then y is B with 0.7\n"
      "    if a is H and b is H then y is C\n    if a is T and b is H then y is B\n  }\n}\n";
  std::vector<Model> models;
  for (const char* file : {"traversability_table2.rules", "traversability.rules"}) {
    const RulesFile f = ReadRulesFile(std::string(TERRAFIS_SOURCE_DIR) + "/rules/" + file);
    ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
    models.push_back(f.model());
  }
  const RulesFile f = ParseRules(shapes, "shapes.rules");
  ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
  models.push_back(f.model());
  for (const Model& model : models) {
    const Program p = CompileOk(model);
    const std::size_t ni = p.num_inputs(), no = p.num_outputs();
    std::vector<double> special = {std::nan(""), std::numeric_limits<double>::infinity(),
                                   -std::numeric_limits<double>::infinity(), -3.0, 42.0};
    for (const System& system : model.systems) {
      for (const Variable& v : system.inputs) {
        for (const Term& t : v.terms) {
          for (double x : t.params) {
            for (double d : {0.0, 0.99e-6, -0.99e-6, 1.01e-6, -1.01e-6}) special.push_back(x + d);
          }
        }
      }
    }
    std::mt19937_64 rng(11);
    const std::size_t rows = 8 * 64 + 5;
    std::vector<double> in(rows * ni);
    for (std::size_t r = 0; r < rows; ++r) {
      for (std::size_t i = 0; i < ni; ++i) {
        const VariableInfo& info = p.inputs()[i];
        in[r * ni + i] = r % 3 == 0 ? special[rng() % special.size()]
                                    : std::uniform_real_distribution<double>(info.min - 0.1,
                                                                             info.max + 0.1)(rng);
      }
    }
    std::vector<double> batch(rows * no), single(no);
    Scratch scratch(p), other(p);
    State batch_state(p), single_state(p);
    EvaluateBatch(p, in.data(), rows, batch.data(), scratch, &batch_state);
    for (std::size_t r = 0; r < rows; ++r) {
      Evaluate(p, in.data() + r * ni, single.data(), other, &single_state);
      for (std::size_t o = 0; o < no; ++o) {
        ASSERT_TRUE(SameBits(single[o], batch[r * no + o]))
            << model.source_name << " row " << r << " output " << o << ": " << single[o] << " vs "
            << batch[r * no + o];
      }
    }
  }
}

TEST(EvalRuntime, EightThreadsGiveIdenticalResults) {
  const Program p = CompileOk(ChainedModel(0));
  const std::size_t rows = 2000;
  const std::vector<double> in = RandomRows(rows, p.num_inputs(), 11);
  std::vector<double> reference(rows * p.num_outputs());
  {
    Scratch scratch(p);
    EvaluateBatch(p, in.data(), rows, reference.data(), scratch);
  }
  std::vector<std::vector<double>> results(8, std::vector<double>(reference.size()));
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      Scratch scratch(p);  // one per thread; the program is shared
      for (int pass = 0; pass < 5; ++pass) {
        for (std::size_t r = 0; r < rows; ++r) {
          Evaluate(p, in.data() + r * p.num_inputs(), results[t].data() + r * p.num_outputs(),
                   scratch);
        }
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (int t = 0; t < 8; ++t) {
    for (std::size_t i = 0; i < reference.size(); ++i) {
      ASSERT_TRUE(SameBits(results[t][i], reference[i])) << "thread " << t << " value " << i;
    }
  }
}

TEST(EvalRuntime, NaNInputMakesWhatDependsOnItNaN) {
  const Program p = CompileOk(ChainedModel(0));
  Scratch scratch(p);
  double out[2];
  // small_rocks NaN: roughness reads it, and traversability reads roughness.
  const double a[4] = {std::nan(""), 0.1, 0.9, 0.1};
  Evaluate(p, a, out, scratch);
  EXPECT_TRUE(std::isnan(out[0]));
  EXPECT_TRUE(std::isnan(out[1]));
  // slope NaN: only traversability depends on it.
  const double b[4] = {0.1, 0.1, 0.9, std::nan("")};
  Evaluate(p, b, out, scratch);
  EXPECT_FALSE(std::isnan(out[0]));
  EXPECT_TRUE(std::isnan(out[1]));
}

TEST(EvalRuntime, NaNInputIgnoresDefaultAndPreviousValue) {
  Model m = Table2Model(0);
  m.systems[0].outputs[0].default_value = 2.0;
  m.systems[0].outputs[0].lock_previous = true;
  const Program p = CompileOk(m);
  Scratch scratch(p);
  State state(p);
  double out = 0;
  const double good[2] = {0.1, 0.1};
  Evaluate(p, good, &out, scratch, &state);
  EXPECT_NEAR(out, 76.0 / 9.0, 1e-12);
  const double bad[2] = {std::nan(""), 0.1};
  Evaluate(p, bad, &out, scratch, &state);
  EXPECT_TRUE(std::isnan(out));
  EXPECT_NEAR(state.previous()[0], 76.0 / 9.0, 1e-12);  // NaN is not kept as the previous value
}

TEST(EvalRuntime, OutOfRangeInputsFollowTheMembershipFunctions) {
  Model m = Table2Model(0);
  // slope -0.5 is outside [0, 1], but FLAT (0 0 0.2 0.4) has a vertical left side at 0: it is 0
  // below it, so no rule fires there.
  m.systems[0].outputs[0].default_value = -1;
  {
    const Program p = CompileOk(m);
    Scratch scratch(p);
    double out;
    const double in[2] = {-0.5, 0.1};
    Evaluate(p, in, &out, scratch);
    EXPECT_EQ(out, -1.0);
  }
  // Clamped, -0.5 reads as 0: FLAT is 1 and the system answers as for slope 0.
  m.systems[0].inputs[0].clamp = true;
  const Program p = CompileOk(m);
  Scratch scratch(p);
  double out;
  const double in[2] = {-0.5, 0.1};
  Evaluate(p, in, &out, scratch);
  EXPECT_NEAR(out, 76.0 / 9.0, 1e-12);
}

TEST(EvalRuntime, ClampedOutput) {
  Model m = Table2Model(0);
  m.systems[0].outputs[0].default_value = 42.0;  // outside 0..10
  m.systems[0].outputs[0].clamp = true;
  const Program p = CompileOk(m);
  Scratch scratch(p);
  double out;
  const double in[2] = {1.5, 1.5};
  Evaluate(p, in, &out, scratch);
  EXPECT_EQ(out, 10.0);
}

TEST(EvalRuntime, NoRuleFiredKeepsThePreviousValueInTheCallersState) {
  Model m = Table2Model(0);
  m.systems[0].outputs[0].default_value = -1.0;
  m.systems[0].outputs[0].lock_previous = true;
  const Program p = CompileOk(m);
  Scratch scratch(p);
  State state(p);
  double out;
  const double none[2] = {1.5, 1.5};  // no rule fires
  Evaluate(p, none, &out, scratch, &state);
  EXPECT_EQ(out, -1.0);  // no previous value yet: the default
  const double high[2] = {0.1, 0.1};
  Evaluate(p, high, &out, scratch, &state);
  EXPECT_NEAR(out, 76.0 / 9.0, 1e-12);
  Evaluate(p, none, &out, scratch, &state);
  EXPECT_NEAR(out, 76.0 / 9.0, 1e-12);  // the previous value
  Evaluate(p, none, &out, scratch);     // without a state: the default
  EXPECT_EQ(out, -1.0);
  state.Reset();
  Evaluate(p, none, &out, scratch, &state);
  EXPECT_EQ(out, -1.0);
  // In a batch the state carries from row to row.
  const double rows[6] = {0.1, 0.1, 1.5, 1.5, 1.5, 1.5};
  double outs[3];
  State batch_state(p);
  EvaluateBatch(p, rows, 3, outs, scratch, &batch_state);
  EXPECT_NEAR(outs[1], 76.0 / 9.0, 1e-12);
  EXPECT_NEAR(outs[2], 76.0 / 9.0, 1e-12);
}

TEST(EvalRuntime, ExplainReportsDegreesRulesAndTheAggregatedSet) {
  Model m = Table2Model(10);
  for (std::size_t i = 0; i < m.systems[0].blocks[0].rules.size(); ++i) {
    m.systems[0].blocks[0].rules[i].text = "rule " + std::to_string(i);
  }
  const Program p = CompileOk(m);
  const double in[2] = {0.3, 0.1};  // FLAT = SLOPED = 0.5, SMOOTH = 1
  const Explanation e = Explain(p, in);
  ASSERT_EQ(e.inputs.size(), 2u);
  EXPECT_EQ(e.inputs[0].variable, "slope");
  EXPECT_EQ(e.inputs[0].value, 0.3);
  ASSERT_EQ(e.inputs[0].degrees.size(), 3u);
  EXPECT_EQ(e.inputs[0].degrees[0].first, "FLAT");
  EXPECT_NEAR(e.inputs[0].degrees[0].second, 0.5, 1e-12);
  EXPECT_NEAR(e.inputs[0].degrees[1].second, 0.5, 1e-12);
  EXPECT_EQ(e.inputs[0].degrees[2].second, 0.0);
  EXPECT_EQ(e.inputs[1].degrees[0].second, 1.0);
  ASSERT_EQ(e.rules.size(), 9u);
  EXPECT_EQ(e.rules[0].system, "traversability");
  EXPECT_EQ(e.rules[0].block, "table2");
  EXPECT_EQ(e.rules[0].text, "rule 0");
  EXPECT_NEAR(e.rules[0].degree, 0.5, 1e-12);  // FLAT and SMOOTH
  EXPECT_NEAR(e.rules[3].degree, 0.5, 1e-12);  // SLOPED and SMOOTH
  EXPECT_EQ(e.rules[1].degree, 0.0);           // FLAT and ROUGH
  ASSERT_EQ(e.outputs.size(), 1u);
  const Explanation::OutputSet& o = e.outputs[0];
  EXPECT_EQ(o.variable, "traversability");
  EXPECT_FALSE(o.no_rule_fired);
  ASSERT_EQ(o.activations.size(), 3u);
  EXPECT_EQ(o.activations[0], (std::pair<std::string, double>("LOW", 0.0)));
  EXPECT_EQ(o.activations[2].first, "HIGH");
  EXPECT_NEAR(o.activations[2].second, 0.5, 1e-12);
  // The aggregated set at the 10 samples: HIGH clipped at 0.5 is 0.25 at 6.5, 0.5 from 7.5 on.
  ASSERT_EQ(o.samples.size(), 10u);
  EXPECT_NEAR(o.samples[6].first, 6.5, 1e-12);
  EXPECT_NEAR(o.samples[6].second, 0.25, 1e-12);
  EXPECT_NEAR(o.samples[7].second, 0.5, 1e-12);
  EXPECT_EQ(o.samples[5].second, 0.0);
  const double expected = (6.5 * 0.25 + (7.5 + 8.5 + 9.5) * 0.5) / 1.75;
  EXPECT_NEAR(o.value, expected, 1e-12);
}

TEST(EvalRuntime, CompileErrorsAreReported) {
  Model m = Table2Model(0);
  m.systems[0].blocks[0].conjunction = TNorm::kNone;
  m.systems[0].blocks[0].rules[0].pos = SourcePos{4, 9};
  m.systems[0].blocks[0].rules[0].antecedent.pos = SourcePos{4, 12};
  const CompileResult r = Compile(m);
  EXPECT_FALSE(r.ok);
  ASSERT_FALSE(r.diagnostics.empty());
  EXPECT_EQ(r.diagnostics[0].Header(),
            "table2:4:12: error: rule uses 'and' but rule block 'table2' has no conjunction");
}

}  // namespace
}  // namespace terrafis::fis
