// Errors and warnings about source text, in the one format every terrafis reader uses:
//
//   file:line:col: error: message
//      12 |   if roughness is ROUGHH then traversability is LOW
//         |                   ^
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "terrafis/fis/model.h"

namespace terrafis::fis {

enum class Severity { kError, kWarning, kNote };

struct Diagnostic {
  Severity severity = Severity::kError;
  std::string file;
  SourcePos pos;
  std::string message;
  std::string source_line;  // the line the position points into, without its newline; may be empty

  // "file:line:col: error: message" (no trailing newline); line/col are left out when unknown.
  std::string Header() const;
  // Header(), then the source line and a caret under the column when both are known, each line
  // ending in '\n'.
  std::string Format() const;
};

// A collector that knows the source text, so that diagnostics carry their source line.
class DiagnosticSink {
 public:
  DiagnosticSink(std::string file, std::string_view text);

  void Error(SourcePos pos, std::string message);
  void Warning(SourcePos pos, std::string message);
  void Note(SourcePos pos, std::string message);
  void Add(Severity severity, SourcePos pos, std::string message);

  bool has_errors() const { return error_count_ > 0; }
  int error_count() const { return error_count_; }
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }
  std::vector<Diagnostic> Take() { return std::move(diagnostics_); }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::string_view text_;
  std::vector<std::size_t> line_starts_;
  std::vector<Diagnostic> diagnostics_;
  int error_count_ = 0;
};

// Every diagnostic formatted, in order.
std::string FormatAll(const std::vector<Diagnostic>& diagnostics);

// The closest candidate to `name` by edit distance when it is close enough to be a likely typo
// (for "did you mean 'ROUGH'?"); empty when none is.
std::string ClosestMatch(std::string_view name, const std::vector<std::string>& candidates);

}  // namespace terrafis::fis
