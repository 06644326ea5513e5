// `terrafis terrain LEFT RIGHT --calib FILE [--rules FILE] [--json] [--debug-out DIR]`: the stereo
// terrain assessment of Howard et al. (2001) on one pair: rock statistics, roughness, slope and
// traversability for the whole view and its left/front/right thirds; with --debug-out, the
// processed image of the paper's Fig. 1 (horizon line and rocks over the left image) and the
// disparity as pictures. `--rig left=L,R[,CALIB] --rig front=... --rig right=...` instead assesses
// three pairs, one rig per sector, as on the paper's rover (three stereo pairs for 180°).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "command.h"
#include "explain_text.h"
#include "terrafis/terrain/image.h"
#include "terrafis/terrain/stereo_pair.h"
#include "terrafis/terrain/terrain_assessment.h"
#include "terrain_binary.h"

namespace terrafis::cli {
namespace {

namespace fs = std::filesystem;

std::string Number(double v, int decimals = 3) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : std::string("unknown");
}

std::string JsonNumber(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : "null"; }

std::string VerdictJson(const terrain::TerrainVerdict& v) {
  return fmt::format(
      "{{\"known\": {}, {}\"ground_points\": {}, \"ground_area_m2\": {}, \"small_count\": {}, "
      "\"large_count\": {}, \"small_cover\": {}, \"large_cover\": {}, \"small_rocks\": {}, "
      "\"large_rocks\": {}, \"separation_m\": {}, \"separation\": {}, \"slope_deg\": {}, "
      "\"slope\": {}, \"roughness\": {}, \"traversability\": {}}}",
      v.known ? "true" : "false",
      v.known ? std::string()
              : "\"unknown_reason\": " + nlohmann::json(v.unknown_reason).dump() + ", ",
      v.ground_points, JsonNumber(v.ground_area_m2), v.small_count, v.large_count,
      JsonNumber(v.small_cover), JsonNumber(v.large_cover), JsonNumber(v.small_rocks),
      JsonNumber(v.large_rocks), JsonNumber(v.separation_m), JsonNumber(v.separation),
      JsonNumber(v.slope_deg), JsonNumber(v.slope), JsonNumber(v.roughness),
      JsonNumber(v.traversability));
}

const char* SourceName(const terrain::DetectedRock& r) {
  return r.source == terrain::DetectedRock::Source::kStereo ? "stereo" : "appearance";
}

// What drove one region's verdict: the rocks counted, the measures and their normalisation, and
// the rule base's own explanation of that evaluation (both systems).
std::string ExplainRegion(const char* name, const terrain::TerrainVerdict& v,
                          const std::vector<const terrain::DetectedRock*>& rocks,
                          const terrain::TerrainAssessor& assessor) {
  if (!v.known) return fmt::format("region {}: unknown ({})\n", name, v.unknown_reason);
  const terrain::RoverProfile& rover = assessor.rover();
  const terrain::TerrainAssessmentOptions& o = assessor.options();
  std::string out =
      fmt::format("region {}: traversability {}\n", name, Number(v.traversability, 2));
  out += fmt::format("  seen ground {} m² ({} points, blind band excluded)\n",
                     Number(v.ground_area_m2, 1), v.ground_points);
  out += fmt::format(
      "  rocks counted: {} small, {} large (large = at least {} m tall, the "
      "clearance; counted from {} m)\n",
      v.small_count, v.large_count, Number(rover.HazardHeight(), 2),
      Number(rover.SmallRockHeight(), 3));
  for (const terrain::DetectedRock* r : rocks)
    out += fmt::format(
        "    {:<5}  {:<10}  distance {} m  height {} m  width {} m  box {},{}..{},{}\n",
        r->large ? "large" : "small", SourceName(*r), Number(r->distance, 2), Number(r->height, 3),
        Number(r->width, 3), r->bbox[0], r->bbox[1], r->bbox[2], r->bbox[3]);
  out += fmt::format("  small_rocks = cover {:.2f} % / {:.0f} % = {}\n", 100 * v.small_cover,
                     100 * o.small_cover_full, Number(v.small_rocks));
  out += fmt::format("  large_rocks = cover {:.2f} % / {:.0f} % = {}\n", 100 * v.large_cover,
                     100 * o.large_cover_full, Number(v.large_rocks));
  out += fmt::format("  separation  = {} m / {} m (six rover widths) = {}\n",
                     Number(v.separation_m, 2), rover.OpenSeparation(), Number(v.separation));
  out += fmt::format("  slope       = {}° / {}° (rated) = {}\n", Number(v.slope_deg, 1),
                     rover.rated_slope_deg, Number(v.slope));
  const fis::Program& program = assessor.program();
  std::vector<double> in(program.num_inputs(), std::numeric_limits<double>::quiet_NaN());
  for (const auto& [input, value] : {std::pair{"small_rocks", v.small_rocks},
                                     {"large_rocks", v.large_rocks},
                                     {"separation", v.separation},
                                     {"slope", v.slope}}) {
    const int i = program.FindInput(input);
    if (i >= 0) in[i] = value;
  }
  std::string fuzzy = FormatExplanation(program, fis::Explain(program, in.data()));
  std::string indented;
  for (std::size_t start = 0; start < fuzzy.size();) {
    const std::size_t end = fuzzy.find('\n', start);
    const std::string line = fuzzy.substr(start, end - start);
    indented += line.empty() ? "\n" : "  " + line + "\n";
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out + indented;
}

class TerrainCommand : public Command {
 public:
  void Setup(CLI::App& app) override {
    app.footer(
        "Stereo terrain assessment (Howard et al. 2001): disparity (StereoSGBM), horizon line, "
        "rocks, ground-plane slope (PCL RANSAC) and the traversability rule base, for the whole "
        "view and its left, front and right thirds. 'unknown' where too little ground is "
        "visible.");
    app.add_option("LEFT", left_, "left image (PNG or JPEG)");
    app.add_option("RIGHT", right_, "right image (PNG or JPEG)");
    app.add_option("--calib", calib_,
                   "stereo calibration (OpenCV YAML, as `terrafis sim render` writes it); with "
                   "--rig, of every rig that names none");
    app.add_option("--rig", rigs_,
                   "one rig per sector instead of LEFT RIGHT: SECTOR=LEFT,RIGHT[,CALIB] with "
                   "SECTOR left, front or right; all three are needed");
    app.add_option("--rules", rules_,
                   "traversability rules (default: the shipped rules/traversability.rules)");
    app.add_flag("--json", json_, "print JSON instead of a table");
    app.add_option("--debug-out", debug_out_,
                   "write overlay.png (horizon and rocks over the left image) and disparity.png "
                   "here");
    app.add_option("--body-pitch", body_pitch_deg_, "body pitch from the IMU (deg, nose up > 0)");
    app.add_option("--body-roll", body_roll_deg_, "body roll from the IMU (deg)");
    app.add_option("--size-rule", size_rule_,
                   "small vs large rocks: 'metric' (height from depth, the default) or 'pixels' "
                   "(the paper's pixel count)")
        ->check(CLI::IsMember({"pixels", "metric"}));
    app.add_option("--rover", rover_,
                   "rover profile (YAML with a 'rover' map: clearance, wheel_diameter, width, "
                   "rated_slope_deg); default: the calibration's 'rover' map, else a 0.5 m wide "
                   "rover with 0.15 m clearance, 0.2 m wheels, rated for 25°");
    app.add_flag("--explain", explain_,
                 "print per region what drove the verdict: the rocks counted, the measures and "
                 "their normalisation, and the rule base's explanation of both systems");
  }

  // One rig of --rig: its files and, once read, its assessor and images.
  struct Pair {
    std::string left_path, right_path, calib_path;
    std::unique_ptr<terrain::StereoPairAssessor> assessor;
    terrain::Image8 left, right;
  };

  // Reads a rig's calibration and images through the assessment every caller shares
  // (stereo_pair.h) and checks them against each other; errors name the file.
  void ReadPair(const terrain::TerrainAssessmentOptions& options, Pair* p) const {
    std::string error;
    p->assessor = terrain::StereoPairAssessor::Create(p->calib_path, options, rules_, &error);
    if (!p->assessor) throw InputError(error);
    if (!terrain::ReadStereoImage(p->left_path, &p->left, &error) ||
        !terrain::ReadStereoImage(p->right_path, &p->right, &error) ||
        !p->assessor->CheckPair(p->left, p->left_path, p->right, p->right_path, &error) ||
        !p->assessor->SetBodyAttitudeDeg(body_pitch_deg_, body_roll_deg_, &error))
      throw InputError(error);
  }

  // The three pairs of --rig, in sector order (left, front, right).
  std::array<Pair, terrain::kSectorCount> ParseRigs() const {
    static const char* const kNames[] = {"left", "front", "right"};
    std::array<Pair, terrain::kSectorCount> pairs;
    std::array<bool, terrain::kSectorCount> seen{};
    for (const std::string& spec : rigs_) {
      const std::size_t eq = spec.find('=');
      int sector = -1;
      for (int s = 0; s < terrain::kSectorCount && eq != std::string::npos; ++s)
        if (spec.compare(0, eq, kNames[s]) == 0 && eq == std::string(kNames[s]).size()) sector = s;
      if (sector < 0)
        throw UsageError(fmt::format(
            "--rig {}: expected SECTOR=LEFT,RIGHT[,CALIB] with SECTOR left, front or right", spec));
      if (seen[sector])
        throw UsageError(fmt::format("--rig {}: the {} rig is given twice", spec, kNames[sector]));
      seen[sector] = true;
      std::vector<std::string> parts;
      std::size_t start = eq + 1;
      for (;;) {
        const std::size_t comma = spec.find(',', start);
        parts.push_back(spec.substr(start, comma - start));
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
      if (parts.size() < 2 || parts.size() > 3 || parts[0].empty() || parts[1].empty() ||
          (parts.size() == 3 && parts[2].empty()))
        throw UsageError(fmt::format(
            "--rig {}: expected SECTOR=LEFT,RIGHT[,CALIB] with SECTOR left, front or right", spec));
      Pair& p = pairs[sector];
      p.left_path = parts[0];
      p.right_path = parts[1];
      p.calib_path = parts.size() == 3 ? parts[2] : calib_;
      if (p.calib_path.empty())
        throw UsageError(
            fmt::format("--rig {}: no calibration (give --calib or a third field)", spec));
    }
    for (int s = 0; s < terrain::kSectorCount; ++s)
      if (!seen[s])
        throw UsageError(
            fmt::format("--rig: the {} rig is missing (left, front and right are all "
                        "needed)",
                        kNames[s]));
    return pairs;
  }

  void WriteDebug(const terrain::TerrainDebugImages& debug, const std::string& suffix) const {
    std::string error;
    if (!terrain::WritePng(debug.overlay,
                           (fs::path(debug_out_) / ("overlay" + suffix + ".png")).string(),
                           &error) ||
        !terrain::WritePng(debug.disparity,
                           (fs::path(debug_out_) / ("disparity" + suffix + ".png")).string(),
                           &error) ||
        !terrain::WritePng(debug.height,
                           (fs::path(debug_out_) / ("height" + suffix + ".png")).string(), &error))
      throw InputError(error);
  }

  int Run() override {
    std::string error;
    const bool three_rigs = !rigs_.empty();
    if (three_rigs && (!left_.empty() || !right_.empty()))
      throw UsageError("give either LEFT RIGHT or three --rig options, not both");
    if (!three_rigs && (left_.empty() || right_.empty()))
      throw UsageError("LEFT and RIGHT are required (or three --rig options)");
    if (!three_rigs && calib_.empty()) throw UsageError("--calib is required");
    // The body attitude is applied per pair, in degrees, as the tuner applies a sample's.
    terrain::TerrainAssessmentOptions options;
    options.size_rule = size_rule_ == "metric" ? terrain::RockSizeRule::kMetricSize
                                               : terrain::RockSizeRule::kPixelCount;
    if (!rover_.empty()) {
      terrain::RoverProfile rover;
      if (!terrain::ReadRoverProfile(rover_, &rover, &error)) throw InputError(error);
      options.rover = rover;
    }
    if (explain_ && json_) throw UsageError("--explain and --json cannot be combined");
    if (!debug_out_.empty()) {
      std::error_code ec;
      fs::create_directories(debug_out_, ec);
      if (ec) throw InputError(debug_out_ + ": cannot create directory: " + ec.message());
    }
    terrain::TerrainAssessment result;
    std::unique_ptr<terrain::StereoPairAssessor> single;
    // The assessor of each region's verdict (for --explain): one, or one per rig.
    std::array<const terrain::TerrainAssessor*, terrain::kSectorCount + 1> judged_by{};
    if (three_rigs) {
      std::array<Pair, terrain::kSectorCount> pairs = ParseRigs();
      std::array<terrain::TerrainAssessor*, terrain::kSectorCount> assessors{};
      std::array<const terrain::Image8*, 2 * terrain::kSectorCount> images{};
      std::array<terrain::TerrainDebugImages, terrain::kSectorCount> debug;
      std::array<terrain::TerrainDebugImages*, terrain::kSectorCount> debug_out{};
      for (int s = 0; s < terrain::kSectorCount; ++s) {
        ReadPair(options, &pairs[s]);
        assessors[s] = &pairs[s].assessor->assessor();
        images[2 * s] = &pairs[s].left;
        images[2 * s + 1] = &pairs[s].right;
        if (!debug_out_.empty()) debug_out[s] = &debug[s];
      }
      // Sizes were checked per file above; what is left fails naming the rig.
      if (!terrain::AssessRigs(assessors, images, &result, &error, debug_out))
        throw InputError(error);
      judged_by = {assessors[0], assessors[1], assessors[2], assessors[1]};
      static const char* const kSuffix[] = {"_left", "_front", "_right"};
      if (!debug_out_.empty())
        for (int s = 0; s < terrain::kSectorCount; ++s) WriteDebug(debug[s], kSuffix[s]);
    } else {
      single = terrain::StereoPairAssessor::Create(calib_, options, rules_, &error);
      terrain::StereoPairAssessor* assessor = single.get();
      if (!assessor) throw InputError(error);
      terrain::TerrainDebugImages debug;
      if (!assessor->AssessFiles(left_, right_, body_pitch_deg_, body_roll_deg_, &result,
                                 debug_out_.empty() ? nullptr : &debug, &error))
        throw InputError(error);
      if (!debug_out_.empty()) WriteDebug(debug, "");
      judged_by.fill(&assessor->assessor());
    }
    const char* names[] = {"left", "front", "right"};
    if (json_) {
      std::string rocks;
      for (const terrain::DetectedRock& r : result.rocks) {
        if (!rocks.empty()) rocks += ", ";
        rocks += fmt::format(
            "{{\"pixels\": {}, \"bbox\": [{}, {}, {}, {}], \"distance_m\": {}, \"height_m\": {}, "
            "\"width_m\": {}, \"large\": {}, \"sector\": \"{}\", \"source\": \"{}\"}}",
            r.pixels, r.bbox[0], r.bbox[1], r.bbox[2], r.bbox[3], JsonNumber(r.distance),
            JsonNumber(r.height), JsonNumber(r.width), r.large ? "true" : "false",
            names[static_cast<int>(r.sector)], SourceName(r));
      }
      std::fputs(fmt::format("{{\"sectors_from\": \"{}\", \"view\": {}, \"sectors\": {{\"left\": "
                             "{}, \"front\": {}, "
                             "\"right\": {}}}, \"horizon_row\": {}, \"rocks\": [{}], "
                             "\"ms\": {{\"disparity\": {:.2f}, \"rocks\": {:.2f}, \"plane\": "
                             "{:.2f}, \"fuzzy\": {:.2f}}}}}\n",
                             three_rigs ? "rigs" : "thirds", VerdictJson(result.view),
                             VerdictJson(result.sectors[0]), VerdictJson(result.sectors[1]),
                             VerdictJson(result.sectors[2]), JsonNumber(result.horizon_row), rocks,
                             result.ms_disparity, result.ms_rocks, result.ms_plane, result.ms_fuzzy)
                     .c_str(),
                 stdout);
      return kExitOk;
    }
    if (explain_) {
      std::string out;
      auto rocks_of = [&](int sector) {  // -1: every rock (the view)
        std::vector<const terrain::DetectedRock*> list;
        for (const terrain::DetectedRock& r : result.rocks)
          if (sector < 0 ? (!three_rigs || r.sector == terrain::Sector::kFront)
                         : static_cast<int>(r.sector) == sector)
            list.push_back(&r);
        return list;
      };
      out += ExplainRegion("view", result.view, rocks_of(-1), *judged_by[terrain::kSectorCount]);
      for (int s = 0; s < terrain::kSectorCount; ++s)
        out += "\n" + ExplainRegion(names[s], result.sectors[s], rocks_of(s), *judged_by[s]);
      std::fputs(out.c_str(), stdout);
      return kExitOk;
    }
    std::string out = fmt::format("{:<7}{:>10}{:>7}{:>7}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}\n",
                                  "region", "ground_m2", "small", "large", "c_small", "c_large",
                                  "sep", "slope°", "slope", "rough", "trav");
    auto row = [&](const char* name, const terrain::TerrainVerdict& v) {
      if (!v.known) {
        out += fmt::format("{:<7}{:>10}  unknown ({})\n", name, "-", v.unknown_reason);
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
    if (three_rigs)
      out += "sectors: one rig each (left, front, right); view and horizon: the front rig\n";
    std::fputs(out.c_str(), stdout);
    return kExitOk;
  }

 private:
  std::string left_, right_, calib_, rules_, debug_out_, rover_, size_rule_ = "metric";
  std::vector<std::string> rigs_;
  bool json_ = false, explain_ = false;
  double body_pitch_deg_ = 0, body_roll_deg_ = 0;
};

}  // namespace

TERRAFIS_REGISTER_COMMAND(TerrainCommand, "terrain", kTerrainSummary)

}  // namespace terrafis::cli
