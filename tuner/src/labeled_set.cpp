// The manifest reader of labelled sets: a small CSV reader (RFC 4180 quoting within a line) and the
// validation of columns, ids, numbers, labels and image paths.
#include "terrafis/tuner/labeled_set.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <system_error>

namespace terrafis::tuner {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Reporter {
  std::string file;
  std::vector<fis::Diagnostic>* out;
  int errors = 0;
  void Error(int line, std::string message) {
    fis::Diagnostic d;
    d.severity = fis::Severity::kError;
    d.file = file;
    d.pos.line = line;
    d.message = std::move(message);
    if (out != nullptr) out->push_back(std::move(d));
    ++errors;
  }
};

std::string Trim(std::string_view s) {
  std::size_t begin = 0, end = s.size();
  while (begin < end && (s[begin] == ' ' || s[begin] == '\t')) ++begin;
  while (end > begin && (s[end - 1] == ' ' || s[end - 1] == '\t' || s[end - 1] == '\r')) --end;
  return std::string(s.substr(begin, end - begin));
}

// Splits one line into fields; returns false on an unterminated quote.
bool SplitCsvLine(std::string_view line, std::vector<std::string>* fields) {
  fields->clear();
  std::string field;
  std::size_t i = 0;
  while (true) {
    // Leading blanks before a quote belong to no field.
    std::size_t j = i;
    while (j < line.size() && (line[j] == ' ' || line[j] == '\t')) ++j;
    if (j < line.size() && line[j] == '"') {
      field.clear();
      i = j + 1;
      bool closed = false;
      while (i < line.size()) {
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          closed = true;
          ++i;
          break;
        }
        field += line[i++];
      }
      if (!closed) return false;
      // Anything between the closing quote and the separator is ignored if blank.
      while (i < line.size() && line[i] != ',') ++i;
      fields->push_back(field);
    } else {
      std::size_t comma = line.find(',', i);
      if (comma == std::string_view::npos) comma = line.size();
      fields->push_back(Trim(line.substr(i, comma - i)));
      i = comma;
    }
    if (i >= line.size()) break;
    ++i;  // the comma
    if (i == line.size()) {
      fields->push_back("");
      break;
    }
  }
  return true;
}

// A finite number written in full (no trailing characters).
bool ParseFinite(const std::string& text, double* value) {
  if (text.empty()) return false;
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (*begin == '+') ++begin;
  double v = 0.0;
  auto [ptr, ec] = std::from_chars(begin, end, v);
  if (ec != std::errc() || ptr != end || !std::isfinite(v)) return false;
  *value = v;
  return true;
}

// Columns starting with "label_" other than the two ratings annotate them (who rated and when,
// a second rater's ratings: `terrafis label`); the tuner reads none of them.
bool IsAnnotation(const std::string& column) {
  return column.rfind("label_", 0) == 0 && column != "label_raw" && column != "label_processed";
}

bool IsReserved(const std::string& column) {
  return column == "id" || column == "left" || column == "right" || column == "label_raw" ||
         column == "label_processed" || column == "imu_pitch_deg" || column == "imu_roll_deg" ||
         IsAnnotation(column);
}

}  // namespace

CsvTable ParseCsv(std::string_view text) {
  CsvTable table;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  bool have_header = false;
  int line = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t nl = text.find('\n', start);
    if (nl == std::string_view::npos) nl = text.size();
    const std::string_view content = text.substr(start, nl - start);
    start = nl + 1;
    ++line;
    if (Trim(content).empty()) continue;
    CsvRow row;
    row.line = line;
    if (!SplitCsvLine(content, &row.fields)) {
      row.fields.clear();
      row.error = "unterminated quoted field";
    } else if (have_header && row.fields.size() != table.header.fields.size()) {
      row.error = "expected " + std::to_string(table.header.fields.size()) + " fields, found " +
                  std::to_string(row.fields.size());
    }
    if (have_header) {
      table.rows.push_back(std::move(row));
    } else {
      table.header = std::move(row);
      have_header = true;
      // Rows of a header that cannot be read cannot be checked against it.
      if (!table.header.error.empty()) return table;
    }
  }
  if (!have_header) table.header.error = kEmptyManifestError;
  return table;
}

int LabeledSet::FindFeature(const std::string& name) const {
  for (std::size_t i = 0; i < feature_names.size(); ++i) {
    if (feature_names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

bool ParseLabeledSet(const std::string& text, const std::string& name, const std::string& base_dir,
                     const std::vector<std::string>& inputs, LabeledSet* set,
                     std::vector<fis::Diagnostic>* diagnostics) {
  Reporter report{name, diagnostics};
  *set = LabeledSet{};
  set->manifest_path = name;

  const CsvTable csv = ParseCsv(text);
  const int header_line = std::max(csv.header.line, 1);
  if (!csv.header.error.empty()) {
    report.Error(header_line, csv.header.error);
    return false;
  }
  const std::vector<std::string>& header = csv.header.fields;

  // Column roles.
  int id_col = -1, left_col = -1, right_col = -1, raw_col = -1, processed_col = -1;
  int pitch_col = -1, roll_col = -1;
  std::vector<int> feature_cols;  // header column of each feature
  std::map<std::string, int> seen;
  for (std::size_t c = 0; c < header.size(); ++c) {
    const std::string& column = header[c];
    if (column.empty()) {
      report.Error(header_line, "empty column name (column " + std::to_string(c + 1) + ")");
      continue;
    }
    if (!seen.emplace(column, static_cast<int>(c)).second) {
      report.Error(header_line, "duplicate column '" + column + "'");
      continue;
    }
    const int col = static_cast<int>(c);
    if (column == "id") {
      id_col = col;
    } else if (column == "left") {
      left_col = col;
    } else if (column == "right") {
      right_col = col;
    } else if (column == "label_raw") {
      raw_col = col;
    } else if (column == "label_processed") {
      processed_col = col;
    } else if (IsAnnotation(column)) {
      continue;
    } else if (column == "imu_pitch_deg") {
      pitch_col = col;
    } else if (column == "imu_roll_deg") {
      roll_col = col;
    } else if (inputs.empty() || std::find(inputs.begin(), inputs.end(), column) != inputs.end()) {
      set->feature_names.push_back(column);
      feature_cols.push_back(col);
    } else {
      std::string message = "unknown column '" + column + "' (not an input of the system";
      const std::string suggestion = fis::ClosestMatch(column, inputs);
      if (!suggestion.empty()) message += "; did you mean '" + suggestion + "'?";
      report.Error(header_line, message + ")");
    }
  }
  if (id_col < 0) report.Error(header_line, "missing column 'id'");
  if (raw_col < 0) report.Error(header_line, "missing column 'label_raw'");
  if (processed_col < 0) report.Error(header_line, "missing column 'label_processed'");
  for (const std::string& input : inputs) {
    if (IsReserved(input)) continue;
    if (seen.find(input) == seen.end()) {
      report.Error(header_line, "missing column '" + input + "' (an input of the system)");
    }
  }

  std::map<std::string, int> id_lines;
  for (const CsvRow& row : csv.rows) {
    const int line = row.line;
    if (!row.error.empty()) {
      report.Error(line, row.error);
      continue;
    }
    const std::vector<std::string>& fields = row.fields;
    Sample sample;
    sample.line = line;
    bool row_ok = true;
    if (id_col >= 0) {
      sample.id = fields[id_col];
      if (sample.id.empty()) {
        report.Error(line, "empty id");
        row_ok = false;
      } else if (auto [it, inserted] = id_lines.emplace(sample.id, line); !inserted) {
        report.Error(line, "duplicate id '" + sample.id + "' (first on line " +
                               std::to_string(it->second) + ")");
        row_ok = false;
      }
    }
    for (int col : {left_col, right_col}) {
      if (col < 0) continue;
      const std::string& image = fields[col];
      (col == left_col ? sample.left : sample.right) = image;
      if (image.empty() || base_dir.empty()) continue;
      std::filesystem::path path(image);
      if (path.is_relative()) path = std::filesystem::path(base_dir) / path;
      std::error_code ec;
      if (!std::filesystem::is_regular_file(path, ec)) {
        report.Error(line, "missing image '" + image + "' (column '" + header[col] + "')");
        row_ok = false;
      }
    }
    for (std::size_t f = 0; f < feature_cols.size(); ++f) {
      const std::string& value = fields[feature_cols[f]];
      const std::string& column = header[feature_cols[f]];
      double v = 0.0;
      if (value.empty()) {
        report.Error(line, "empty field in column '" + column + "'");
        row_ok = false;
      } else if (!ParseFinite(value, &v)) {
        report.Error(line, "'" + value + "' in column '" + column + "' is not a number");
        row_ok = false;
      }
      sample.features.push_back(v);
    }
    for (int col : {pitch_col, roll_col}) {
      if (col < 0) continue;
      const std::string& value = fields[col];
      double v = 0.0;
      if (!value.empty() && (!ParseFinite(value, &v) || v < -90 || v > 90)) {
        report.Error(line, "'" + value + "' in column '" + header[col] +
                               "' is not an angle in -90..90 degrees");
        row_ok = false;
      }
      (col == pitch_col ? sample.pitch_deg : sample.roll_deg) = v;
    }
    for (int col : {raw_col, processed_col}) {
      if (col < 0) continue;
      double& label = col == raw_col ? sample.label_raw : sample.label_processed;
      const std::string& value = fields[col];
      label = kNaN;
      if (value.empty()) continue;
      double v = 0.0;
      if (!ParseFinite(value, &v)) {
        report.Error(line, "'" + value + "' in column '" + header[col] + "' is not a number");
        row_ok = false;
      } else if (v < kLabelMin || v > kLabelMax) {
        report.Error(line, header[col] + " '" + value + "' is outside 0..10");
        row_ok = false;
      } else {
        label = v;
      }
    }
    if (row_ok) set->samples.push_back(std::move(sample));
  }
  if (report.errors == 0 && set->samples.empty()) {
    report.Error(header_line, "no samples: the manifest has a header only");
  }
  return report.errors == 0;
}

bool ReadLabeledSet(const std::string& path, const std::vector<std::string>& inputs,
                    LabeledSet* set, std::vector<fis::Diagnostic>* diagnostics) {
  std::filesystem::path manifest(path);
  std::error_code ec;
  if (std::filesystem::is_directory(manifest, ec)) manifest /= "manifest.csv";
  std::ifstream in(manifest, std::ios::binary);
  if (!in) {
    fis::Diagnostic d;
    d.file = manifest.string();
    d.message =
        "cannot read the manifest (" +
        std::string(std::filesystem::exists(manifest, ec) ? "permission denied or not a file"
                                                          : "no such file") +
        ")";
    if (diagnostics != nullptr) diagnostics->push_back(std::move(d));
    *set = LabeledSet{};
    return false;
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::filesystem::path base = manifest.parent_path();
  if (base.empty()) base = std::filesystem::path(".");
  return ParseLabeledSet(buffer.str(), manifest.string(), base.string(), inputs, set, diagnostics);
}

}  // namespace terrafis::tuner
