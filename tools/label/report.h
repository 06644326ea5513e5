// The observability check of Howard et al. (2001, section 4.1): the expert's phase-1 (raw image)
// and phase-2 (processed image) ratings of each sample side by side with the fuzzy system's
// output, and the agreement between raters of one phase.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "manifest.h"

namespace terrafis::label {

// Agreement of two sequences of ratings on the samples both rated (NaN when undefined).
struct Agreement {
  int samples = 0;
  double mean_abs_diff = 0;  // mean |a - b|, in rating points
  double spearman = 0;       // Spearman's rank correlation (average ranks for ties)
  double kappa = 0;          // Cohen's kappa, quadratic weights, on the half-point scale 0..10
};
Agreement Agree(const std::vector<std::optional<double>>& a,
                const std::vector<std::optional<double>>& b);

// A sample whose ratings disagree by this many points or more is flagged in the report (two
// points: more than the half-point to one-point spread an expert shows when re-rating one image).
inline constexpr double kFlagPoints = 2.0;

struct SampleRow {
  std::string id;
  std::optional<double> raw, processed, fuzzy;  // the primary raters' ratings; the system's output
  std::string flag;                             // why it is flagged; empty when it is not
};

struct RaterPair {
  Phase phase;
  std::string a, b;
  Agreement agreement;
};

struct LabelReport {
  std::string raw_rater, processed_rater;  // primary raters (empty when nobody rated)
  std::vector<SampleRow> samples;
  Agreement raw_vs_processed, raw_vs_fuzzy, processed_vs_fuzzy;
  double raw_fuzzy_pi = 0, processed_fuzzy_pi = 0;  // Σ (FC − HC)², the tuner's PI
  std::vector<RaterPair> raters;                    // every pair of raters of a phase
  std::string fuzzy_source;                         // where the fuzzy outputs came from
};

// `fuzzy` maps sample ids to the fuzzy system's output (ids without one show "-").
LabelReport BuildReport(const Table& table, const std::map<std::string, double>& fuzzy,
                        const std::string& fuzzy_source);
std::string ReportText(const LabelReport& report);
std::string ReportJson(const LabelReport& report);

}  // namespace terrafis::label
