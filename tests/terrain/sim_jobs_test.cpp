// The batch jobs behind `terrafis sim render` and `terrafis sim labelset`: files written, formats,
// and errors for bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "terrafis/sim/labelset.h"
#include "terrafis/sim/simulator.h"

namespace terrafis::terrain {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> Lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

fs::path Scratch(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("terrafis_sim_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

TEST(SimJobs, RenderWritesFramesTruthAndCalibration) {
  const fs::path out = Scratch("render");
  RenderJobOptions o;
  o.scenario = "mars_yard";
  o.out_dir = out.string();
  o.frames = 2;
  std::string summary, error;
  ASSERT_TRUE(RunRenderJob(o, &summary, &error)) << error;
  for (const char* f :
       {"left_000000.png", "right_000000.png", "depth_000000.png", "rocks_000000.png",
        "left_000001.png", "calibration.yaml", "world.json", "truth.jsonl"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "left_000002.png"));
  const auto truth = Lines(out / "truth.jsonl");
  ASSERT_EQ(truth.size(), 2u);
  EXPECT_EQ(truth[0].rfind("{\"collided\":false", 0), 0u) << truth[0].substr(0, 80);
  CameraRig rig;
  ASSERT_TRUE(ReadCalibration((out / "calibration.yaml").string(), &rig, &error)) << error;
  EXPECT_DOUBLE_EQ(rig.baseline, 0.2);
  EXPECT_EQ(rig.camera.width, 640);
  fs::remove_all(out);
}

TEST(SimJobs, MissingScenarioIsAnError) {
  RenderJobOptions o;
  o.scenario = "/nonexistent/world.yaml";
  o.out_dir = Scratch("missing").string();
  std::string summary, error;
  EXPECT_FALSE(RunRenderJob(o, &summary, &error));
  EXPECT_EQ(error, "/nonexistent/world.yaml: error: cannot open scenario file");
  EXPECT_FALSE(fs::exists(o.out_dir));
}

TEST(SimJobs, LabelSetWritesManifestFactsAndReadme) {
  const fs::path out = Scratch("labelset");
  LabelSetOptions o;
  o.scenario = "mars_yard";
  o.out_dir = out.string();
  o.count = 3;
  std::string summary, error;
  ASSERT_TRUE(RunLabelSetJob(o, &summary, &error)) << error;
  const auto manifest = Lines(out / "manifest.csv");
  ASSERT_EQ(manifest.size(), 4u);
  EXPECT_EQ(manifest[0],
            "id,left,right,imu_pitch_deg,imu_roll_deg,small_rocks,large_rocks,separation,slope,"
            "label_raw,label_processed");
  const auto facts = Lines(out / "facts.csv");
  ASSERT_EQ(facts.size(), 4u);
  for (std::size_t i = 1; i < manifest.size(); ++i) {
    std::vector<std::string> f;
    std::stringstream ss(manifest[i]);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    ASSERT_EQ(f.size(), 11u) << manifest[i];
    EXPECT_TRUE(fs::exists(out / f[1])) << f[1];
    EXPECT_TRUE(fs::exists(out / f[2])) << f[2];
    for (int k = 3; k <= 4; ++k) {  // the IMU's attitude (degrees)
      const double v = std::stod(f[k]);
      EXPECT_GE(v, -90.0);
      EXPECT_LE(v, 90.0);
    }
    for (int k = 5; k <= 8; ++k) {
      const double v = std::stod(f[k]);
      EXPECT_GE(v, 0.0);
      EXPECT_LE(v, 1.0);
    }
    for (int k = 9; k <= 10; ++k) {
      const double v = std::stod(f[k]);
      EXPECT_GE(v, 0.0);
      EXPECT_LE(v, 10.0);
    }
    // The labels in the manifest are the ones computed from the facts (last two columns).
    EXPECT_EQ(facts[i].substr(facts[i].size() - (f[9].size() + f[10].size() + 1)),
              f[9] + "," + f[10]);
  }
  EXPECT_TRUE(fs::exists(out / "README.md"));
  EXPECT_TRUE(fs::exists(out / "calibration.yaml"));
  fs::remove_all(out);
}

}  // namespace
}  // namespace terrafis::terrain
