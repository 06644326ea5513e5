// `terrafis label`'s local web server: one labelled set, one phase, one rater. It serves the
// embedded page (page.html, label.js, label.css, report.html) and a small JSON API, bound to
// 127.0.0.1 only (cpp-httplib). Every rating is stored in the manifest before the reply
// (manifest.h: locked re-read, then temp + rename), so a closed browser or a crash loses nothing.
//
// API (JSON bodies; errors are {"error": "..."} with status 400/403/404/500):
//   GET  /api/state                       set, phase, rater, order, per-sample rating/skip,
//   progress GET  /api/image?id=ID[&view=raw|processed]   the sample's image for the phase (or
//   `view`) POST /api/rate   {"id": ID, "rating": 0..10 in half points, or null to clear} POST
//   /api/skip   {"id": ID}           marks the sample skipped (until rated) GET  /api/report the
//   observability report (report.h) as JSON
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "manifest.h"

namespace terrafis::label {

struct LabelOptions {
  std::string set_path;  // the set's folder or its manifest.csv
  Phase phase = Phase::kRaw;
  std::string rater;
  std::uint64_t seed = 0;  // 0 = derived from the rater and the phase
  // Ids presented first, in this order (`--order suggested`: `terrafis tune --suggest`'s list);
  // the other samples follow in the shuffled order. Ids the set does not have are ignored.
  std::vector<std::string> first;
  // Raw phase: processed images stay hidden until every sample is rated (the paper's order: the
  // expert sees the reduced data only after judging the raw images).
  bool hide_processed = true;
  // The fuzzy system's output per sample id, for the report, and where it came from.
  std::map<std::string, double> fuzzy;
  std::string fuzzy_source = "none";
  bool IsValid(std::string* why) const;
};

// The set's folder and manifest path for a set argument (a folder or a manifest.csv).
void ResolveSet(const std::string& set_path, std::string* dir, std::string* manifest);

// The processed image of a sample: DIR/processed/ID.png.
std::string ProcessedImagePath(const std::string& set_dir, const std::string& id);

// The presentation order: the ids shuffled by a Fisher–Yates shuffle driven by mt19937_64(seed)
// (whose output the C++ standard fixes, so an order is the same on every platform).
std::vector<std::string> ShuffledOrder(std::vector<std::string> ids, std::uint64_t seed);
// `first` (those of `ids`, in their order), then the rest of `ids` shuffled with `seed`.
std::vector<std::string> OrderWithFirst(const std::vector<std::string>& ids,
                                        const std::vector<std::string>& first, std::uint64_t seed);
// The ids of a suggestions file (`terrafis tune --suggest`: a CSV whose first column is `id`), in
// file order; false and `error` when it cannot be read.
bool ReadSuggestedIds(const std::string& path, std::vector<std::string>* ids, std::string* error);
std::uint64_t DefaultSeed(const std::string& rater, Phase phase);

class LabelServer {
 public:
  // Reads and checks the set: every sample needs its image for the phase (the left image in the
  // raw phase, processed/ID.png in the processed phase); the error lists every missing one.
  static std::unique_ptr<LabelServer> Create(const LabelOptions& options, std::string* error);
  ~LabelServer();
  // Binds 127.0.0.1:port (0 = any free port); false with a reason when the port is taken.
  bool Bind(int port, std::string* error);
  int port() const;
  // Serves until Stop() (from any thread).
  void Run();
  void Stop();
  const std::vector<std::string>& order() const;

 private:
  LabelServer();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace terrafis::label
