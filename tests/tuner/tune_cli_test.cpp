// `terrafis tune` end to end: the tuned file keeps the original's text except the moved numbers,
// its reported PI is the PI of the written file, bad manifests and usage give the documented
// errors, SIGINT writes the best so far, and SIGKILL leaves the previous file intact.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "terrafis/fis/rules.h"
#include "terrafis/tuner/labeled_set.h"
#include "terrafis/tuner/parameter_space.h"
#include "terrafis/tuner/tuner.h"

namespace terrafis::tuner {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream s(text);
  for (std::string line; std::getline(s, line);) lines.push_back(line);
  return lines;
}

struct Child {
  pid_t pid = -1;
  int err = -1;  // read end of the child's standard error
};

// Starts terrafis with `args`; standard output goes to /dev/null, standard error to a pipe.
Child Start(const std::vector<std::string>& args) {
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, STDOUT_FILENO);
    dup2(pipe_fds[1], STDERR_FILENO);
    close(pipe_fds[0]);
    std::vector<char*> argv;
    std::string program = TERRAFIS_CLI;
    argv.push_back(program.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(program.c_str(), argv.data());
    _exit(127);
  }
  close(pipe_fds[1]);
  return {pid, pipe_fds[0]};
}

// Reads the child's standard error until `text` appears (or it closes).
bool WaitFor(const Child& child, const std::string& text, std::string* seen) {
  char buffer[4096];
  while (seen->find(text) == std::string::npos) {
    const ssize_t n = read(child.err, buffer, sizeof buffer);
    if (n <= 0) return false;
    seen->append(buffer, static_cast<std::size_t>(n));
  }
  return true;
}

struct Result {
  int exit_code = -1;
  std::string err;
};

Result RunCli(const std::vector<std::string>& args) {
  Child child = Start(args);
  Result r;
  WaitFor(child, "\x01never", &r.err);  // read to the end
  close(child.err);
  int status = 0;
  waitpid(child.pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

fs::path TestDir(const std::string& name) {
  const fs::path dir = fs::path(TERRAFIS_BINARY_DIR) / "tuner_cli_tmp" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

const std::string kRules = TERRAFIS_SOURCE_DIR "/rules/traversability.rules";
const std::string kSet = TERRAFIS_SOURCE_DIR "/labeled_sets/default";

TEST(TuneCli, KeepsTheTextAndReportsThePiOfTheWrittenFile) {
  const fs::path dir = TestDir("keeps_text");
  const Result r = RunCli(
      {"tune", kRules, kSet, "--phase", "both", "--out", (dir / "tuned.rules").string(),
       "--raw-out", (dir / "tuned_raw.rules").string(), "--report", (dir / "report.json").string(),
       "--maxeval", "3000", "--plots", (dir / "plots").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> before = Lines(ReadAll(kRules));
  const std::vector<std::string> after = Lines(ReadAll(dir / "tuned.rules"));
  ASSERT_EQ(before.size(), after.size());
  int changed = 0;
  for (std::size_t i = 0; i < before.size(); ++i) {
    if (before[i] == after[i]) continue;
    ++changed;
    // Only term lines of the tuned variables change, and only in their numbers.
    EXPECT_NE(after[i].find("term "), std::string::npos) << after[i];
    auto words = [](const std::string& line) {
      std::vector<std::string> out;
      std::stringstream s(line);
      for (std::string w; s >> w;) {
        if (w.find_first_not_of("0123456789.e-") != std::string::npos) out.push_back(w);
      }
      return out;
    };
    EXPECT_EQ(words(before[i]), words(after[i]));
  }
  EXPECT_GT(changed, 0);

  const fis::RulesFile tuned = fis::ReadRulesFile((dir / "tuned.rules").string());
  ASSERT_TRUE(tuned.ok()) << fis::FormatAll(tuned.diagnostics());
  LabeledSet set;
  std::vector<fis::Diagnostic> diagnostics;
  ASSERT_TRUE(ReadLabeledSet(kSet, ExternalInputs(tuned.model()), &set, &diagnostics));
  const nlohmann::json j = nlohmann::json::parse(ReadAll(dir / "report.json"));
  // --out holds the last phase's system: its PI on the processed ratings is the reported one.
  EXPECT_EQ(PerformanceIndex(tuned.model(), set, Phase::kProcessed, TunerOptions{}),
            j["phases"][1]["final_pi"].get<double>());
  // --raw-out holds phase 1's system, tuned against the raw ratings.
  const fis::RulesFile tuned_raw = fis::ReadRulesFile((dir / "tuned_raw.rules").string());
  ASSERT_TRUE(tuned_raw.ok()) << fis::FormatAll(tuned_raw.diagnostics());
  EXPECT_EQ(PerformanceIndex(tuned_raw.model(), set, Phase::kRaw, TunerOptions{}),
            j["phases"][0]["final_pi"].get<double>());
  EXPECT_NE(ReadAll(dir / "tuned_raw.rules"), ReadAll(dir / "tuned.rules"));
  EXPECT_TRUE(fs::is_regular_file(dir / "plots" / "pi_history_raw.png"));
  EXPECT_TRUE(fs::is_regular_file(dir / "plots" / "mf_processed_traversability_roughness.png"));
}

// A copy of the default set whose samples `blank` have no raw rating.
fs::path SetWithoutSomeLabels(const fs::path& dir, const std::set<std::string>& blank) {
  std::stringstream in(ReadAll(fs::path(kSet) / "manifest.csv"));
  std::ofstream out(dir / "manifest.csv");
  std::string line;
  std::getline(in, line);
  out << line << "\n";  // id,small_rocks,large_rocks,separation,slope,label_raw,label_processed
  while (std::getline(in, line)) {
    const std::string id = line.substr(0, line.find(','));
    if (blank.count(id) != 0) {
      // Empty label_raw: the sixth field.
      std::vector<std::string> fields;
      std::stringstream l(line);
      for (std::string f; std::getline(l, f, ',');) fields.push_back(f);
      fields[5].clear();
      line.clear();
      for (std::size_t i = 0; i < fields.size(); ++i) line += (i ? "," : "") + fields[i];
    }
    out << line << "\n";
  }
  return dir / "manifest.csv";
}

TEST(TuneCli, SuggestWritesTheSamplesToLabelNextBesideTheManifest) {
  const fs::path dir = TestDir("suggest");
  const std::set<std::string> blank = {"t03", "t07", "t11", "t15"};
  const fs::path manifest = SetWithoutSomeLabels(dir, blank);
  const Result r = RunCli({"tune", kRules, manifest.string(), "--phase", "raw", "--suggest", "3",
                           "--maxeval", "500", "--out", (dir / "tuned.rules").string(), "--plots",
                           (dir / "plots").string(), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = Lines(ReadAll(dir / "suggested.csv"));
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], "id,spread,distance,rating");
  for (std::size_t i = 1; i < lines.size(); ++i) {
    EXPECT_EQ(blank.count(lines[i].substr(0, lines[i].find(','))), 1u) << lines[i];
  }
  // --suggest alone cross-validates with 5 folds: the folds chart is drawn.
  EXPECT_TRUE(fs::is_regular_file(dir / "plots" / "folds_raw.png"));
  const Result usage = RunCli({"tune", kRules, manifest.string(), "--suggest-out", "x.csv", "--out",
                               (dir / "t.rules").string()});
  EXPECT_EQ(usage.exit_code, 2);
  EXPECT_EQ(usage.err,
            "terrafis tune: error: --suggest-out needs --suggest N\nRun with --help for more "
            "information.\n");
}

TEST(TuneCli, PriorWeightsAreChosenByCrossValidation) {
  const fs::path dir = TestDir("prior_weight");
  const Result r =
      RunCli({"tune", kRules, kSet, "--phase", "raw", "--prior-weight", "0,1,100", "--folds", "3",
              "--maxeval", "500", "--out", (dir / "tuned.rules").string(), "--report",
              (dir / "report.json").string(), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(ReadAll(dir / "report.json"));
  const double chosen = j["prior_weight"].get<double>();
  EXPECT_TRUE(chosen == 0 || chosen == 1 || chosen == 100) << chosen;
  EXPECT_TRUE(j["phases"][0]["cross_validation"].contains("held_out_pi_per_sample"));
}

TEST(TuneCli, BadManifestIsReportedWithItsLine) {
  const fs::path dir = TestDir("bad_manifest");
  std::ofstream(dir / "manifest.csv")
      << "id,small_rocks,large_rocks,separation,slope,label_raw,label_processed\n"
         "a,0.1,0.1,0.5,0.2,5,5\n"
         "b,0.1,0.1,0.5,0.2,12,5\n";
  const Result r =
      RunCli({"tune", kRules, dir.string(), "--out", (dir / "tuned.rules").string(), "-q"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err,
            (dir / "manifest.csv").string() + ":3: error: label_raw '12' is outside 0..10\n");
  EXPECT_FALSE(fs::exists(dir / "tuned.rules"));
}

TEST(TuneCli, UsageErrors) {
  const fs::path dir = TestDir("usage");
  Result r = RunCli({"tune", kRules, kSet, "--out", (dir / "t.rules").string(), "--continue"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "terrafis tune: error: --continue needs --phase both\nRun with --help for more "
            "information.\n");
  r = RunCli({"tune", kRules, kSet, "--out", (dir / "t.rules").string(), "--raw-out",
              (dir / "r.rules").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "terrafis tune: error: --raw-out needs --phase both\nRun with --help for more "
            "information.\n");
  EXPECT_FALSE(fs::exists(dir / "r.rules"));
  r = RunCli({"tune", kRules, kSet, "--out", (dir / "t.rules").string(), "--params", "nothing.*"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, kRules +
                       ": error: --params 'nothing.*' matches no term (input terms are named "
                       "'variable.term', e.g. 'slope.FLAT'; any variable's terms "
                       "'system.variable.term')\n");
}

// A run with no stopping criterion but a generous time limit, for the signal tests.
std::vector<std::string> LongRun(const fs::path& out) {
  return {"tune",      kRules, kSet,         "--out", out.string(), "--ftol", "0",
          "--maxeval", "0",    "--max-time", "60",    "--restarts", "1000",   "--progress"};
}

TEST(TuneCli, SigintWritesTheBestSoFar) {
  const fs::path dir = TestDir("sigint");
  const fs::path out = dir / "tuned.rules";
  Child child = Start(LongRun(out));
  std::string err;
  ASSERT_TRUE(WaitFor(child, "iteration", &err)) << err;
  kill(child.pid, SIGINT);
  WaitFor(child, "\x01never", &err);
  close(child.err);
  int status = 0;
  waitpid(child.pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << err;
  EXPECT_EQ(WEXITSTATUS(status), 130) << err;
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
}

TEST(TuneCli, SigkillLeavesThePreviousFileIntact) {
  const fs::path dir = TestDir("sigkill");
  const fs::path out = dir / "tuned.rules";
  const std::string previous = ReadAll(kRules) + "# the previous tuned file\n";
  std::ofstream(out) << previous;
  Child child = Start(LongRun(out));
  std::string err;
  ASSERT_TRUE(WaitFor(child, "iteration", &err)) << err;
  kill(child.pid, SIGKILL);
  close(child.err);
  int status = 0;
  waitpid(child.pid, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(ReadAll(out), previous);
}

}  // namespace
}  // namespace terrafis::tuner
