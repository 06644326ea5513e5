// The labelling server: the set's state (order, ratings, skips) behind one mutex, the JSON API
// and the embedded page, on cpp-httplib bound to 127.0.0.1.
#include "label_server.h"

#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <system_error>

#include "assets.h"
#include "report.h"

namespace terrafis::label {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

bool IsAnnotationOrReserved(const std::string& column) {
  return column == "id" || column == "left" || column == "right" || column.rfind("label_", 0) == 0;
}

// An id that can name a file of its own (processed/ID.png).
bool IsFileNameSafe(const std::string& id) {
  if (id.empty() || id.front() == '.' || id.size() > 128) return false;
  for (char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

std::string ContentTypeOf(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".bmp") return "image/bmp";
  return "application/octet-stream";
}

void SendJson(httplib::Response& res, const json& body, int status = 200) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(body.dump(), "application/json");
}

void SendError(httplib::Response& res, int status, const std::string& message) {
  SendJson(res, json{{"error", message}}, status);
}

// A free-standing bind probe: cpp-httplib reports a failed bind without the reason.
std::string BindFailureReason(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return std::strerror(errno);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string reason = "unknown reason";
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    reason = std::strerror(errno);
  }
  ::close(fd);
  return reason;
}

}  // namespace

bool LabelOptions::IsValid(std::string* why) const {
  if (set_path.empty()) {
    *why = "no labelled set given";
    return false;
  }
  return IsValidRaterName(rater, why);
}

void ResolveSet(const std::string& set_path, std::string* dir, std::string* manifest) {
  std::error_code ec;
  fs::path path(set_path);
  if (fs::is_directory(path, ec)) {
    *dir = path.string();
    *manifest = (path / "manifest.csv").string();
  } else {
    fs::path parent = path.parent_path();
    *dir = parent.empty() ? "." : parent.string();
    *manifest = path.string();
  }
}

std::string ProcessedImagePath(const std::string& set_dir, const std::string& id) {
  return (fs::path(set_dir) / "processed" / (id + ".png")).string();
}

std::vector<std::string> OrderWithFirst(const std::vector<std::string>& ids,
                                        const std::vector<std::string>& first, std::uint64_t seed) {
  std::vector<std::string> order, rest;
  std::set<std::string> taken;
  const std::set<std::string> known(ids.begin(), ids.end());
  for (const std::string& id : first) {
    if (known.count(id) != 0 && taken.insert(id).second) order.push_back(id);
  }
  for (const std::string& id : ids) {
    if (taken.count(id) == 0) rest.push_back(id);
  }
  for (std::string& id : ShuffledOrder(std::move(rest), seed)) order.push_back(std::move(id));
  return order;
}

bool ReadSuggestedIds(const std::string& path, std::vector<std::string>* ids, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot read the suggestions (run `terrafis tune ... --suggest N` first)";
    return false;
  }
  ids->clear();
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string id = line.substr(0, line.find(','));
    if (number == 1) {
      if (id != "id") {
        *error = path + ":1:1: error: expected the header 'id,...' of a suggestions file";
        return false;
      }
      continue;
    }
    if (!id.empty()) ids->push_back(id);
  }
  return true;
}

std::vector<std::string> ShuffledOrder(std::vector<std::string> ids, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  for (std::size_t i = ids.size(); i > 1; --i) {
    // Rejection sampling keeps every position equally likely (no modulo bias).
    const std::uint64_t bound = i;
    const std::uint64_t limit = std::mt19937_64::max() - std::mt19937_64::max() % bound;
    std::uint64_t draw = random();
    while (draw >= limit) draw = random();
    std::swap(ids[i - 1], ids[draw % bound]);
  }
  return ids;
}

std::uint64_t DefaultSeed(const std::string& rater, Phase phase) {
  std::uint64_t hash = 1469598103934665603ull;  // FNV-1a 64
  const std::string key = rater + "/" + ToString(phase);
  for (unsigned char c : key) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  return hash;
}

struct LabelServer::Impl {
  LabelOptions options;
  std::string set_dir;
  ManifestFile manifest{""};
  RaterColumns columns;
  std::vector<std::string> order;

  std::mutex mutex;  // guards everything below and serialises manifest writes
  Table table;
  std::map<std::string, std::string> images;            // id -> image for the phase
  std::map<std::string, std::string> processed_images;  // id -> processed image, when present
  std::map<std::string, json> features;                 // id -> {name: value}
  std::set<std::string> skipped;

  httplib::Server http;
  int port = -1;

  std::optional<double> RatingOf(int row) const {
    const int col = table.Find(columns.rating);
    if (col < 0) return std::nullopt;
    if (columns.primary) {
      const int by = table.Find(columns.by);
      if (by < 0 || table.rows[row][by] != options.rater) return std::nullopt;
    }
    return ParseRating(table.rows[row][col]);
  }

  json Progress() const {
    int rated = 0;
    for (std::size_t r = 0; r < table.rows.size(); ++r)
      rated += RatingOf(static_cast<int>(r)) ? 1 : 0;
    int skipped_unrated = 0;
    for (const auto& id : skipped) {
      const int row = table.FindRow(id);
      if (row >= 0 && !RatingOf(row)) ++skipped_unrated;
    }
    return {{"rated", rated},
            {"total", static_cast<int>(table.rows.size())},
            {"skipped", skipped_unrated}};
  }

  bool Finished() const {
    const json p = Progress();
    return p["rated"] == p["total"];
  }

  json SampleJson(const std::string& id) const {
    const int row = table.FindRow(id);
    json sample = {{"id", id}};
    const auto rating = row >= 0 ? RatingOf(row) : std::nullopt;
    sample["rating"] = rating ? json(*rating) : json(nullptr);
    sample["skipped"] = !rating && skipped.count(id) > 0;
    if (const int at = table.Find(columns.at); row >= 0 && at >= 0 && rating) {
      sample["at"] = table.rows[row][at];
    }
    if (auto it = features.find(id); it != features.end()) sample["features"] = it->second;
    return sample;
  }

  json State() const {
    json samples = json::array();
    for (const auto& id : order) samples.push_back(SampleJson(id));
    const bool processed_available = !processed_images.empty();
    return {{"set", fs::path(set_dir).filename().string()},
            {"phase", ToString(options.phase)},
            {"rater", options.rater},
            {"columns", {{"rating", columns.rating}, {"at", columns.at}, {"by", columns.by}}},
            {"second_rater", !columns.primary},
            {"samples", samples},
            {"progress", Progress()},
            {"processed_available", processed_available},
            {"processed_hidden",
             options.phase == Phase::kRaw &&
                 (!processed_available || (options.hide_processed && !Finished()))}};
  }

  void Routes();
};

LabelServer::LabelServer() : impl_(std::make_unique<Impl>()) {}
LabelServer::~LabelServer() { Stop(); }

std::unique_ptr<LabelServer> LabelServer::Create(const LabelOptions& options, std::string* error) {
  std::string why;
  if (!options.IsValid(&why)) {
    *error = why;
    return nullptr;
  }
  std::unique_ptr<LabelServer> server(new LabelServer());
  Impl& impl = *server->impl_;
  impl.options = options;
  std::string manifest_path;
  ResolveSet(options.set_path, &impl.set_dir, &manifest_path);
  impl.manifest = ManifestFile(manifest_path);
  if (!impl.manifest.Read(&impl.table, error)) return nullptr;
  if (impl.table.rows.empty()) {
    *error = manifest_path + ": no samples: the manifest has a header only";
    return nullptr;
  }
  const int id_col = impl.table.Find("id");
  std::vector<std::string> ids;
  std::set<std::string> seen;
  for (const auto& row : impl.table.rows) {
    if (row[id_col].empty() || !seen.insert(row[id_col]).second) {
      *error =
          manifest_path + ": " +
          (row[id_col].empty() ? "a sample has an empty id" : "duplicate id '" + row[id_col] + "'");
      return nullptr;
    }
    ids.push_back(row[id_col]);
  }

  // Images: every one the phase needs must be there before the expert starts.
  const int left_col = impl.table.Find("left");
  std::vector<std::string> missing;
  std::error_code ec;
  for (std::size_t r = 0; r < ids.size(); ++r) {
    const std::string& id = ids[r];
    std::string left;
    if (left_col >= 0 && !impl.table.rows[r][left_col].empty()) {
      fs::path path(impl.table.rows[r][left_col]);
      if (path.is_relative()) path = fs::path(impl.set_dir) / path;
      left = path.string();
    }
    std::string processed;
    if (IsFileNameSafe(id)) processed = ProcessedImagePath(impl.set_dir, id);
    if (!processed.empty() && fs::is_regular_file(processed, ec)) {
      impl.processed_images[id] = processed;
    }
    if (options.phase == Phase::kRaw) {
      if (left.empty()) {
        missing.push_back(id + ": no left image (empty or absent 'left' column)");
      } else if (!fs::is_regular_file(left, ec)) {
        missing.push_back(id + ": " + impl.table.rows[r][left_col] + " (column 'left')");
      } else {
        impl.images[id] = left;
      }
    } else {
      if (processed.empty()) {
        missing.push_back(id + ": the id cannot name a processed image file");
      } else if (!impl.processed_images.count(id)) {
        missing.push_back(id + ": " + fs::relative(processed, impl.set_dir, ec).string() +
                          " (processed image)");
      } else {
        impl.images[id] = processed;
      }
    }
  }
  if (!missing.empty()) {
    *error = manifest_path + ": " + std::to_string(missing.size()) + " of " +
             std::to_string(ids.size()) + " samples have no image for the " +
             ToString(options.phase) + " phase:";
    for (const auto& m : missing) *error += "\n  " + m;
    return nullptr;
  }

  // Feature values: the manifest's numeric columns, then what the processed pipeline measured.
  for (std::size_t r = 0; r < ids.size(); ++r) {
    json values = json::object();
    for (std::size_t c = 0; c < impl.table.columns.size(); ++c) {
      if (IsAnnotationOrReserved(impl.table.columns[c])) continue;
      char* end = nullptr;
      const std::string& text = impl.table.rows[r][c];
      const double v = std::strtod(text.c_str(), &end);
      if (!text.empty() && end == text.c_str() + text.size() && std::isfinite(v)) {
        values[impl.table.columns[c]] = v;
      }
    }
    if (IsFileNameSafe(ids[r])) {
      std::ifstream in(fs::path(impl.set_dir) / "processed" / (ids[r] + ".json"));
      if (in) {
        const json measured = json::parse(in, nullptr, false);
        if (measured.is_object() && measured.contains("features") &&
            measured["features"].is_object()) {
          for (const auto& [name, value] : measured["features"].items()) {
            if (value.is_number() && !values.contains(name)) values[name] = value;
          }
        }
      }
    }
    if (!values.empty()) impl.features[ids[r]] = values;
  }

  impl.columns = ColumnsFor(impl.table, options.phase, options.rater);
  const std::uint64_t seed =
      options.seed != 0 ? options.seed : DefaultSeed(options.rater, options.phase);
  impl.order = OrderWithFirst(ids, options.first, seed);
  impl.Routes();
  return server;
}

void LabelServer::Impl::Routes() {
  // httplib's default adds SO_REUSEPORT, with which a second server would share a port already in
  // use (and get half of its requests); SO_REUSEADDR alone still allows a quick restart.
  http.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  http.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
    std::lock_guard lock(mutex);
    SendJson(res, State());
  });

  http.Get("/api/image", [this](const httplib::Request& req, httplib::Response& res) {
    const std::string id = req.get_param_value("id");
    std::string view =
        req.has_param("view") ? req.get_param_value("view") : ToString(options.phase);
    std::string path;
    {
      std::lock_guard lock(mutex);
      if (table.FindRow(id) < 0) return SendError(res, 404, "no sample '" + id + "'");
      if (view == ToString(options.phase)) {
        path = images[id];
      } else if (view == "processed") {
        if (options.hide_processed && !Finished()) {
          return SendError(res, 403, "processed images are hidden until every raw image is rated");
        }
        auto it = processed_images.find(id);
        if (it == processed_images.end()) {
          return SendError(res, 404, "no processed image for '" + id + "'");
        }
        path = it->second;
      } else if (view == "raw") {
        return SendError(res, 403, "the processed phase shows only processed images");
      } else {
        return SendError(res, 400, "view must be raw or processed, not '" + view + "'");
      }
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) return SendError(res, 500, "cannot read " + path);
    std::stringstream data;
    data << in.rdbuf();
    res.set_header("Cache-Control", "no-store");
    res.set_content(data.str(), ContentTypeOf(path));
  });

  auto parse_body = [](const httplib::Request& req, httplib::Response& res, json* body) {
    *body = json::parse(req.body, nullptr, false);
    if (body->is_discarded() || !body->is_object() || !body->contains("id") ||
        !(*body)["id"].is_string()) {
      SendError(res, 400, "expected a JSON object with a string \"id\"");
      return false;
    }
    return true;
  };

  http.Post("/api/rate", [this, parse_body](const httplib::Request& req, httplib::Response& res) {
    json body;
    if (!parse_body(req, res, &body)) return;
    const std::string id = body["id"];
    if (!body.contains("rating")) return SendError(res, 400, "missing \"rating\"");
    std::optional<double> rating;
    if (!body["rating"].is_null()) {
      if (!body["rating"].is_number()) return SendError(res, 400, "\"rating\" must be a number");
      const double v = body["rating"];
      if (!(v >= 0 && v <= 10) || std::fmod(v * 2.0, 1.0) != 0.0) {
        return SendError(res, 400, "a rating is 0..10 in steps of 0.5");
      }
      rating = v;
    }
    std::lock_guard lock(mutex);
    if (table.FindRow(id) < 0) return SendError(res, 404, "no sample '" + id + "'");
    std::string error;
    Table written;
    if (!manifest.StoreRating(id, columns, options.rater, rating, UtcTimestampNow(), &written,
                              &error)) {
      return SendError(res, 500, error);
    }
    table = std::move(written);
    if (rating) skipped.erase(id);
    SendJson(res, {{"sample", SampleJson(id)}, {"progress", Progress()}});
  });

  http.Post("/api/skip", [this, parse_body](const httplib::Request& req, httplib::Response& res) {
    json body;
    if (!parse_body(req, res, &body)) return;
    const std::string id = body["id"];
    std::lock_guard lock(mutex);
    if (table.FindRow(id) < 0) return SendError(res, 404, "no sample '" + id + "'");
    skipped.insert(id);
    SendJson(res, {{"sample", SampleJson(id)}, {"progress", Progress()}});
  });

  http.Get("/api/report", [this](const httplib::Request&, httplib::Response& res) {
    std::lock_guard lock(mutex);
    // The file, not the cached table: other raters' processes may have written since.
    Table current;
    std::string error;
    if (!manifest.Read(&current, &error)) return SendError(res, 500, error);
    res.set_header("Cache-Control", "no-store");
    res.set_content(ReportJson(BuildReport(current, options.fuzzy, options.fuzzy_source)),
                    "application/json");
  });

  http.Get(R"(/[a-z.]*)", [](const httplib::Request& req, httplib::Response& res) {
    const Asset* asset = FindAsset(req.path);
    if (asset == nullptr) return SendError(res, 404, "no page " + req.path);
    res.set_content(std::string(asset->body), std::string(asset->content_type).c_str());
  });
}

bool LabelServer::Bind(int port, std::string* error) {
  if (port < 0 || port > 65535) {
    *error = "port " + std::to_string(port) + " is not 0..65535";
    return false;
  }
  if (port == 0) {
    impl_->port = impl_->http.bind_to_any_port("127.0.0.1");
    if (impl_->port < 0) {
      *error = "cannot listen on 127.0.0.1 (" + BindFailureReason(0) + ")";
      return false;
    }
    return true;
  }
  if (!impl_->http.bind_to_port("127.0.0.1", port)) {
    *error = "cannot listen on 127.0.0.1:" + std::to_string(port) + " (" + BindFailureReason(port) +
             "); is another server using the port? Choose one with --port";
    return false;
  }
  impl_->port = port;
  return true;
}

int LabelServer::port() const { return impl_->port; }
void LabelServer::Run() { impl_->http.listen_after_bind(); }
void LabelServer::Stop() {
  if (impl_ && impl_->http.is_running()) impl_->http.stop();
}
const std::vector<std::string>& LabelServer::order() const { return impl_->order; }

}  // namespace terrafis::label
