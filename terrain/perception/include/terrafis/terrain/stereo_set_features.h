// Features of a labelled set of stereo pairs for the tuner (Howard et al. 2001's DOP rates images;
// the fuzzy system sees the features extracted from them): runs the stereo terrain assessment on
// every pair and caches the whole-view features by content hash, so that tuning a set again does
// not repeat the extraction. The tuner itself never sees an image (it stays free of OpenCV).
//
// The cache is one JSON file in the set's folder (features.cache.json), written atomically. An
// entry is used only when its key matches: SHA-256 over the bytes of both images, of the
// calibration file, the extraction options, the sample's body attitude and the fingerprint of the
// stereo pipeline's code (StereoPipelineFingerprint, stereo_pair.h). A stale entry is recomputed;
// a corrupt or foreign file is ignored (with a warning) and rewritten. The pairs are assessed
// through StereoPairAssessor (stereo_pair.h), as `terrafis terrain` and `terrafis label` do.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "terrafis/terrain/terrain_assessment.h"

namespace terrafis::terrain {

// The inputs of rules/traversability.rules that the extraction provides, in this order.
const std::vector<std::string>& StereoFeatureNames();

// One stereo pair of the set. Paths relative to the set's folder or absolute.
struct StereoSetSample {
  std::string id;
  std::string left, right;
  // Body attitude from the IMU when the pair was taken (degrees; 0 = level), removed from the
  // plane fit's incline so that the slope is relative to gravity.
  double pitch_deg = 0, roll_deg = 0;
};

// Whole-view features of one pair, in StereoFeatureNames() order; every value is NaN when the view
// shows too little ground (`known` false).
struct StereoSetFeatures {
  bool known = false;
  std::vector<double> values;
  double slope_deg = 0;     // incline relative to gravity (NaN when unknown)
  bool from_cache = false;  // taken from the cache, not extracted in this run
};

struct StereoSetProgress {
  int done = 0, total = 0;      // pairs handled so far (cached ones included)
  int extracted = 0;            // of which extracted in this run
  double pairs_per_second = 0;  // extraction rate (cached pairs excluded); 0 before the first
};

struct StereoSetOptions {
  std::string set_dir;      // the folder relative paths resolve against
  std::string calibration;  // "" = SET_DIR/calibration.yaml
  std::string cache_path;   // "" = SET_DIR/features.cache.json
  bool use_cache = true;    // false: extract everything, neither read nor write the cache
  TerrainAssessmentOptions assessment;  // body_pitch/body_roll are set per sample
  std::function<void(const StereoSetProgress&)> progress;  // after every pair (may be empty)
  bool IsValid(std::string* why) const;
};

struct StereoSetResult {
  std::vector<StereoSetFeatures> features;  // one per sample, in order
  int cache_hits = 0, extracted = 0;
  bool cache_written = false;
  std::vector<std::string> warnings;  // e.g. a corrupt cache that was ignored, an unwritable one
  double seconds = 0;                 // wall time of the whole call
};

// Extracts (or takes from the cache) the features of every sample. False with an error naming the
// file when an image or the calibration cannot be read, is truncated, or does not fit the rig;
// the cache is then left as it was.
bool ExtractStereoSetFeatures(const std::vector<StereoSetSample>& samples,
                              const StereoSetOptions& options, StereoSetResult* result,
                              std::string* error);

}  // namespace terrafis::terrain
