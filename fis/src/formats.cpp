// The format registry: picks a reader or writer by extension or name, loads and saves files
// (atomically), and implements `terrafis convert`.
#include "terrafis/fis/formats.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <system_error>

#include "formats_internal.h"
#include "terrafis/fis/fcl.h"
#include "terrafis/fis/fll.h"
#include "terrafis/fis/fll_writer.h"
#include "terrafis/fis/matlab_fis.h"
#include "terrafis/fis/rules.h"

namespace terrafis::fis {

const char* ToString(Format format) {
  switch (format) {
    case Format::kRules:
      return "rules";
    case Format::kFll:
      return "fll";
    case Format::kFis:
      return "fis";
    case Format::kFcl:
      return "fcl";
  }
  return "?";
}

std::optional<Format> ParseFormat(std::string_view name) {
  if (!name.empty() && name.front() == '.') name.remove_prefix(1);
  for (Format f : {Format::kRules, Format::kFll, Format::kFis, Format::kFcl}) {
    if (detail::EqualsIgnoreCase(name, ToString(f))) return f;
  }
  return std::nullopt;
}

std::optional<Format> FormatFromPath(std::string_view path) {
  const std::string extension = std::filesystem::path(std::string(path)).extension().string();
  if (extension.empty()) return std::nullopt;
  return ParseFormat(extension);
}

ImportResult ParseModel(std::string_view text, std::string name, Format format) {
  switch (format) {
    case Format::kRules: {
      RulesFile file = ParseRules(text, name);
      ImportResult result;
      result.ok = file.ok();
      result.model = file.model();
      result.diagnostics = file.diagnostics();
      return result;
    }
    case Format::kFll: {
      FllReadResult fll = ReadFll(text, name);
      ImportResult result;
      result.ok = fll.ok;
      result.model = std::move(fll.model);
      result.diagnostics = std::move(fll.diagnostics);
      return result;
    }
    case Format::kFis:
      return ReadFis(text, std::move(name));
    case Format::kFcl:
      return ReadFcl(text, std::move(name));
  }
  return {};
}

namespace {

// The .rules writer prints names as they are, so each must read back as one identifier
// ([A-Za-z_][A-Za-z0-9_]*, not a word of the rule syntax; rules/README.md): an imported model
// may carry any string (FCL and .fis names are free text), and a name that is not an identifier
// would give a file that does not parse.
std::string RulesNameProblem(const std::string& name) {
  static const char* const kReserved[] = {"if",        "then",   "and", "or",   "not",
                                          "is",        "with",   "any", "very", "somewhat",
                                          "extremely", "seldom", "nan", "inf"};
  const auto start = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
  };
  const auto rest = [&](char c) { return start(c) || (c >= '0' && c <= '9'); };
  bool ok = !name.empty() && start(name[0]);
  for (char c : name) ok = ok && rest(c);
  if (!ok) return "is not an identifier ([A-Za-z_][A-Za-z0-9_]*)";
  for (const char* word : kReserved)
    if (name == word) return "is a reserved word of the rules language";
  return {};
}

// Empty when every name of `model` can be written as .rules; otherwise the first that cannot.
std::string RulesNamesError(const Model& model) {
  auto quoted = [](const std::string& name) { return "'" + name + "'"; };
  for (const System& system : model.systems) {
    if (std::string why = RulesNameProblem(system.name); !why.empty())
      return "system name " + quoted(system.name) + " " + why;
    for (const std::vector<Variable>* variables : {&system.inputs, &system.outputs})
      for (const Variable& variable : *variables) {
        if (std::string why = RulesNameProblem(variable.name); !why.empty())
          return "variable name " + quoted(variable.name) + " in system " + system.name + " " + why;
        for (const Term& term : variable.terms)
          if (std::string why = RulesNameProblem(term.name); !why.empty())
            return "term name " + quoted(term.name) + " of variable " + variable.name + " " + why;
      }
    for (const RuleBlock& block : system.blocks)
      if (!block.name.empty())
        if (std::string why = RulesNameProblem(block.name); !why.empty())
          return "rule block name " + quoted(block.name) + " in system " + system.name + " " + why;
  }
  return {};
}

}  // namespace

WriteResult WriteModel(const Model& model, Format format, const WriteOptions& options) {
  switch (format) {
    case Format::kRules: {
      WriteResult result;
      if (!options.IsValid(&result.error)) return result;
      result.error = RulesNamesError(model);
      if (!result.error.empty()) return result;
      result.text = WriteRules(model);
      result.ok = true;
      return result;
    }
    case Format::kFll:
      return WriteFll(model, options);
    case Format::kFis:
      return WriteFis(model, options);
    case Format::kFcl:
      return WriteFcl(model, options);
  }
  return {};
}

namespace {

ImportResult SingleError(const std::string& file, std::string message) {
  ImportResult result;
  DiagnosticSink sink(file, "");
  sink.Error(SourcePos{}, std::move(message));
  result.diagnostics = sink.Take();
  return result;
}

std::string KnownFormats() { return "rules, fll, fis or fcl"; }

}  // namespace

ImportResult LoadModel(const std::string& path, std::optional<Format> format) {
  if (!format) format = FormatFromPath(path);
  if (!format) {
    return SingleError(path, "cannot tell the format from the file name; use a ." +
                                 std::string("rules, .fll, .fis or .fcl extension or name it "
                                             "(--from ") +
                                 KnownFormats() + ")");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return SingleError(path, "cannot open the file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return SingleError(path, "cannot read the file");
  const std::string text = buffer.str();
  ImportResult result = ParseModel(text, path, *format);
  if (result.model.source_name.empty()) result.model.source_name = path;
  return result;
}

SaveResult SaveModel(const Model& model, const std::string& path, std::optional<Format> format,
                     const WriteOptions& options) {
  SaveResult result;
  if (!format) format = FormatFromPath(path);
  if (!format) {
    result.error = path +
                   ": cannot tell the format from the file name; use a .rules, .fll, "
                   ".fis or .fcl extension or name it (--to " +
                   KnownFormats() + ")";
    return result;
  }
  const WriteResult exported = WriteModel(model, *format, options);
  if (!exported.ok) {
    result.error = path + ": cannot write as ." + ToString(*format) + ": " + exported.error;
    return result;
  }
  // A temporary file in the same directory, so that the rename is atomic and never crosses
  // file systems.
  const std::filesystem::path target(path);
  std::random_device random;
  const std::filesystem::path temporary =
      target.parent_path() /
      ("." + target.filename().string() + ".tmp" + std::to_string(random() % 1000000));
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) {
      result.error = path + ": cannot create a temporary file beside it";
      return result;
    }
    // A full disk shows at the write, the flush or the close (whichever finally hands the
    // buffered bytes to the system), so every one of them is checked.
    errno = 0;
    out.write(exported.text.data(), static_cast<std::streamsize>(exported.text.size()));
    out.flush();
    out.close();
    if (out.fail()) {
      const int saved = errno;
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      result.error = path + ": writing failed";
      if (saved != 0) result.error += std::string(": ") + std::strerror(saved);
      return result;
    }
  }
  std::error_code error;
  std::filesystem::rename(temporary, target, error);
  if (error) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    result.error = path + ": cannot replace the file: " + error.message();
    return result;
  }
  result.ok = true;
  return result;
}

bool ConvertOptions::IsValid(std::string* why) const {
  if (input_path.empty() || output_path.empty()) {
    if (why) *why = "convert needs an input and an output file";
    return false;
  }
  if (!from.empty() && !ParseFormat(from)) {
    if (why) *why = "unknown format '" + from + "' (expected " + KnownFormats() + ")";
    return false;
  }
  if (!to.empty() && !ParseFormat(to)) {
    if (why) *why = "unknown format '" + to + "' (expected " + KnownFormats() + ")";
    return false;
  }
  if (exact_resolution < 0) {
    if (why) *why = "--resolution must be a positive sample count";
    return false;
  }
  return true;
}

int RunConvert(const ConvertOptions& options, std::string* err) {
  std::string why;
  if (!options.IsValid(&why)) {
    *err += "terrafis convert: " + why + '\n';
    return 2;
  }
  const std::optional<Format> from =
      options.from.empty() ? FormatFromPath(options.input_path) : ParseFormat(options.from);
  const std::optional<Format> to =
      options.to.empty() ? FormatFromPath(options.output_path) : ParseFormat(options.to);
  if (!from) {
    *err += "terrafis convert: cannot tell the format of '" + options.input_path +
            "' from its name; use --from " + KnownFormats() + '\n';
    return 2;
  }
  if (!to) {
    *err += "terrafis convert: cannot tell the format of '" + options.output_path +
            "' from its name; use --to " + KnownFormats() + '\n';
    return 2;
  }
  const ImportResult loaded = LoadModel(options.input_path, from);
  *err += FormatAll(loaded.diagnostics);
  if (!loaded.ok) return 1;
  WriteOptions export_options;
  export_options.exact_resolution = options.exact_resolution;
  const SaveResult saved = SaveModel(loaded.model, options.output_path, to, export_options);
  if (!saved.ok) {
    *err += saved.error + '\n';
    return 1;
  }
  return 0;
}

}  // namespace terrafis::fis
