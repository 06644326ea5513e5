// A first fuzzy system from data, to start tuning from instead of a blank file (`terrafis learn`):
// - a grid partition of every input into N evenly spaced terms and Wang & Mendel's (1992) rule
//   generation, one rule per grid cell that holds data, written as a `.rules` table;
// - subtractive clustering (Chiu 1994) to a Takagi–Sugeno system: one rule per cluster centre,
//   gaussian input terms, linear consequents fitted by least squares;
// - fuzzy c-means (Bezdek 1981) to a Mamdani system: one rule per cluster, gaussian input terms
//   and triangular output terms from the clusters' centres and fuzzy spreads.
#pragma once

#include <string>
#include <vector>

namespace terrafis::tuner {

// Rows of data: inputs[i][k] is input k of sample i, targets[i] its output value.
struct LearnData {
  std::vector<std::string> input_names;
  std::string output_name;
  std::vector<std::vector<double>> inputs;
  std::vector<double> targets;
};

struct GridLearnOptions {
  // Terms per input and on the output, evenly spaced over the range the data spans: a left
  // shoulder, triangles, a right shoulder (each marked `tune`).
  int input_terms = 3;
  int output_terms = 5;
  std::string system_name = "learned";
  bool IsValid(std::string* why) const;
};

// One rule: the term index per input and the output term, with its Wang–Mendel degree (the
// product of the sample's memberships in them); the rule of highest degree wins its cell.
struct LearnedRule {
  std::vector<int> antecedent;
  int consequent = 0;
  double degree = 0;
};

struct LearnSummary {
  int samples = 0;
  int cells = 0;      // input grid cells
  int rules = 0;      // cells with data: one rule each
  int conflicts = 0;  // samples whose cell already had a rule of another consequent
  std::vector<LearnedRule> learned;
  std::string BriefReport() const;  // one line
};

// Learns the rules of `data` on the grid of `options`; `rules_text` is the system as a .rules
// file (ranges from the data, the rules as a list table). False with `error` (one line) for data
// the grid cannot be built from: no samples, rows of the wrong width, non-finite values, an input
// or the output without spread, more terms than distinct values of a variable.
bool LearnGridPartition(const LearnData& data, const GridLearnOptions& options,
                        std::string* rules_text, LearnSummary* summary, std::string* error);

struct ClusterLearnOptions {
  // Subtractive clustering: the cluster radius as a fraction of each variable's range (Chiu's
  // r_a; MATLAB's genfis2 default 0.5), in (0, 1].
  double radius = 0.5;
  // Fuzzy c-means: the number of clusters (rules), at least 2 and at most the number of samples;
  // the fuzzifier exponent m > 1, and a seed for the initial memberships.
  int clusters = 4;
  double exponent = 2.0;
  unsigned long long seed = 1;
  std::string system_name = "learned";
  bool IsValid(std::string* why) const;
};

struct ClusterLearnSummary {
  int samples = 0;
  int clusters = 0;
  int iterations = 0;               // fuzzy c-means only
  double training_rmse = 0.0;       // of the written system on the data it was learned from
  std::string BriefReport() const;  // one line
};

// Subtractive clustering to a Takagi–Sugeno system (see above); errors as LearnGridPartition's,
// and a radius outside (0, 1].
bool LearnSubtractiveClustering(const LearnData& data, const ClusterLearnOptions& options,
                                std::string* rules_text, ClusterLearnSummary* summary,
                                std::string* error);

// Fuzzy c-means to a Mamdani system (see above); errors as LearnGridPartition's, and more clusters
// than samples.
bool LearnFuzzyCMeans(const LearnData& data, const ClusterLearnOptions& options,
                      std::string* rules_text, ClusterLearnSummary* summary, std::string* error);

}  // namespace terrafis::tuner
