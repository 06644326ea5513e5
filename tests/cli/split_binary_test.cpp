// Tests of the split of the CLI into `terrafis` (fis commands, no OpenCV/PCL/OSMesa) and
// `terrafis-terrain` beside it (every command; tools/terrafis/terrain_binary.h): what each loads,
// that `terrafis --help` still lists every command, that the terrain commands are handed over,
// and the error when terrafis-terrain is missing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "run_cli.h"
#include "test_directory.h"

namespace {

namespace fs = std::filesystem;
using terrafis::test_support::CliResult;
using terrafis::test_support::RunCli;

class SplitBinaryTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = terrafis::test_support::FreshTestDirectory("cli_test_tmp"); }
  // The shared objects the dynamic loader would map for `program` (it is not run).
  CliResult LoadedObjects(const std::string& program) {
    return RunCli("/usr/bin/env", {"LD_TRACE_LOADED_OBJECTS=1", program}, dir_);
  }
  fs::path dir_;
};

const std::string kCli = TERRAFIS_CLI;
const std::string kTerrainCli = (fs::path(kCli).parent_path() / "terrafis-terrain").string();

TEST_F(SplitBinaryTest, FisBinaryLoadsNoImagePointCloudOrGlLibrary) {
  const CliResult fis = LoadedObjects(kCli);
  ASSERT_EQ(fis.exit_code, 0) << fis.err;
  ASSERT_NE(fis.out.find("libstdc++"), std::string::npos) << fis.out;
  for (const char* library : {"libopencv", "libpcl", "libOSMesa", "libvtk", "libavcodec"}) {
    EXPECT_EQ(fis.out.find(library), std::string::npos) << library << " in\n" << fis.out;
  }
  // The other binary does load them: the listing above is a real one.
  const CliResult terrain = LoadedObjects(kTerrainCli);
  ASSERT_EQ(terrain.exit_code, 0) << terrain.err;
  EXPECT_NE(terrain.out.find("libopencv_core"), std::string::npos) << terrain.out;
  EXPECT_NE(terrain.out.find("libOSMesa"), std::string::npos) << terrain.out;
}

TEST_F(SplitBinaryTest, HelpListsEveryCommandOfBothBinaries) {
  const CliResult fis = RunCli(kCli, {"--help"}, dir_);
  const CliResult terrain = RunCli(kTerrainCli, {"--help"}, dir_);
  EXPECT_EQ(fis.exit_code, 0);
  EXPECT_EQ(fis.err, "");
  EXPECT_EQ(fis.out, terrain.out);
  for (const char* command : {"check", "convert", "demo", "eval", "export", "fmt", "follow",
                              "label", "motion", "plot", "sim", "terrain", "tune"}) {
    EXPECT_NE(fis.out.find(std::string("\n  ") + command + " "), std::string::npos)
        << command << " in\n"
        << fis.out;
  }
}

TEST_F(SplitBinaryTest, TerrainCommandsAreHandedOverWithTheirArguments) {
  for (const char* command : {"demo", "follow", "label", "motion", "sim", "terrain"}) {
    const CliResult fis = RunCli(kCli, {command, "--help"}, dir_);
    const CliResult terrain = RunCli(kTerrainCli, {command, "--help"}, dir_);
    EXPECT_EQ(fis.exit_code, 0) << command;
    EXPECT_EQ(fis.err, "") << command;
    EXPECT_NE(fis.out.find(std::string("Usage: terrafis ") + command), std::string::npos)
        << fis.out;
    EXPECT_EQ(fis.out, terrain.out) << command;
  }
  // A usage error inside a handed-over command is that command's own.
  const CliResult bad = RunCli(kCli, {"terrain", "--frobnicate"}, dir_);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.err,
            "The following argument was not expected: --frobnicate\nRun with --help for more "
            "information.\n");
}

TEST_F(SplitBinaryTest, TuneOnStereoPairsIsHandedOver) {
  // A set of stereo pairs (no feature columns) needs the stereo assessment: `terrafis tune` reads
  // the files, then the run starts again in terrafis-terrain, whose messages are the ones printed.
  fs::create_directories(dir_ / "set");
  std::ofstream(dir_ / "set" / "manifest.csv")
      << "id,left,right,label_raw,label_processed\n0,missing_left.png,missing_right.png,5,5\n";
  const std::vector<std::string> args = {
      "tune",        std::string(TERRAFIS_SOURCE_DIR) + "/rules/traversability.rules",
      "set",         "--out",
      "tuned.rules", "--quiet"};
  const CliResult fis = RunCli(kCli, args, dir_);
  const CliResult terrain = RunCli(kTerrainCli, args, dir_);
  EXPECT_EQ(fis.exit_code, 1);
  EXPECT_EQ(fis.exit_code, terrain.exit_code);
  EXPECT_EQ(fis.out, terrain.out);
  EXPECT_EQ(fis.err, terrain.err);
  EXPECT_NE(fis.err, "");
  EXPECT_EQ(fis.err.find("cannot run"), std::string::npos) << fis.err;
  EXPECT_FALSE(fs::exists(dir_ / "tuned.rules"));
}

TEST_F(SplitBinaryTest, MissingTerrainBinaryIsAClearError) {
  // terrafis alone in a folder: fis commands work, terrain commands say what is missing.
  const fs::path lonely = dir_ / "terrafis";
  fs::copy_file(kCli, lonely);
  std::ofstream(dir_ / "tiny.rules") << "system s {\n  input x [0, 1] { term LO triangle 0 0 1 }\n"
                                        "  output y [0, 1] { term Y triangle 0 0.5 1 }\n"
                                        "  rules { if x is LO then y is Y }\n}\n";
  const CliResult eval = RunCli(lonely.string(), {"eval", "tiny.rules", "--at", "x=0"}, dir_);
  EXPECT_EQ(eval.exit_code, 0) << eval.err;
  EXPECT_EQ(eval.out, "x,y\n0,0.5\n");
  const CliResult terrain = RunCli(lonely.string(), {"terrain", "--help"}, dir_);
  EXPECT_EQ(terrain.exit_code, 1);
  EXPECT_EQ(terrain.out, "");
  EXPECT_EQ(terrain.err, "terrafis: error: cannot run " + (dir_ / "terrafis-terrain").string() +
                             ": No such file or directory\n");
}

}  // namespace
