// `terrafis motion`: runs the binary on frames written by `terrafis sim render` and asserts what
// it prints, the annotated frames it writes and its errors.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "run_cli.h"
#include "terrafis/terrain/image.h"

namespace {

namespace fs = std::filesystem;

using Result = terrafis::test_support::CliResult;

Result RunCli(const fs::path& dir, const std::vector<std::string>& args) {
  return terrafis::test_support::RunCli(TERRAFIS_CLI, args, dir);
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// Frames of the shipped sparse grassland, rendered once for all tests of this file.
class MotionCliTest : public ::testing::Test {
 protected:
  // One folder per process: ctest runs every test of the suite as its own process, in parallel.
  static void SetUpTestSuite() {
    dir_ = fs::path(TERRAFIS_BINARY_DIR) /
           ("motion_cli_test_tmp_" + std::to_string(static_cast<long>(::getpid())));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const Result r = RunCli(dir_, {"sim", "render", "grassland_sparse", "--frames", "16",
                                   "--no-depth", "--no-masks", "--out", "frames"});
    render_error_ = r.exit_code == 0 ? "" : "sim render failed: " + r.err;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  // A failed render fails every test (a failure in SetUpTestSuite would only skip them).
  void SetUp() override { ASSERT_EQ(render_error_, ""); }
  static fs::path dir_;
  static std::string render_error_;
};
fs::path MotionCliTest::dir_;
std::string MotionCliTest::render_error_;

TEST_F(MotionCliTest, PrintsEachDecision) {
  const Result r = RunCli(dir_, {"motion", "frames"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const auto lines = Lines(r.out);
  // 16 frames: 10 of initialisation, then a decision every 2nd frame (frames 10, 12, 14).
  ASSERT_EQ(lines.size(), 4u) << r.out;
  EXPECT_EQ(lines[0].rfind("frame 10 (left_000010.png): S_L ", 0), 0u) << lines[0];
  EXPECT_EQ(lines[1].rfind("frame 12 (left_000012.png): S_L ", 0), 0u) << lines[1];
  EXPECT_EQ(lines[2].rfind("frame 14 (left_000014.png): S_L ", 0), 0u) << lines[2];
  EXPECT_NE(lines[0].find(" rotation "), std::string::npos);
  EXPECT_EQ(lines[3], "16 frames, 3 decisions");
}

TEST_F(MotionCliTest, JsonHasEveryDecision) {
  const Result r = RunCli(dir_, {"motion", "frames", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("{\"frames\":16,\"decisions\":3,\"steps\":[{", 0), 0u) << r.out;
  std::size_t count = 0;
  for (std::size_t at = r.out.find("\"rotation_deg\""); at != std::string::npos;
       at = r.out.find("\"rotation_deg\"", at + 1))
    ++count;
  EXPECT_EQ(count, 3u);
}

TEST_F(MotionCliTest, WritesAnnotatedFrames) {
  const Result r = RunCli(dir_, {"motion", "frames", "--out", "annotated"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Lines(r.out).back(), "16 frames, 3 decisions, annotated frames in annotated");
  for (int i = 0; i < 16; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "motion_%06d.png", i);
    EXPECT_TRUE(fs::exists(dir_ / "annotated" / name)) << name;
  }
  EXPECT_FALSE(fs::exists(dir_ / "annotated" / "motion_000016.png"));
  terrafis::terrain::Image8 original, annotated;
  std::string error;
  ASSERT_TRUE(terrafis::terrain::ReadImage((dir_ / "frames" / "left_000012.png").string(), 3,
                                           &original, &error))
      << error;
  ASSERT_TRUE(terrafis::terrain::ReadImage((dir_ / "annotated" / "motion_000012.png").string(), 3,
                                           &annotated, &error))
      << error;
  ASSERT_EQ(annotated.width, original.width);
  ASSERT_EQ(annotated.height, original.height);
  // Arrows: pixels in the score colours (green safe, orange sloped, red unsafe) that the rendered
  // grassland does not contain in these exact values.
  auto coloured = [](const terrafis::terrain::Image8& image) {
    int n = 0;
    for (std::size_t i = 0; i + 2 < image.pixels.size(); i += 3) {
      const int r8 = image.pixels[i], g8 = image.pixels[i + 1], b8 = image.pixels[i + 2];
      if ((r8 == 0 && g8 == 210 && b8 == 0) || (r8 == 255 && g8 == 150 && b8 == 0) ||
          (r8 == 235 && g8 == 0 && b8 == 0))
        ++n;
    }
    return n;
  };
  EXPECT_EQ(coloured(original), 0);
  EXPECT_GT(coloured(annotated), 50);  // the arrows' anti-aliased lines leave fewer exact pixels
}

TEST_F(MotionCliTest, OptionsFromSetAndConfig) {
  std::ofstream(dir_ / "nav.yaml") << "decision_interval: 3\n";
  Result r = RunCli(dir_, {"motion", "frames", "--config", "nav.yaml"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Lines(r.out).back(), "16 frames, 2 decisions");  // frames 10 and 13
  r = RunCli(dir_, {"motion", "frames", "--config", "nav.yaml", "--set", "decision_interval=1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Lines(r.out).back(), "16 frames, 6 decisions");
  r = RunCli(dir_, {"motion", "--print-options", "frames", "--set", "memory=false"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\nmemory: false\n"), std::string::npos) << r.out;
}

TEST_F(MotionCliTest, BadInputIsAnError) {
  Result r = RunCli(dir_, {"motion", "no_such_dir"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "no_such_dir: error: no such directory or video file\n");
  fs::create_directories(dir_ / "empty");
  r = RunCli(dir_, {"motion", "empty"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "empty: error: no images (.png, .jpg, .bmp, .ppm) in the directory\n");
  r = RunCli(dir_, {"motion", "frames", "--set", "max_rotation_deg=fast"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err,
            "terrafis: error: motion option max_rotation_deg: 'fast' is not a finite number\n");
  r = RunCli(dir_, {"motion", "frames", "--set", "memory"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "terrafis motion: error: --set expects KEY=VALUE, got 'memory'\nRun with --help for "
            "more information.\n");
  std::ofstream(dir_ / "not_a_video.avi") << "plain text";
  r = RunCli(dir_, {"motion", "not_a_video.avi"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "not_a_video.avi: error: cannot open as a video\n");
}

}  // namespace
