// Tests of `terrafis terrain`: the real binary on files written here, asserting exit codes and the
// whole text of every error message (bad images, mismatched sizes, bad calibrations), the defined
// "unknown" result for a view without visible ground, the debug pictures of a rendered pair, and
// the three-rig form (`--rig`) against single-pair runs of the same pairs.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

#include "run_cli.h"
#include "stereo_testing.h"
#include "terrafis/terrain/camera.h"
#include "terrafis/terrain/image.h"
#include "test_directory.h"

namespace terrafis::terrain {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

using Result = test_support::CliResult;

Image8 Noise(int width, int height, std::uint32_t seed) {
  Image8 im;
  im.width = width;
  im.height = height;
  im.channels = 3;
  im.pixels.resize(static_cast<std::size_t>(width) * height * 3);
  std::mt19937 rng(seed);
  for (auto& p : im.pixels) p = static_cast<std::uint8_t>(rng() & 0xFF);
  return im;
}

Image8 Uniform(int width, int height, std::uint8_t value) {
  Image8 im;
  im.width = width;
  im.height = height;
  im.channels = 3;
  im.pixels.assign(static_cast<std::size_t>(width) * height * 3, value);
  return im;
}

class TerrainCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = terrafis::test_support::FreshTestDirectory("stereo_cli_tmp");
    rig_.camera = PinholeCamera::FromHorizontalFov(160, 120, 45);
    rig_.baseline = 0.15;
    rig_.tilt_deg = 8;
    std::string error;
    ASSERT_TRUE(rig_.WriteCalibration((dir_ / "calib.yaml").string(), &error)) << error;
    ASSERT_TRUE(WritePng(Noise(160, 120, 1), (dir_ / "left.png").string(), &error)) << error;
    ASSERT_TRUE(WritePng(Noise(160, 120, 2), (dir_ / "right.png").string(), &error)) << error;
  }

  Result Run(const std::vector<std::string>& args) {
    return test_support::RunCli(TERRAFIS_CLI, args, dir_);
  }

  // Runs with the default pair and calibration, replacing `file` by `content` first.
  Result RunWith(const std::string& file, const std::string& content) {
    WriteFile(dir_ / file, content);
    return Run({"terrain", "left.png", "right.png", "--calib", "calib.yaml"});
  }

  void ExpectError(const Result& r, const std::string& message) {
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(r.err, "terrafis terrain: error: " + message + "\n");
  }

  std::string Calibration() { return ReadFile(dir_ / "calib.yaml"); }

  fs::path dir_;
  CameraRig rig_;
};

TEST_F(TerrainCliTest, MissingImageIsNamed) {
  ExpectError(Run({"terrain", "nope.png", "right.png", "--calib", "calib.yaml"}),
              "nope.png: no such file");
}

TEST_F(TerrainCliTest, EmptyImageFileIsNamed) {
  ExpectError(RunWith("right.png", ""), "right.png: empty file, not an image");
}

TEST_F(TerrainCliTest, NonImageIsNamed) {
  ExpectError(RunWith("left.png", "hello, I am text\n"), "left.png: not a PNG or JPEG image");
}

TEST_F(TerrainCliTest, TruncatedPngIsRefused) {
  const std::string png = ReadFile(dir_ / "left.png");
  ExpectError(RunWith("left.png", png.substr(0, png.size() / 2)),
              "left.png: truncated PNG (no IEND chunk at the end)");
}

TEST_F(TerrainCliTest, TruncatedJpegIsRefusedThoughOpenCvDecodesIt) {
  const cv::Mat noise = cv::imread((dir_ / "left.png").string(), cv::IMREAD_COLOR);
  ASSERT_TRUE(cv::imwrite((dir_ / "full.jpg").string(), noise));
  const std::string jpeg = ReadFile(dir_ / "full.jpg");
  WriteFile(dir_ / "cut.jpg", jpeg.substr(0, jpeg.size() * 3 / 4));
  // The reason for the container check: OpenCV returns a picture for the cut file.
  EXPECT_FALSE(cv::imread((dir_ / "cut.jpg").string(), cv::IMREAD_COLOR).empty());
  ExpectError(Run({"terrain", "cut.jpg", "right.png", "--calib", "calib.yaml"}),
              "cut.jpg: truncated JPEG (no end-of-image marker)");
}

TEST_F(TerrainCliTest, SizeMismatchNamesBothImages) {
  std::string error;
  ASSERT_TRUE(WritePng(Noise(150, 120, 3), (dir_ / "small.png").string(), &error)) << error;
  ExpectError(Run({"terrain", "left.png", "small.png", "--calib", "calib.yaml"}),
              "small.png: image is 150x120 but left.png is 160x120");
}

TEST_F(TerrainCliTest, ImagesOfAnotherSizeThanTheCalibration) {
  std::string error;
  ASSERT_TRUE(WritePng(Noise(150, 120, 3), (dir_ / "a.png").string(), &error)) << error;
  ASSERT_TRUE(WritePng(Noise(150, 120, 4), (dir_ / "b.png").string(), &error)) << error;
  ExpectError(Run({"terrain", "a.png", "b.png", "--calib", "calib.yaml"}),
              "a.png: image is 150x120 but calibration calib.yaml is for 160x120");
}

TEST_F(TerrainCliTest, MissingCalibration) {
  ExpectError(Run({"terrain", "left.png", "right.png", "--calib", "none.yaml"}),
              "none.yaml: cannot read calibration");
}

TEST_F(TerrainCliTest, BadRoverProfilesAreNamed) {
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  };
  write("nomap.yaml", "%YAML:1.0\n---\nclearance: 0.1\n");
  ExpectError(
      Run({"terrain", "left.png", "right.png", "--calib", "calib.yaml", "--rover", "nomap.yaml"}),
      "nomap.yaml: no 'rover' map (clearance, wheel_diameter, width, rated_slope_deg)");
  write("nowidth.yaml",
        "%YAML:1.0\n---\nrover:\n   clearance: 0.1\n   wheel_diameter: 0.2\n"
        "   rated_slope_deg: 20\n");
  ExpectError(
      Run({"terrain", "left.png", "right.png", "--calib", "calib.yaml", "--rover", "nowidth.yaml"}),
      "nowidth.yaml: 'rover' lacks 'width'");
  write("negative.yaml",
        "%YAML:1.0\n---\nrover:\n   clearance: -0.1\n   wheel_diameter: 0.2\n"
        "   width: 0.5\n   rated_slope_deg: 20\n");
  ExpectError(Run({"terrain", "left.png", "right.png", "--calib", "calib.yaml", "--rover",
                   "negative.yaml"}),
              "negative.yaml: 'rover.clearance' must lie within (0, 5] m");
  // The same map inside the calibration file is checked the same way.
  ExpectError(RunWith("calib.yaml", Calibration() + "rover:\n   clearance: 0.1\n"),
              "calib.yaml: 'rover' lacks 'wheel_diameter'");
}

// A rig whose depth is too coarse for any ground in range (f·B / min_ground_disparity nearer than
// min_range) is refused, naming the calibration, rather than judged on noise.
TEST_F(TerrainCliTest, RigThatResolvesNoGroundInRangeIsRefused) {
  CameraRig tiny = rig_;
  tiny.baseline = 0.001;
  std::string error;
  ASSERT_TRUE(tiny.WriteCalibration((dir_ / "tiny.yaml").string(), &error)) << error;
  ExpectError(Run({"terrain", "left.png", "right.png", "--calib", "tiny.yaml"}),
              "tiny.yaml: the rig resolves depth only to " +
                  std::to_string(rig_.camera.fx * 0.001 / 5) +
                  " m (f·B / min_ground_disparity), nearer than min_range");
}

TEST_F(TerrainCliTest, MalformedCalibration) {
  ExpectError(RunWith("calib.yaml", "this: is: not\n  - calibration ["),
              "calib.yaml: malformed calibration: expected OpenCV FileStorage YAML (starting "
              "with %YAML)");
  ExpectError(RunWith("calib.yaml", "%YAML:1.0\n---\nM1: [unclosed\n"),
              "calib.yaml: malformed calibration: cannot parse");
}

std::string Without(const std::string& text, const std::string& key) {
  // Drops the line `key: ...` and, for a matrix, its indented continuation lines.
  std::string out;
  std::size_t pos = 0;
  bool skipping = false;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(pos, end - pos);
    if (line.rfind(key + ":", 0) == 0) {
      skipping = true;
    } else if (skipping && !line.empty() && line[0] == ' ') {
    } else {
      skipping = false;
      out += line + "\n";
    }
    pos = end + 1;
  }
  return out;
}

TEST_F(TerrainCliTest, CalibrationMissingFieldsAreNamed) {
  const std::string full = Calibration();
  ExpectError(RunWith("calib.yaml", Without(full, "camera_tilt_deg")),
              "calib.yaml: calibration lacks 'camera_tilt_deg' (the mounting tilt the slope is "
              "measured against)");
  ExpectError(RunWith("calib.yaml", Without(Without(full, "M1"), "camera_matrix")),
              "calib.yaml: calibration lacks 'M1' (left camera matrix, 3x3)");
  ExpectError(RunWith("calib.yaml", Without(full, "T")),
              "calib.yaml: calibration lacks 'T' (translation left to right, 3x1, metres)");
  ExpectError(RunWith("calib.yaml", Without(full, "image_width")),
              "calib.yaml: calibration lacks 'image_width'");
}

TEST_F(TerrainCliTest, CalibrationBadValuesAreNamed) {
  const std::string full = Calibration();
  std::string text = full;
  const std::size_t at = text.find("image_width: 160");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 16, "image_width: wide");
  ExpectError(RunWith("calib.yaml", text), "calib.yaml: 'image_width' is not a number");
  // A translation along +x puts the right camera on the left.
  text = full;
  const std::size_t t = text.find("T: !!opencv-matrix");
  ASSERT_NE(t, std::string::npos);
  const std::size_t data = text.find("data: [ -", t);
  ASSERT_NE(data, std::string::npos);
  text.replace(data, 9, "data: [ ");
  ExpectError(RunWith("calib.yaml", text),
              "calib.yaml: the right camera must lie to the right of the left one (T.x < 0)");
}

TEST_F(TerrainCliTest, ViewWithoutGroundIsUnknown) {
  std::string error;
  ASSERT_TRUE(WritePng(Uniform(160, 120, 128), (dir_ / "grey_l.png").string(), &error));
  ASSERT_TRUE(WritePng(Uniform(160, 120, 128), (dir_ / "grey_r.png").string(), &error));
  const Result r = Run({"terrain", "grey_l.png", "grey_r.png", "--calib", "calib.yaml"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out,
            "region  ground_m2  small  large c_small c_large     sep  slope°   slope   rough    "
            "trav\n"
            "view            -  unknown (0 ground points seen, need 300)\n"
            "left            -  unknown (0 ground points seen, need 300)\n"
            "front           -  unknown (0 ground points seen, need 300)\n"
            "right           -  unknown (0 ground points seen, need 300)\n"
            "horizon row at the centre: unknown\n");
  const Result j = Run({"terrain", "grey_l.png", "grey_r.png", "--calib", "calib.yaml", "--json"});
  EXPECT_EQ(j.exit_code, 0);
  const std::string unknown =
      "{\"known\": false, \"unknown_reason\": \"0 ground points seen, need 300\", "
      "\"ground_points\": 0, \"ground_area_m2\": null, \"small_count\": 0, \"large_count\": 0, "
      "\"small_cover\": null, \"large_cover\": null, \"small_rocks\": null, \"large_rocks\": "
      "null, \"separation_m\": null, \"separation\": null, \"slope_deg\": null, \"slope\": null, "
      "\"roughness\": null, \"traversability\": null}";
  EXPECT_EQ(j.out.substr(0, j.out.find(", \"ms\"")),
            "{\"sectors_from\": \"thirds\", \"view\": " + unknown +
                ", \"sectors\": {\"left\": " + unknown + ", \"front\": " + unknown +
                ", \"right\": " + unknown + "}, \"horizon_row\": null, \"rocks\": []");
}

TEST_F(TerrainCliTest, RenderedPairGivesVerdictsAndDebugPictures) {
  Scenario s = testing::LoadShipped("mars_yard");
  Frame frame;
  CameraRig rig;
  ASSERT_TRUE(testing::RenderFrame(s, 1, 8, &frame, &rig));
  std::string error;
  ASSERT_TRUE(rig.WriteCalibration((dir_ / "rig.yaml").string(), &error)) << error;
  ASSERT_TRUE(WritePng(frame.views[0].color, (dir_ / "l.png").string(), &error));
  ASSERT_TRUE(WritePng(frame.views[1].color, (dir_ / "r.png").string(), &error));
  const Result r =
      Run({"terrain", "l.png", "r.png", "--calib", "rig.yaml", "--debug-out", "debug"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out.find("unknown"), std::string::npos) << r.out;
  Image8 overlay, disparity;
  ASSERT_TRUE(ReadImage((dir_ / "debug" / "overlay.png").string(), 3, &overlay, &error)) << error;
  ASSERT_TRUE(ReadImage((dir_ / "debug" / "disparity.png").string(), 3, &disparity, &error))
      << error;
  Image8 height;
  ASSERT_TRUE(ReadImage((dir_ / "debug" / "height.png").string(), 3, &height, &error)) << error;
  EXPECT_EQ(overlay.width, 640);
  EXPECT_EQ(disparity.height, 480);
  EXPECT_EQ(height.width, 640);
  // Atomic writes leave no temporaries behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "debug")) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 3);
}

// The rover profile decides the size classes: with a lower clearance, every rock at least that
// tall is large; the profile comes from --rover, else from the calibration's `rover` map. And
// --explain shows per region the rocks counted, the normalised inputs and both systems' rules.
TEST_F(TerrainCliTest, RoverProfileSetsTheSizeClassesAndExplainShowsThem) {
  Scenario s = testing::LoadShipped("mars_yard");
  Frame frame;
  CameraRig rig;
  ASSERT_TRUE(testing::RenderFrame(s, 1, 8, &frame, &rig));
  std::string error;
  ASSERT_TRUE(rig.WriteCalibration((dir_ / "rig.yaml").string(), &error)) << error;
  ASSERT_TRUE(WritePng(frame.views[0].color, (dir_ / "l.png").string(), &error));
  ASSERT_TRUE(WritePng(frame.views[1].color, (dir_ / "r.png").string(), &error));
  const std::string low =
      "rover:\n   clearance: 0.05\n   wheel_diameter: 0.2\n   width: 0.5\n"
      "   rated_slope_deg: 20\n";
  std::ofstream(dir_ / "low.yaml") << "%YAML:1.0\n---\n" << low;
  std::ofstream(dir_ / "rig_low.yaml") << ReadFile(dir_ / "rig.yaml") << low;
  auto rocks_of = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> args = {"terrain", "l.png", "r.png", "--json"};
    args.insert(args.end(), extra.begin(), extra.end());
    const Result r = Run(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out);
  };
  const nlohmann::json standard = rocks_of({"--calib", "rig.yaml"});
  const nlohmann::json from_flag = rocks_of({"--calib", "rig.yaml", "--rover", "low.yaml"});
  const nlohmann::json from_calib = rocks_of({"--calib", "rig_low.yaml"});
  ASSERT_FALSE(standard["rocks"].empty());
  int large_standard = 0, large_low = 0;
  for (const auto& r : standard["rocks"]) {
    large_standard += r["large"].get<bool>();
    EXPECT_EQ(r["large"].get<bool>(), r["height_m"].get<double>() >= 0.15) << r.dump();
  }
  for (const auto& r : from_flag["rocks"]) {
    large_low += r["large"].get<bool>();
    EXPECT_EQ(r["large"].get<bool>(), r["height_m"].get<double>() >= 0.05) << r.dump();
  }
  EXPECT_GT(large_low, large_standard);
  EXPECT_EQ(from_flag["rocks"], from_calib["rocks"]);
  EXPECT_EQ(from_flag["view"], from_calib["view"]);
  // The slope is normalised by the rated slope: 20° here, 25° by default.
  EXPECT_NEAR(from_flag["view"]["slope"].get<double>(),
              standard["view"]["slope"].get<double>() * 25.0 / 20.0, 1e-4);

  const Result e = Run({"terrain", "l.png", "r.png", "--calib", "rig.yaml", "--explain"});
  EXPECT_EQ(e.exit_code, 0) << e.err;
  for (const char* region : {"region view: ", "region left: ", "region front: ", "region right: "})
    EXPECT_NE(e.out.find(region), std::string::npos) << region << "\n" << e.out;
  EXPECT_NE(e.out.find("  system roughness\n"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("  system traversability\n"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("small_rocks = cover "), std::string::npos) << e.out;
  // Every rock of the JSON is listed under the view with its class and source.
  std::size_t listed = 0;
  for (std::size_t at = e.out.find("region view: "); at < e.out.find("region left: ");) {
    at = e.out.find("\n    ", at);
    if (at == std::string::npos || at > e.out.find("region left: ")) break;
    const std::string line = e.out.substr(at + 5, 5);
    listed += line == "small" || line == "large";
    ++at;
  }
  EXPECT_EQ(listed, standard["rocks"].size()) << e.out;
  EXPECT_EQ(
      Run({"terrain", "l.png", "r.png", "--calib", "rig.yaml", "--explain", "--json"}).exit_code,
      2);
}

// Three rendered pairs, one per rig: each sector of the `--rig` run is exactly the whole-view
// verdict of a single-pair run of that rig's pair, and the view is the front rig's.
TEST_F(TerrainCliTest, ThreeRigsGiveEachRigsViewAsItsSector) {
  const char* const names[] = {"left", "front", "right"};
  std::string error;
  for (int s = 0; s < 3; ++s) {
    Frame frame;
    CameraRig rig;
    ASSERT_TRUE(testing::RenderFrame(testing::LoadShipped("mars_yard"), 1 + s, 8, &frame, &rig));
    const std::string n = names[s];
    ASSERT_TRUE(rig.WriteCalibration((dir_ / (n + ".yaml")).string(), &error)) << error;
    ASSERT_TRUE(WritePng(frame.views[0].color, (dir_ / (n + "_l.png")).string(), &error));
    ASSERT_TRUE(WritePng(frame.views[1].color, (dir_ / (n + "_r.png")).string(), &error));
  }
  // The left rig names its own calibration; the others take --calib (all rigs are alike here).
  const std::vector<std::string> rigs = {"--rig", "right=right_l.png,right_r.png",
                                         "--rig", "left=left_l.png,left_r.png,left.yaml",
                                         "--rig", "front=front_l.png,front_r.png"};
  std::vector<std::string> args = {"terrain", "--calib",     "front.yaml",
                                   "--json",  "--debug-out", "debug"};
  args.insert(args.end(), rigs.begin(), rigs.end());
  const Result three = Run(args);
  ASSERT_EQ(three.exit_code, 0) << three.err;
  EXPECT_EQ(three.err, "");
  const nlohmann::json j = nlohmann::json::parse(three.out);
  EXPECT_EQ(j["sectors_from"], "rigs");
  std::size_t rocks = 0;
  for (int s = 0; s < 3; ++s) {
    const std::string n = names[s];
    const Result one =
        Run({"terrain", n + "_l.png", n + "_r.png", "--calib", n + ".yaml", "--json"});
    ASSERT_EQ(one.exit_code, 0) << one.err;
    const nlohmann::json single = nlohmann::json::parse(one.out);
    ASSERT_TRUE(single["view"]["known"].get<bool>()) << n;
    EXPECT_EQ(j["sectors"][n], single["view"]) << n;
    if (s == 1) {
      EXPECT_EQ(j["view"], single["view"]);
      EXPECT_EQ(j["horizon_row"], single["horizon_row"]);
    }
    std::size_t in_sector = 0;
    for (const auto& r : j["rocks"]) in_sector += r["sector"] == n;
    EXPECT_EQ(in_sector, single["rocks"].size()) << n;
    rocks += single["rocks"].size();
  }
  EXPECT_EQ(j["rocks"].size(), rocks);
  // One overlay and one disparity picture per rig.
  for (const std::string n : {"left", "front", "right"})
    for (const std::string what : {"overlay_", "disparity_"}) {
      Image8 im;
      EXPECT_TRUE(ReadImage((dir_ / "debug" / (what + n + ".png")).string(), 3, &im, &error))
          << error;
      EXPECT_EQ(im.width, 640);
    }
  // The table says where the sectors come from.
  args = {"terrain", "--calib", "front.yaml"};
  args.insert(args.end(), rigs.begin(), rigs.end());
  const Result table = Run(args);
  EXPECT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("\nsectors: one rig each (left, front, right); view and horizon: the "
                           "front rig\n"),
            std::string::npos)
      << table.out;
}

TEST_F(TerrainCliTest, ThreeRigsErrorsAreNamed) {
  const std::string pair = "left.png,right.png";
  auto usage = [&](const Result& r, const std::string& message) {
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(r.err,
              "terrafis terrain: error: " + message + "\nRun with --help for more information.\n");
  };
  usage(
      Run({"terrain", "--calib", "calib.yaml", "--rig", "left=" + pair, "--rig", "right=" + pair}),
      "--rig: the front rig is missing (left, front and right are all needed)");
  usage(Run({"terrain", "--calib", "calib.yaml", "--rig", "middle=" + pair}),
        "--rig middle=left.png,right.png: expected SECTOR=LEFT,RIGHT[,CALIB] with SECTOR left, "
        "front or right");
  usage(Run({"terrain", "--calib", "calib.yaml", "--rig", "left=left.png"}),
        "--rig left=left.png: expected SECTOR=LEFT,RIGHT[,CALIB] with SECTOR left, front or right");
  usage(Run({"terrain", "--calib", "calib.yaml", "--rig", "left=" + pair, "--rig", "left=" + pair}),
        "--rig left=left.png,right.png: the left rig is given twice");
  usage(
      Run({"terrain", "--rig", "left=" + pair, "--rig", "front=" + pair, "--rig", "right=" + pair}),
      "--rig left=left.png,right.png: no calibration (give --calib or a third field)");
  usage(Run({"terrain", "left.png", "right.png", "--calib", "calib.yaml", "--rig", "left=" + pair}),
        "give either LEFT RIGHT or three --rig options, not both");
  usage(Run({"terrain", "--calib", "calib.yaml"}),
        "LEFT and RIGHT are required (or three --rig options)");
  // A bad file of one rig is named.
  ExpectError(Run({"terrain", "--calib", "calib.yaml", "--rig", "left=" + pair, "--rig",
                   "front=" + pair, "--rig", "right=left.png,nope.png"}),
              "nope.png: no such file");
  ExpectError(Run({"terrain", "--rig", "left=" + pair + ",none.yaml", "--rig",
                   "front=" + pair + ",calib.yaml", "--rig", "right=" + pair + ",calib.yaml"}),
              "none.yaml: cannot read calibration");
}

}  // namespace
}  // namespace terrafis::terrain
