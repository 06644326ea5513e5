// `terrafis terrain LEFT RIGHT --calib FILE [--rules FILE] [--json] [--debug-out DIR]`: the stereo
// terrain assessment of Howard et al. (2001) on one pair: rock statistics, roughness, slope and
// traversability for the whole view and its left/front/right thirds; with --debug-out, the
// processed image of the paper's Fig. 1 (horizon line and rocks over the left image) and the
// disparity as pictures.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>

#include "command.h"
#include "terrafis/terrain/image.h"
#include "terrafis/terrain/terrain_assessment.h"

namespace terrafis::cli {
namespace {

namespace fs = std::filesystem;

// Checks an image file before decoding it: OpenCV decodes some truncated files without complaint
// (a JPEG cut short decodes to a picture grey at the bottom), so the container must be complete.
bool CheckImageFile(const std::string& path, std::string* error) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    *error = path + ": no such file";
    return false;
  }
  if (fs::is_directory(path, ec)) {
    *error = path + ": is a directory, not an image";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot read image";
    return false;
  }
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.empty()) {
    *error = path + ": empty file, not an image";
    return false;
  }
  const std::string png_magic = "\x89PNG\r\n\x1a\n";
  if (bytes.rfind(png_magic, 0) == 0) {
    // The last chunk of a complete PNG is IEND: length 0, type, CRC AE 42 60 82.
    const std::string iend("IEND\xae\x42\x60\x82", 8);
    if (bytes.size() < png_magic.size() + 12 || bytes.compare(bytes.size() - 8, 8, iend) != 0) {
      *error = path + ": truncated PNG (no IEND chunk at the end)";
      return false;
    }
    return true;
  }
  if (bytes.size() >= 3 && static_cast<unsigned char>(bytes[0]) == 0xFF &&
      static_cast<unsigned char>(bytes[1]) == 0xD8 &&
      static_cast<unsigned char>(bytes[2]) == 0xFF) {
    // A complete JPEG ends with the EOI marker FF D9 (some writers pad after it).
    const std::size_t eoi = bytes.rfind("\xff\xd9");
    if (eoi == std::string::npos || eoi + 2 + 16 < bytes.size() || eoi < 3) {
      *error = path + ": truncated JPEG (no end-of-image marker)";
      return false;
    }
    return true;
  }
  *error = path + ": not a PNG or JPEG image";
  return false;
}

std::string Number(double v, int decimals = 3) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : std::string("unknown");
}

std::string JsonNumber(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : "null"; }

std::string VerdictJson(const terrain::TerrainVerdict& v) {
  return fmt::format(
      "{{\"known\": {}, \"ground_points\": {}, \"ground_area_m2\": {}, \"small_count\": {}, "
      "\"large_count\": {}, \"small_rocks\": {}, \"large_rocks\": {}, \"separation_m\": {}, "
      "\"separation\": {}, \"slope_deg\": {}, \"slope\": {}, \"roughness\": {}, "
      "\"traversability\": {}}}",
      v.known ? "true" : "false", v.ground_points, JsonNumber(v.ground_area_m2), v.small_count,
      v.large_count, JsonNumber(v.small_rocks), JsonNumber(v.large_rocks),
      JsonNumber(v.separation_m), JsonNumber(v.separation), JsonNumber(v.slope_deg),
      JsonNumber(v.slope), JsonNumber(v.roughness), JsonNumber(v.traversability));
}

class TerrainCommand : public Command {
 public:
  void Setup(CLI::App& app) override {
    app.footer(
        "Stereo terrain assessment (Howard et al. 2001): disparity (StereoSGBM), horizon line, "
        "rocks, ground-plane slope (PCL RANSAC) and the traversability rule base, for the whole "
        "view and its left, front and right thirds. 'unknown' where too little ground is "
        "visible.");
    app.add_option("LEFT", left_, "left image (PNG or JPEG)")->required();
    app.add_option("RIGHT", right_, "right image (PNG or JPEG)")->required();
    app.add_option("--calib", calib_,
                   "stereo calibration (OpenCV YAML, as `terrafis sim render` writes it)")
        ->required();
    app.add_option("--rules", rules_,
                   "traversability rules (default: the shipped rules/traversability.rules)");
    app.add_flag("--json", json_, "print JSON instead of a table");
    app.add_option("--debug-out", debug_out_,
                   "write overlay.png (horizon and rocks over the left image) and disparity.png "
                   "here");
    app.add_option("--body-pitch", body_pitch_deg_, "body pitch from the IMU (deg, nose up > 0)");
    app.add_option("--body-roll", body_roll_deg_, "body roll from the IMU (deg)");
    app.add_option("--size-rule", size_rule_,
                   "small vs large rocks: 'pixels' (the paper's pixel count) or 'metric' (height "
                   "from depth)")
        ->check(CLI::IsMember({"pixels", "metric"}));
  }

  int Run() override {
    std::string error;
    terrain::StereoCalibration calibration;
    if (!terrain::ReadStereoCalibration(calib_, &calibration, &error)) throw InputError(error);
    terrain::Image8 left, right;
    for (const auto& [path, image] : {std::pair{&left_, &left}, {&right_, &right}}) {
      if (!CheckImageFile(*path, &error)) throw InputError(error);
      if (!terrain::ReadImage(*path, 3, image, &error)) throw InputError(error);
    }
    if (left.width != right.width || left.height != right.height)
      throw InputError(fmt::format("{}: image is {}x{} but {} is {}x{}", right_, right.width,
                                   right.height, left_, left.width, left.height));
    if (left.width != calibration.rig.camera.width || left.height != calibration.rig.camera.height)
      throw InputError(fmt::format("{}: image is {}x{} but calibration {} is for {}x{}", left_,
                                   left.width, left.height, calib_, calibration.rig.camera.width,
                                   calibration.rig.camera.height));
    terrain::TerrainAssessmentOptions options;
    options.body_pitch = body_pitch_deg_ * std::numbers::pi / 180.0;
    options.body_roll = body_roll_deg_ * std::numbers::pi / 180.0;
    options.size_rule = size_rule_ == "metric" ? terrain::RockSizeRule::kMetricSize
                                               : terrain::RockSizeRule::kPixelCount;
    std::unique_ptr<terrain::TerrainAssessor> assessor =
        terrain::TerrainAssessor::Create(calibration, options, rules_, &error);
    if (!assessor) throw InputError(error);
    terrain::TerrainAssessment result;
    terrain::TerrainDebugImages debug;
    if (!assessor->Assess(left, right, &result, debug_out_.empty() ? nullptr : &debug, &error))
      throw InputError(left_ + ": " + error);
    if (!debug_out_.empty()) {
      std::error_code ec;
      fs::create_directories(debug_out_, ec);
      if (ec) throw InputError(debug_out_ + ": cannot create directory: " + ec.message());
      if (!terrain::WritePng(debug.overlay, (fs::path(debug_out_) / "overlay.png").string(),
                             &error) ||
          !terrain::WritePng(debug.disparity, (fs::path(debug_out_) / "disparity.png").string(),
                             &error))
        throw InputError(error);
    }
    const char* names[] = {"left", "front", "right"};
    if (json_) {
      std::string rocks;
      for (const terrain::DetectedRock& r : result.rocks) {
        if (!rocks.empty()) rocks += ", ";
        rocks += fmt::format(
            "{{\"pixels\": {}, \"bbox\": [{}, {}, {}, {}], \"distance_m\": {}, \"height_m\": {}, "
            "\"width_m\": {}, \"large\": {}, \"sector\": \"{}\"}}",
            r.pixels, r.bbox[0], r.bbox[1], r.bbox[2], r.bbox[3], JsonNumber(r.distance),
            JsonNumber(r.height), JsonNumber(r.width), r.large ? "true" : "false",
            names[static_cast<int>(r.sector)]);
      }
      std::fputs(fmt::format("{{\"view\": {}, \"sectors\": {{\"left\": {}, \"front\": {}, "
                             "\"right\": {}}}, \"horizon_row\": {}, \"rocks\": [{}], "
                             "\"ms\": {{\"disparity\": {:.2f}, \"rocks\": {:.2f}, \"plane\": "
                             "{:.2f}, \"fuzzy\": {:.2f}}}}}\n",
                             VerdictJson(result.view), VerdictJson(result.sectors[0]),
                             VerdictJson(result.sectors[1]), VerdictJson(result.sectors[2]),
                             JsonNumber(result.horizon_row), rocks, result.ms_disparity,
                             result.ms_rocks, result.ms_plane, result.ms_fuzzy)
                     .c_str(),
                 stdout);
      return kExitOk;
    }
    std::string out = fmt::format("{:<7}{:>10}{:>7}{:>7}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}\n",
                                  "region", "ground_m2", "small", "large", "c_small", "c_large",
                                  "sep", "slope°", "slope", "rough", "trav");
    auto row = [&](const char* name, const terrain::TerrainVerdict& v) {
      if (!v.known) {
        out += fmt::format("{:<7}{:>10}  unknown (too little visible ground: {} points)\n", name,
                           "-", v.ground_points);
        return;
      }
      out += fmt::format("{:<7}{:>10}{:>7}{:>7}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}\n", name,
                         Number(v.ground_area_m2, 1), v.small_count, v.large_count,
                         Number(v.small_rocks), Number(v.large_rocks), Number(v.separation),
                         Number(v.slope_deg, 1), Number(v.slope), Number(v.roughness),
                         Number(v.traversability, 2));
    };
    row("view", result.view);
    for (int s = 0; s < terrain::kSectorCount; ++s) row(names[s], result.sectors[s]);
    out += fmt::format("horizon row at the centre: {}\n", Number(result.horizon_row, 0));
    std::fputs(out.c_str(), stdout);
    return kExitOk;
  }

 private:
  std::string left_, right_, calib_, rules_, debug_out_, size_rule_ = "pixels";
  bool json_ = false;
  double body_pitch_deg_ = 0, body_roll_deg_ = 0;
};

}  // namespace

TERRAFIS_REGISTER_COMMAND(TerrainCommand, "terrain",
                          "stereo terrain assessment of one pair (Howard et al. 2001)")

}  // namespace terrafis::cli
