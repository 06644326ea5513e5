// UpdateTermParameters(): a compiled program given new term parameters evaluates bit for bit like a
// freshly compiled program of the tuned model (random parameters, random inputs, every defuzzifier
// form the shipped traversability files can take), leaves copies of itself alone
// (copy-on-write), and refuses models whose term layout differs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"

namespace terrafis::fis {
namespace {

Model LoadModel(const std::string& name) {
  const RulesFile file = ReadRulesFile(std::string(TERRAFIS_SOURCE_DIR) + "/rules/" + name);
  EXPECT_TRUE(file.ok()) << FormatAll(file.diagnostics());
  return file.model();
}

Program CompileOk(const Model& m) {
  CompileResult r = Compile(m);
  EXPECT_TRUE(r.ok) << FormatAll(r.diagnostics);
  return r.program;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every trapezoid of every variable moved to four random ordered points around its range; some
// points coincide with a neighbour (shoulders, triangles, zero-width sides are degenerate knots
// the exact integration must handle) and some fall outside the range.
void Randomise(Model* model, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto move = [&](Variable& v) {
    const double span = v.max - v.min;
    for (Term& t : v.terms) {
      if (t.type != TermType::kTrapezoid) continue;
      for (double& x : t.params) x = v.min - 0.1 * span + 1.2 * span * unit(rng);
      std::sort(t.params.begin(), t.params.end());
      for (std::size_t i = 1; i < t.params.size(); ++i) {
        if (unit(rng) < 0.15) t.params[i] = t.params[i - 1];
      }
    }
  };
  for (System& s : model->systems) {
    for (Variable& v : s.inputs) move(v);
    for (Variable& v : s.outputs) move(v);
  }
}

void SetDefuzzifier(Model* model, DefuzzifierType type, int resolution) {
  for (System& s : model->systems) {
    for (Variable& v : s.outputs) {
      v.defuzzifier.type = type;
      v.defuzzifier.resolution = resolution;
    }
  }
}

// Rows over the inputs' ranges and a little beyond, with a NaN in every 37th value.
std::vector<double> RandomInputs(const Program& p, std::size_t rows, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> in(rows * p.num_inputs());
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t i = 0; i < p.num_inputs(); ++i) {
      const VariableInfo& v = p.inputs()[i];
      const double span = v.max - v.min;
      in[r * p.num_inputs() + i] = (r * p.num_inputs() + i) % 37 == 36
                                       ? std::numeric_limits<double>::quiet_NaN()
                                       : v.min - 0.1 * span + 1.2 * span * unit(rng);
    }
  }
  return in;
}

std::vector<double> EvaluateAll(const Program& p, const std::vector<double>& in) {
  const std::size_t rows = in.size() / p.num_inputs();
  std::vector<double> out(rows * p.num_outputs());
  Scratch scratch(p);
  EvaluateBatch(p, in.data(), rows, out.data(), scratch);
  return out;
}

void ExpectSameOutputs(const std::vector<double>& expected, const std::vector<double>& actual,
                       const std::string& what) {
  ASSERT_EQ(expected.size(), actual.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    ASSERT_TRUE(SameBits(expected[i], actual[i]))
        << what << ": value " << i << " is " << actual[i] << ", compiled afresh " << expected[i];
  }
}

struct Case {
  const char* file;
  DefuzzifierType defuzzifier;
  int resolution;
};

class UpdateTermParametersTest : public ::testing::TestWithParam<Case> {};

TEST_P(UpdateTermParametersTest, EvaluatesLikeAFreshCompile) {
  const Case c = GetParam();
  Model model = LoadModel(c.file);
  SetDefuzzifier(&model, c.defuzzifier, c.resolution);
  Program program = CompileOk(model);
  // One scratch for every update: the layout must not change under it.
  Scratch scratch(program);
  std::mt19937_64 rng(2001);
  int updated = 0;
  for (int trial = 0; trial < 60; ++trial) {
    Model tuned = model;
    Randomise(&tuned, rng);
    const std::vector<double> in = RandomInputs(program, 200, rng);
    const std::vector<double> before = EvaluateAll(program, in);
    const Program fresh = CompileOk(tuned);
    if (!UpdateTermParameters(program, tuned)) {
      // Only the polyline of the non-centroid exact defuzzifiers can outgrow the compiled layout;
      // the program must then be exactly as it was.
      ASSERT_TRUE(c.resolution == 0 && c.defuzzifier != DefuzzifierType::kCentroid)
          << "trial " << trial;
      ExpectSameOutputs(before, EvaluateAll(program, in), "refused update");
      continue;
    }
    ++updated;
    const std::string what = std::string(c.file) + " trial " + std::to_string(trial);
    ExpectSameOutputs(EvaluateAll(fresh, in), EvaluateAll(program, in), what);
    std::vector<double> with_old_scratch(in.size() / program.num_inputs() * program.num_outputs());
    EvaluateBatch(program, in.data(), in.size() / program.num_inputs(), with_old_scratch.data(),
                  scratch);
    ExpectSameOutputs(EvaluateAll(fresh, in), with_old_scratch, what + " (scratch kept)");
    // The program's model records the parameters it evaluates.
    for (std::size_t s = 0; s < tuned.systems.size(); ++s) {
      for (std::size_t v = 0; v < tuned.systems[s].inputs.size(); ++v) {
        for (std::size_t t = 0; t < tuned.systems[s].inputs[v].terms.size(); ++t) {
          ASSERT_EQ(program.model().systems[s].inputs[v].terms[t].params,
                    tuned.systems[s].inputs[v].terms[t].params);
        }
      }
      for (std::size_t v = 0; v < tuned.systems[s].outputs.size(); ++v) {
        for (std::size_t t = 0; t < tuned.systems[s].outputs[v].terms.size(); ++t) {
          ASSERT_EQ(program.model().systems[s].outputs[v].terms[t].params,
                    tuned.systems[s].outputs[v].terms[t].params);
        }
      }
    }
  }
  EXPECT_GT(updated, 30);
}

INSTANTIATE_TEST_SUITE_P(
    Traversability, UpdateTermParametersTest,
    ::testing::Values(Case{"traversability.rules", DefuzzifierType::kCentroid, 0},
                      Case{"traversability_table2.rules", DefuzzifierType::kCentroid, 0},
                      Case{"traversability.rules", DefuzzifierType::kCentroid, 100},
                      Case{"traversability_table2.rules", DefuzzifierType::kCentroid, 100},
                      Case{"traversability_table2.rules", DefuzzifierType::kBisector, 0},
                      Case{"traversability_table2.rules", DefuzzifierType::kMeanOfMaximum, 0},
                      Case{"traversability.rules", DefuzzifierType::kBisector, 100}),
    [](const ::testing::TestParamInfo<Case>& info) {
      std::string name = info.param.file;
      name = name.substr(0, name.find('.'));
      name += std::string("_") + ToString(info.param.defuzzifier) + "_" +
              (info.param.resolution ? std::to_string(info.param.resolution) : "exact");
      for (char& ch : name) {
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      }
      return name;
    });

TEST(UpdateTermParameters, CopiesKeepTheirParameters) {
  const Model model = LoadModel("traversability.rules");
  Program program = CompileOk(model);
  const Program copy = program;  // shares the compiled data, as another thread's copy would
  std::mt19937_64 rng(7);
  Model tuned = model;
  Randomise(&tuned, rng);
  const std::vector<double> in = RandomInputs(program, 300, rng);
  const std::vector<double> original = EvaluateAll(copy, in);
  ASSERT_TRUE(UpdateTermParameters(program, tuned));
  ExpectSameOutputs(original, EvaluateAll(copy, in), "copy after the update");
  ExpectSameOutputs(EvaluateAll(CompileOk(tuned), in), EvaluateAll(program, in), "updated");
  EXPECT_EQ(copy.model().systems[0].inputs[0].terms[0].params,
            model.systems[0].inputs[0].terms[0].params);
  // The randomised parameters differ from the shipped ones, so the comparison above can fail.
  const std::vector<double> a = EvaluateAll(copy, in), b = EvaluateAll(program, in);
  int differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differing += SameBits(a[i], b[i]) ? 0 : 1;
  EXPECT_GT(differing, 0);
}

TEST(UpdateTermParameters, RefusesAnotherTermLayout) {
  const Model model = LoadModel("traversability_table2.rules");
  Program program = CompileOk(model);
  std::mt19937_64 rng(3);
  const std::vector<double> in = RandomInputs(program, 100, rng);
  const std::vector<double> original = EvaluateAll(program, in);

  Model fewer_terms = model;
  fewer_terms.systems[0].inputs[0].terms.pop_back();
  EXPECT_FALSE(UpdateTermParameters(program, fewer_terms));

  Model other_type = model;
  Term& t = other_type.systems[0].inputs[1].terms[1];
  t.type = TermType::kTriangle;
  t.params = {0.2, 0.4, 0.6};
  EXPECT_FALSE(UpdateTermParameters(program, other_type));

  Model other_count = model;
  other_count.systems[0].outputs[0].terms[0].params.push_back(5.0);
  EXPECT_FALSE(UpdateTermParameters(program, other_count));

  Model no_system;
  EXPECT_FALSE(UpdateTermParameters(program, no_system));

  ExpectSameOutputs(original, EvaluateAll(program, in), "after refused updates");
}

}  // namespace
}  // namespace terrafis::fis
