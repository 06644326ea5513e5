// RulesFile: reading, parsing and checking a .rules file, and rewriting its numbers in place.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "rules_document.h"
#include "terrafis/fis/rules.h"

namespace terrafis::fis {
namespace {

// Offsets are 32-bit in the token stream; a rule file is far smaller.
constexpr std::size_t kMaxFileSize = std::size_t{1} << 30;

bool Same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

}  // namespace

RulesFile::RulesFile() = default;
RulesFile::~RulesFile() = default;
RulesFile::RulesFile(RulesFile&&) noexcept = default;
RulesFile& RulesFile::operator=(RulesFile&&) noexcept = default;

bool RulesFile::ok() const {
  for (const Diagnostic& d : diagnostics_) {
    if (d.severity == Severity::kError) return false;
  }
  return true;
}

std::string RulesFile::Format() const {
  // A file with errors is returned unchanged: its tree may have lost parts of the text.
  if (!document_ || !ok()) return text_;
  return detail::Print(*document_);
}

std::string RulesFile::RewriteNumbers(const Model& tuned) const {
  if (!ok()) return text_;
  std::vector<std::pair<SourceSpan, double>> edits;
  const auto edit = [&](const SourceSpan& span, double from, double to) {
    if (span.valid() && !Same(from, to)) edits.emplace_back(span, to);
  };
  const std::size_t systems = std::min(model_.systems.size(), tuned.systems.size());
  for (std::size_t s = 0; s < systems; ++s) {
    const System& a = model_.systems[s];
    const System& b = tuned.systems[s];
    const auto variables = [&](const std::vector<Variable>& va, const std::vector<Variable>& vb) {
      for (std::size_t v = 0; v < std::min(va.size(), vb.size()); ++v) {
        edit(va[v].min_span, va[v].min, vb[v].min);
        edit(va[v].max_span, va[v].max, vb[v].max);
        for (std::size_t t = 0; t < std::min(va[v].terms.size(), vb[v].terms.size()); ++t) {
          const Term& ta = va[v].terms[t];
          const Term& tb = vb[v].terms[t];
          const std::size_t n =
              std::min({ta.params.size(), tb.params.size(), ta.param_spans.size()});
          for (std::size_t p = 0; p < n; ++p) edit(ta.param_spans[p], ta.params[p], tb.params[p]);
        }
      }
    };
    variables(a.inputs, b.inputs);
    variables(a.outputs, b.outputs);
  }
  std::sort(edits.begin(), edits.end(),
            [](const auto& x, const auto& y) { return x.first.offset < y.first.offset; });
  std::string out;
  out.reserve(text_.size() + edits.size() * 8);
  std::size_t at = 0;
  for (const auto& [span, value] : edits) {
    if (span.offset < at || span.offset + span.length > text_.size()) continue;
    out.append(text_, at, span.offset - at);
    out += FormatNumber(value);
    at = span.offset + span.length;
  }
  out.append(text_, at, std::string::npos);
  return out;
}

RulesFile ParseRules(std::string_view text, std::string name) {
  RulesFile file;
  file.name_ = std::move(name);
  file.text_ = std::string(text);
  file.model_.source_name = file.name_;
  DiagnosticSink sink(file.name_, file.text_);
  detail::Reporter reporter(sink);
  file.document_ = std::make_unique<detail::RulesDocument>();
  if (file.text_.size() >= kMaxFileSize) {
    sink.Error(SourcePos{}, "file too large (" + std::to_string(file.text_.size()) +
                                " bytes; at most " + std::to_string(kMaxFileSize - 1) + ")");
  } else {
    {
      // The tokens are not needed once the tree is built: freed before the checker allocates.
      const detail::Lexed lexed = detail::Lex(file.text_);
      detail::Parse(file.text_, lexed, reporter, *file.document_);
    }
    if (!reporter.stopped()) detail::Check(*file.document_, reporter, file.model_);
  }
  file.diagnostics_ = sink.Take();
  return file;
}

RulesFile ReadRulesFile(const std::string& path) {
  std::error_code ec;
  const bool directory = std::filesystem::is_directory(path, ec);
  std::ifstream in(path, std::ios::binary);
  std::string text;
  if (in && !directory) {
    std::ostringstream buffer;
    buffer << in.rdbuf();
    if (in.good() || in.eof()) {
      text = std::move(buffer).str();
      return ParseRules(text, path);
    }
  }
  RulesFile file;
  file.name_ = path;
  file.model_.source_name = path;
  Diagnostic d;
  d.severity = Severity::kError;
  d.file = path;
  d.message = directory ? std::string("cannot read the file: it is a directory")
                        : std::string("cannot read the file: ") + std::strerror(errno);
  file.diagnostics_.push_back(std::move(d));
  return file;
}

}  // namespace terrafis::fis
