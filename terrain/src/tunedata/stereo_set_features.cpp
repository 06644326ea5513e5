// Stereo features of a labelled set, with the content-hash cache (see stereo_set_features.h).
// Images are read once as bytes: the same bytes are hashed and decoded, so the key always
// describes what was assessed.
#include "terrafis/terrain/stereo_set_features.h"

#include <openssl/evp.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>
#include <utility>

#include "../sim/files.h"
#include "terrafis/terrain/camera.h"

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

// OpenCV decodes some truncated files without complaint (a JPEG cut short comes back grey at the
// bottom), so PNG and JPEG must end the way their formats say a file ends.
bool CheckComplete(const std::string& bytes, const std::string& path, std::string* error) {
  auto starts = [&](std::string_view magic) { return bytes.compare(0, magic.size(), magic) == 0; };
  if (starts("\x89PNG\r\n\x1a\n")) {
    // The last chunk is IEND: length 0, type, CRC (12 bytes).
    if (bytes.size() < 20 || bytes.compare(bytes.size() - 8, 4, "IEND") != 0) {
      *error = path + ": truncated PNG (no IEND chunk at the end)";
      return false;
    }
  } else if (starts("\xff\xd8")) {
    std::size_t end = bytes.size();
    while (end > 2 && bytes[end - 1] == '\0') --end;  // some writers pad with zeros
    if (end < 4 || static_cast<unsigned char>(bytes[end - 2]) != 0xFF ||
        static_cast<unsigned char>(bytes[end - 1]) != 0xD9) {
      *error = path + ": truncated JPEG (no end-of-image marker)";
      return false;
    }
  }
  return true;
}

bool DecodeRgb(const std::string& bytes, const std::string& path, Image8* image,
               std::string* error) {
  if (!CheckComplete(bytes, path, error)) return false;
  cv::Mat mat;
  try {
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
    mat = cv::imdecode(raw, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    mat.release();
  }
  if (mat.empty()) {
    *error = path + ": cannot decode the image (not a PNG/JPEG OpenCV reads, or corrupt)";
    return false;
  }
  cv::cvtColor(mat, mat, cv::COLOR_BGR2RGB);
  image->width = mat.cols;
  image->height = mat.rows;
  image->channels = 3;
  image->pixels.assign(mat.data, mat.data + mat.total() * mat.elemSize());
  return true;
}

// Every option that changes the extracted numbers, in a fixed textual form ("%.17g" keeps every
// double exactly). A field added to the options must be added here, or caches would not see it.
std::string OptionsText(const TerrainAssessmentOptions& o, double pitch_deg, double roll_deg) {
  const DisparitySettings& d = o.disparity;
  char disparity[512], rest[1024];
  std::snprintf(disparity, sizeof disparity,
                "min_disparity=%d num_disparities=%d block_size=%d p1=%d p2=%d disp12=%d "
                "prefilter=%d uniqueness=%d speckle_window=%d speckle_range=%d three_way=%d",
                d.min_disparity, d.num_disparities, d.block_size, d.p1_per_pixel, d.p2_per_pixel,
                d.disp12_max_diff, d.pre_filter_cap, d.uniqueness_ratio, d.speckle_window,
                d.speckle_range, d.three_way ? 1 : 0);
  std::snprintf(rest, sizeof rest,
                " size_rule=%d large_rock_pixels=%d large_rock_height=%.17g min_rock_pixels=%d "
                "min_rock_height=%.17g min_range=%.17g max_range=%.17g small_full=%.17g "
                "large_full=%.17g separation_full=%.17g max_slope_deg=%.17g "
                "min_ground_points=%d min_ground_area=%.17g pitch_deg=%.17g roll_deg=%.17g",
                static_cast<int>(o.size_rule), o.large_rock_pixels, o.large_rock_height,
                o.min_rock_pixels, o.min_rock_height, o.min_range, o.max_range, o.small_rocks_full,
                o.large_rocks_full, o.separation_full, o.max_slope_deg, o.min_ground_points,
                o.min_ground_area_m2, pitch_deg, roll_deg);
  const TerrainAssessmentOptions::GroundSettings& g = o.ground;
  const TerrainAssessmentOptions::RockDetectionSettings& r = o.rocks;
  char ground[512], rocks[2048];
  std::snprintf(ground, sizeof ground,
                " ground.point_step=%d ground.voxel=%.17g ground.inlier_distance=%.17g "
                "ground.ransac_iterations=%d ground.max_tilt_deg=%.17g ground.area_cell=%.17g "
                "ground.horizon_band=%.17g ground.horizon_band_per_m=%.17g "
                "ground.horizon_max_range=%.17g ground.horizon_window=%d ground.horizon_need=%d "
                "ground.horizon_median_half=%d",
                g.point_step, g.voxel, g.inlier_distance, g.ransac_iterations, g.max_tilt_deg,
                g.area_cell, g.horizon_band, g.horizon_band_per_m, g.horizon_max_range,
                g.horizon_window, g.horizon_need, g.horizon_median_half);
  std::snprintf(
      rocks, sizeof rocks,
      " rocks.ground_cell=%.17g rocks.ground_margin=%.17g rocks.ground_cell_points=%d "
      "rocks.grow_factor=%.17g rocks.min_seed_pixels=%d rocks.min_seed_share=%.17g "
      "rocks.height_percentile=%.17g rocks.top_margin=%.17g rocks.depth_step=%.9g "
      "rocks.canny_low=%.17g rocks.canny_high=%.17g rocks.min_silhouette=%.17g "
      "rocks.flank_passes=%d rocks.flank_height=%.9g rocks.band_widths=%d rocks.smear_reach=%d "
      "rocks.band_silhouette=%.17g rocks.tile=%d rocks.blur=%d rocks.sample_tolerance=%.9g "
      "rocks.tile_min_samples=%d rocks.min_chroma_spread=%.9g rocks.min_intensity_spread=%.9g "
      "rocks.unlike_ground=%.9g rocks.unlike_close=%d rocks.appearance_reach=%.17g "
      "rocks.confirm_height=%.17g rocks.min_fill=%.17g rocks.max_width=%.17g "
      "rocks.max_overlap=%.17g rocks.below_horizon=%d rocks.row_reach=%.17g",
      r.ground_cell, r.ground_margin, r.ground_cell_points, r.grow_factor, r.min_seed_pixels,
      r.min_seed_share, r.height_percentile, r.top_margin, static_cast<double>(r.depth_step),
      r.canny_low, r.canny_high, r.min_silhouette, r.flank_passes,
      static_cast<double>(r.flank_height), r.band_widths, r.smear_reach, r.band_silhouette, r.tile,
      r.blur, static_cast<double>(r.sample_tolerance), r.tile_min_samples,
      static_cast<double>(r.min_chroma_spread), static_cast<double>(r.min_intensity_spread),
      static_cast<double>(r.unlike_ground), r.unlike_close, r.appearance_reach, r.confirm_height,
      r.min_fill, r.max_width, r.max_overlap, r.below_horizon, r.row_reach);
  return std::string(disparity) + rest + ground + rocks;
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
                      {"extractor", StereoFeatureExtractorVersion()},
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

const std::string& StereoFeatureExtractorVersion() {
  // Bump the suffix whenever the stereo pipeline's numbers change.
  static const std::string version = "terrain-assessment-6";
  return version;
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
  CameraRig rig;
  std::string calib_error;
  if (!ReadCalibration(calibration_path, &rig, &calib_error)) {
    *error = calib_error.rfind(calibration_path, 0) == 0 ? calib_error
                                                         : calibration_path + ": " + calib_error;
    return false;
  }
  const std::string calibration_hash = Sha256Hex(calibration_bytes);

  bool rewrite = false;
  std::map<std::string, StereoSetFeatures> cache;
  if (options.use_cache) cache = ReadCache(cache_path, &result->warnings, &rewrite);

  // One assessor per body attitude (its options are fixed at creation); sets are taken from few.
  std::map<std::pair<double, double>, std::unique_ptr<TerrainAssessor>> assessors;
  std::vector<std::pair<std::string, std::string>> id_keys;
  double extract_seconds = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const StereoSetSample& s = samples[i];
    const std::string left_path = Resolve(options.set_dir, s.left);
    const std::string right_path = Resolve(options.set_dir, s.right);
    std::string left_bytes, right_bytes;
    if (!ReadBytes(left_path, &left_bytes, error)) return false;
    if (!ReadBytes(right_path, &right_bytes, error)) return false;
    const std::string key =
        Sha256Hex(StereoFeatureExtractorVersion() + "\n" + Sha256Hex(left_bytes) + "\n" +
                  Sha256Hex(right_bytes) + "\n" + calibration_hash + "\n" +
                  OptionsText(options.assessment, s.pitch_deg, s.roll_deg));
    id_keys.emplace_back(s.id, key);

    if (auto it = cache.find(key); it != cache.end()) {
      StereoSetFeatures f = it->second;
      f.from_cache = true;
      result->features.push_back(std::move(f));
      ++result->cache_hits;
    } else {
      const Clock::time_point t0 = Clock::now();
      Image8 left, right;
      if (!DecodeRgb(left_bytes, left_path, &left, error)) return false;
      if (!DecodeRgb(right_bytes, right_path, &right, error)) return false;
      std::unique_ptr<TerrainAssessor>& assessor = assessors[{s.pitch_deg, s.roll_deg}];
      if (!assessor) {
        TerrainAssessmentOptions o = options.assessment;
        o.body_pitch = s.pitch_deg * M_PI / 180.0;
        o.body_roll = s.roll_deg * M_PI / 180.0;
        std::string create_error;
        assessor = TerrainAssessor::Create(rig, o, "", &create_error);
        if (!assessor) {
          *error = calibration_path + ": " + create_error;
          return false;
        }
      }
      TerrainAssessment assessment;
      std::string assess_error;
      if (!assessor->Assess(left, right, &assessment, nullptr, &assess_error)) {
        *error = left_path + ", " + right_path + ": " + assess_error;
        return false;
      }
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
    if (detail::WriteTextAtomically(cache_path, CacheText(id_keys, result->features),
                                    &write_error)) {
      result->cache_written = true;
    } else {
      result->warnings.push_back(write_error + " (the feature cache is not saved)");
    }
  }
  result->seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return true;
}

}  // namespace terrafis::terrain
