// Labelled sets for tuning: features from the manifest, or from the stereo pairs through
// LoadStereoTuneSet (tune_set.h).
#include "tune_set.h"

#include <fmt/format.h>

#include <cstdio>
#include <utility>

#include "terrafis/tuner/tuner.h"

namespace terrafis::cli {
namespace {

void PrintDiagnostics(const std::vector<fis::Diagnostic>& diagnostics) {
  for (const fis::Diagnostic& d : diagnostics) std::fprintf(stderr, "%s\n", d.Header().c_str());
}

}  // namespace

bool LoadTuneSet(const std::string& set_path, const fis::Model& model,
                 const TuneSetOptions& options, tuner::LabeledSet* set, TuneSetInfo* info) {
  *info = TuneSetInfo{};
  const std::vector<std::string> inputs = tuner::ExternalInputs(model);
  // First without naming the inputs: a manifest of stereo pairs has no feature columns at all.
  std::vector<fis::Diagnostic> diagnostics;
  tuner::LabeledSet lenient;
  const bool lenient_ok = tuner::ReadLabeledSet(set_path, {}, &lenient, &diagnostics);
  if (!lenient_ok || (!options.extract && !lenient.feature_names.empty())) {
    // A features CSV (or a broken manifest): the strict reading names every problem.
    diagnostics.clear();
    if (!tuner::ReadLabeledSet(set_path, inputs, set, &diagnostics)) {
      PrintDiagnostics(diagnostics);
      return false;
    }
    return true;
  }

  return LoadStereoTuneSet(std::move(lenient), inputs, options, set, info);
}

std::string DescribeTuneSet(const TuneSetInfo& info) {
  if (!info.extracted) return "";
  std::string out =
      fmt::format("features of {} stereo pairs: {} extracted, {} from the cache ({:.1f} s)",
                  info.pairs, info.computed, info.cache_hits, info.seconds);
  if (info.unknown_views > 0) {
    out += fmt::format("; {} views show too little ground (unknown: counted with the NaN penalty)",
                       info.unknown_views);
  }
  return out + "\n";
}

}  // namespace terrafis::cli
