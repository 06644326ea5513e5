// The .rules language: parse and check a rule file into a `Model`, print its canonical form, and
// rewrite its numbers in place (the tuner's output keeps the user's comments and layout).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "terrafis/fis/diagnostic.h"
#include "terrafis/fis/model.h"

namespace terrafis::fis {

namespace detail {
struct RulesDocument;  // the parse tree with positions and comments
}

// A parsed and checked .rules file.
class RulesFile {
 public:
  RulesFile();
  ~RulesFile();
  RulesFile(RulesFile&&) noexcept;
  RulesFile& operator=(RulesFile&&) noexcept;

  const std::string& name() const { return name_; }
  const std::string& text() const { return text_; }
  // The checked model; meaningful only when there were no errors.
  const Model& model() const { return model_; }
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }
  bool ok() const;  // no errors (warnings allowed)

  // The canonical form: idempotent, keeps comments, and evaluates exactly like the original.
  std::string Format() const;

  // The source text with every term parameter and variable range of `tuned` written where the
  // corresponding number stands in this file; only numbers that changed are rewritten, everything
  // else (comments, spacing, order) is kept byte for byte. `tuned` must have this file's structure
  // (same systems, variables and terms, e.g. a copy of model() with moved parameters).
  std::string RewriteNumbers(const Model& tuned) const;

  // Moves the checked model out, for a caller that needs nothing else of the file (a copy of a
  // 100 000-rule model costs as much as checking it). Afterwards model() is empty, and Format()
  // and RewriteNumbers() must not be used.
  Model TakeModel() && { return std::move(model_); }

 private:
  friend RulesFile ParseRules(std::string_view text, std::string name);
  friend RulesFile ReadRulesFile(const std::string& path);
  std::string name_;
  std::string text_;
  Model model_;
  std::vector<Diagnostic> diagnostics_;
  std::unique_ptr<detail::RulesDocument> document_;
};

// Parses and checks `text`; `name` is used in messages. Never throws on bad input: errors and
// warnings are in diagnostics().
RulesFile ParseRules(std::string_view text, std::string name);

// Reads and parses a file; an unreadable file gives a single error diagnostic.
RulesFile ReadRulesFile(const std::string& path);

// The model as .rules text, without comments (the canonical exporter for imported models).
std::string WriteRules(const Model& model);

// Format a number the way the canonical form does: the shortest text that reads back exactly.
std::string FormatNumber(double value);

}  // namespace terrafis::fis
