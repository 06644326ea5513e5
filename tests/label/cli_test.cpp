// `terrafis label` as a program: the refusals (missing images, a port in use, no name) with their
// exit codes and messages, the report, and the rating page driven end to end by real headless
// Chromium through the DevTools protocol (tests/label/cdp_drive.py).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "label_fixture.h"
#include "label_server.h"
#include "manifest.h"
#include "processed.h"

namespace terrafis::label {
namespace {

using testing::MakeSet;
using testing::ReadFile;

struct Result {
  int status = -1;
  std::string out, err;
};

// Runs the CLI with `args`, capturing stdout and stderr in files.
Result RunCli(const std::string& args) {
  const std::string dir = testing::MakeTempDir();
  const std::string command =
      std::string(TERRAFIS_CLI) + " " + args + " >" + dir + "/out 2>" + dir + "/err </dev/null";
  Result result;
  const int raw = std::system(command.c_str());
  result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  result.out = ReadFile(dir + "/out");
  result.err = ReadFile(dir + "/err");
  std::filesystem::remove_all(dir);
  return result;
}

// `terrafis label` in the background; its first line of output says where it listens.
class Child {
 public:
  explicit Child(const std::vector<std::string>& args) {
    int out[2];
    if (pipe(out) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], 1);
      close(out[0]);
      close(out[1]);
      std::vector<char*> argv;
      std::string cli = TERRAFIS_CLI;
      argv.push_back(cli.data());
      std::vector<std::string> copy = args;
      for (auto& a : copy) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(out[1]);
    out_ = fdopen(out[0], "r");
  }
  ~Child() {
    if (pid_ > 0 && !waited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (out_ != nullptr) fclose(out_);
  }
  std::string ReadLine() {
    char line[1024];
    if (out_ == nullptr || fgets(line, sizeof line, out_) == nullptr) return "";
    return line;
  }
  // SIGTERM, then the exit status.
  int Stop() {
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    waited_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  pid_t pid_ = -1;
  FILE* out_ = nullptr;
  bool waited_ = false;
};

int PortFrom(const std::string& line) {
  const std::size_t at = line.find("http://127.0.0.1:");
  if (at == std::string::npos) return -1;
  return std::stoi(line.substr(at + 17));
}

TEST(LabelCli, RefusesASetWithMissingImages) {
  const std::string set = MakeSet(3);
  std::filesystem::remove(set + "/images/s01_left.png");
  const Result r = RunCli("label " + set + " --name alice --port 0");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "terrafis label: error: " + set +
                       "/manifest.csv: 1 of 3 samples have no image for the raw phase:\n"
                       "  s01: images/s01_left.png (column 'left')\n"
                       "terrafis label: not starting\n");
  EXPECT_EQ(r.out, "");
}

TEST(LabelCli, RefusesAPortInUse) {
  const std::string set = MakeSet(2);
  Child first({"label", set, "--name", "alice", "--port", "0"});
  const int port = PortFrom(first.ReadLine());
  ASSERT_GT(port, 0);
  const Result r = RunCli("label " + set + " --name bob --port " + std::to_string(port));
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "terrafis label: error: cannot listen on 127.0.0.1:" + std::to_string(port) +
                       " (Address already in use); is another server using the port? Choose "
                       "one with --port\n");
  EXPECT_EQ(first.Stop(), 0);
}

TEST(LabelCli, SuggestedOrderNeedsTheSuggestions) {
  const std::string set = MakeSet(2);
  const Result r = RunCli("label " + set + " --name alice --port 0 --order suggested");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(set + "/suggested.csv: cannot read the suggestions (run `terrafis tune ... "
                             "--suggest N` first)"),
            std::string::npos)
      << r.err;
}

TEST(LabelCli, NeedsARaterName) {
  const std::string set = MakeSet(1);
  const Result r = RunCli("label " + set);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--name WHO is required to rate (or --report)"), std::string::npos) << r.err;
}

TEST(LabelCli, ReportComparesPhasesWithTheShippedRules) {
  // The features of two samples of labeled_sets/default, with the ratings moved to rater columns.
  const std::string dir = testing::MakeTempDir();
  testing::WriteFile(dir + "/manifest.csv",
                     "id,small_rocks,large_rocks,separation,slope,label_raw,label_raw_by,"
                     "label_processed,label_processed_by\n"
                     "t01,0.054,0.003,0.895,0.059,8.5,al,10,al\n"
                     "t06,0.5,0.9,0.1,0.05,6,al,2,al\n");
  const Result r = RunCli("label " + dir + " --report --report-json " + dir + "/report.json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("raw ratings by al, processed ratings by al; fuzzy output: rules/"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("t06            6.0       2.0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("observability: raw and processed ratings differ by 4.0"), std::string::npos)
      << r.out;
  const auto json = nlohmann::json::parse(ReadFile(dir + "/report.json"));
  ASSERT_EQ(json["samples"].size(), 2u);
  EXPECT_TRUE(json["samples"][0]["fuzzy"].is_number()) << "every input is a manifest column";
  EXPECT_EQ(json["raw_vs_processed"]["samples"], 2);
}

TEST(LabelCli, ProcessedImagesAreMadeOnceFromTheStereoPairs) {
  const std::string set = testing::MakeTempDir() + "/sim";
  const Result sim = RunCli("sim labelset mars_yard --count 2 --out " + set);
  ASSERT_EQ(sim.status, 0) << sim.err;
  ProcessedSummary summary;
  std::string error;
  ASSERT_TRUE(MakeProcessedImages(set, "", nullptr, &summary, &error)) << error;
  EXPECT_EQ(summary.made, 2);
  EXPECT_EQ(summary.cached, 0);
  EXPECT_TRUE(summary.failed.empty()) << summary.failed[0];
  Table table;
  ASSERT_TRUE(ManifestFile(set + "/manifest.csv").Read(&table, &error)) << error;
  for (const auto& row : table.rows) {
    const std::string id = row[table.Find("id")];
    terrain::Image8 overlay, left;
    ASSERT_TRUE(terrain::ReadImage(ProcessedImagePath(set, id), 3, &overlay, &error)) << error;
    ASSERT_TRUE(terrain::ReadImage(set + "/" + row[table.Find("left")], 3, &left, &error));
    EXPECT_EQ(overlay.width, left.width);
    EXPECT_EQ(overlay.height, left.height);
    EXPECT_NE(overlay.pixels, left.pixels) << "the overlay draws the horizon and rocks";
    const auto measured = nlohmann::json::parse(ReadFile(set + "/processed/" + id + ".json"));
    EXPECT_EQ(measured["id"], id);
    ASSERT_TRUE(measured.contains("known"));
  }
  // Cached: nothing is made again until a pair changes.
  ASSERT_TRUE(MakeProcessedImages(set, "", nullptr, &summary, &error)) << error;
  EXPECT_EQ(summary.made, 0);
  EXPECT_EQ(summary.cached, 2);
  LabelOptions options;
  options.set_path = set;
  options.rater = "alice";
  options.phase = Phase::kProcessed;
  EXPECT_NE(LabelServer::Create(options, &error), nullptr) << error;
}

TEST(LabelCli, ChromiumRatesThreeSamplesWithTheKeyboard) {
  if (access("/usr/bin/chromium", X_OK) != 0) {
    GTEST_SKIP() << "chromium is not installed at /usr/bin/chromium (Debian package chromium)";
  }
  const std::string set = MakeSet(5);
  Child server({"label", set, "--name", "alice", "--port", "0", "--seed", "11"});
  const int port = PortFrom(server.ReadLine());
  ASSERT_GT(port, 0);
  const std::string url = "http://127.0.0.1:" + std::to_string(port) + "/";
  const std::string driver = std::string(TERRAFIS_SOURCE_DIR) + "/tests/label/cdp_drive.py";
  const std::string log = set + "/driver.log";
  // 3, 7 and t (= 10): each key rates the sample shown and moves to the next unrated one.
  const int status = std::system(
      ("timeout 120 python3 " + driver + " --url " + url + " --keys 3 7 t >" + log + " 2>&1")
          .c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << ReadFile(log);
  EXPECT_EQ(ReadFile(log), "progress: rated 3 / 5\n");

  httplib::Client client("127.0.0.1", port);
  auto res = client.Get("/api/state");
  ASSERT_TRUE(res);
  const auto state = nlohmann::json::parse(res->body);
  std::vector<std::string> order;
  for (const auto& s : state["samples"]) order.push_back(s["id"]);
  ASSERT_EQ(order.size(), 5u);
  EXPECT_EQ(server.Stop(), 0);

  Table table;
  std::string error;
  ASSERT_TRUE(ManifestFile(set + "/manifest.csv").Read(&table, &error)) << error;
  const std::vector<std::string> expected = {"3", "7", "10", "", ""};
  for (std::size_t i = 0; i < order.size(); ++i) {
    const int row = table.FindRow(order[i]);
    ASSERT_GE(row, 0);
    EXPECT_EQ(table.rows[row][table.Find("label_raw")], expected[i]) << order[i];
    EXPECT_EQ(table.rows[row][table.Find("label_raw_by")], expected[i].empty() ? "" : "alice");
    EXPECT_EQ(table.rows[row][table.Find("label_raw_at")].empty(), expected[i].empty());
  }
}

}  // namespace
}  // namespace terrafis::label
