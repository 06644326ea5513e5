// The accuracy check of Howard et al. (2001)'s tuned traversability index on scenes it was not
// tuned on: tune the shipped rules on the shipped set of stereo pairs (labeled_sets/sim_stereo,
// through the CLI, both phases), render new scenes with the simulator (other seeds), and rank-
// correlate the whole-view traversability of the tuned system with the scenes' labels.
#pragma once

#include "tunedata_util.h"

namespace terrafis::tunedata_test {

struct AccuracyResult {
  int scenes = 0, known = 0;
  double spearman_processed = NAN, spearman_raw = NAN;
  double nominal_spearman_processed = NAN;
};

inline AccuracyResult MeasureAccuracy(const std::string& name, int scenes, std::uint64_t seed) {
  AccuracyResult result;
  const fs::path dir = FreshDir(name);
  const std::string shipped = std::string(TERRAFIS_SOURCE_DIR) + "/labeled_sets/sim_stereo";
  const std::string rules = std::string(TERRAFIS_SOURCE_DIR) + "/rules/traversability.rules";
  const std::string tuned = (dir / "tuned.rules").string();
  // The cache goes to the scratch folder: tests never write into the source tree.
  const CliResult tune = RunCli({"tune", rules, shipped, "--phase", "both", "--restarts", "2", "-q",
                                 "--cache", (dir / "cache.json").string(), "--out", tuned},
                                dir);
  EXPECT_EQ(tune.exit_code, 0) << tune.err;
  if (tune.exit_code != 0) return result;
  std::printf("%s", tune.out.c_str());

  const fs::path unseen = dir / "unseen";
  RenderSet(unseen, scenes, seed);
  const Judged after = JudgeSet(unseen, tuned);
  const Judged before = JudgeSet(unseen, rules);
  result.scenes = static_cast<int>(after.traversability.size());
  result.known = result.scenes - after.unknown;
  result.spearman_processed =
      tuner::SpearmanCorrelation(after.traversability, after.label_processed);
  result.spearman_raw = tuner::SpearmanCorrelation(after.traversability, after.label_raw);
  result.nominal_spearman_processed =
      tuner::SpearmanCorrelation(before.traversability, before.label_processed);
  std::printf(
      "%d unseen scenes (seeds %llu..%llu), %d with a known view; Spearman of the tuned "
      "whole-view traversability with label_processed %.3f, with label_raw %.3f "
      "(nominal system: %.3f with label_processed)\n",
      result.scenes, static_cast<unsigned long long>(seed),
      static_cast<unsigned long long>(seed + scenes - 1), result.known, result.spearman_processed,
      result.spearman_raw, result.nominal_spearman_processed);
  for (std::size_t i = 0; i < after.traversability.size(); ++i) {
    std::printf(
        "  scene %2zu: label_processed %4.1f  label_raw %4.1f  nominal %5.2f  tuned %5.2f\n", i,
        after.label_processed[i], after.label_raw[i], before.traversability[i],
        after.traversability[i]);
  }
  fs::remove_all(dir);
  return result;
}

}  // namespace terrafis::tunedata_test
