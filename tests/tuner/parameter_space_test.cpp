// The reparametrisation: every box point gives valid membership functions, the inverse map
// recovers valid parameters, pinned sides stay, and selection by marks and patterns.
#include "terrafis/tuner/parameter_space.h"

#include <gtest/gtest.h>

#include <random>

namespace terrafis::tuner {
namespace {

fis::Term Trapezoid(std::string name, double a, double b, double c, double d, bool tune = true) {
  fis::Term t;
  t.name = std::move(name);
  t.type = fis::TermType::kTrapezoid;
  t.params = {a, b, c, d};
  t.tune = tune;
  return t;
}

// Table 2 of Howard et al. (2001) in the shape of rules/traversability_table2.rules (terms only:
// the parameter space does not look at rules).
fis::Model TableTwo() {
  fis::Model model;
  fis::System s;
  s.name = "traversability";
  fis::Variable roughness;
  roughness.name = "roughness";
  roughness.terms = {Trapezoid("SMOOTH", 0, 0, 0.25, 0.45),
                     Trapezoid("ROUGH", 0.25, 0.45, 0.55, 0.75),
                     Trapezoid("ROCKY", 0.55, 0.75, 1, 1)};
  fis::Variable slope;
  slope.name = "slope";
  slope.terms = {Trapezoid("FLAT", 0, 0, 0.15, 0.35), Trapezoid("SLOPED", 0.15, 0.35, 0.55, 0.75),
                 Trapezoid("STEEP", 0.55, 0.75, 1, 1, false)};
  fis::Variable out;
  out.name = "traversability";
  out.min = 0;
  out.max = 10;
  out.terms = {Trapezoid("LOW", 0, 0, 2, 4, false)};
  s.inputs = {roughness, slope};
  s.outputs = {out};
  model.systems.push_back(s);
  return model;
}

TEST(ParameterSpace, TuningMarksSelectTermsAndOpenSidesArePinned) {
  ParameterSpace space;
  std::string error;
  ASSERT_TRUE(ParameterSpace::Build(TableTwo(), {}, &space, &error)) << error;
  // SMOOTH: c d free; ROUGH: 4; ROCKY: a b; FLAT: c d; SLOPED: 4 (STEEP is not marked).
  EXPECT_EQ(space.dimension(), 2u + 4u + 2u + 2u + 4u);
  EXPECT_EQ(space.CoordinateName(0), "roughness.SMOOTH.c");
  EXPECT_EQ(space.CoordinateName(6), "roughness.ROCKY.a");
  EXPECT_EQ(space.terms().size(), 5u);
}

TEST(ParameterSpace, WithoutPinningEveryParameterMoves) {
  ParameterSpaceOptions options;
  options.pin_open_sides = false;
  ParameterSpace space;
  std::string error;
  ASSERT_TRUE(ParameterSpace::Build(TableTwo(), options, &space, &error)) << error;
  EXPECT_EQ(space.dimension(), 20u);
}

TEST(ParameterSpace, PatternsSelectInputTermsAndQualifiedNamesAnyTerm) {
  ParameterSpaceOptions options;
  options.patterns = {"roughness.*", "traversability.traversability.LOW"};
  ParameterSpace space;
  std::string error;
  ASSERT_TRUE(ParameterSpace::Build(TableTwo(), options, &space, &error)) << error;
  ASSERT_EQ(space.terms().size(), 4u);
  EXPECT_EQ(space.terms()[0].name, "roughness.SMOOTH");
  EXPECT_EQ(space.terms()[3].name, "traversability.traversability.LOW");
  EXPECT_TRUE(space.terms()[3].output);

  options.patterns = {"slope"};
  ASSERT_TRUE(ParameterSpace::Build(TableTwo(), options, &space, &error)) << error;
  EXPECT_EQ(space.terms().size(), 3u);  // a bare variable name selects all of its terms
  // An output is only reachable by its qualified name.
  options.patterns = {"traversability.*"};
  EXPECT_FALSE(ParameterSpace::Build(TableTwo(), options, &space, &error));
  EXPECT_EQ(error,
            "--params 'traversability.*' matches no term (input terms are named "
            "'variable.term', e.g. 'slope.FLAT'; any variable's terms 'system.variable.term')");
}

TEST(ParameterSpace, NothingToTune) {
  fis::Model model = TableTwo();
  for (auto& v : model.systems[0].inputs) {
    for (auto& t : v.terms) t.tune = false;
  }
  ParameterSpace space;
  std::string error;
  EXPECT_FALSE(ParameterSpace::Build(model, {}, &space, &error));
  EXPECT_EQ(error,
            "nothing to tune: no term or variable is marked 'tune' and no --params were given");
}

TEST(ParameterSpace, UntunableType) {
  fis::Model model = TableTwo();
  model.systems[0].inputs[0].terms[1].type = fis::TermType::kSigmoidDifference;
  ParameterSpace space;
  std::string error;
  EXPECT_FALSE(ParameterSpace::Build(model, {}, &space, &error));
  EXPECT_EQ(error,
            "term 'roughness.ROUGH' is a sigmoid_difference: the tuner moves trapezoid, triangle, "
            "left_shoulder, right_shoulder, rectangle, gaussian, bell, pi_shape, s_shape, z_shape, "
            "constant, linear and semi_ellipse terms");
}

TEST(ParameterSpace, RoundTripOfValidParameters) {
  const fis::Model model = TableTwo();
  ParameterSpace space;
  std::string error;
  ASSERT_TRUE(ParameterSpace::Build(model, {}, &space, &error));
  std::vector<std::string> adjusted;
  const std::vector<double> u = space.ToBox(model, &adjusted);
  EXPECT_TRUE(adjusted.empty());
  fis::Model back = model;
  space.Apply(u.data(), &back);
  for (std::size_t v = 0; v < 2; ++v) {
    for (std::size_t t = 0; t < 3; ++t) {
      const auto& want = model.systems[0].inputs[v].terms[t].params;
      const auto& got = back.systems[0].inputs[v].terms[t].params;
      for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(got[i], want[i], 1e-15) << v << t << i;
    }
  }
}

TEST(ParameterSpace, InvalidNominalIsMovedToTheNearestValid) {
  fis::Model model = TableTwo();
  model.systems[0].inputs[0].terms[1].params = {0.5, 0.3, 0.6, 1.2};  // out of order and range
  ParameterSpace space;
  std::string error;
  ASSERT_TRUE(ParameterSpace::Build(model, {}, &space, &error));
  std::vector<std::string> adjusted;
  const std::vector<double> u = space.ToBox(model, &adjusted);
  EXPECT_EQ(adjusted, std::vector<std::string>{"roughness.ROUGH"});
  space.Apply(u.data(), &model);
  EXPECT_EQ(model.systems[0].inputs[0].terms[1].params, (std::vector<double>{0.3, 0.5, 0.6, 1.0}));
}

// The property the issue asks for: no point the optimiser can propose, inside the box or
// outside it, gives an invalid membership function.
TEST(ParameterSpaceProperty, EveryPointGivesValidTerms) {
  fis::Model model = TableTwo();
  // Add the other tunable shapes, on an odd range, so that each mapping is exercised.
  fis::Variable odd;
  odd.name = "odd";
  odd.min = -3.7;
  odd.max = 12.1;
  auto add = [&](const char* name, fis::TermType type, std::vector<double> params) {
    fis::Term t;
    t.name = name;
    t.type = type;
    t.params = std::move(params);
    t.tune = true;
    odd.terms.push_back(t);
  };
  add("tri", fis::TermType::kTriangle, {-3.7, 0, 5});
  add("left", fis::TermType::kLeftShoulder, {0, 2});
  add("right", fis::TermType::kRightShoulder, {8, 12.1});
  add("rect", fis::TermType::kRectangle, {1, 3});
  add("pi", fis::TermType::kPiShape, {0, 1, 2, 3});
  add("s", fis::TermType::kSShape, {1, 4});
  add("z", fis::TermType::kZShape, {1, 4});
  add("gauss", fis::TermType::kGaussian, {4, 1.5});
  add("bell", fis::TermType::kBell, {4, 2, 3});
  add("trap", fis::TermType::kTrapezoid, {-3.7, -3.7, 12.1, 12.1});
  model.systems[0].inputs.push_back(odd);
  for (bool pin : {true, false}) {
    ParameterSpaceOptions options;
    options.pin_open_sides = pin;
    ParameterSpace space;
    std::string error;
    ASSERT_TRUE(ParameterSpace::Build(model, options, &space, &error)) << error;
    std::mt19937_64 generator(42);
    std::uniform_real_distribution<double> inside(0.0, 1.0), anywhere(-2.0, 3.0);
    std::vector<double> u(space.dimension());
    const double specials[] = {0.0, 1.0, 0.5, 1e-300, 1 - 1e-16};
    for (int trial = 0; trial < 20000; ++trial) {
      for (std::size_t i = 0; i < u.size(); ++i) {
        if (trial % 4 == 0) {
          u[i] = specials[generator() % 5];
        } else if (trial % 4 == 1) {
          u[i] = anywhere(generator);
        } else {
          u[i] = inside(generator);
        }
      }
      if (trial == 7) u[0] = std::numeric_limits<double>::quiet_NaN();
      fis::Model moved = model;
      space.Apply(u.data(), &moved);
      for (const TunedTerm& t : space.terms()) {
        const fis::Variable& v = moved.systems[t.system].inputs[t.variable];
        std::string why;
        ASSERT_TRUE(IsValidTerm(v.terms[t.term], v.min, v.max, &why))
            << t.name << " trial " << trial << ": " << why;
      }
    }
  }
}

TEST(ParameterSpace, IsValidTermRejectsDisorderAndRange) {
  std::string why;
  EXPECT_FALSE(IsValidTerm(Trapezoid("x", 0.2, 0.1, 0.3, 0.4), 0, 1, &why));
  EXPECT_EQ(why, "parameter 2 is below parameter 1");
  EXPECT_FALSE(IsValidTerm(Trapezoid("x", 0.2, 0.3, 0.4, 1.5), 0, 1, &why));
  EXPECT_EQ(why, "parameter 4 (1.500000) is outside the range");
  EXPECT_TRUE(IsValidTerm(Trapezoid("x", 0, 0, 1, 1), 0, 1, &why));
}

}  // namespace
}  // namespace terrafis::tuner
