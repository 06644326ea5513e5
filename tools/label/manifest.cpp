// The manifest as a text table, the rating columns of each rater, and the locked atomic update.
#include "manifest.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "terrafis/tuner/labeled_set.h"
#include "terrafis/tuner/output.h"

namespace terrafis::label {
namespace {

std::string TrimBlanks(std::string_view s) {
  std::size_t begin = 0, end = s.size();
  while (begin < end && (s[begin] == ' ' || s[begin] == '\t')) ++begin;
  while (end > begin && (s[end - 1] == ' ' || s[end - 1] == '\t' || s[end - 1] == '\r')) --end;
  return std::string(s.substr(begin, end - begin));
}

std::string QuoteField(const std::string& field) {
  const bool needs = field.find_first_of(",\"\n\r") != std::string::npos ||
                     (!field.empty() && (field.front() == ' ' || field.front() == '\t' ||
                                         field.back() == ' ' || field.back() == '\t'));
  if (!needs) return field;
  std::string out = "\"";
  for (char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string PhaseColumn(Phase phase) { return std::string("label_") + ToString(phase); }

// Holds an exclusive flock on a lock file for its lifetime.
class FileLock {
 public:
  explicit FileLock(const std::string& path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ >= 0 && ::flock(fd_, LOCK_EX) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~FileLock() {
    if (fd_ >= 0) ::close(fd_);  // closing releases the lock
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  bool ok() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

}  // namespace

const char* ToString(Phase phase) { return phase == Phase::kRaw ? "raw" : "processed"; }

int Table::Find(const std::string& column) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == column) return static_cast<int>(i);
  }
  return -1;
}

int Table::Ensure(const std::string& column) {
  int index = Find(column);
  if (index >= 0) return index;
  columns.push_back(column);
  for (auto& row : rows) row.emplace_back();
  return static_cast<int>(columns.size()) - 1;
}

int Table::FindRow(const std::string& id) const {
  const int id_col = Find("id");
  if (id_col < 0) return -1;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r][id_col] == id) return static_cast<int>(r);
  }
  return -1;
}

bool ParseTable(const std::string& text, Table* table, std::string* error) {
  // The tuner's CSV reader, so that `terrafis label` and `terrafis tune` read a manifest alike.
  *table = Table{};
  const tuner::CsvTable csv = tuner::ParseCsv(text);
  const auto fail = [error](const tuner::CsvRow& row) {
    *error = row.line > 0 ? "line " + std::to_string(row.line) + ": " + row.error : row.error;
    return false;
  };
  if (!csv.header.error.empty()) return fail(csv.header);
  table->columns = csv.header.fields;
  for (const tuner::CsvRow& row : csv.rows) {
    if (!row.error.empty()) return fail(row);
    table->rows.push_back(row.fields);
  }
  return true;
}

std::string FormatTable(const Table& table) {
  std::string out;
  auto append_row = [&out](const std::vector<std::string>& row) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i > 0) out += ',';
      out += QuoteField(row[i]);
    }
    out += '\n';
  };
  append_row(table.columns);
  for (const auto& row : table.rows) append_row(row);
  return out;
}

bool IsValidRaterName(const std::string& name, std::string* why) {
  if (name.empty() || name.size() > 32) {
    *why = "a rater name has 1 to 32 characters";
    return false;
  }
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) {
      *why = "rater name '" + name + "' may hold only letters, digits, '_' and '-'";
      return false;
    }
  }
  return true;
}

RaterColumns ColumnsFor(const Table& table, Phase phase, const std::string& rater) {
  const std::string base = PhaseColumn(phase);
  std::string owner;
  if (const int by = table.Find(base + "_by"); by >= 0) {
    for (const auto& row : table.rows) {
      if (!row[by].empty()) {
        owner = row[by];
        break;
      }
    }
  }
  RaterColumns columns;
  if (owner.empty() || owner == rater) {
    columns.primary = true;
    columns.rating = base;
    columns.by = base + "_by";
    columns.at = base + "_at";
  } else {
    columns.rating = base + "." + rater;
    columns.at = base + "." + rater + ".at";
  }
  return columns;
}

std::vector<RaterRatings> RatingsOf(const Table& table, Phase phase) {
  const std::string base = PhaseColumn(phase);
  std::vector<RaterRatings> raters;
  auto rater_index = [&raters, &table](const std::string& name, bool primary) {
    for (std::size_t i = 0; i < raters.size(); ++i) {
      if (raters[i].rater == name) return i;
    }
    raters.push_back({name, primary, std::vector<std::optional<double>>(table.rows.size())});
    return raters.size() - 1;
  };
  const int rating_col = table.Find(base), by_col = table.Find(base + "_by");
  if (rating_col >= 0 && by_col >= 0) {
    for (std::size_t r = 0; r < table.rows.size(); ++r) {
      const std::string& name = table.rows[r][by_col];
      if (name.empty()) continue;
      const std::size_t i = rater_index(name, raters.empty());
      raters[i].ratings[r] = ParseRating(table.rows[r][rating_col]);
    }
  }
  const std::string prefix = base + ".";
  for (std::size_t c = 0; c < table.columns.size(); ++c) {
    const std::string& column = table.columns[c];
    if (column.rfind(prefix, 0) != 0) continue;
    const std::string name = column.substr(prefix.size());
    if (name.empty() || name.find('.') != std::string::npos) continue;  // NAME.at
    const std::size_t i = rater_index(name, false);
    for (std::size_t r = 0; r < table.rows.size(); ++r) {
      raters[i].ratings[r] = ParseRating(table.rows[r][c]);
    }
  }
  return raters;
}

bool ManifestFile::Read(Table* table, std::string* error) const {
  std::ifstream in(path_, std::ios::binary);
  if (!in) {
    *error = path_ + ": cannot read the manifest";
    return false;
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string why;
  if (!ParseTable(buffer.str(), table, &why)) {
    *error = path_ + ": " + why;
    return false;
  }
  if (table->Find("id") < 0) {
    *error = path_ + ": missing column 'id'";
    return false;
  }
  return true;
}

bool ManifestFile::StoreRating(const std::string& id, const RaterColumns& columns,
                               const std::string& rater, const std::optional<double>& rating,
                               const std::string& timestamp, Table* written,
                               std::string* error) const {
  const std::filesystem::path manifest(path_);
  FileLock lock((manifest.parent_path() / ".manifest.lock").string());
  if (!lock.ok()) {
    *error = path_ + ": cannot lock the manifest (" + std::strerror(errno) + ")";
    return false;
  }
  // Re-read under the lock: another process may have stored ratings since.
  Table table;
  if (!Read(&table, error)) return false;
  const int row = table.FindRow(id);
  if (row < 0) {
    *error = path_ + ": no sample '" + id + "'";
    return false;
  }
  const int rating_col = table.Ensure(columns.rating);
  const int at_col = table.Ensure(columns.at);
  const int by_col = columns.by.empty() ? -1 : table.Ensure(columns.by);
  auto& fields = table.rows[row];
  fields[rating_col] = rating ? FormatRating(*rating) : "";
  fields[at_col] = rating ? timestamp : "";
  if (by_col >= 0) fields[by_col] = rating ? rater : "";
  if (!tuner::WriteFileAtomically(path_, FormatTable(table), error)) return false;
  if (written != nullptr) *written = std::move(table);
  return true;
}

std::string UtcTimestampNow() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

std::string FormatRating(double rating) {
  char text[32];
  auto [end, ec] = std::to_chars(text, text + sizeof text, rating);
  return ec == std::errc() ? std::string(text, end) : std::string();
}

std::optional<double> ParseRating(const std::string& text) {
  const std::string trimmed = TrimBlanks(text);
  if (trimmed.empty()) return std::nullopt;
  double value = 0;
  auto [end, ec] = std::from_chars(trimmed.data(), trimmed.data() + trimmed.size(), value);
  if (ec != std::errc() || end != trimmed.data() + trimmed.size() || !std::isfinite(value) ||
      value < 0 || value > 10) {
    return std::nullopt;
  }
  return value;
}

}  // namespace terrafis::label
