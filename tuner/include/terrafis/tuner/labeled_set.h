// Expert-labelled sets for the tuner: a manifest (CSV) with one row per sample, read and validated
// with `file:line: error: message` diagnostics.
//
// Manifest columns (labeled_sets/README.md): `id`, optional `left` and `right` image paths
// (relative to the manifest's folder), one column per input of the system being tuned, named after
// the input, and `label_raw` / `label_processed`: the expert's traversability ratings on 0..10 of
// the raw and of the processed image (Howard et al. 2001's two DOP phases); either may be empty.
// Every other column whose name starts with `label_` is an annotation of the ratings (rater, time,
// a second rater's ratings; written by `terrafis label`) and is ignored.
// Optional `imu_pitch_deg` / `imu_roll_deg`: the body's attitude when a stereo pair was taken, for
// the extraction of the slope relative to gravity from the images.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "terrafis/fis/diagnostic.h"

namespace terrafis::tuner {

struct Sample {
  std::string id;
  std::string left, right;  // image paths as written (empty when the column is absent or empty)
  std::vector<double> features;            // one per LabeledSet::feature_names entry
  double pitch_deg = 0.0, roll_deg = 0.0;  // body attitude (IMU) of the pair; 0 when not given
  double label_raw = 0.0;                  // NaN when the field is empty
  double label_processed = 0.0;            // NaN when the field is empty
  int line = 0;                            // line of the manifest the sample was read from
};

struct LabeledSet {
  std::string manifest_path;
  std::vector<std::string> feature_names;  // in column order
  std::vector<Sample> samples;

  int FindFeature(const std::string& name) const;  // -1 when absent
};

// The lowest and highest rating on the expert's scale.
inline constexpr double kLabelMin = 0.0;
inline constexpr double kLabelMax = 10.0;

// A manifest's CSV as text fields, before any column has a meaning: the reader below and the
// labelling tool (which rewrites manifests keeping every column) both read manifests through it.
// RFC 4180 quoting within a line; blank lines are skipped; a UTF-8 byte-order mark is skipped.
struct CsvRow {
  int line = 0;                     // 1-based
  std::vector<std::string> fields;  // as many as the header's unless `error` is set
  std::string error;                // "unterminated quoted field", "expected 3 fields, found 2"
};
struct CsvTable {
  // The first non-blank line; line 0 with `error` set when there is none.
  CsvRow header;
  std::vector<CsvRow> rows;  // every later non-blank line, in order, broken ones included
};
CsvTable ParseCsv(std::string_view text);
// The header error of a text without a non-blank line.
inline constexpr const char* kEmptyManifestError =
    "empty manifest: expected a header line naming the columns";

// Reads the manifest at `path`: either the CSV file itself or a set's folder holding
// manifest.csv. When `inputs` is non-empty the feature columns must be exactly those names
// (missing and unknown columns are errors); when it is empty every column that is not a reserved
// one is taken as a feature. Every problem found is reported (errors are not fatal to the reading
// of further rows); returns true when there was no error.
bool ReadLabeledSet(const std::string& path, const std::vector<std::string>& inputs,
                    LabeledSet* set, std::vector<fis::Diagnostic>* diagnostics);

// The same from text already in memory; `name` is used in messages and `base_dir` is where image
// paths are resolved ("" = do not check images).
bool ParseLabeledSet(const std::string& text, const std::string& name, const std::string& base_dir,
                     const std::vector<std::string>& inputs, LabeledSet* set,
                     std::vector<fis::Diagnostic>* diagnostics);

}  // namespace terrafis::tuner
