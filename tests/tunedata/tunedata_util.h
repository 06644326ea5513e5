// Shared helpers of the tunedata tests: rendering labelled stereo sets with the simulator at test
// time, turning them into image-only sets, running the CLI, and judging a tuned system on scenes
// it was not tuned on.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "run_cli.h"
#include "terrafis/sim/labelset.h"
#include "terrafis/terrain/camera.h"
#include "terrafis/terrain/stereo_pair.h"
#include "terrafis/terrain/terrain_assessment.h"
#include "terrafis/tuner/labeled_set.h"
#include "terrafis/tuner/statistics.h"

namespace terrafis::tunedata_test {

namespace fs = std::filesystem;

// The scenario and label limits of the shipped set (labeled_sets/sim_stereo/README.md).
inline constexpr char kScenario[] = "mars_yard";

inline std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void WriteAll(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

// A fresh, empty folder under the test temp directory.
inline fs::path FreshDir(const std::string& name) {
  const char* tmp = std::getenv("TMPDIR");
  fs::path dir = fs::path(tmp && *tmp ? tmp : "/tmp") /
                 ("terrafis_tunedata_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Renders `count` labelled stereo pairs with seeds seed..seed+count-1 (terrafis sim labelset).
inline void RenderSet(const fs::path& dir, int count, std::uint64_t seed) {
  terrain::LabelSetOptions options;
  options.scenario = kScenario;
  options.out_dir = dir.string();
  options.count = count;
  options.seed = seed;
  std::string summary, error;
  ASSERT_TRUE(terrain::RunLabelSetJob(options, &summary, &error)) << error;
}

// Rewrites the manifest without its feature columns: what a set of images rated by an expert has.
inline void StripFeatureColumns(const fs::path& dir) {
  const std::string text = ReadAll(dir / "manifest.csv");
  std::stringstream in(text);
  std::string out;
  std::vector<bool> keep;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::stringstream fs_line(line);
    for (std::string f; std::getline(fs_line, f, ',');) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.push_back("");
    if (keep.empty()) {
      for (const std::string& f : fields) {
        keep.push_back(f == "id" || f == "left" || f == "right" || f == "imu_pitch_deg" ||
                       f == "imu_roll_deg" || f == "label_raw" || f == "label_processed");
      }
    }
    std::string row;
    for (std::size_t i = 0; i < fields.size() && i < keep.size(); ++i) {
      if (!keep[i]) continue;
      if (!row.empty()) row += ",";
      row += fields[i];
    }
    out += row + "\n";
  }
  WriteAll(dir / "manifest.csv", out);
}

using test_support::CliResult;

// Runs the terrafis binary with `args` in `scratch`, capturing both streams.
inline CliResult RunCli(const std::vector<std::string>& args, const fs::path& scratch) {
  return test_support::RunCli(TERRAFIS_CLI, args, scratch);
}

// The whole-view traversability of `rules` on every pair of a rendered set, next to its labels.
struct Judged {
  std::vector<double> traversability, label_raw, label_processed;
  int unknown = 0;
};

inline Judged JudgeSet(const fs::path& dir, const std::string& rules) {
  Judged j;
  tuner::LabeledSet set;
  std::vector<fis::Diagnostic> diagnostics;
  EXPECT_TRUE(tuner::ReadLabeledSet(dir.string(), {}, &set, &diagnostics));
  std::string error;
  // The one extraction every caller uses (stereo_pair.h): the tuner's, the label page's.
  auto assessor = terrain::StereoPairAssessor::Create(
      (dir / "calibration.yaml").string(), terrain::TerrainAssessmentOptions{}, rules, &error);
  EXPECT_NE(assessor, nullptr) << error;
  if (!assessor) return j;
  for (const tuner::Sample& s : set.samples) {
    terrain::TerrainAssessment a;
    EXPECT_TRUE(assessor->AssessFiles((dir / s.left).string(), (dir / s.right).string(),
                                      s.pitch_deg, s.roll_deg, &a, nullptr, &error))
        << error;
    const double t = a.view.known ? a.view.traversability : NAN;
    j.unknown += std::isfinite(t) ? 0 : 1;
    j.traversability.push_back(t);
    j.label_raw.push_back(s.label_raw);
    j.label_processed.push_back(s.label_processed);
  }
  return j;
}

inline int CountFinite(const std::vector<double>& a, const std::vector<double>& b) {
  int n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) n += std::isfinite(a[i]) && std::isfinite(b[i]);
  return n;
}

}  // namespace terrafis::tunedata_test
