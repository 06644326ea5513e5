// Stereo features of a labelled set, with the content-hash cache (see stereo_set_features.h).
// Images are read once as bytes: the same bytes are hashed and decoded, so the key always
// describes what was assessed.
#include "terrafis/terrain/stereo_set_features.h"

#include <openssl/evp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <utility>

#include "terrafis/terrain/atomic_file.h"
#include "terrafis/terrain/stereo_pair.h"

namespace terrafis::terrain {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr char kCacheFormat[] = "terrafis-stereo-feature-cache";
constexpr int kCacheFormatVersion = 1;

std::string Resolve(const std::string& dir, const std::string& path) {
  fs::path p(path);
  if (p.is_relative() && !dir.empty()) p = fs::path(dir) / p;
  return p.string();
}

bool ReadBytes(const std::string& path, std::string* bytes, std::string* error) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    *error = path + ": no such file";
    return false;
  }
  if (!fs::is_regular_file(path, ec)) {
    *error = path + ": not a regular file";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot read (permission denied?)";
    return false;
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) {
    *error = path + ": read error";
    return false;
  }
  *bytes = std::move(buffer).str();
  return true;
}

std::string Sha256Hex(const std::string& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_Digest(bytes.data(), bytes.size(), digest, &length, EVP_sha256(), nullptr);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(2 * length);
  for (unsigned int i = 0; i < length; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 15];
  }
  return hex;
}

nlohmann::json NumberOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

bool ReadNumberOrNull(const nlohmann::json& j, double* v) {
  if (j.is_null()) {
    *v = kNaN;
    return true;
  }
  if (!j.is_number()) return false;
  *v = j.get<double>();
  return std::isfinite(*v);
}

// A cache entry, checked field by field: anything malformed is not an entry.
bool ParseEntry(const nlohmann::json& j, std::string* key, StereoSetFeatures* f) {
  if (!j.is_object() || !j.contains("key") || !j["key"].is_string() || !j.contains("known") ||
      !j["known"].is_boolean() || !j.contains("values") || !j["values"].is_array() ||
      !j.contains("slope_deg")) {
    return false;
  }
  *key = j["key"].get<std::string>();
  f->known = j["known"].get<bool>();
  const auto& values = j["values"];
  if (values.size() != StereoFeatureNames().size()) return false;
  f->values.clear();
  for (const auto& v : values) {
    double d = 0;
    if (!ReadNumberOrNull(v, &d)) return false;
    // A known view has every feature in 0..1; an unknown one has none.
    if (f->known ? !(d >= 0 && d <= 1) : std::isfinite(d)) return false;
    f->values.push_back(d);
  }
  if (!ReadNumberOrNull(j["slope_deg"], &f->slope_deg)) return false;
  return true;
}

// Reads the cache; a missing file is an empty cache, an unusable one an empty cache and a warning.
std::map<std::string, StereoSetFeatures> ReadCache(const std::string& path,
                                                   std::vector<std::string>* warnings,
                                                   bool* needs_rewrite) {
  std::map<std::string, StereoSetFeatures> entries;
  std::error_code ec;
  if (!fs::exists(path, ec)) return entries;
  std::string text, error;
  auto reject = [&](const std::string& why) {
    warnings->push_back(path + ": ignoring the feature cache (" + why + "); recomputing");
    *needs_rewrite = true;
    entries.clear();
    return entries;
  };
  if (!ReadBytes(path, &text, &error)) return reject(error);
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return reject("not valid JSON");
  if (!j.contains("format") || j["format"] != kCacheFormat) return reject("not a feature cache");
  if (!j.contains("format_version") || j["format_version"] != kCacheFormatVersion) {
    return reject("unsupported format version");
  }
  if (!j.contains("entries") || !j["entries"].is_array() || !j.contains("checksum") ||
      !j["checksum"].is_string()) {
    return reject("missing entries or checksum");
  }
  // The checksum catches edits and damage that still parse as JSON (a changed digit).
  if (Sha256Hex(j["entries"].dump()) != j["checksum"].get<std::string>()) {
    return reject("checksum mismatch");
  }
  for (const auto& e : j["entries"]) {
    std::string key;
    StereoSetFeatures f;
    if (!ParseEntry(e, &key, &f)) return reject("malformed entry");
    entries.emplace(key, std::move(f));
  }
  return entries;
}

std::string CacheText(const std::vector<std::pair<std::string, std::string>>& id_keys,
                      const std::vector<StereoSetFeatures>& features) {
  nlohmann::json entries = nlohmann::json::array();
  for (std::size_t i = 0; i < features.size(); ++i) {
    nlohmann::json values = nlohmann::json::array();
    for (double v : features[i].values) values.push_back(NumberOrNull(v));
    entries.push_back({{"id", id_keys[i].first},
                       {"key", id_keys[i].second},
                       {"known", features[i].known},
                       {"values", values},
                       {"slope_deg", NumberOrNull(features[i].slope_deg)}});
  }
  nlohmann::json names = StereoFeatureNames();
  nlohmann::json j = {{"format", kCacheFormat},
                      {"format_version", kCacheFormatVersion},
                      {"extractor", StereoPipelineFingerprint()},
                      {"features", names},
                      {"checksum", Sha256Hex(entries.dump())},
                      {"entries", entries}};
  return j.dump(1) + "\n";
}

StereoSetFeatures FromVerdict(const TerrainVerdict& v) {
  StereoSetFeatures f;
  f.known = v.known;
  if (v.known) {
    f.values = {v.small_rocks, v.large_rocks, v.separation, v.slope};
    f.slope_deg = v.slope_deg;
    // The assessor promises normalised inputs; anything else is reported as unknown, not fed on.
    for (double x : f.values) f.known &= x >= 0 && x <= 1;
  }
  if (!f.known) {
    f.values.assign(StereoFeatureNames().size(), kNaN);
    f.slope_deg = kNaN;
  }
  return f;
}

}  // namespace

const std::vector<std::string>& StereoFeatureNames() {
  static const std::vector<std::string> names = {"small_rocks", "large_rocks", "separation",
                                                 "slope"};
  return names;
}

bool StereoSetOptions::IsValid(std::string* why) const {
  std::string reason;
  if (!assessment.IsValid(&reason)) {
    if (why) *why = "extraction options: " + reason;
    return false;
  }
  return true;
}

bool ExtractStereoSetFeatures(const std::vector<StereoSetSample>& samples,
                              const StereoSetOptions& options, StereoSetResult* result,
                              std::string* error) {
  const Clock::time_point start = Clock::now();
  *result = StereoSetResult{};
  std::string why;
  if (!options.IsValid(&why)) {
    *error = why;
    return false;
  }
  const std::string calibration_path = options.calibration.empty()
                                           ? Resolve(options.set_dir, "calibration.yaml")
                                           : options.calibration;
  const std::string cache_path = options.cache_path.empty()
                                     ? Resolve(options.set_dir, "features.cache.json")
                                     : options.cache_path;
  std::string calibration_bytes;
  if (!ReadBytes(calibration_path, &calibration_bytes, error)) return false;
  // The one assessment every caller shares (stereo_pair.h), with the set's options.
  std::unique_ptr<StereoPairAssessor> assessor =
      StereoPairAssessor::Create(calibration_path, options.assessment, "", error);
  if (!assessor) return false;
  const std::string calibration_hash = Sha256Hex(calibration_bytes);
  const std::string options_text = AssessmentOptionsFingerprint(options.assessment);

  bool rewrite = false;
  std::map<std::string, StereoSetFeatures> cache;
  if (options.use_cache) cache = ReadCache(cache_path, &result->warnings, &rewrite);

  std::vector<std::pair<std::string, std::string>> id_keys;
  double extract_seconds = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const StereoSetSample& s = samples[i];
    const std::string left_path = Resolve(options.set_dir, s.left);
    const std::string right_path = Resolve(options.set_dir, s.right);
    // Read once: the bytes hashed for the key are the bytes decoded.
    std::string left_bytes, right_bytes;
    if (!ReadStereoImageBytes(left_path, &left_bytes, error)) return false;
    if (!ReadStereoImageBytes(right_path, &right_bytes, error)) return false;
    char attitude[96];
    std::snprintf(attitude, sizeof attitude, " pitch_deg=%.17g roll_deg=%.17g", s.pitch_deg,
                  s.roll_deg);
    const std::string key = Sha256Hex(StereoPipelineFingerprint() + "\n" + Sha256Hex(left_bytes) +
                                      "\n" + Sha256Hex(right_bytes) + "\n" + calibration_hash +
                                      "\n" + options_text + attitude);
    id_keys.emplace_back(s.id, key);

    if (auto it = cache.find(key); it != cache.end()) {
      StereoSetFeatures f = it->second;
      f.from_cache = true;
      result->features.push_back(std::move(f));
      ++result->cache_hits;
    } else {
      const Clock::time_point t0 = Clock::now();
      Image8 left, right;
      if (!DecodeStereoImage(left_bytes, left_path, &left, error)) return false;
      if (!DecodeStereoImage(right_bytes, right_path, &right, error)) return false;
      TerrainAssessment assessment;
      if (!assessor->Assess(left, left_path, right, right_path, s.pitch_deg, s.roll_deg,
                            &assessment, nullptr, error))
        return false;
      result->features.push_back(FromVerdict(assessment.view));
      ++result->extracted;
      rewrite = true;
      extract_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    }
    if (options.progress) {
      StereoSetProgress p;
      p.done = static_cast<int>(i + 1);
      p.total = static_cast<int>(samples.size());
      p.extracted = result->extracted;
      p.pairs_per_second = extract_seconds > 0 ? result->extracted / extract_seconds : 0;
      options.progress(p);
    }
  }
  // Only this set's entries are kept: a cache describes the set next to it.
  std::set<std::string> keys;
  for (const auto& ik : id_keys) keys.insert(ik.second);
  if (options.use_cache && (rewrite || cache.size() != keys.size())) {
    std::string write_error;
    if (WriteFileAtomically(cache_path, CacheText(id_keys, result->features), &write_error)) {
      result->cache_written = true;
    } else {
      result->warnings.push_back(write_error + " (the feature cache is not saved)");
    }
  }
  result->seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return true;
}

}  // namespace terrafis::terrain
