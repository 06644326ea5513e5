// Interrupted runs: a write killed with SIGKILL at any moment leaves the previous file intact,
// and SIGINT stops a tuning run cleanly with the best system so far written as a valid file.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "terrafis/fis/rules.h"
#include "terrafis/tuner/output.h"
#include "terrafis/tuner/parameter_space.h"
#include "terrafis/tuner/tuner.h"

namespace terrafis::tuner {
namespace {

std::string ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::filesystem::path TestDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(TERRAFIS_BINARY_DIR) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(AtomicWrite, ReplacesTheFileAndKeepsItsMode) {
  const std::filesystem::path dir = TestDir("tuner_atomic_basic");
  const std::filesystem::path file = dir / "out.rules";
  std::string error;
  ASSERT_TRUE(WriteFileAtomically(file.string(), "first\n", &error)) << error;
  EXPECT_EQ(ReadAll(file), "first\n");
  std::filesystem::permissions(file, std::filesystem::perms::owner_read |
                                         std::filesystem::perms::owner_write |
                                         std::filesystem::perms::group_read);
  ASSERT_TRUE(WriteFileAtomically(file.string(), "second\n", &error)) << error;
  EXPECT_EQ(ReadAll(file), "second\n");
  EXPECT_EQ(std::filesystem::status(file).permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_read | std::filesystem::perms::owner_write |
                std::filesystem::perms::group_read);
  // Only the target is left: no temporary file.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);
}

TEST(AtomicWrite, FailureLeavesTheOldFileAndNoTemporary) {
  const std::filesystem::path dir = TestDir("tuner_atomic_fail");
  std::string error;
  EXPECT_FALSE(WriteFileAtomically((dir / "missing" / "out.rules").string(), "x", &error));
  // Built piecewise: `"literal" + path.string()` trips a GCC 12 -Wrestrict false positive.
  std::string expected = "cannot write '";
  expected += (dir / "missing" / "out.rules").string();
  expected += "': cannot create a temporary file in '";
  expected += (dir / "missing").string();
  expected += "': No such file or directory";
  EXPECT_EQ(error, expected);
}

// A child rewrites a 4 MB file in a loop and is killed with SIGKILL at varied moments; the file
// is always exactly the old or exactly the new content.
TEST(AtomicWrite, SigkillAtAnyMomentLeavesACompleteFile) {
  const std::filesystem::path dir = TestDir("tuner_atomic_kill");
  const std::filesystem::path file = dir / "tuned.rules";
  const std::string old_content = "# the previous tuned file\n";
  std::string error;
  ASSERT_TRUE(WriteFileAtomically(file.string(), old_content, &error));
  const std::string new_content(4 << 20, 'n');
  for (int trial = 0; trial < 12; ++trial) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      std::string e;
      for (;;) WriteFileAtomically(file.string(), new_content, &e);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(300 + 1700 * trial));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));
    const std::string now = ReadAll(file);
    EXPECT_TRUE(now == old_content || now == new_content)
        << "trial " << trial << ": " << now.size() << " bytes";
  }
}

// The traversability Table 2 file from rules/, tuned against a set its own nominal cannot fit
// exactly, with a budget large enough that only SIGINT ends the run.
TEST(Interrupt, SigintWritesTheBestSoFarAsAValidFile) {
  const fis::RulesFile original =
      fis::ReadRulesFile(TERRAFIS_SOURCE_DIR "/rules/traversability_table2.rules");
  ASSERT_TRUE(original.ok()) << fis::FormatAll(original.diagnostics());
  LabeledSet set;
  set.feature_names = {"roughness", "slope"};
  for (int i = 0; i < 17; ++i) {
    Sample s;
    s.id = std::string("s") + std::to_string(i);
    s.features = {(i % 5) / 4.0, (i % 7) / 6.0};
    s.label_raw = s.label_processed = (i * 37 % 11);
    set.samples.push_back(s);
  }
  const std::filesystem::path dir = TestDir("tuner_sigint");
  const std::filesystem::path out = dir / "tuned.rules";
  const std::filesystem::path report = dir / "report.json";
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    static std::atomic<bool> stop{false};
    struct sigaction action {};
    action.sa_handler = [](int) { stop.store(true); };
    sigaction(SIGINT, &action, nullptr);
    TunerOptions options;
    options.ftol = 0;
    options.max_evaluations = 0;
    options.max_seconds = 60;  // a safety net should the signal never come
    options.restarts = 1000;
    options.stop_flag = &stop;
    options.progress_interval_seconds = 0;
    bool told = false;
    options.progress = [&](const TunerOptions::Progress& p) {
      if (!told && p.iteration > 50) {
        told = true;
        [[maybe_unused]] ssize_t n = write(ready[1], "r", 1);
      }
    };
    const Summary summary = Tune(original.model(), set, options);
    std::string error;
    const bool ok =
        summary.ok && summary.interrupted &&
        WriteFileAtomically(out.string(), TunedRulesText(original, summary.final_model), &error) &&
        WriteFileAtomically(report.string(), summary.JsonReport(), &error);
    _exit(ok ? 0 : 3);
  }
  close(ready[1]);
  char byte = 0;
  ASSERT_EQ(read(ready[0], &byte, 1), 1);
  close(ready[0]);
  kill(child, SIGINT);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);

  const nlohmann::json j = nlohmann::json::parse(ReadAll(report));
  EXPECT_TRUE(j["interrupted"].get<bool>());
  EXPECT_EQ(j["phases"][0]["stop_reason"].get<std::string>(), "interrupted");
  EXPECT_LE(j["phases"][0]["final_pi"].get<double>(), j["phases"][0]["initial_pi"].get<double>());
  // The written file parses without errors and holds the tuned, valid membership functions.
  const fis::RulesFile tuned = fis::ReadRulesFile(out.string());
  ASSERT_TRUE(tuned.ok()) << fis::FormatAll(tuned.diagnostics());
  for (const fis::System& s : tuned.model().systems) {
    for (const fis::Variable& v : s.inputs) {
      for (const fis::Term& t : v.terms) {
        std::string why;
        EXPECT_TRUE(IsValidTerm(t, v.min, v.max, &why)) << v.name << "." << t.name << ": " << why;
      }
    }
  }
  LabeledSet again = set;
  EXPECT_DOUBLE_EQ(PerformanceIndex(tuned.model(), again, Phase::kRaw, TunerOptions{}),
                   j["phases"][0]["final_pi"].get<double>());
}

}  // namespace
}  // namespace terrafis::tuner
