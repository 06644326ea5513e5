// Mamdani evaluation against hand-computed values: Howard et al. (2001) Table 2 with exact and
// sampled centroid, chaining, and the compiler's view of inputs and outputs.
#include <gtest/gtest.h>

#include <cmath>

#include "eval_models.h"
#include "terrafis/fis/program.h"

namespace terrafis::fis {
namespace {

using testing::ChainedModel;
using testing::Table2Model;

double Eval1(const Program& p, std::vector<double> in) {
  Scratch scratch(p);
  std::vector<double> out(p.num_outputs());
  Evaluate(p, in.data(), out.data(), scratch);
  return out[0];
}

Program CompileOk(const Model& m) {
  CompileResult r = Compile(m);
  EXPECT_TRUE(r.ok) << FormatAll(r.diagnostics);
  return r.program;
}

TEST(EvalMamdani, ExactCentroidSingleFullRule) {
  // FLAT and SMOOTH at 1: only HIGH = trapezoid 6 8 10 10 on [0, 10]; centroid 76/9.
  const Program p = CompileOk(Table2Model(0));
  EXPECT_NEAR(Eval1(p, {0.1, 0.1}), 76.0 / 9.0, 1e-12);
}

TEST(EvalMamdani, ExactCentroidClippedHigh) {
  // slope 0.3: FLAT = SLOPED = 0.5; SMOOTH = 1 -> HIGH clipped at 0.5; centroid 173/21.
  const Program p = CompileOk(Table2Model(0));
  EXPECT_NEAR(Eval1(p, {0.3, 0.1}), 173.0 / 21.0, 1e-12);
}

TEST(EvalMamdani, ExactCentroidTwoClippedTerms) {
  // roughness 0.3: SMOOTH = ROUGH = 0.5 with FLAT = 1 -> HIGH and MEDIUM clipped at 0.5;
  // the union is a ramp 2..3 then 0.5 up to 10: centroid 281/45.
  const Program p = CompileOk(Table2Model(0));
  EXPECT_NEAR(Eval1(p, {0.1, 0.3}), 281.0 / 45.0, 1e-12);
}

TEST(EvalMamdani, ExactCentroidSymmetricMedium) {
  const Program p = CompileOk(Table2Model(0));
  EXPECT_NEAR(Eval1(p, {0.1, 0.5}), 5.0, 1e-12);
}

TEST(EvalMamdani, SampledCentroidMatchesHandSum) {
  // Resolution 10: samples at 0.5, 1.5, …, 9.5; HIGH there is 0.25, 0.75, 1, 1 from x = 6.5.
  const Program p = CompileOk(Table2Model(10));
  const double sxy = 6.5 * 0.25 + 7.5 * 0.75 + 8.5 + 9.5;
  EXPECT_NEAR(Eval1(p, {0.1, 0.1}), sxy / 3.0, 1e-12);
}

TEST(EvalMamdani, NoRuleFiredGivesDefault) {
  Model m = Table2Model(0);
  m.systems[0].outputs[0].default_value = 3.5;
  // Every input term is zero at 1.5 (outside every support).
  const Program p = CompileOk(m);
  EXPECT_EQ(Eval1(p, {1.5, 1.5}), 3.5);
  m.systems[0].outputs[0].default_value = std::nan("");
  const Program q = CompileOk(m);
  EXPECT_TRUE(std::isnan(Eval1(q, {1.5, 1.5})));
}

TEST(EvalMamdani, ChainedInputsAndOutputs) {
  const Program p = CompileOk(ChainedModel(0));
  ASSERT_EQ(p.num_inputs(), 4u);
  EXPECT_EQ(p.inputs()[0].name, "small_rocks");
  EXPECT_EQ(p.inputs()[1].name, "large_rocks");
  EXPECT_EQ(p.inputs()[2].name, "separation");
  EXPECT_EQ(p.inputs()[3].name, "slope");
  ASSERT_EQ(p.num_outputs(), 2u);
  EXPECT_EQ(p.outputs()[0].name, "roughness");
  EXPECT_EQ(p.outputs()[1].name, "traversability");
  // FEW FEW -> SMOOTH (trapezoid 0 0 0.2 0.4): centroid (0.2*0.1 + 0.1*(0.2+0.2/3))/0.3.
  Scratch scratch(p);
  double in[4] = {0.1, 0.1, 0.9, 0.1};
  double out[2];
  Evaluate(p, in, out, scratch);
  const double roughness = (0.2 * 0.1 + 0.1 * (0.2 + 0.2 / 3.0)) / 0.3;
  EXPECT_NEAR(out[0], roughness, 1e-12);
  // That roughness (0.1444…) is fully SMOOTH, slope 0.1 fully FLAT: traversability is HIGH.
  EXPECT_NEAR(out[1], 76.0 / 9.0, 1e-12);
}

}  // namespace
}  // namespace terrafis::fis
