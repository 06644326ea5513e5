// The plain reference program (CompileOptions::fast_paths = false): it holds no fast-path data,
// stays so through UpdateTermParameters(), and the fast program of every shipped rule file gives
// its bits on random, out-of-range and NaN rows (one row at a time and in batches).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "../../fis/src/eval_program.h"
#include "level_models.h"
#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"

namespace terrafis::fis {
namespace {

bool SameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b));
}

void ExpectNoFastPath(const detail::ProgramData& d, const std::string& what) {
  EXPECT_FALSE(d.lanes) << what;
  EXPECT_FALSE(d.plain_row) << what;
  EXPECT_FALSE(d.plain_maxima_row) << what;
  EXPECT_FALSE(d.direct_row) << what;
  EXPECT_TRUE(d.direct_rules.empty()) << what;
  EXPECT_TRUE(d.ramps.empty()) << what;
  EXPECT_TRUE(d.scale_centroids.empty()) << what;
  EXPECT_TRUE(d.maxima_plateaus.empty()) << what;
  EXPECT_TRUE(d.rule_grids.empty()) << what;
  for (const detail::CSystem& sys : d.systems) EXPECT_FALSE(sys.ramp_mus) << what;
  for (const detail::COutput& co : d.out) EXPECT_FALSE(co.direct_sums) << what;
  for (const detail::CRule& rule : d.rules) EXPECT_FALSE(rule.direct_sum) << what;
}

std::vector<double> RandomRow(std::mt19937_64& rng, const Program& p) {
  std::vector<double> row(p.num_inputs());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < row.size(); ++i) {
    const VariableInfo& v = p.inputs()[i];
    const int k = static_cast<int>(rng() % 50);
    row[i] = k == 0   ? std::nan("")
             : k == 1 ? v.min - 1.0
             : k == 2 ? v.max + 1.0
                      : v.min + (v.max - v.min) * u(rng);
  }
  return row;
}

TEST(ReferenceProgram, ShippedFilesGiveTheReferenceBits) {
  std::mt19937_64 rng(2026);
  int files_with_fast_paths = 0;
  for (const char* file :
       {"example.rules", "motion_scoring.rules", "motion_steering.rules",
        "motion_steering_avoid.rules", "traversability.rules", "traversability_table2.rules"}) {
    // Appended piecewise: `string&& + const char*` trips a GCC 12 -Warray-bounds false positive.
    std::string path = TERRAFIS_SOURCE_DIR;
    path += "/rules/";
    path += file;
    const RulesFile f = ReadRulesFile(path);
    ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
    CompileResult fast = Compile(f.model());
    ASSERT_TRUE(fast.ok) << file;
    const Program reference = test_support::ReferenceProgram(fast.program);
    ExpectNoFastPath(reference.data(), file);
    const detail::ProgramData& d = fast.program.data();
    files_with_fast_paths += d.lanes || d.plain_row || d.plain_maxima_row || d.direct_row ||
                             !d.rule_grids.empty() || !d.maxima_plateaus.empty();
    const std::size_t no = fast.program.num_outputs();
    Scratch sf(fast.program), sr(reference);
    constexpr int kRows = 2000;
    std::vector<double> batch;
    std::vector<double> expected;
    for (int row = 0; row < kRows; ++row) {
      const std::vector<double> in = RandomRow(rng, fast.program);
      std::vector<double> yf(no), yr(no);
      Evaluate(fast.program, in.data(), yf.data(), sf);
      Evaluate(reference, in.data(), yr.data(), sr);
      for (std::size_t o = 0; o < no; ++o) {
        ASSERT_TRUE(SameBits(yf[o], yr[o]))
            << file << " row " << row << " output " << o << ": " << yf[o] << " vs " << yr[o];
      }
      batch.insert(batch.end(), in.begin(), in.end());
      expected.insert(expected.end(), yr.begin(), yr.end());
    }
    std::vector<double> got(expected.size());
    Scratch sb(fast.program);
    EvaluateBatch(fast.program, batch.data(), kRows, got.data(), sb);
    for (std::size_t k = 0; k < got.size(); ++k) {
      ASSERT_TRUE(SameBits(got[k], expected[k])) << file << " batch value " << k;
    }
  }
  // The comparison means something only if the fast programs do take fast paths.
  EXPECT_GE(files_with_fast_paths, 3);
}

TEST(ReferenceProgram, StaysTheReferenceWhenTheParametersChange) {
  std::string path = TERRAFIS_SOURCE_DIR;
  path += "/rules/traversability_table2.rules";
  const RulesFile f = ReadRulesFile(path);
  ASSERT_TRUE(f.ok()) << FormatAll(f.diagnostics());
  CompileOptions options;
  options.fast_paths = false;
  CompileResult r = Compile(f.model(), options);
  ASSERT_TRUE(r.ok);
  Model tuned = f.model();
  for (Variable& v : tuned.systems[0].inputs) {
    for (Term& t : v.terms) {
      for (double& p : t.params) p = p * 0.99 + 0.001 * (v.max - v.min);
    }
  }
  ASSERT_TRUE(UpdateTermParameters(r.program, tuned));
  ExpectNoFastPath(r.program.data(), "after UpdateTermParameters");
}

}  // namespace
}  // namespace terrafis::fis
