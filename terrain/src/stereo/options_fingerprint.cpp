// The fingerprints of stereo_pair.h: the assessment options as text, and the pipeline's code
// (hashed at build time into stereo_pipeline_fingerprint.h, tools/cmake/TerrafisFingerprint.cmake).
#include <cstdio>
#include <string>

#include "stereo_pipeline_fingerprint.h"
#include "terrafis/terrain/stereo_pair.h"

namespace terrafis::terrain {
namespace {

void Add(std::string* out, const char* name, double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%s%s=%.17g", out->empty() ? "" : " ", name, v);
  *out += buffer;
}

void Add(std::string* out, const char* name, int v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%s%s=%d", out->empty() ? "" : " ", name, v);
  *out += buffer;
}

}  // namespace

// EVERY field of TerrainAssessmentOptions and DisparitySettings must be listed here: a field left
// out would let a cache hand back features extracted with other options. The asserts below catch a
// field added to the structs (their size changes); list it here, then update the sizes.
static_assert(sizeof(DisparitySettings) == 11 * sizeof(int),
              "DisparitySettings changed: add the new field to AssessmentOptionsFingerprint");
static_assert(
    sizeof(TerrainAssessmentOptions) == 168,
    "TerrainAssessmentOptions changed: add the new field to AssessmentOptionsFingerprint");

std::string AssessmentOptionsFingerprint(const TerrainAssessmentOptions& o) {
  std::string text;
  const DisparitySettings& d = o.disparity;
  Add(&text, "min_disparity", d.min_disparity);
  Add(&text, "num_disparities", d.num_disparities);
  Add(&text, "block_size", d.block_size);
  Add(&text, "p1", d.p1_per_pixel);
  Add(&text, "p2", d.p2_per_pixel);
  Add(&text, "disp12", d.disp12_max_diff);
  Add(&text, "prefilter", d.pre_filter_cap);
  Add(&text, "uniqueness", d.uniqueness_ratio);
  Add(&text, "speckle_window", d.speckle_window);
  Add(&text, "speckle_range", d.speckle_range);
  Add(&text, "three_way", d.three_way ? 1 : 0);
  Add(&text, "size_rule", static_cast<int>(o.size_rule));
  Add(&text, "large_rock_pixels", o.large_rock_pixels);
  Add(&text, "min_rock_pixels", o.min_rock_pixels);
  Add(&text, "min_range", o.min_range);
  Add(&text, "max_range", o.max_range);
  Add(&text, "body_pitch", o.body_pitch);
  Add(&text, "body_roll", o.body_roll);
  Add(&text, "small_cover_full", o.small_cover_full);
  Add(&text, "large_cover_full", o.large_cover_full);
  // The calibration's rover map, when the options name none, is in the calibration file's bytes.
  Add(&text, "rover", o.rover ? 1 : 0);
  if (o.rover) {
    Add(&text, "clearance", o.rover->clearance);
    Add(&text, "wheel_diameter", o.rover->wheel_diameter);
    Add(&text, "width", o.rover->width);
    Add(&text, "rated_slope_deg", o.rover->rated_slope_deg);
  }
  Add(&text, "min_ground_points", o.min_ground_points);
  Add(&text, "min_ground_area", o.min_ground_area_m2);
  return text;
}

const std::string& StereoPipelineFingerprint() {
  static const std::string fingerprint = detail::kStereoPipelineFingerprint;
  return fingerprint;
}

}  // namespace terrafis::terrain
