// The stereo assessment on real rover pairs rated by a person (../shared/real_stereo, beside the
// repository; never copied into it): a report (ctest label `report`, TERRAFIS_REPORT=1) that
// prints rating, verdict and what drove it per region, and holds each sector within 1.5 points of
// the rating with left and right in the person's order; and the same pair at half resolution.
// Every test skips when the folder is absent.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>

#include "terrafis/terrain/stereo_pair.h"
#include "terrafis/terrain/terrain_assessment.h"

namespace terrafis::terrain {
namespace {

namespace fs = std::filesystem;

const fs::path kRealStereo = fs::path(TERRAFIS_SOURCE_DIR) / ".." / "shared" / "real_stereo";
const char* const kRegions[] = {"view", "left", "front", "right"};

// ratings.csv: pair,region,rating.
std::map<std::string, double> ReadRatings() {
  std::map<std::string, double> ratings;
  std::ifstream in(kRealStereo / "ratings.csv");
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream fields(line);
    std::string pair, region, rating;
    std::getline(fields, pair, ',');
    std::getline(fields, region, ',');
    std::getline(fields, rating, ',');
    if (!pair.empty()) ratings[pair + "/" + region] = std::stod(rating);
  }
  return ratings;
}

const TerrainVerdict& Region(const TerrainAssessment& a, int i) {
  return i == 0 ? a.view : a.sectors[i - 1];
}

bool AssessPair(const std::string& pair, TerrainAssessment* a, std::string* error) {
  const fs::path dir = kRealStereo / pair;
  auto assessor = StereoPairAssessor::Create((dir / "calib.yaml").string(),
                                             TerrainAssessmentOptions{}, "", error);
  if (!assessor) return false;
  return assessor->AssessFiles((dir / "left.png").string(), (dir / "right.png").string(), 0, 0, a,
                               nullptr, error);
}

// What drove a verdict, in a few words: the rocks counted and the inputs that mattered.
std::string Causes(const TerrainVerdict& v) {
  if (!v.known) return "unknown: " + v.unknown_reason;
  char text[256];
  std::snprintf(text, sizeof text,
                "%d small (cover %.2f %% -> %.2f), %d large (cover %.2f %% -> %.2f), "
                "separation %.2f m, slope %.1f°",
                v.small_count, 100 * v.small_cover, v.small_rocks, v.large_count,
                100 * v.large_cover, v.large_rocks, v.separation_m, v.slope_deg);
  return text;
}

TEST(RealPairs, SectorsWithinOneAndAHalfPointsOfThePersonsRatings) {
  if (std::getenv("TERRAFIS_REPORT") == nullptr)
    GTEST_SKIP() << "report (ctest -L report, or TERRAFIS_REPORT=1)";
  if (!fs::exists(kRealStereo / "ratings.csv")) GTEST_SKIP() << kRealStereo << " is absent";
  const std::map<std::string, double> ratings = ReadRatings();
  std::printf("%-16s %-6s %7s %8s  %s\n", "pair", "region", "rating", "verdict", "causes");
  for (const std::string pair : {"marsyard", "devon_island_a"}) {
    TerrainAssessment a;
    std::string error;
    ASSERT_TRUE(AssessPair(pair, &a, &error)) << error;
    for (int i = 0; i < 4; ++i) {
      const std::string key = pair + "/" + kRegions[i];
      ASSERT_TRUE(ratings.count(key)) << key;
      const TerrainVerdict& v = Region(a, i);
      std::printf("%-16s %-6s %7.1f %8.2f  %s\n", pair.c_str(), kRegions[i], ratings.at(key),
                  v.known ? v.traversability : NAN, Causes(v).c_str());
      if (i == 0) continue;  // the target is per sector
      ASSERT_TRUE(v.known) << key;
      EXPECT_LE(std::abs(v.traversability - ratings.at(key)), 1.5) << key;
    }
    // Left and right in the person's order.
    const double rated_left = ratings.at(pair + "/left"), rated_right = ratings.at(pair + "/right");
    if (rated_left != rated_right) {
      EXPECT_EQ(a.sectors[0].traversability < a.sectors[2].traversability, rated_left < rated_right)
          << pair << ": left " << a.sectors[0].traversability << ", right "
          << a.sectors[2].traversability;
    }
  }
}

// The same pair at half resolution (2×2 means, the calibration scaled) must give verdicts within
// one point of the full-resolution ones: nothing in the measures may depend on the pixel count.
TEST(RealPairs, HalfResolutionGivesVerdictsWithinOnePoint) {
  if (std::getenv("TERRAFIS_REPORT") == nullptr)
    GTEST_SKIP() << "report (ctest -L report, or TERRAFIS_REPORT=1)";
  if (!fs::exists(kRealStereo / "ratings.csv")) GTEST_SKIP() << kRealStereo << " is absent";
  for (const std::string pair : {"marsyard", "devon_island_a"}) {
    const fs::path dir = kRealStereo / pair;
    StereoCalibration full;
    std::string error;
    ASSERT_TRUE(ReadStereoCalibration((dir / "calib.yaml").string(), &full, &error)) << error;
    Image8 images[2];
    ASSERT_TRUE(ReadStereoImage((dir / "left.png").string(), &images[0], &error)) << error;
    ASSERT_TRUE(ReadStereoImage((dir / "right.png").string(), &images[1], &error)) << error;
    StereoCalibration half = full;
    for (PinholeCamera* c : {&half.rig.camera, &half.right}) {
      c->width /= 2;
      c->height /= 2;
      c->fx /= 2;
      c->fy /= 2;
      c->cx = (c->cx + 0.5) / 2 - 0.5;  // pixel centres: (0, 0) is the top-left pixel's centre
      c->cy = (c->cy + 0.5) / 2 - 0.5;
    }
    Image8 halves[2];
    for (int k = 0; k < 2; ++k) {
      const cv::Mat in(images[k].height, images[k].width, CV_8UC3, images[k].pixels.data());
      cv::Mat out;
      cv::resize(in, out, cv::Size(in.cols / 2, in.rows / 2), 0, 0, cv::INTER_AREA);
      halves[k].width = out.cols;
      halves[k].height = out.rows;
      halves[k].channels = 3;
      halves[k].pixels.assign(out.data, out.data + out.total() * out.elemSize());
    }
    auto a_full = TerrainAssessor::Create(full, TerrainAssessmentOptions{}, "", &error);
    auto a_half = TerrainAssessor::Create(half, TerrainAssessmentOptions{}, "", &error);
    ASSERT_TRUE(a_full && a_half) << error;
    TerrainAssessment r_full, r_half;
    ASSERT_TRUE(a_full->Assess(images[0], images[1], &r_full, nullptr, &error)) << error;
    ASSERT_TRUE(a_half->Assess(halves[0], halves[1], &r_half, nullptr, &error)) << error;
    for (int i = 0; i < 4; ++i) {
      const TerrainVerdict &f = Region(r_full, i), &h = Region(r_half, i);
      std::printf("%-16s %-6s full %5.2f  half %5.2f\n", pair.c_str(), kRegions[i],
                  f.known ? f.traversability : NAN, h.known ? h.traversability : NAN);
      EXPECT_EQ(f.known, h.known) << pair << " " << kRegions[i];
      if (f.known && h.known) {
        EXPECT_LE(std::abs(f.traversability - h.traversability), 1.0) << pair << " " << kRegions[i];
      }
    }
  }
}

}  // namespace
}  // namespace terrafis::terrain
