// A small reader for numeric CSV tables (a header naming the columns, then rows of numbers), with
// errors reported as diagnostics at the offending line and column.
//
// A leading UTF-8 byte order mark is skipped. Fields are separated by commas; spaces around a field
// are ignored; a field may be quoted with double quotes ("" inside quotes is a quote). Lines end in
// \n or \r\n; blank lines are skipped. Numbers are read exactly (std::from_chars), with an optional
// leading '+'; nan, inf and -inf are accepted.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "terrafis/fis/diagnostic.h"

namespace terrafis::cli {

struct CsvTable {
  std::vector<std::string> columns;
  std::vector<fis::SourcePos> column_pos;  // where each column name starts
  std::vector<std::vector<double>> rows;
  std::vector<int> row_lines;  // the source line of each row
};

// Reads `text`; returns false (with at least one error in `sink`) when it is not a valid table.
// Reading stops at the first error.
bool ReadNumericCsv(std::string_view text, fis::DiagnosticSink& sink, CsvTable* table);

}  // namespace terrafis::cli
