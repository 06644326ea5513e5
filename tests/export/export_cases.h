// The systems every export test runs on: each rules/*.rules file, each fuzzylite example .fll
// (read by ReadFll), and the models of test_models.h that cover what neither
// reaches (chaining with lock-previous, clamps, every hedge, weighted sum, Tsukamoto, …).
#pragma once

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "compile_harness.h"
#include "terrafis/fis/fll.h"
#include "terrafis/fis/model.h"
#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"
#include "test_models.h"

namespace terrafis::fis::testing {

inline const char* kFuzzyliteExamples = "/usr/share/doc/fuzzylite/examples";

struct ExportCase {
  std::string name;     // for test names: [A-Za-z0-9_]
  std::string path;     // file, or empty for a model built in code
  std::string builtin;  // name of the built-in model
};

inline std::string TestName(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

inline std::vector<ExportCase> AllExportCases() {
  std::vector<ExportCase> cases;
  std::vector<std::string> rules;
  for (const auto& e : std::filesystem::directory_iterator(TERRAFIS_SOURCE_DIR "/rules"))
    if (e.path().extension() == ".rules") rules.push_back(e.path().string());
  std::sort(rules.begin(), rules.end());
  for (const auto& p : rules)
    cases.push_back({"rules_" + TestName(std::filesystem::path(p).stem().string()), p, ""});
  std::vector<std::string> fll;
  if (std::filesystem::exists(kFuzzyliteExamples)) {
    for (const auto& e : std::filesystem::recursive_directory_iterator(kFuzzyliteExamples))
      if (e.path().extension() == ".fll") fll.push_back(e.path().string());
  }
  std::sort(fll.begin(), fll.end());
  for (const auto& p : fll) {
    std::string rel = std::filesystem::relative(p, kFuzzyliteExamples).replace_extension().string();
    cases.push_back({"fll_" + TestName(rel), p, ""});
  }
  for (const char* b :
       {"traversability_exact", "traversability_sampled", "traversability_bisector",
        "traversability_exact_bisector", "traversability_mom", "traversability_som",
        "traversability_lom", "traversability_exact_mom", "traversability_exact_som",
        "traversability_exact_lom", "chained", "sugeno", "every_shape"})
    cases.push_back({std::string("model_") + b, "", b});
  return cases;
}

struct LoadedCase {
  bool ok = false;
  std::string error;
  Model model;
  std::string source_text;
};

inline LoadedCase LoadExportCase(const ExportCase& c) {
  LoadedCase out;
  if (!c.builtin.empty()) {
    const std::string& b = c.builtin;
    if (b == "chained") {
      out.model = Chained();
    } else if (b == "sugeno") {
      out.model = Sugeno();
    } else if (b == "every_shape") {
      out.model = EveryShape();
    } else {
      DefuzzifierType type = DefuzzifierType::kCentroid;
      if (b.find("bisector") != std::string::npos) type = DefuzzifierType::kBisector;
      if (b.find("mom") != std::string::npos) type = DefuzzifierType::kMeanOfMaximum;
      if (b.find("som") != std::string::npos) type = DefuzzifierType::kSmallestOfMaximum;
      if (b.find("lom") != std::string::npos) type = DefuzzifierType::kLargestOfMaximum;
      int resolution = b.find("exact") != std::string::npos ? 0 : 100;
      if (b == "traversability_exact") resolution = 0;
      out.model.systems.push_back(Traversability(resolution, type));
    }
    out.model.source_name = b;
    out.source_text = b;
    out.ok = true;
    return out;
  }
  out.source_text = ReadText(c.path);
  if (c.path.ends_with(".rules")) {
    RulesFile file = ParseRules(out.source_text, c.path);
    if (!file.ok()) {
      out.error = FormatAll(file.diagnostics());
      return out;
    }
    out.model = file.model();
  } else {
    FllReadResult fll = ReadFll(out.source_text, c.path);
    if (!fll.ok) {
      out.error = FormatAll(fll.diagnostics);
      return out;
    }
    out.model = fll.model;
  }
  out.ok = true;
  return out;
}

// Rows of inputs: mostly uniform over each input's range, some beyond it (clamping and shoulders)
// and a few NaN (the NaN rule).
inline std::vector<double> RandomInputs(const Program& program, int rows, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::size_t n = program.num_inputs();
  std::vector<double> in(rows * n);
  for (int r = 0; r < rows; ++r) {
    for (std::size_t i = 0; i < n; ++i) {
      const VariableInfo& v = program.inputs()[i];
      const double kind = u(rng), t = u(rng);
      double x;
      if (kind < 0.02) {
        x = std::numeric_limits<double>::quiet_NaN();
      } else if (kind < 0.10) {
        x = v.min + (v.max - v.min) * (-0.2 + 1.4 * t);
      } else {
        x = v.min + (v.max - v.min) * t;
      }
      in[r * n + i] = x;
    }
  }
  return in;
}

// Per program output: the step of a sampled maxima/bisector defuzzifier (0 otherwise), which is
// how far two evaluations may differ where two samples tie within fuzzylite's 1e-6.
inline std::vector<double> TieSteps(const Model& model) {
  std::vector<double> steps;
  for (const System& s : model.systems) {
    for (const Variable& v : s.outputs) {
      DefuzzifierType t = v.defuzzifier.type;
      bool maxima = t == DefuzzifierType::kBisector || t == DefuzzifierType::kMeanOfMaximum ||
                    t == DefuzzifierType::kSmallestOfMaximum ||
                    t == DefuzzifierType::kLargestOfMaximum;
      steps.push_back(maxima && v.defuzzifier.resolution > 0
                          ? (v.max - v.min) / v.defuzzifier.resolution
                          : 0.0);
    }
  }
  return steps;
}

inline bool AnyLockPrevious(const Model& model) {
  for (const System& s : model.systems)
    for (const Variable& v : s.outputs)
      if (v.lock_previous) return true;
  return false;
}

}  // namespace terrafis::fis::testing
