// Processed images by the stereo terrain assessment, cached. The pairs go through the assessment
// the tuner's extraction uses (terrafis/terrain/stereo_pair.h) with the tuner's default options
// and each sample's IMU attitude, so the features shown are the features the system is tuned on.
#include "processed.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <system_error>

#include "label_server.h"
#include "manifest.h"
#include "terrafis/terrain/image.h"
#include "terrafis/terrain/stereo_pair.h"
#include "terrafis/terrain/stereo_set_features.h"
#include "terrafis/tuner/output.h"

namespace terrafis::label {
namespace {

namespace fs = std::filesystem;

fs::path Resolve(const std::string& dir, const std::string& image) {
  fs::path path(image);
  return path.is_relative() ? fs::path(dir) / path : path;
}

// True when `out` exists and is at least as new as every input.
bool UpToDate(const fs::path& out, const std::vector<fs::path>& inputs) {
  std::error_code ec;
  const auto out_time = fs::last_write_time(out, ec);
  if (ec) return false;
  for (const auto& input : inputs) {
    const auto t = fs::last_write_time(input, ec);
    if (ec || t > out_time) return false;
  }
  return true;
}

// The IMU attitude of a sample in degrees: an empty field is level (0), as the tuner reads it.
bool ReadAngle(const std::string& text, const std::string& column, double* deg, std::string* why) {
  *deg = 0;
  if (text.empty()) return true;
  const char* begin = text.data() + (text[0] == '+' ? 1 : 0);
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(begin, end, *deg);
  if (ec != std::errc() || ptr != end || !std::isfinite(*deg) || *deg < -90 || *deg > 90) {
    *why = "'" + text + "' in column '" + column + "' is not an angle in -90..90 degrees";
    return false;
  }
  return true;
}

// What a processed JSON was made by: the pipeline's code and every assessment option (the
// attitude included). A JSON made otherwise is made again.
std::string Extraction(const terrain::TerrainAssessmentOptions& options, double pitch_deg,
                       double roll_deg) {
  char attitude[96];
  std::snprintf(attitude, sizeof attitude, " pitch_deg=%.17g roll_deg=%.17g", pitch_deg, roll_deg);
  return terrain::StereoPipelineFingerprint() + " " +
         terrain::AssessmentOptionsFingerprint(options) + attitude;
}

bool MadeBy(const fs::path& json_path, const std::string& extraction) {
  std::ifstream in(json_path, std::ios::binary);
  if (!in) return false;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  return j.is_object() && j.contains("extraction") && j["extraction"] == extraction;
}

nlohmann::json VerdictJson(const terrain::TerrainVerdict& v) {
  if (!v.known) return {{"known", false}};
  return {{"known", true},
          {"features",
           {{"small_rocks", v.small_rocks},
            {"large_rocks", v.large_rocks},
            {"separation", v.separation},
            {"slope", v.slope}}},
          {"slope_deg", v.slope_deg},
          {"roughness", v.roughness},
          {"traversability", v.traversability},
          {"small_count", v.small_count},
          {"large_count", v.large_count}};
}

}  // namespace

bool MakeProcessedImages(const std::string& set_path, const std::string& rules_path,
                         const std::function<void(const std::string& id)>& progress,
                         ProcessedSummary* summary, std::string* error) {
  *summary = ProcessedSummary{};
  std::string dir, manifest_path;
  ResolveSet(set_path, &dir, &manifest_path);
  Table table;
  if (!ManifestFile(manifest_path).Read(&table, error)) return false;
  const int id_col = table.Find("id"), left_col = table.Find("left"),
            right_col = table.Find("right");
  if (left_col < 0 || right_col < 0) {
    *error = manifest_path +
             ": processed images need stereo pairs (columns 'left' and 'right'), or make "
             "processed/ID.png yourself";
    return false;
  }
  const fs::path calibration = fs::path(dir) / "calibration.yaml";
  const int pitch_col = table.Find("imu_pitch_deg"), roll_col = table.Find("imu_roll_deg");
  // The options `terrafis tune` extracts with by default: one options set for both.
  const terrain::TerrainAssessmentOptions options = terrain::StereoSetOptions{}.assessment;
  std::unique_ptr<terrain::StereoPairAssessor> assessor;  // made only when a sample needs it
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "processed", ec);
  if (ec) {
    *error = (fs::path(dir) / "processed").string() + ": " + ec.message();
    return false;
  }
  for (const auto& row : table.rows) {
    const std::string& id = row[id_col];
    const fs::path png = ProcessedImagePath(dir, id);
    const fs::path json_path = fs::path(dir) / "processed" / (id + ".json");
    if (row[left_col].empty() || row[right_col].empty()) {
      if (fs::is_regular_file(png, ec)) {
        ++summary->cached;
      } else {
        summary->failed.push_back(id + ": no stereo pair");
      }
      continue;
    }
    std::string why;
    double pitch_deg = 0, roll_deg = 0;
    if ((pitch_col >= 0 && !ReadAngle(row[pitch_col], "imu_pitch_deg", &pitch_deg, &why)) ||
        (roll_col >= 0 && !ReadAngle(row[roll_col], "imu_roll_deg", &roll_deg, &why))) {
      summary->failed.push_back(id + ": " + why);
      continue;
    }
    const std::string extraction = Extraction(options, pitch_deg, roll_deg);
    const fs::path left = Resolve(dir, row[left_col]), right = Resolve(dir, row[right_col]);
    if (UpToDate(png, {left, right, calibration}) && MadeBy(json_path, extraction)) {
      ++summary->cached;
      if (progress) progress(id);
      continue;
    }
    if (!assessor) {
      assessor =
          terrain::StereoPairAssessor::Create(calibration.string(), options, rules_path, &why);
      if (!assessor) {
        *error = "cannot make the stereo assessment: " + why;
        return false;
      }
    }
    terrain::TerrainAssessment assessment;
    terrain::TerrainDebugImages debug;
    if (!assessor->AssessFiles(left.string(), right.string(), pitch_deg, roll_deg, &assessment,
                               &debug, &why)) {
      summary->failed.push_back(id + ": " + why);
      continue;
    }
    nlohmann::json json = VerdictJson(assessment.view);
    json["id"] = id;
    json["horizon_row"] = std::isfinite(assessment.horizon_row)
                              ? nlohmann::json(assessment.horizon_row)
                              : nlohmann::json(nullptr);
    json["rocks"] = static_cast<int>(assessment.rocks.size());
    json["extraction"] = extraction;
    // The JSON first: a PNG newer than its JSON marks the pair complete.
    if (!tuner::WriteFileAtomically(json_path.string(), json.dump(1) + "\n", &why) ||
        !terrain::WritePng(debug.overlay, png.string(), &why)) {
      summary->failed.push_back(id + ": " + why);
      continue;
    }
    ++summary->made;
    if (progress) progress(id);
  }
  return true;
}

}  // namespace terrafis::label
