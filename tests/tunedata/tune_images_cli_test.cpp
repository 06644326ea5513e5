// `terrafis tune` on a set of stereo pairs end to end: the features are extracted from the images
// (then taken from the cache), the tuned file is written, and bad sets fail with the documented
// messages. A features CSV still tunes as before.
#include <gtest/gtest.h>

#include "terrafis/fis/rules.h"
#include "tunedata_util.h"

namespace terrafis::tunedata_test {
namespace {

class TuneImagesCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    source_ = new fs::path(FreshDir("cli_source"));
    RenderSet(*source_, 6, 6000);
    StripFeatureColumns(*source_);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*source_);
    delete source_;
  }
  void SetUp() override {
    dir_ = FreshDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    set_ = dir_ / "set";
    fs::create_directories(set_);
    fs::copy(*source_, set_, fs::copy_options::recursive);
  }
  void TearDown() override { fs::remove_all(dir_); }

  CliResult Tune(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {
        "tune",
        std::string(TERRAFIS_SOURCE_DIR) + "/rules/traversability.rules",
        set_.string(),
        "--phase",
        "processed",
        "--maxeval",
        "300",
        "--out",
        (dir_ / "tuned.rules").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunCli(args, dir_);
  }

  static fs::path* source_;
  fs::path dir_, set_;
};

fs::path* TuneImagesCliTest::source_ = nullptr;

TEST_F(TuneImagesCliTest, ExtractsThenUsesTheCacheAndWritesTheTunedFile) {
  const CliResult first = Tune({"--progress"});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_EQ(first.out.rfind("features of 6 stereo pairs: 6 extracted, 0 from the cache (", 0), 0u)
      << first.out;
  // Progress, one line per update when standard error is not a terminal.
  EXPECT_NE(first.err.find("extracting features: image 1/6  (1 extracted, 0 cached)"),
            std::string::npos)
      << first.err;
  EXPECT_NE(first.err.find("extracting features: image 6/6  (6 extracted, 0 cached)"),
            std::string::npos)
      << first.err;
  EXPECT_TRUE(fs::exists(set_ / "features.cache.json"));
  const fis::RulesFile tuned = fis::ReadRulesFile((dir_ / "tuned.rules").string());
  EXPECT_TRUE(tuned.ok());

  const CliResult second = Tune({"-q"});
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_EQ(second.out.rfind("features of 6 stereo pairs: 0 extracted, 6 from the cache (", 0), 0u)
      << second.out;
  EXPECT_EQ(second.err, "");
}

TEST_F(TuneImagesCliTest, SameFeaturesFromTheCacheTuneTheSame) {
  ASSERT_EQ(Tune({"-q"}).exit_code, 0);
  const std::string from_images = ReadAll(dir_ / "tuned.rules");
  ASSERT_EQ(Tune({"-q"}).exit_code, 0);
  EXPECT_EQ(ReadAll(dir_ / "tuned.rules"), from_images);
}

TEST_F(TuneImagesCliTest, CorruptCacheWarnsAndRecomputes) {
  WriteAll(set_ / "features.cache.json", "garbage");
  const CliResult r = Tune({"-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "warning: " + (set_ / "features.cache.json").string() +
                       ": ignoring the feature cache (not valid JSON); recomputing\n");
  EXPECT_EQ(r.out.rfind("features of 6 stereo pairs: 6 extracted, 0 from the cache (", 0), 0u);
}

TEST_F(TuneImagesCliTest, NoCacheLeavesNoFile) {
  const CliResult r = Tune({"-q", "--no-cache"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(set_ / "features.cache.json"));
}

TEST_F(TuneImagesCliTest, PairWithoutRightImageIsAnError) {
  std::string manifest = ReadAll(set_ / "manifest.csv");
  const std::string right = "images/0002_right.png";
  manifest.replace(manifest.find(right), right.size(), "");
  WriteAll(set_ / "manifest.csv", manifest);
  const CliResult r = Tune({"-q"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, (set_ / "manifest.csv").string() +
                       ":4: error: sample '0002' has no stereo pair (columns 'left' and 'right') "
                       "to extract features from\n");
}

TEST_F(TuneImagesCliTest, TruncatedImageIsAnErrorNamingTheFile) {
  const fs::path left = set_ / "images/0001_left.png";
  const std::string bytes = ReadAll(left);
  WriteAll(left, bytes.substr(0, bytes.size() - 100));
  const CliResult r = Tune({"-q"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "error: " + left.string() + ": truncated PNG (no IEND chunk at the end)\n");
  EXPECT_FALSE(fs::exists(dir_ / "tuned.rules"));
}

TEST_F(TuneImagesCliTest, MissingCalibrationIsAnErrorNamingTheFile) {
  fs::remove(set_ / "calibration.yaml");
  const CliResult r = Tune({"-q"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "error: " + (set_ / "calibration.yaml").string() + ": no such file\n");
}

TEST_F(TuneImagesCliTest, FeaturesCsvStillTunesWithoutExtraction) {
  std::vector<std::string> args = {"tune",
                                   std::string(TERRAFIS_SOURCE_DIR) + "/rules/traversability.rules",
                                   std::string(TERRAFIS_SOURCE_DIR) + "/labeled_sets/default",
                                   "--maxeval",
                                   "200",
                                   "-q",
                                   "--out",
                                   (dir_ / "tuned.rules").string()};
  const CliResult r = RunCli(args, dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.find("stereo pairs"), std::string::npos);
  EXPECT_FALSE(fs::exists(std::string(TERRAFIS_SOURCE_DIR) + "/labeled_sets/default/"
                                                             "features.cache.json"));
}

}  // namespace
}  // namespace terrafis::tunedata_test
