// Numeric CSV reader (see csv.h).
#include "csv.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace terrafis::cli {
namespace {

struct Field {
  std::string text;
  int column = 0;  // 1-based column of the field's first non-blank character
  bool quoted = false;
};

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

// Splits one line (without its line ending) into fields. Returns false on a malformed quote.
bool SplitLine(std::string_view line, int line_number, fis::DiagnosticSink& sink,
               std::vector<Field>* fields) {
  fields->clear();
  std::size_t i = 0;
  while (true) {
    while (i < line.size() && IsBlank(line[i])) ++i;
    Field field;
    field.column = static_cast<int>(i) + 1;
    if (i < line.size() && line[i] == '"') {
      field.quoted = true;
      ++i;
      bool closed = false;
      while (i < line.size()) {
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field.text += '"';
            i += 2;
            continue;
          }
          closed = true;
          ++i;
          break;
        }
        field.text += line[i++];
      }
      if (!closed) {
        sink.Error({line_number, field.column}, "unterminated quoted field");
        return false;
      }
      while (i < line.size() && IsBlank(line[i])) ++i;
      if (i < line.size() && line[i] != ',') {
        sink.Error({line_number, static_cast<int>(i) + 1},
                   "expected ',' or the end of the line after a quoted field");
        return false;
      }
    } else {
      std::size_t start = i;
      while (i < line.size() && line[i] != ',') ++i;
      std::size_t end = i;
      while (end > start && IsBlank(line[end - 1])) --end;
      field.text.assign(line.substr(start, end - start));
    }
    fields->push_back(std::move(field));
    if (i >= line.size()) break;
    ++i;  // the comma
  }
  return true;
}

bool ParseNumber(const std::string& text, double* value) {
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') ++begin;
  if (begin == end) return false;
  auto [ptr, ec] = std::from_chars(begin, end, *value);
  if (ec == std::errc::result_out_of_range) {
    // from_chars reports overflow and underflow alike; keep what strtod would give.
    *value = std::strtod(std::string(begin, end).c_str(), nullptr);
    return ptr == end;
  }
  return ec == std::errc() && ptr == end;
}

}  // namespace

bool ReadNumericCsv(std::string_view text, fis::DiagnosticSink& sink, CsvTable* table) {
  *table = CsvTable{};
  std::vector<Field> fields;
  bool have_header = false;
  int line_number = 0;
  std::size_t offset = 0;
  // Spreadsheets often start a CSV with a UTF-8 byte order mark; it is not part of the first name.
  if (text.substr(0, 3) == "\xEF\xBB\xBF") offset = 3;
  while (offset < text.size()) {
    std::size_t newline = text.find('\n', offset);
    std::size_t end = newline == std::string_view::npos ? text.size() : newline;
    std::string_view line = text.substr(offset, end - offset);
    offset = newline == std::string_view::npos ? text.size() : newline + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);

    bool blank = true;
    for (char c : line) blank = blank && IsBlank(c);
    if (blank) continue;
    if (line.find('\0') != std::string_view::npos) {
      sink.Error({line_number, static_cast<int>(line.find('\0')) + 1},
                 "unexpected NUL byte (is this a binary file?)");
      return false;
    }
    if (!SplitLine(line, line_number, sink, &fields)) return false;

    if (!have_header) {
      for (const Field& field : fields) {
        if (field.text.empty()) {
          sink.Error({line_number, field.column}, "empty column name in the header");
          return false;
        }
        for (std::size_t i = 0; i < table->columns.size(); ++i) {
          if (table->columns[i] == field.text) {
            sink.Error({line_number, field.column}, "duplicate column '" + field.text + "'");
            return false;
          }
        }
        table->columns.push_back(field.text);
        table->column_pos.push_back({line_number, field.column});
      }
      have_header = true;
      continue;
    }

    if (fields.size() != table->columns.size()) {
      const int column = fields.size() > table->columns.size()
                             ? fields[table->columns.size()].column
                             : static_cast<int>(line.size()) + 1;
      sink.Error({line_number, column}, "expected " + std::to_string(table->columns.size()) +
                                            " fields as in the header, found " +
                                            std::to_string(fields.size()));
      return false;
    }
    std::vector<double> row(fields.size());
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (fields[i].text.empty()) {
        sink.Error({line_number, fields[i].column},
                   "empty value for column '" + table->columns[i] + "'");
        return false;
      }
      if (!ParseNumber(fields[i].text, &row[i])) {
        sink.Error({line_number, fields[i].column}, "invalid number '" + fields[i].text +
                                                        "' for column '" + table->columns[i] + "'");
        return false;
      }
    }
    table->rows.push_back(std::move(row));
    table->row_lines.push_back(line_number);
  }
  if (!have_header) {
    sink.Error({1, 1}, "empty CSV: expected a header line naming the inputs");
    return false;
  }
  return true;
}

}  // namespace terrafis::cli
