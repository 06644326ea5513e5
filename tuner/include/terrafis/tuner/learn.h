// A first fuzzy system from data, to start tuning from instead of a blank file: a grid partition
// of every input into N evenly spaced terms and Wang & Mendel's (1992) rule generation, one rule
// per grid cell that holds data, written as a `.rules` table (`terrafis learn`).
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

}  // namespace terrafis::tuner
