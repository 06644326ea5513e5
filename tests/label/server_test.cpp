// The labelling server's HTTP API through cpp-httplib's client: state and progress, rating and
// skipping, the manifest written at once and atomically, second raters, hidden processed images,
// concurrent requests, and the refusals (missing images, a port in use).
#include <gtest/gtest.h>
#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "label_fixture.h"
#include "label_server.h"
#include "manifest.h"
#include "terrafis/tuner/labeled_set.h"

namespace terrafis::label {
namespace {

using nlohmann::json;
using testing::MakeSet;
using testing::ReadFile;
using testing::RunningServer;

LabelOptions Options(const std::string& set, const std::string& rater, Phase phase = Phase::kRaw) {
  LabelOptions options;
  options.set_path = set;
  options.rater = rater;
  options.phase = phase;
  options.seed = 7;
  return options;
}

json Post(httplib::Client& client, const std::string& path, const json& body, int* status) {
  auto res = client.Post(path.c_str(), body.dump(), "application/json");
  if (!res) {
    *status = -1;
    return json();
  }
  *status = res->status;
  return json::parse(res->body, nullptr, false);
}

Table ReadTable(const std::string& set) {
  Table table;
  std::string error;
  EXPECT_TRUE(ManifestFile(set + "/manifest.csv").Read(&table, &error)) << error;
  return table;
}

std::string Field(const Table& table, const std::string& id, const std::string& column) {
  const int row = table.FindRow(id), col = table.Find(column);
  if (row < 0 || col < 0) return "<absent>";
  return table.rows[row][col];
}

TEST(LabelServer, StateListsEverySampleInTheSeededOrder) {
  const std::string set = MakeSet(6);
  RunningServer server(Options(set, "alice"));
  ASSERT_TRUE(server.ok());
  auto client = server.Client();
  auto res = client.Get("/api/state");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  const json state = json::parse(res->body);
  EXPECT_EQ(state["phase"], "raw");
  EXPECT_EQ(state["rater"], "alice");
  EXPECT_EQ(state["progress"]["rated"], 0);
  EXPECT_EQ(state["progress"]["total"], 6);
  ASSERT_EQ(state["samples"].size(), 6u);
  std::vector<std::string> ids;
  for (const auto& s : state["samples"]) ids.push_back(s["id"]);
  EXPECT_EQ(ids, server.order());
  EXPECT_EQ(ids, ShuffledOrder({"s01", "s02", "s03", "s04", "s05", "s06"}, 7));
  std::vector<std::string> sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, (std::vector<std::string>{"s01", "s02", "s03", "s04", "s05", "s06"}));
  EXPECT_NE(ids, sorted) << "seed 7 should not leave six samples in order";
}

TEST(LabelServer, ShuffleDependsOnTheSeedOnly) {
  const std::vector<std::string> ids = {"a", "b", "c", "d", "e", "f", "g", "h"};
  EXPECT_EQ(ShuffledOrder(ids, 42), ShuffledOrder(ids, 42));
  EXPECT_NE(ShuffledOrder(ids, 42), ShuffledOrder(ids, 43));
  EXPECT_NE(DefaultSeed("alice", Phase::kRaw), DefaultSeed("bob", Phase::kRaw));
  EXPECT_NE(DefaultSeed("alice", Phase::kRaw), DefaultSeed("alice", Phase::kProcessed));
}

// `terrafis label --order suggested`: the ids of `terrafis tune --suggest`'s file come first, in
// its order, then the rest in the seeded shuffle.
TEST(LabelServer, SuggestedSamplesComeFirst) {
  const std::string set = MakeSet(6);
  const std::string suggested = set + "/suggested.csv";
  {
    std::ofstream out(suggested);
    out << "id,spread,distance,rating\ns05,1.2,0.3,4.5\nnot_in_the_set,1,0,0\ns02,0.8,0.1,7\n";
  }
  LabelOptions options = Options(set, "alice");
  std::string error;
  ASSERT_TRUE(ReadSuggestedIds(suggested, &options.first, &error)) << error;
  EXPECT_EQ(options.first, (std::vector<std::string>{"s05", "not_in_the_set", "s02"}));
  RunningServer server(options);
  ASSERT_TRUE(server.ok());
  std::vector<std::string> expected = {"s05", "s02"};
  for (const std::string& id : ShuffledOrder({"s01", "s03", "s04", "s06"}, 7)) {
    expected.push_back(id);
  }
  EXPECT_EQ(server.order(), expected);

  std::vector<std::string> ids;
  EXPECT_FALSE(ReadSuggestedIds(set + "/missing.csv", &ids, &error));
  EXPECT_EQ(error, set +
                       "/missing.csv: cannot read the suggestions (run `terrafis tune ... "
                       "--suggest N` first)");
  {
    std::ofstream out(set + "/bad.csv");
    out << "name\ns01\n";
  }
  EXPECT_FALSE(ReadSuggestedIds(set + "/bad.csv", &ids, &error));
  EXPECT_EQ(error, set + "/bad.csv:1:1: error: expected the header 'id,...' of a suggestions file");
}

TEST(LabelServer, RatingIsInTheManifestWhenTheReplyArrives) {
  const std::string set = MakeSet(4);
  RunningServer server(Options(set, "alice"));
  ASSERT_TRUE(server.ok());
  auto client = server.Client();
  int status = 0;
  json reply = Post(client, "/api/rate", {{"id", "s03"}, {"rating", 7.5}}, &status);
  EXPECT_EQ(status, 200);
  EXPECT_EQ(reply["sample"]["rating"], 7.5);
  EXPECT_EQ(reply["progress"]["rated"], 1);
  EXPECT_EQ(reply["progress"]["total"], 4);
  const Table table = ReadTable(set);
  EXPECT_EQ(Field(table, "s03", "label_raw"), "7.5");
  EXPECT_EQ(Field(table, "s03", "label_raw_by"), "alice");
  const std::string at = Field(table, "s03", "label_raw_at");
  ASSERT_EQ(at.size(), 20u) << at;  // 2026-12-13T21:30:05Z
  EXPECT_EQ(at[4], '-');
  EXPECT_EQ(at[10], 'T');
  EXPECT_EQ(at[19], 'Z');
  // The other samples and columns are untouched.
  EXPECT_EQ(Field(table, "s01", "label_raw"), "");
  EXPECT_EQ(Field(table, "s02", "slope"), "0.2");
  EXPECT_EQ(Field(table, "s02", "left"), "images/s02_left.png");
  // Clearing.
  reply = Post(client, "/api/rate", {{"id", "s03"}, {"rating", nullptr}}, &status);
  EXPECT_EQ(status, 200);
  EXPECT_EQ(reply["progress"]["rated"], 0);
  EXPECT_EQ(Field(ReadTable(set), "s03", "label_raw"), "");
  EXPECT_EQ(Field(ReadTable(set), "s03", "label_raw_by"), "");
}

TEST(LabelServer, TheTunerStillReadsTheManifestWithRaterColumns) {
  const std::string set = MakeSet(3);
  {
    RunningServer server(Options(set, "alice"));
    ASSERT_TRUE(server.ok());
    auto client = server.Client();
    int status = 0;
    Post(client, "/api/rate", {{"id", "s01"}, {"rating", 4}}, &status);
    ASSERT_EQ(status, 200);
  }
  {
    RunningServer server(Options(set, "bob"));
    ASSERT_TRUE(server.ok());
    auto client = server.Client();
    int status = 0;
    Post(client, "/api/rate", {{"id", "s01"}, {"rating", 6}}, &status);
    ASSERT_EQ(status, 200);
  }
  tuner::LabeledSet labeled;
  std::vector<fis::Diagnostic> diagnostics;
  ASSERT_TRUE(tuner::ReadLabeledSet(set, {"slope"}, &labeled, &diagnostics))
      << (diagnostics.empty() ? "" : diagnostics[0].Format());
  ASSERT_EQ(labeled.samples.size(), 3u);
  EXPECT_EQ(labeled.feature_names, std::vector<std::string>{"slope"});
  EXPECT_EQ(labeled.samples[0].label_raw, 4.0);  // the first rater's column
  EXPECT_TRUE(std::isnan(labeled.samples[1].label_raw));
}

TEST(LabelServer, SecondRaterGetsOwnColumns) {
  const std::string set = MakeSet(3);
  {
    RunningServer server(Options(set, "alice"));
    ASSERT_TRUE(server.ok());
    auto client = server.Client();
    int status = 0;
    Post(client, "/api/rate", {{"id", "s02"}, {"rating", 3}}, &status);
    ASSERT_EQ(status, 200);
  }
  RunningServer server(Options(set, "bob"));
  ASSERT_TRUE(server.ok());
  auto client = server.Client();
  const json state = json::parse(client.Get("/api/state")->body);
  EXPECT_EQ(state["second_rater"], true);
  EXPECT_EQ(state["columns"]["rating"], "label_raw.bob");
  EXPECT_EQ(state["progress"]["rated"], 0) << "alice's rating is not bob's";
  int status = 0;
  Post(client, "/api/rate", {{"id", "s02"}, {"rating", 5}}, &status);
  ASSERT_EQ(status, 200);
  const Table table = ReadTable(set);
  EXPECT_EQ(Field(table, "s02", "label_raw"), "3");
  EXPECT_EQ(Field(table, "s02", "label_raw_by"), "alice");
  EXPECT_EQ(Field(table, "s02", "label_raw.bob"), "5");
  EXPECT_NE(Field(table, "s02", "label_raw.bob.at"), "");
  // The primary rater coming back still writes label_raw.
  EXPECT_EQ(ColumnsFor(table, Phase::kRaw, "alice").rating, "label_raw");
  const auto raters = RatingsOf(table, Phase::kRaw);
  ASSERT_EQ(raters.size(), 2u);
  EXPECT_EQ(raters[0].rater, "alice");
  EXPECT_EQ(raters[1].rater, "bob");
  EXPECT_EQ(raters[1].ratings[1], 5.0);
}

TEST(LabelServer, SkipCountsUntilRated) {
  const std::string set = MakeSet(3);
  RunningServer server(Options(set, "alice"));
  ASSERT_TRUE(server.ok());
  auto client = server.Client();
  int status = 0;
  json reply = Post(client, "/api/skip", {{"id", "s01"}}, &status);
  EXPECT_EQ(status, 200);
  EXPECT_EQ(reply["sample"]["skipped"], true);
  EXPECT_EQ(reply["progress"]["skipped"], 1);
  EXPECT_EQ(reply["progress"]["rated"], 0);
  EXPECT_EQ(Field(ReadTable(set), "s01", "label_raw"), "") << "a skip stores no rating";
  reply = Post(client, "/api/rate", {{"id", "s01"}, {"rating", 2}}, &status);
  EXPECT_EQ(reply["sample"]["skipped"], false);
  EXPECT_EQ(reply["progress"]["skipped"], 0);
  EXPECT_EQ(reply["progress"]["rated"], 1);
}

TEST(LabelServer, RejectsBadRequestsWithAReason) {
  const std::string set = MakeSet(2);
  RunningServer server(Options(set, "alice"));
  ASSERT_TRUE(server.ok());
  auto client = server.Client();
  int status = 0;
  json reply = Post(client, "/api/rate", {{"id", "s01"}, {"rating", 10.5}}, &status);
  EXPECT_EQ(status, 400);
  EXPECT_EQ(reply["error"], "a rating is 0..10 in steps of 0.5");
  reply = Post(client, "/api/rate", {{"id", "s01"}, {"rating", 3.3}}, &status);
  EXPECT_EQ(status, 400);
  EXPECT_EQ(reply["error"], "a rating is 0..10 in steps of 0.5");
  reply = Post(client, "/api/rate", {{"id", "nope"}, {"rating", 3}}, &status);
  EXPECT_EQ(status, 404);
  EXPECT_EQ(reply["error"], "no sample 'nope'");
  reply = Post(client, "/api/rate", {{"rating", 3}}, &status);
  EXPECT_EQ(status, 400);
  EXPECT_EQ(reply["error"], "expected a JSON object with a string \"id\"");
  reply = Post(client, "/api/rate", {{"id", "s01"}}, &status);
  EXPECT_EQ(status, 400);
  EXPECT_EQ(reply["error"], "missing \"rating\"");
  auto res = client.Post("/api/rate", "{not json", "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  EXPECT_EQ(ReadFile(set + "/manifest.csv"),
            "id,left,slope,label_raw,label_processed\ns01,images/s01_left.png,0.1,,\n"
            "s02,images/s02_left.png,0.2,,\n")
      << "refused requests do not touch the manifest";
}

TEST(LabelServer, ServesThePhaseImageAndHidesProcessedUntilRawIsDone) {
  const std::string set = MakeSet(2);
  RunningServer server(Options(set, "alice"));
  ASSERT_TRUE(server.ok());
  auto client = server.Client();
  auto res = client.Get("/api/image?id=s01");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(res->body, ReadFile(set + "/images/s01_left.png"));
  res = client.Get("/api/image?id=s01&view=processed");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 403);
  EXPECT_EQ(json::parse(res->body)["error"],
            "processed images are hidden until every raw image is rated");
  EXPECT_EQ(json::parse(client.Get("/api/state")->body)["processed_hidden"], true);
  int status = 0;
  Post(client, "/api/rate", {{"id", "s01"}, {"rating", 1}}, &status);
  Post(client, "/api/rate", {{"id", "s02"}, {"rating", 9}}, &status);
  res = client.Get("/api/image?id=s01&view=processed");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->body, ReadFile(set + "/processed/s01.png"));
  EXPECT_EQ(json::parse(client.Get("/api/state")->body)["processed_hidden"], false);
}

TEST(LabelServer, ProcessedPhaseShowsProcessedImagesAndFeatures) {
  const std::string set = MakeSet(2);
  testing::WriteFile(set + "/processed/s01.json",
                     R"({"features": {"small_rocks": 0.25, "slope": 0.9}})");
  RunningServer server(Options(set, "alice", Phase::kProcessed));
  ASSERT_TRUE(server.ok());
  auto client = server.Client();
  auto res = client.Get("/api/image?id=s02");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->body, ReadFile(set + "/processed/s02.png"));
  res = client.Get("/api/image?id=s02&view=raw");
  EXPECT_EQ(res->status, 403);
  const json state = json::parse(client.Get("/api/state")->body);
  for (const auto& s : state["samples"]) {
    if (s["id"] == "s01") {
      // The manifest's column wins over the measured value of the same name.
      EXPECT_EQ(s["features"], json({{"slope", 0.1}, {"small_rocks", 0.25}}));
    }
  }
  int status = 0;
  Post(client, "/api/rate", {{"id", "s02"}, {"rating", 6}}, &status);
  EXPECT_EQ(Field(ReadTable(set), "s02", "label_processed"), "6");
  EXPECT_EQ(Field(ReadTable(set), "s02", "label_processed_by"), "alice");
  EXPECT_EQ(Field(ReadTable(set), "s02", "label_raw"), "");
}

TEST(LabelServer, ServesTheEmbeddedPage) {
  const std::string set = MakeSet(1);
  RunningServer server(Options(set, "alice"));
  ASSERT_TRUE(server.ok());
  auto client = server.Client();
  for (const char* path : {"/", "/label.js", "/label.css", "/report.html", "/report.js"}) {
    auto res = client.Get(path);
    ASSERT_TRUE(res) << path;
    EXPECT_EQ(res->status, 200) << path;
    EXPECT_FALSE(res->body.empty()) << path;
  }
  EXPECT_NE(client.Get("/")->body.find("<script src=\"/label.js\">"), std::string::npos);
  EXPECT_EQ(client.Get("/nothing.html")->status, 404);
}

TEST(LabelServer, ConcurrentRatingsAreAllStoredAndTheFileIsAlwaysWhole) {
  constexpr int kSamples = 24;
  const std::string set = MakeSet(kSamples, false);
  RunningServer server(Options(set, "alice"));
  ASSERT_TRUE(server.ok());
  const std::string header = "id,left,slope,label_raw,label_processed";
  std::atomic<bool> done{false};
  std::atomic<int> torn{0}, reads{0};
  // A reader that must only ever see a whole manifest (the rename is atomic).
  std::thread reader([&] {
    while (!done.load()) {
      Table table;
      std::string error;
      if (!ParseTable(ReadFile(set + "/manifest.csv"), &table, &error) ||
          table.rows.size() != kSamples) {
        ++torn;
      }
      ++reads;
    }
  });
  std::vector<std::thread> raters;
  std::atomic<int> failures{0};
  for (int t = 0; t < 8; ++t) {
    raters.emplace_back([&, t] {
      auto client = server.Client();
      for (int i = t; i < kSamples; i += 8) {
        char id[16];
        std::snprintf(id, sizeof id, "s%02d", i + 1);
        int status = 0;
        Post(client, "/api/rate", {{"id", id}, {"rating", (i % 21) / 2.0}}, &status);
        if (status != 200) ++failures;
        // The same sample from two threads at once: one of the two values must win, whole.
        Post(client, "/api/rate", {{"id", "s01"}, {"rating", t % 2 == 0 ? 1 : 9}}, &status);
        if (status != 200) ++failures;
      }
    });
  }
  for (auto& thread : raters) thread.join();
  done = true;
  reader.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(torn.load(), 0) << "of " << reads.load() << " reads";
  const Table table = ReadTable(set);
  for (int i = 1; i < kSamples; ++i) {
    char id[16];
    std::snprintf(id, sizeof id, "s%02d", i + 1);
    EXPECT_EQ(Field(table, id, "label_raw"), FormatRating((i % 21) / 2.0)) << id;
    EXPECT_EQ(Field(table, id, "label_raw_by"), "alice") << id;
  }
  const std::string s01 = Field(table, "s01", "label_raw");
  EXPECT_TRUE(s01 == "1" || s01 == "9") << s01;
  auto client = server.Client();
  EXPECT_EQ(json::parse(client.Get("/api/state")->body)["progress"]["rated"], kSamples);
  // No temporary file is left next to the manifest.
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(set)) {
    names.insert(entry.path().filename().string());
  }
  EXPECT_EQ(names,
            (std::set<std::string>{".manifest.lock", "images", "manifest.csv", "processed"}));
}

TEST(LabelServer, TwoServersOnOneSetKeepEachOthersRatings) {
  const std::string set = MakeSet(4);
  RunningServer alice(Options(set, "alice"));
  ASSERT_TRUE(alice.ok());
  {
    // alice has claimed the primary column before bob starts.
    auto client = alice.Client();
    int status = 0;
    Post(client, "/api/rate", {{"id", "s01"}, {"rating", 2}}, &status);
  }
  RunningServer bob(Options(set, "bob"));
  ASSERT_TRUE(bob.ok());
  auto a = alice.Client();
  auto b = bob.Client();
  int status = 0;
  Post(a, "/api/rate", {{"id", "s02"}, {"rating", 3}}, &status);
  Post(b, "/api/rate", {{"id", "s02"}, {"rating", 4}}, &status);
  Post(a, "/api/rate", {{"id", "s03"}, {"rating", 5}}, &status);
  const Table table = ReadTable(set);
  EXPECT_EQ(Field(table, "s01", "label_raw"), "2");
  EXPECT_EQ(Field(table, "s02", "label_raw"), "3");
  EXPECT_EQ(Field(table, "s03", "label_raw"), "5");
  EXPECT_EQ(Field(table, "s02", "label_raw.bob"), "4");
}

TEST(LabelServer, RefusesASetWithMissingImagesNamingThem) {
  const std::string set = MakeSet(3);
  std::filesystem::remove(set + "/images/s02_left.png");
  std::filesystem::remove(set + "/images/s03_left.png");
  std::string error;
  EXPECT_EQ(LabelServer::Create(Options(set, "alice"), &error), nullptr);
  EXPECT_EQ(error, set +
                       "/manifest.csv: 2 of 3 samples have no image for the raw phase:\n"
                       "  s02: images/s02_left.png (column 'left')\n"
                       "  s03: images/s03_left.png (column 'left')");
  std::filesystem::remove(set + "/processed/s01.png");
  EXPECT_EQ(LabelServer::Create(Options(set, "alice", Phase::kProcessed), &error), nullptr);
  EXPECT_EQ(error, set +
                       "/manifest.csv: 1 of 3 samples have no image for the processed phase:\n"
                       "  s01: processed/s01.png (processed image)");
}

TEST(LabelServer, RefusesAPortInUse) {
  const std::string set = MakeSet(1);
  RunningServer first(Options(set, "alice"));
  ASSERT_TRUE(first.ok());
  std::string error;
  auto second = LabelServer::Create(Options(set, "bob"), &error);
  ASSERT_NE(second, nullptr) << error;
  EXPECT_FALSE(second->Bind(first.port(), &error));
  EXPECT_EQ(error, "cannot listen on 127.0.0.1:" + std::to_string(first.port()) +
                       " (Address already in use); is another server using the port? Choose "
                       "one with --port");
}

TEST(LabelServer, RefusesABadRaterName) {
  const std::string set = MakeSet(1);
  std::string error;
  EXPECT_EQ(LabelServer::Create(Options(set, "a b"), &error), nullptr);
  EXPECT_EQ(error, "rater name 'a b' may hold only letters, digits, '_' and '-'");
}

}  // namespace
}  // namespace terrafis::label
