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

// Lexes, parses and checks `text` (a RulesFile's own text, which its document copies).
void ParseText(const std::string& name, const std::string& text, Model& model,
               std::vector<Diagnostic>& diagnostics,
               std::unique_ptr<detail::RulesDocument>& document) {
  model.source_name = name;
  DiagnosticSink sink(name, text);
  detail::Reporter reporter(sink);
  document = std::make_unique<detail::RulesDocument>();
  if (text.size() >= kMaxFileSize) {
    sink.Error(SourcePos{}, "file too large (" + std::to_string(text.size()) + " bytes; at most " +
                                std::to_string(kMaxFileSize - 1) + ")");
  } else {
    {
      // The tokens are not needed once the tree is built: freed before the checker allocates.
      const detail::Lexed lexed = detail::Lex(text);
      detail::Parse(text, lexed, reporter, *document);
    }
    if (!reporter.stopped()) detail::Check(*document, reporter, model);
  }
  diagnostics = sink.Take();
}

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
  ParseText(file.name_, file.text_, file.model_, file.diagnostics_, file.document_);
  return file;
}

RulesFile ReadRulesFile(const std::string& path) {
  std::error_code ec;
  const bool directory = std::filesystem::is_directory(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (in && !directory) {
    // A regular file is read in one piece into the text the RulesFile keeps (no growing buffer,
    // no copy); anything else (a pipe, a device) through a string stream.
    std::string text;
    const auto size = std::filesystem::is_regular_file(path, ec)
                          ? std::filesystem::file_size(path, ec)
                          : std::uintmax_t{0};
    if (!ec && size > 0 && size < kMaxFileSize) {
      text.resize(static_cast<std::size_t>(size));
      in.read(text.data(), static_cast<std::streamsize>(size));
      text.resize(static_cast<std::size_t>(in.gcount()));
      if (in.good() && in.peek() != std::ifstream::traits_type::eof()) {
        // The file grew since its size was taken: read the rest too.
        std::ostringstream rest;
        rest << in.rdbuf();
        text += std::move(rest).str();
      }
    } else {
      std::ostringstream buffer;
      buffer << in.rdbuf();
      text = std::move(buffer).str();
    }
    if (!in.bad()) {
      RulesFile file;
      file.name_ = path;
      file.text_ = std::move(text);
      ParseText(file.name_, file.text_, file.model_, file.diagnostics_, file.document_);
      return file;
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
