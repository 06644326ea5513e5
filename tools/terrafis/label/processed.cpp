// Processed images by the stereo terrain assessment (terrain/terrain_assessment.h), cached.
#include "processed.h"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <system_error>

#include "label_server.h"
#include "manifest.h"
#include "terrafis/terrain/camera.h"
#include "terrafis/terrain/image.h"
#include "terrafis/terrain/terrain_assessment.h"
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
  std::unique_ptr<terrain::TerrainAssessor> assessor;  // made only when a sample needs it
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
    const fs::path left = Resolve(dir, row[left_col]), right = Resolve(dir, row[right_col]);
    if (UpToDate(png, {left, right, calibration}) && fs::is_regular_file(json_path, ec)) {
      ++summary->cached;
      if (progress) progress(id);
      continue;
    }
    if (!assessor) {
      terrain::CameraRig rig;
      std::string why;
      if (!terrain::ReadCalibration(calibration.string(), &rig, &why)) {
        *error = calibration.string() + ": " + why;
        return false;
      }
      assessor = terrain::TerrainAssessor::Create(rig, terrain::TerrainAssessmentOptions{},
                                                  rules_path, &why);
      if (!assessor) {
        *error = "cannot make the stereo assessment: " + why;
        return false;
      }
    }
    terrain::Image8 left_image, right_image;
    std::string why;
    if (!terrain::ReadImage(left.string(), 1, &left_image, &why) ||
        !terrain::ReadImage(right.string(), 1, &right_image, &why)) {
      summary->failed.push_back(id + ": " + why);
      continue;
    }
    terrain::TerrainAssessment assessment;
    terrain::TerrainDebugImages debug;
    if (!assessor->Assess(left_image, right_image, &assessment, &debug, &why)) {
      summary->failed.push_back(id + ": " + why);
      continue;
    }
    nlohmann::json json = VerdictJson(assessment.view);
    json["id"] = id;
    json["horizon_row"] = std::isfinite(assessment.horizon_row)
                              ? nlohmann::json(assessment.horizon_row)
                              : nlohmann::json(nullptr);
    json["rocks"] = static_cast<int>(assessment.rocks.size());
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
