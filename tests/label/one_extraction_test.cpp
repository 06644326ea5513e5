// One extraction: the features the label page shows the expert (processed/ID.json, made by
// MakeProcessedImages) are the features the tuner extracts (ExtractStereoSetFeatures) from the
// same pairs, bit for bit, and its overlay is the one `terrafis terrain --debug-out` draws. On two
// pairs of the shipped labeled_sets/sim_stereo (colour JPEGs with the IMU attitude), copied to a
// scratch folder.

// Eigen (through the terrain headers) before httplib (label_fixture.h): glibc's <resolv.h>,
// which httplib includes, defines `_res`, a name Eigen uses.
#include "terrafis/terrain/image.h"
#include "terrafis/terrain/stereo_set_features.h"
#include "terrafis/tuner/labeled_set.h"
// Then the rest.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "label_fixture.h"
#include "processed.h"
#include "run_cli.h"

namespace terrafis::label {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;

// Pairs 0000 and 0006 of labeled_sets/sim_stereo with their manifest rows.
std::string CopyTwoShippedPairs() {
  const fs::path source = fs::path(TERRAFIS_SOURCE_DIR) / "labeled_sets" / "sim_stereo";
  const fs::path dir = fs::path(testing::MakeTempDir()) / "set";
  fs::create_directories(dir / "images");
  fs::copy_file(source / "calibration.yaml", dir / "calibration.yaml");
  std::string manifest;
  std::stringstream in(ReadFile((source / "manifest.csv").string()));
  for (std::string line; std::getline(in, line);) {
    if (manifest.empty() || line.rfind("0000,", 0) == 0 || line.rfind("0006,", 0) == 0)
      manifest += line + "\n";
  }
  for (const char* id : {"0000", "0006"}) {
    for (const char* side : {"_left.jpg", "_right.jpg"}) {
      const std::string name = std::string("images/") + id + side;
      fs::copy_file(source / name, dir / name);
    }
  }
  testing::WriteFile((dir / "manifest.csv").string(), manifest);
  return dir.string();
}

TEST(OneExtraction, LabelPageShowsTheFeaturesTheTunerExtracts) {
  const std::string set = CopyTwoShippedPairs();

  // What the label page shows.
  ProcessedSummary summary;
  std::string error;
  ASSERT_TRUE(MakeProcessedImages(set, "", nullptr, &summary, &error)) << error;
  ASSERT_EQ(summary.made, 2);
  ASSERT_TRUE(summary.failed.empty()) << summary.failed[0];

  // What the tuner extracts, as `terrafis tune` reads the set (no cache: extracted now).
  tuner::LabeledSet labeled;
  std::vector<fis::Diagnostic> diagnostics;
  ASSERT_TRUE(tuner::ReadLabeledSet(set, {}, &labeled, &diagnostics));
  std::vector<terrain::StereoSetSample> samples;
  for (const tuner::Sample& s : labeled.samples)
    samples.push_back({s.id, s.left, s.right, s.pitch_deg, s.roll_deg});
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_NE(samples[0].pitch_deg, 0.0) << "the pairs carry an IMU attitude";
  terrain::StereoSetOptions options;
  options.set_dir = set;
  options.use_cache = false;
  terrain::StereoSetResult extracted;
  ASSERT_TRUE(terrain::ExtractStereoSetFeatures(samples, options, &extracted, &error)) << error;
  ASSERT_EQ(extracted.features.size(), 2u);

  int known = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    SCOPED_TRACE("pair " + samples[i].id);
    const auto shown =
        nlohmann::json::parse(ReadFile(set + "/processed/" + samples[i].id + ".json"));
    const terrain::StereoSetFeatures& f = extracted.features[i];
    ASSERT_EQ(shown["known"].get<bool>(), f.known);
    if (!f.known) continue;
    ++known;
    const std::vector<std::string>& names = terrain::StereoFeatureNames();
    for (std::size_t k = 0; k < names.size(); ++k) {
      // JSON numbers round-trip doubles exactly: equal means bit for bit.
      EXPECT_EQ(shown["features"][names[k]].get<double>(), f.values[k]) << names[k];
    }
    EXPECT_EQ(shown["slope_deg"].get<double>(), f.slope_deg);
  }
  // Otherwise the comparison above would have compared nothing.
  EXPECT_EQ(known, 2);
  fs::remove_all(fs::path(set).parent_path());
}

TEST(OneExtraction, LabelOverlayIsTheOneTerrafisTerrainDraws) {
  const std::string set = CopyTwoShippedPairs();
  ProcessedSummary summary;
  std::string error;
  ASSERT_TRUE(MakeProcessedImages(set, "", nullptr, &summary, &error)) << error;
  ASSERT_EQ(summary.made, 2);
  // Pair 0000 with its attitude from the manifest (12.600, -0.228).
  const test_support::CliResult r = test_support::RunCli(
      TERRAFIS_CLI,
      {"terrain", "images/0000_left.jpg", "images/0000_right.jpg", "--calib", "calibration.yaml",
       "--body-pitch", "12.600", "--body-roll", "-0.228", "--debug-out", "debug"},
      set);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  terrain::Image8 label_overlay, cli_overlay;
  ASSERT_TRUE(terrain::ReadImage(ProcessedImagePath(set, "0000"), 3, &label_overlay, &error))
      << error;
  ASSERT_TRUE(terrain::ReadImage(set + "/debug/overlay.png", 3, &cli_overlay, &error)) << error;
  EXPECT_EQ(label_overlay.width, cli_overlay.width);
  EXPECT_EQ(label_overlay.height, cli_overlay.height);
  EXPECT_TRUE(label_overlay.pixels == cli_overlay.pixels) << "the overlays differ";
  fs::remove_all(fs::path(set).parent_path());
}

TEST(OneExtraction, ProcessedJsonOfOtherOptionsIsMadeAgain) {
  const std::string set = CopyTwoShippedPairs();
  ProcessedSummary summary;
  std::string error;
  ASSERT_TRUE(MakeProcessedImages(set, "", nullptr, &summary, &error)) << error;
  ASSERT_EQ(summary.made, 2);
  // A JSON made by other code or options (here: its extraction record edited) is not reused.
  const std::string path = set + "/processed/0006.json";
  auto json = nlohmann::json::parse(ReadFile(path));
  ASSERT_TRUE(json["extraction"].is_string());
  const std::string before = json.dump(1) + "\n";
  json["extraction"] = "older code";
  testing::WriteFile(path, json.dump(1) + "\n");
  ASSERT_TRUE(MakeProcessedImages(set, "", nullptr, &summary, &error)) << error;
  EXPECT_EQ(summary.made, 1);
  EXPECT_EQ(summary.cached, 1);
  EXPECT_EQ(ReadFile(path), before);
  fs::remove_all(fs::path(set).parent_path());
}

}  // namespace
}  // namespace terrafis::label
