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
    sizeof(TerrainAssessmentOptions) == 472,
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
  Add(&text, "min_ground_disparity", o.min_ground_disparity);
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
  Add(&text, "ground.point_step", o.ground.point_step);
  Add(&text, "ground.voxel", o.ground.voxel);
  Add(&text, "ground.inlier_distance", o.ground.inlier_distance);
  Add(&text, "ground.ransac_iterations", o.ground.ransac_iterations);
  Add(&text, "ground.max_tilt_deg", o.ground.max_tilt_deg);
  Add(&text, "ground.area_cell", o.ground.area_cell);
  Add(&text, "ground.horizon_band", o.ground.horizon_band);
  Add(&text, "ground.horizon_band_per_m", o.ground.horizon_band_per_m);
  Add(&text, "ground.horizon_max_range", o.ground.horizon_max_range);
  Add(&text, "ground.horizon_window", o.ground.horizon_window);
  Add(&text, "ground.horizon_need", o.ground.horizon_need);
  Add(&text, "ground.horizon_median_half", o.ground.horizon_median_half);
  Add(&text, "rocks.ground_cell", o.rocks.ground_cell);
  Add(&text, "rocks.ground_margin", o.rocks.ground_margin);
  Add(&text, "rocks.ground_cell_points", o.rocks.ground_cell_points);
  Add(&text, "rocks.grow_factor", o.rocks.grow_factor);
  Add(&text, "rocks.min_seed_pixels", o.rocks.min_seed_pixels);
  Add(&text, "rocks.min_seed_share", o.rocks.min_seed_share);
  Add(&text, "rocks.height_percentile", o.rocks.height_percentile);
  Add(&text, "rocks.top_margin", o.rocks.top_margin);
  Add(&text, "rocks.depth_step", static_cast<double>(o.rocks.depth_step));
  Add(&text, "rocks.canny_low", o.rocks.canny_low);
  Add(&text, "rocks.canny_high", o.rocks.canny_high);
  Add(&text, "rocks.min_silhouette", o.rocks.min_silhouette);
  Add(&text, "rocks.flank_passes", o.rocks.flank_passes);
  Add(&text, "rocks.flank_height", static_cast<double>(o.rocks.flank_height));
  Add(&text, "rocks.band_widths", o.rocks.band_widths);
  Add(&text, "rocks.smear_reach", o.rocks.smear_reach);
  Add(&text, "rocks.band_silhouette", o.rocks.band_silhouette);
  Add(&text, "rocks.tile", o.rocks.tile);
  Add(&text, "rocks.blur", o.rocks.blur);
  Add(&text, "rocks.sample_tolerance", static_cast<double>(o.rocks.sample_tolerance));
  Add(&text, "rocks.tile_min_samples", o.rocks.tile_min_samples);
  Add(&text, "rocks.min_chroma_spread", static_cast<double>(o.rocks.min_chroma_spread));
  Add(&text, "rocks.min_intensity_spread", static_cast<double>(o.rocks.min_intensity_spread));
  Add(&text, "rocks.unlike_ground", static_cast<double>(o.rocks.unlike_ground));
  Add(&text, "rocks.unlike_close", o.rocks.unlike_close);
  Add(&text, "rocks.appearance_reach", o.rocks.appearance_reach);
  Add(&text, "rocks.confirm_height", o.rocks.confirm_height);
  Add(&text, "rocks.min_fill", o.rocks.min_fill);
  Add(&text, "rocks.max_width", o.rocks.max_width);
  Add(&text, "rocks.max_overlap", o.rocks.max_overlap);
  Add(&text, "rocks.below_horizon", o.rocks.below_horizon);
  Add(&text, "rocks.row_reach", o.rocks.row_reach);
  return text;
}

const std::string& StereoPipelineFingerprint() {
  static const std::string fingerprint = detail::kStereoPipelineFingerprint;
  return fingerprint;
}

}  // namespace terrafis::terrain
