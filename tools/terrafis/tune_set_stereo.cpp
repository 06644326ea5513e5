// The stereo half of loading a labelled set for tuning: features extracted from the pairs by the
// stereo terrain assessment (Howard et al. 2001) and cached by content hash (tune_set.h). Part of
// terrafis-terrain only; the fis-only binary hands such a run over to it (terrain_binary.h).
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "terrafis/terrain/stereo_set_features.h"
#include "tune_set.h"

namespace terrafis::cli {
namespace {

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

}  // namespace

bool LoadStereoTuneSet(tuner::LabeledSet lenient, const std::vector<std::string>& inputs,
                       const TuneSetOptions& options, tuner::LabeledSet* set, TuneSetInfo* info) {
  const std::string& manifest = lenient.manifest_path;
  const std::vector<std::string>& provided = terrain::StereoFeatureNames();
  bool ok = true;
  for (const std::string& input : inputs) {
    if (std::find(provided.begin(), provided.end(), input) == provided.end()) {
      std::fprintf(stderr,
                   "%s: error: the system reads input '%s', which the stereo extraction does not "
                   "provide (it provides %s)\n",
                   manifest.c_str(), input.c_str(), Join(provided).c_str());
      ok = false;
    }
  }
  std::vector<terrain::StereoSetSample> pairs;
  for (const tuner::Sample& s : lenient.samples) {
    if (s.left.empty() || s.right.empty()) {
      std::fprintf(stderr,
                   "%s:%d: error: sample '%s' has no stereo pair (columns 'left' and 'right') to "
                   "extract features from\n",
                   manifest.c_str(), s.line, s.id.c_str());
      ok = false;
      continue;
    }
    pairs.push_back({s.id, s.left, s.right, s.pitch_deg, s.roll_deg});
  }
  if (!ok) return false;

  terrain::StereoSetOptions extraction;
  std::filesystem::path set_dir = std::filesystem::path(manifest).parent_path();
  if (set_dir.empty()) set_dir = std::filesystem::path(".");
  extraction.set_dir = set_dir.string();
  extraction.calibration = options.calibration;
  extraction.cache_path = options.cache_path;
  extraction.use_cache = options.use_cache;
  if (options.progress) {
    const bool terminal = options.terminal;
    extraction.progress = [terminal](const terrain::StereoSetProgress& p) {
      const std::string line =
          fmt::format("extracting features: image {}/{}  ({} extracted, {} cached)  {:.1f} pairs/s",
                      p.done, p.total, p.extracted, p.done - p.extracted, p.pairs_per_second);
      std::fprintf(stderr, terminal ? "\r%s\033[K" : "%s\n", line.c_str());
      std::fflush(stderr);
    };
  }
  terrain::StereoSetResult result;
  std::string error;
  const bool extracted = terrain::ExtractStereoSetFeatures(pairs, extraction, &result, &error);
  if (options.progress && options.terminal) std::fprintf(stderr, "\r\033[K");
  for (const std::string& w : result.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (!extracted) {
    std::fprintf(stderr, "error: %s\n", error.c_str());
    return false;
  }

  *set = std::move(lenient);
  set->feature_names = provided;
  for (std::size_t i = 0; i < set->samples.size(); ++i) {
    set->samples[i].features = result.features[i].values;
    info->unknown_views += result.features[i].known ? 0 : 1;
  }
  info->extracted = true;
  info->pairs = static_cast<int>(pairs.size());
  info->cache_hits = result.cache_hits;
  info->computed = result.extracted;
  info->seconds = result.seconds;
  return true;
}

}  // namespace terrafis::cli
