// Every atomic writer of the toolkit on a really full disk: a 64 KiB tmpfs mounted in a private
// mount namespace of this test process and filled to ENOSPC. Each writer must fail with a clear
// error naming the file, leave the previous file byte for byte, and leave no temporary behind.
// Mounting needs root (CAP_SYS_ADMIN); without it the tests skip and say so.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "terrafis/fis/formats.h"
#include "terrafis/fis/rules.h"
#include "terrafis/terrain/atomic_file.h"
#include "terrafis/terrain/camera.h"
#include "terrafis/terrain/image.h"
#include "terrafis/tuner/output.h"

namespace terrafis {
namespace {

namespace fs = std::filesystem;

const std::string kNoSpace = std::strerror(ENOSPC);

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class FullDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    // A private mount namespace: the tmpfs is invisible to the rest of the machine and vanishes
    // with this process, however it ends.
    if (::unshare(CLONE_NEWNS) != 0)
      GTEST_SKIP() << "cannot create a mount namespace (" << std::strerror(errno)
                   << "); a full disk needs root to mount a small tmpfs";
    if (::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0)
      GTEST_SKIP() << "cannot make mounts private: " << std::strerror(errno);
    std::string pattern = (fs::temp_directory_path() / "terrafis_full_disk_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) GTEST_SKIP() << "mkdtemp: " << std::strerror(errno);
    dir_ = pattern;
    if (::mount("tmpfs", dir_.c_str(), "tmpfs", 0, "size=64k,mode=0755") != 0) {
      const int saved = errno;
      fs::remove(dir_);
      dir_.clear();
      GTEST_SKIP() << "cannot mount a tmpfs: " << std::strerror(saved);
    }
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  // Puts `content` at `name` (while there is still room), then fills the disk to the last byte.
  fs::path Existing(const std::string& name, const std::string& content) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << content;
    EXPECT_EQ(Slurp(p), content);
    return p;
  }
  void Fill() {
    const int fd = ::open((dir_ / "filler").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ASSERT_GE(fd, 0) << std::strerror(errno);
    const std::string block(4096, 'x');
    while (::write(fd, block.data(), block.size()) > 0) {
    }
    while (::write(fd, block.data(), 1) > 0) {
    }
    const int saved = errno;
    ::close(fd);
    ASSERT_EQ(saved, ENOSPC);
  }
  // The directory holds exactly `names` (the filler and the untouched previous files).
  void ExpectOnly(std::set<std::string> names) {
    names.insert("filler");
    std::set<std::string> seen;
    for (const auto& entry : fs::directory_iterator(dir_)) seen.insert(entry.path().filename());
    EXPECT_EQ(seen, names);
  }

  fs::path dir_;
  bool mounted_ = false;
};

const char* kRules =
    "system s {\n"
    "  input x [0, 10] { term LOW left_shoulder 2 8; term HIGH right_shoulder 2 8 }\n"
    "  output y [0, 1] { term A triangle 0 0.25 0.5; term B triangle 0.5 0.75 1 }\n"
    "  rules { if x is LOW then y is A; if x is HIGH then y is B }\n"
    "}\n";

TEST_F(FullDisk, FisSaveModel) {
  const fis::RulesFile rules = fis::ParseRules(kRules, "t.rules");
  ASSERT_TRUE(rules.ok()) << fis::FormatAll(rules.diagnostics());
  const fs::path fll = Existing("out.fll", "previous\n");
  const fs::path rules_out = Existing("out.rules", "previous\n");
  Fill();
  fis::WriteOptions options;
  options.exact_resolution = 100;  // FLL has no exact centroid
  for (const fs::path& out : {fll, rules_out}) {
    const fis::SaveResult saved =
        fis::SaveModel(rules.model(), out.string(), std::nullopt, options);
    EXPECT_FALSE(saved.ok);
    EXPECT_EQ(saved.error, out.string() + ": writing failed: " + kNoSpace);
    EXPECT_EQ(Slurp(out), "previous\n");
  }
  ExpectOnly({"out.fll", "out.rules"});
}

TEST_F(FullDisk, TunerWriteFileAtomically) {
  const fs::path out = Existing("tuned.rules", "previous\n");
  Fill();
  std::string error;
  EXPECT_FALSE(tuner::WriteFileAtomically(out.string(), std::string(10000, 'n'), &error));
  EXPECT_EQ(error, "cannot write '" + out.string() + "': write failed: " + kNoSpace);
  EXPECT_EQ(Slurp(out), "previous\n");
  ExpectOnly({"tuned.rules"});
}

TEST_F(FullDisk, TerrainWriters) {
  const fs::path text = Existing("truth.jsonl", "previous\n");
  const fs::path png = Existing("left.png", "previous\n");
  const fs::path calibration = Existing("calibration.yaml", "previous\n");
  Fill();
  std::string error;
  EXPECT_FALSE(terrain::WriteFileAtomically(text.string(), "{}\n", &error));
  EXPECT_EQ(error, text.string() + ": cannot write: write failed: " + kNoSpace);
  terrain::Image8 image;
  image.width = 64;
  image.height = 48;
  image.channels = 3;
  image.pixels.assign(64 * 48 * 3, 128);
  EXPECT_FALSE(terrain::WritePng(image, png.string(), &error));
  EXPECT_EQ(error, png.string() + ": cannot write: write failed: " + kNoSpace);
  terrain::CameraRig rig;
  rig.camera = terrain::PinholeCamera::FromHorizontalFov(320, 240, 70);
  rig.baseline = 0.2;
  EXPECT_FALSE(rig.WriteCalibration(calibration.string(), &error));
  EXPECT_EQ(error, calibration.string() + ": cannot write: write failed: " + kNoSpace);
  for (const fs::path& p : {text, png, calibration}) EXPECT_EQ(Slurp(p), "previous\n") << p;
  ExpectOnly({"truth.jsonl", "left.png", "calibration.yaml"});
}

struct CliRun {
  int exit_code = -1;
  std::string err;
};

CliRun RunCli(std::vector<std::string> args) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) return {};
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDOUT_FILENO);
    ::dup2(pipe_fds[1], STDERR_FILENO);
    ::close(pipe_fds[0]);
    std::string program = TERRAFIS_CLI;
    std::vector<char*> argv{program.data()};
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(pipe_fds[1]);
  CliRun r;
  char buffer[4096];
  for (ssize_t n; (n = ::read(pipe_fds[0], buffer, sizeof buffer)) > 0;)
    r.err.append(buffer, static_cast<std::size_t>(n));
  ::close(pipe_fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST_F(FullDisk, CliFmtInPlaceAndConvert) {
  // Not in canonical form (indentation), so fmt --in-place has to rewrite it.
  std::string messy = kRules;
  messy.insert(messy.find("input"), "  ");
  const fs::path rules = Existing("t.rules", messy);
  Fill();
  CliRun r = RunCli({"fmt", "--in-place", rules.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err,
            "error: cannot write '" + rules.string() + "': write failed: " + kNoSpace + "\n");
  EXPECT_EQ(Slurp(rules), messy);
  r = RunCli({"convert", rules.string(), (dir_ / "t.fll").string(), "--resolution", "100"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, (dir_ / "t.fll").string() + ": writing failed: " + kNoSpace + "\n");
  ExpectOnly({"t.rules"});
}

}  // namespace
}  // namespace terrafis
