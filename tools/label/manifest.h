// The labelling tool's view of a labelled set's manifest.csv: every column kept as text (so that
// columns the tool does not know survive a rewrite), the rating columns of one rater in one phase,
// and the atomic, locked read-modify-write that stores one rating.
//
// Rating columns (labeled_sets/README.md): the first rater of a phase owns `label_PHASE` (what
// `terrafis tune` reads) with `label_PHASE_by` (name) and `label_PHASE_at` (UTC time); every other
// rater gets `label_PHASE.NAME` and `label_PHASE.NAME.at`.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace terrafis::label {

enum class Phase { kRaw, kProcessed };
const char* ToString(Phase phase);  // "raw", "processed"

// A CSV table of text fields.
struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;  // each as long as `columns`

  int Find(const std::string& column) const;  // -1 when absent
  // The index of `column`, appended (empty in every row) when absent.
  int Ensure(const std::string& column);
  int FindRow(const std::string& id) const;  // by the `id` column; -1 when absent
};

// Parses CSV (RFC 4180 quoting within a line, blank lines skipped, a UTF-8 BOM skipped); false with
// `error` ("line N: ...") on an unterminated quote or a row of the wrong length.
bool ParseTable(const std::string& text, Table* table, std::string* error);
// CSV text: fields quoted only when they hold a comma, a quote or leading/trailing blanks.
std::string FormatTable(const Table& table);

// A rater name fit for a column name: letters, digits, '_' and '-', 1..32 characters.
bool IsValidRaterName(const std::string& name, std::string* why);

// Where one rater's ratings of one phase are kept.
struct RaterColumns {
  std::string rating, by, at;  // `by` is empty for a second rater (the name is in the column)
  bool primary = false;
};

// The columns `rater` writes in `phase` of `table`: primary when no row names a rater in
// label_PHASE_by yet, or the one named first is `rater`.
RaterColumns ColumnsFor(const Table& table, Phase phase, const std::string& rater);

// One rater's ratings in a phase, by the rater's name (primary and second raters alike).
struct RaterRatings {
  std::string rater;
  bool primary = false;
  std::vector<std::optional<double>> ratings;  // one per row of the table
};
// Every rater found in `table` for `phase`. Values of label_PHASE whose label_PHASE_by is empty
// are not anybody's (e.g. a simulator's formula labels) and are left out.
std::vector<RaterRatings> RatingsOf(const Table& table, Phase phase);

// The set's manifest file: reads, and stores ratings by re-reading the file under an exclusive
// lock (a `.manifest.lock` file next to it, flock), changing one row and renaming a temporary file
// over it — so that two labelling processes on one set never lose each other's ratings, and a
// crash at any moment leaves either the old or the new file.
class ManifestFile {
 public:
  explicit ManifestFile(std::string path) : path_(std::move(path)) {}
  const std::string& path() const { return path_; }
  bool Read(Table* table, std::string* error) const;
  // Sets (or, with `rating` empty, clears) `id`'s rating in `columns`, stamped with `rater` and
  // `timestamp`; returns the table as written.
  bool StoreRating(const std::string& id, const RaterColumns& columns, const std::string& rater,
                   const std::optional<double>& rating, const std::string& timestamp,
                   Table* written, std::string* error) const;

 private:
  std::string path_;
};

// "2026-12-13T21:30:05Z".
std::string UtcTimestampNow();
// The shortest text of a rating ("7", "7.5").
std::string FormatRating(double rating);
// A rating read from a manifest field; nullopt when empty or not a number in 0..10.
std::optional<double> ParseRating(const std::string& text);

}  // namespace terrafis::label
