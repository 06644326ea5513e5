// Loading a labelled set for `terrafis tune` and `terrafis demo`: either a features CSV (the
// manifest's feature columns) or a set of stereo pairs whose features are extracted by the stereo
// terrain assessment (Howard et al. 2001) and cached by content hash in the set's folder.
#pragma once

#include <string>
#include <vector>

#include "terrafis/fis/model.h"
#include "terrafis/tuner/labeled_set.h"

namespace terrafis::cli {

struct TuneSetOptions {
  bool extract = false;     // extract from the images even when the manifest has features
  bool use_cache = true;    // --no-cache: extract everything, leave the cache alone
  std::string cache_path;   // "" = SET/features.cache.json
  std::string calibration;  // "" = SET/calibration.yaml
  bool progress = false;    // print "image i/N" progress on standard error
  bool terminal = false;    // redraw it in place (else one line per update)
};

// What happened, for the command's summary line.
struct TuneSetInfo {
  bool extracted = false;  // the features came from the images
  int pairs = 0, cache_hits = 0, computed = 0, unknown_views = 0;
  double seconds = 0;
};

// Reads SET for tuning `model`. Diagnostics and errors go to standard error, warnings too; returns
// false when the set cannot be used (the command then exits with kExitBadInput).
bool LoadTuneSet(const std::string& set_path, const fis::Model& model,
                 const TuneSetOptions& options, tuner::LabeledSet* set, TuneSetInfo* info);

// "features of 24 stereo pairs: 3 extracted (2.1 pairs/s), 21 from the cache …" or "" for a
// features CSV.
std::string DescribeTuneSet(const TuneSetInfo& info);

// The stereo half of LoadTuneSet, for a manifest read without feature columns (`lenient`) whose
// system reads `inputs`. In terrafis-terrain it extracts the features (tune_set_stereo.cpp); in
// the fis-only terrafis it hands the whole run over to terrafis-terrain (terrain_binary.h).
bool LoadStereoTuneSet(tuner::LabeledSet lenient, const std::vector<std::string>& inputs,
                       const TuneSetOptions& options, tuner::LabeledSet* set, TuneSetInfo* info);

}  // namespace terrafis::cli
