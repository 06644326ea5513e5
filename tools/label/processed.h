// The processed images of a labelled set (the paper's Fig. 1 right: what the fuzzy system sees):
// the stereo terrain pipeline's debug overlay (horizon line, small and large rocks) for each
// sample, made once and cached as SET/processed/ID.png with the measured features in ID.json.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace terrafis::label {

struct ProcessedSummary {
  int made = 0, cached = 0;
  std::vector<std::string> failed;  // "ID: reason"
};

// Makes the processed image of every sample that has none newer than its stereo pair (or whose
// JSON was made by other code or options), using SET/calibration.yaml and the rules at
// `rules_path` ("" = the shipped traversability rules). The pairs are assessed as `terrafis tune`
// extracts their features (terrafis/terrain/stereo_pair.h, its default options, the sample's
// imu_pitch_deg/imu_roll_deg), so ID.json holds the features the tuner sees.
// Each file is written to a temporary name and renamed. `progress` (may be empty) is called after
// each sample. False with `error` when the set cannot be processed at all (no calibration, no
// stereo columns); samples that fail are listed in `summary->failed`.
bool MakeProcessedImages(const std::string& set_path, const std::string& rules_path,
                         const std::function<void(const std::string& id)>& progress,
                         ProcessedSummary* summary, std::string* error);

}  // namespace terrafis::label
