// The stereo feature cache of labelled sets: a second run takes every pair from the cache with the
// same numbers; a changed image, calibration or option is extracted again; a corrupt, truncated
// or edited cache is ignored with a warning and rewritten; bad images fail naming the file.
#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>
#include <set>

#include "terrafis/terrain/stereo_pair.h"
#include "terrafis/terrain/stereo_set_features.h"
#include "tunedata_util.h"

namespace terrafis::tunedata_test {
namespace {

class FeatureCacheTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    source_ = new fs::path(FreshDir("cache_source"));
    RenderSet(*source_, 3, 5000);
    StripFeatureColumns(*source_);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*source_);
    delete source_;
  }

  void SetUp() override {
    dir_ = FreshDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::copy(*source_, dir_, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    tuner::LabeledSet set;
    std::vector<fis::Diagnostic> diagnostics;
    ASSERT_TRUE(tuner::ReadLabeledSet(dir_.string(), {}, &set, &diagnostics));
    for (const tuner::Sample& s : set.samples) {
      samples_.push_back({s.id, s.left, s.right, s.pitch_deg, s.roll_deg});
    }
    ASSERT_EQ(samples_.size(), 3u);
    options_.set_dir = dir_.string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  terrain::StereoSetResult Run(const terrain::StereoSetOptions& options) {
    terrain::StereoSetResult result;
    std::string error;
    EXPECT_TRUE(terrain::ExtractStereoSetFeatures(samples_, options, &result, &error)) << error;
    return result;
  }
  std::string CachePath() const { return (dir_ / "features.cache.json").string(); }

  static void ExpectSameFeatures(const terrain::StereoSetFeatures& a,
                                 const terrain::StereoSetFeatures& b) {
    EXPECT_EQ(a.known, b.known);
    ASSERT_EQ(a.values.size(), b.values.size());
    for (std::size_t i = 0; i < a.values.size(); ++i) {
      if (std::isnan(a.values[i])) {
        EXPECT_TRUE(std::isnan(b.values[i]));
      } else {
        EXPECT_EQ(a.values[i], b.values[i]) << "feature " << i;
      }
    }
  }

  static fs::path* source_;
  fs::path dir_;
  std::vector<terrain::StereoSetSample> samples_;
  terrain::StereoSetOptions options_;
};

fs::path* FeatureCacheTest::source_ = nullptr;

TEST_F(FeatureCacheTest, SecondRunTakesEveryPairFromTheCache) {
  const terrain::StereoSetResult first = Run(options_);
  EXPECT_EQ(first.extracted, 3);
  EXPECT_EQ(first.cache_hits, 0);
  EXPECT_TRUE(first.cache_written);
  EXPECT_TRUE(first.warnings.empty());
  ASSERT_TRUE(fs::exists(CachePath()));

  const terrain::StereoSetResult second = Run(options_);
  EXPECT_EQ(second.extracted, 0);
  EXPECT_EQ(second.cache_hits, 3);
  EXPECT_FALSE(second.cache_written);  // nothing changed: the file is left alone
  EXPECT_TRUE(second.warnings.empty());
  ASSERT_EQ(second.features.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(second.features[i].from_cache);
    ExpectSameFeatures(first.features[i], second.features[i]);
  }
}

TEST_F(FeatureCacheTest, ChangedImageIsExtractedAgain) {
  const terrain::StereoSetResult first = Run(options_);
  // Pair 1 now shows another scene's left image.
  fs::copy_file(dir_ / samples_[2].left, dir_ / samples_[1].left,
                fs::copy_options::overwrite_existing);
  const terrain::StereoSetResult second = Run(options_);
  EXPECT_EQ(second.extracted, 1);
  EXPECT_EQ(second.cache_hits, 2);
  EXPECT_TRUE(second.features[0].from_cache);
  EXPECT_FALSE(second.features[1].from_cache);
  EXPECT_TRUE(second.features[2].from_cache);

  terrain::StereoSetOptions no_cache = options_;
  no_cache.use_cache = false;
  const terrain::StereoSetResult fresh = Run(no_cache);
  ExpectSameFeatures(fresh.features[1], second.features[1]);
  // The rewritten cache now knows the changed pair.
  EXPECT_EQ(Run(options_).cache_hits, 3);
}

TEST_F(FeatureCacheTest, ChangedCalibrationOrOptionsExtractEverythingAgain) {
  Run(options_);
  {
    std::ofstream calib(dir_ / "calibration.yaml", std::ios::app);
    calib << "# edited\n";
  }
  terrain::StereoSetResult r = Run(options_);
  EXPECT_EQ(r.extracted, 3);
  EXPECT_EQ(r.cache_hits, 0);

  terrain::StereoSetOptions other = options_;
  other.assessment.min_rock_pixels += 5;
  r = Run(other);
  EXPECT_EQ(r.extracted, 3);
  EXPECT_EQ(r.cache_hits, 0);

  std::vector<terrain::StereoSetSample> tilted = samples_;
  tilted[0].pitch_deg += 1.0;
  std::string error;
  ASSERT_TRUE(terrain::ExtractStereoSetFeatures(tilted, other, &r, &error)) << error;
  EXPECT_EQ(r.extracted, 1);
  EXPECT_EQ(r.cache_hits, 2);
}

TEST_F(FeatureCacheTest, CorruptCacheIsIgnoredAndRewritten) {
  const terrain::StereoSetResult first = Run(options_);
  WriteAll(CachePath(), "{\"format\": \"terrafis-stereo-feature-cache\", \"entr");
  const terrain::StereoSetResult second = Run(options_);
  EXPECT_EQ(second.warnings,
            std::vector<std::string>{CachePath() +
                                     ": ignoring the feature cache (not valid JSON); recomputing"});
  EXPECT_EQ(second.extracted, 3);
  EXPECT_TRUE(second.cache_written);
  for (int i = 0; i < 3; ++i) ExpectSameFeatures(first.features[i], second.features[i]);
  const terrain::StereoSetResult third = Run(options_);
  EXPECT_EQ(third.cache_hits, 3);
  EXPECT_TRUE(third.warnings.empty());
}

TEST_F(FeatureCacheTest, EditedValueFailsTheChecksum) {
  const terrain::StereoSetResult first = Run(options_);
  nlohmann::json j = nlohmann::json::parse(ReadAll(CachePath()));
  // Still valid JSON and a plausible value: only the checksum tells.
  const double original =
      j["entries"][0]["values"][0].is_number() ? j["entries"][0]["values"][0].get<double>() : 0.0;
  j["entries"][0]["values"][0] = original > 0.5 ? 0.25 : 0.75;
  WriteAll(CachePath(), j.dump(1));
  const terrain::StereoSetResult second = Run(options_);
  EXPECT_EQ(second.warnings,
            std::vector<std::string>{
                CachePath() + ": ignoring the feature cache (checksum mismatch); recomputing"});
  EXPECT_EQ(second.extracted, 3);
  ExpectSameFeatures(first.features[0], second.features[0]);
}

TEST_F(FeatureCacheTest, ForeignJsonIsNotACache) {
  Run(options_);
  WriteAll(CachePath(), "{\"entries\": []}");
  const terrain::StereoSetResult r = Run(options_);
  EXPECT_EQ(r.warnings,
            std::vector<std::string>{CachePath() + ": ignoring the feature cache (not a feature "
                                                   "cache); recomputing"});
  EXPECT_EQ(r.extracted, 3);
}

TEST_F(FeatureCacheTest, NoCacheNeitherReadsNorWrites) {
  terrain::StereoSetOptions no_cache = options_;
  no_cache.use_cache = false;
  const terrain::StereoSetResult r = Run(no_cache);
  EXPECT_EQ(r.extracted, 3);
  EXPECT_FALSE(r.cache_written);
  EXPECT_FALSE(fs::exists(CachePath()));
}

TEST_F(FeatureCacheTest, TruncatedImageFailsNamingTheFileAndLeavesTheCache) {
  Run(options_);
  const std::string cache_before = ReadAll(CachePath());
  const fs::path left = dir_ / samples_[1].left;
  const std::string bytes = ReadAll(left);
  WriteAll(left, bytes.substr(0, bytes.size() / 2));
  terrain::StereoSetResult r;
  std::string error;
  EXPECT_FALSE(terrain::ExtractStereoSetFeatures(samples_, options_, &r, &error));
  EXPECT_EQ(error, left.string() + ": truncated PNG (no IEND chunk at the end)");
  EXPECT_EQ(ReadAll(CachePath()), cache_before);
}

TEST_F(FeatureCacheTest, MissingImageFailsNamingTheFile) {
  const fs::path right = dir_ / samples_[0].right;
  fs::remove(right);
  terrain::StereoSetResult r;
  std::string error;
  EXPECT_FALSE(terrain::ExtractStereoSetFeatures(samples_, options_, &r, &error));
  EXPECT_EQ(error, right.string() + ": no such file");
  EXPECT_FALSE(fs::exists(CachePath()));
}

TEST_F(FeatureCacheTest, CacheRecordsThePipelineFingerprint) {
  Run(options_);
  const nlohmann::json j = nlohmann::json::parse(ReadAll(CachePath()));
  const std::string& fingerprint = terrain::StereoPipelineFingerprint();
  EXPECT_EQ(j["extractor"], fingerprint);
  ASSERT_EQ(fingerprint.size(), 64u);
  EXPECT_EQ(fingerprint.find_first_not_of("0123456789abcdef"), std::string::npos) << fingerprint;
}

// The fingerprint is made at build time by tools/cmake/TerrafisFingerprint.cmake; here the script
// runs on scratch files: any edit changes it, another checkout of the same files does not.
TEST(PipelineFingerprint, ScriptSeesAnyEditButNotWhereTheFilesAre) {
  const fs::path dir = FreshDir("fingerprint");
  auto fingerprint = [&](const fs::path& base) {
    const fs::path header = dir / "out.h";
    const std::string command =
        std::string(TERRAFIS_CMAKE) + " -DOUTPUT=" + header.string() + " -DBASE=" + base.string() +
        " \"-DFILES=" + (base / "a.cpp").string() + "|" + (base / "sub" / "b.h").string() +
        "\" -DNAMESPACE=ns -DCONSTANT=kPrint -P " + TERRAFIS_SOURCE_DIR +
        "/tools/cmake/TerrafisFingerprint.cmake";
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    const std::string text = ReadAll(header);
    const std::size_t at = text.find("kPrint[] = \"");
    EXPECT_NE(at, std::string::npos) << text;
    return at == std::string::npos ? std::string() : text.substr(at + 12, 64);
  };
  fs::create_directories(dir / "one" / "sub");
  WriteAll(dir / "one" / "a.cpp", "int a = 1;\n");
  WriteAll(dir / "one" / "sub" / "b.h", "#pragma once\n");
  const std::string first = fingerprint(dir / "one");
  EXPECT_EQ(first.find_first_not_of("0123456789abcdef"), std::string::npos) << first;
  EXPECT_EQ(fingerprint(dir / "one"), first);
  fs::copy(dir / "one", dir / "two", fs::copy_options::recursive);
  EXPECT_EQ(fingerprint(dir / "two"), first);
  WriteAll(dir / "two" / "sub" / "b.h", "#pragma once \n");  // one byte more
  EXPECT_NE(fingerprint(dir / "two"), first);
  // Contents moved from one file to the other are a change too.
  WriteAll(dir / "two" / "a.cpp", "");
  WriteAll(dir / "two" / "sub" / "b.h", "int a = 1;\n#pragma once\n");
  const std::string moved = fingerprint(dir / "two");
  EXPECT_NE(moved, first);
  fs::remove_all(dir);
}

TEST(PipelineFingerprint, OptionsFingerprintTellsEveryFieldApart) {
  using Options = terrain::TerrainAssessmentOptions;
  const std::vector<std::function<void(Options&)>> changes = {
      [](Options& o) { o.disparity.min_disparity += 1; },
      [](Options& o) { o.disparity.num_disparities += 16; },
      [](Options& o) { o.disparity.block_size += 2; },
      [](Options& o) { o.disparity.p1_per_pixel += 1; },
      [](Options& o) { o.disparity.p2_per_pixel += 1; },
      [](Options& o) { o.disparity.disp12_max_diff += 1; },
      [](Options& o) { o.disparity.pre_filter_cap += 1; },
      [](Options& o) { o.disparity.uniqueness_ratio += 1; },
      [](Options& o) { o.disparity.speckle_window += 1; },
      [](Options& o) { o.disparity.speckle_range += 1; },
      [](Options& o) { o.disparity.three_way = !o.disparity.three_way; },
      [](Options& o) { o.size_rule = terrain::RockSizeRule::kPixelCount; },
      [](Options& o) { o.large_rock_pixels += 1; },
      [](Options& o) { o.min_rock_pixels += 1; },
      [](Options& o) { o.min_range += 0.5; },
      [](Options& o) { o.max_range += 0.5; },
      [](Options& o) { o.min_ground_disparity += 0.5; },
      [](Options& o) { o.body_pitch = 1e-17; },
      [](Options& o) { o.body_roll = 1e-17; },
      [](Options& o) { o.small_cover_full *= 2; },
      [](Options& o) { o.large_cover_full *= 2; },
      [](Options& o) { o.rover = terrain::RoverProfile(); },
      [](Options& o) {
        o.rover = terrain::RoverProfile();
        o.rover->clearance = std::nextafter(o.rover->clearance, 1.0);
      },
      [](Options& o) {
        o.rover = terrain::RoverProfile();
        o.rover->wheel_diameter *= 2;
      },
      [](Options& o) {
        o.rover = terrain::RoverProfile();
        o.rover->width *= 2;
      },
      [](Options& o) {
        o.rover = terrain::RoverProfile();
        o.rover->rated_slope_deg += 1;
      },
      [](Options& o) { o.min_ground_points += 1; },
      [](Options& o) { o.min_ground_area_m2 += 0.25; },
  };
  std::set<std::string> texts = {terrain::AssessmentOptionsFingerprint(Options{})};
  for (std::size_t i = 0; i < changes.size(); ++i) {
    Options o;
    changes[i](o);
    EXPECT_TRUE(texts.insert(terrain::AssessmentOptionsFingerprint(o)).second) << "change " << i;
  }
  EXPECT_EQ(terrain::AssessmentOptionsFingerprint(Options{}),
            terrain::AssessmentOptionsFingerprint(Options{}));
}

}  // namespace
}  // namespace terrafis::tunedata_test
