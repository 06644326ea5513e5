// `terrafis fmt --in-place`, `convert` and `tune --out` on an output that cannot be written (a
// read-only directory, a path through a regular file): a clear error, a non-zero exit, and the
// directory exactly as it was (no partial or temporary file, the previous file intact).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "test_directory.h"

namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::set<std::string> Listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    names.insert(fs::relative(entry.path(), dir).string());
  return names;
}

struct Outcome {
  int exit_code = -1;
  std::string err;
};

// Runs terrafis with `args` (no shell quoting needed: test paths have no special characters).
Outcome RunCli(const fs::path& dir, const std::string& args) {
  const fs::path err = dir.parent_path() / (dir.filename().string() + ".stderr");
  const std::string command =
      std::string(TERRAFIS_CLI) + " " + args + " >/dev/null 2>" + err.string();
  const int status = std::system(command.c_str());
  Outcome outcome;
  outcome.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  outcome.err = ReadAll(err);
  fs::remove(err);
  return outcome;
}

class UnwritableOutput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = terrafis::test_support::FreshTestDirectory("unwritable_output_tmp");
    rules_ = dir_ / "in.rules";
    fs::copy_file(fs::path(TERRAFIS_CLI_DATA) / "two_inputs.rules", rules_);
    std::ofstream(dir_ / "blocker") << "a regular file\n";
  }
  void TearDown() override {
    fs::permissions(dir_, fs::perms::owner_all);
    fs::remove_all(dir_);
  }
  // Permissions do not stop root: the read-only cases are meaningful only for other users.
  bool CanTestReadOnly() const { return geteuid() != 0; }
  void MakeReadOnly() { fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec); }

  fs::path dir_, rules_;
};

TEST_F(UnwritableOutput, ConvertThroughARegularFile) {
  const std::set<std::string> before = Listing(dir_);
  const std::string out = (dir_ / "blocker/out.fll").string();
  const Outcome r = RunCli(dir_, "convert --resolution 100 " + rules_.string() + " " + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, out + ": cannot create a temporary file beside it\n");
  EXPECT_EQ(Listing(dir_), before);
}

TEST_F(UnwritableOutput, TuneOutThroughARegularFile) {
  const std::set<std::string> before = Listing(dir_);
  const std::string out = (dir_ / "blocker/tuned.rules").string();
  const Outcome r =
      RunCli(dir_, "tune " TERRAFIS_SOURCE_DIR "/rules/traversability.rules " TERRAFIS_SOURCE_DIR
                   "/labeled_sets/default --maxeval 20 --out " +
                       out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "terrafis tune: error: cannot write '" + out +
                       "': cannot create a temporary file in '" + (dir_ / "blocker").string() +
                       "': Not a directory\n");
  EXPECT_EQ(Listing(dir_), before);
}

TEST_F(UnwritableOutput, ReadOnlyDirectory) {
  if (!CanTestReadOnly()) GTEST_SKIP() << "running as root: permissions do not apply";
  std::string messy = ReadAll(rules_) + "\n\n\n";
  std::ofstream(rules_, std::ios::binary) << messy;
  MakeReadOnly();
  const std::set<std::string> before = Listing(dir_);

  const Outcome fmt = RunCli(dir_, "fmt --in-place " + rules_.string());
  EXPECT_EQ(fmt.exit_code, 1);
  EXPECT_NE(fmt.err.find(rules_.string()), std::string::npos) << fmt.err;
  EXPECT_EQ(ReadAll(rules_), messy);

  const Outcome convert = RunCli(
      dir_, "convert --resolution 100 " + rules_.string() + " " + (dir_ / "out.fll").string());
  EXPECT_EQ(convert.exit_code, 1);
  EXPECT_NE(convert.err.find((dir_ / "out.fll").string()), std::string::npos) << convert.err;

  const Outcome tune =
      RunCli(dir_, "tune " TERRAFIS_SOURCE_DIR "/rules/traversability.rules " TERRAFIS_SOURCE_DIR
                   "/labeled_sets/default --maxeval 20 --out " +
                       (dir_ / "tuned.rules").string());
  EXPECT_NE(tune.exit_code, 0);
  EXPECT_NE(tune.err.find((dir_ / "tuned.rules").string()), std::string::npos) << tune.err;

  EXPECT_EQ(Listing(dir_), before);
}

}  // namespace
