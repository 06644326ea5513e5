// Formatting of diagnostics and the "did you mean" suggestion shared by every reader.
#include "terrafis/fis/diagnostic.h"

#include <algorithm>
#include <cctype>

namespace terrafis::fis {
namespace {

const char* SeverityName(Severity severity) {
  switch (severity) {
    case Severity::kError:
      return "error";
    case Severity::kWarning:
      return "warning";
    case Severity::kNote:
      return "note";
  }
  return "error";
}

// Optimal string alignment distance (Damerau–Levenshtein without moving a letter twice), case
// insensitive: insertions, deletions, substitutions and swaps of two adjacent letters count one
// edit each, since a swapped pair ("ROUHG") is as common a typo as a wrong letter.
std::size_t EditDistance(std::string_view a, std::string_view b) {
  const auto same = [&](std::size_t i, std::size_t j) {  // a[i] and b[j], 0-based
    return std::tolower(static_cast<unsigned char>(a[i])) ==
           std::tolower(static_cast<unsigned char>(b[j]));
  };
  // Rows i-2, i-1 and i of the distance table between prefixes of a and b.
  std::vector<std::size_t> before(b.size() + 1), previous(b.size() + 1), row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::swap(before, previous);
    std::swap(previous, row);
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      row[j] = std::min(
          {previous[j] + 1, row[j - 1] + 1, previous[j - 1] + (same(i - 1, j - 1) ? 0 : 1)});
      if (i > 1 && j > 1 && same(i - 1, j - 2) && same(i - 2, j - 1))
        row[j] = std::min(row[j], before[j - 2] + 1);
    }
  }
  return row[b.size()];
}

}  // namespace

std::string Diagnostic::Header() const {
  std::string out = file;
  if (pos.line > 0) {
    out += ':' + std::to_string(pos.line);
    if (pos.column > 0) out += ':' + std::to_string(pos.column);
  }
  out += ": ";
  out += SeverityName(severity);
  out += ": ";
  out += message;
  return out;
}

std::string Diagnostic::Format() const {
  std::string out = Header() + '\n';
  if (pos.line > 0 && !source_line.empty()) {
    const std::string number = std::to_string(pos.line);
    const std::string gutter(number.size(), ' ');
    out += ' ' + number + " | " + source_line + '\n';
    if (pos.column > 0) {
      std::string pad;
      // Keep tabs so that the caret lines up under the same character in a terminal.
      for (int i = 0; i + 1 < pos.column && i < static_cast<int>(source_line.size()); ++i) {
        pad += source_line[i] == '\t' ? '\t' : ' ';
      }
      out += ' ' + gutter + " | " + pad + "^\n";
    }
  }
  return out;
}

DiagnosticSink::DiagnosticSink(std::string file, std::string_view text)
    : file_(std::move(file)), text_(text) {
  line_starts_.push_back(0);
  for (std::size_t i = 0; i < text_.size(); ++i) {
    if (text_[i] == '\n') line_starts_.push_back(i + 1);
  }
}

void DiagnosticSink::Error(SourcePos pos, std::string message) {
  Add(Severity::kError, pos, std::move(message));
}
void DiagnosticSink::Warning(SourcePos pos, std::string message) {
  Add(Severity::kWarning, pos, std::move(message));
}
void DiagnosticSink::Note(SourcePos pos, std::string message) {
  Add(Severity::kNote, pos, std::move(message));
}

void DiagnosticSink::Add(Severity severity, SourcePos pos, std::string message) {
  Diagnostic d;
  d.severity = severity;
  d.file = file_;
  d.pos = pos;
  d.message = std::move(message);
  if (pos.line > 0 && static_cast<std::size_t>(pos.line) <= line_starts_.size()) {
    const std::size_t begin = line_starts_[pos.line - 1];
    std::size_t end = text_.find('\n', begin);
    if (end == std::string_view::npos) end = text_.size();
    if (end > begin && text_[end - 1] == '\r') --end;
    d.source_line = std::string(text_.substr(begin, end - begin));
  }
  if (severity == Severity::kError) ++error_count_;
  diagnostics_.push_back(std::move(d));
}

std::string FormatAll(const std::vector<Diagnostic>& diagnostics) {
  std::string out;
  for (const Diagnostic& d : diagnostics) out += d.Format();
  return out;
}

std::string ClosestMatch(std::string_view name, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::string::npos;
  for (const std::string& candidate : candidates) {
    const std::size_t distance = EditDistance(name, candidate);
    if (distance < best_distance) {
      best_distance = distance;
      best = candidate;
    }
  }
  // A third of the name's length (at least one edit, at most three) reads as a typo.
  const std::size_t allowed = std::clamp<std::size_t>(name.size() / 3, 1, 3);
  if (best.empty() || best_distance > allowed) return {};
  return best;
}

}  // namespace terrafis::fis
