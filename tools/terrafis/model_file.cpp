// Loading fuzzy system files for the CLI (see model_file.h).
#include "model_file.h"

#include <filesystem>

#include "files.h"
#include "terrafis/fis/formats.h"

namespace terrafis::cli {
namespace {

std::string Extension(const std::string& path) {
  return std::filesystem::path(path).extension().string();
}

fis::Diagnostic FileError(const std::string& name, std::string message) {
  fis::Diagnostic diagnostic;
  diagnostic.severity = fis::Severity::kError;
  diagnostic.file = name;
  diagnostic.message = std::move(message);
  return diagnostic;
}

LoadedModel FromRulesFile(fis::RulesFile rules, std::string name, bool keep_parse_tree) {
  LoadedModel loaded;
  loaded.name = std::move(name);
  loaded.ok = rules.ok();
  loaded.diagnostics = rules.diagnostics();
  if (keep_parse_tree) {
    loaded.model = rules.model();
    loaded.rules.emplace(std::move(rules));
  } else {
    // The parse tree is freed here, before the caller compiles, and the model is not copied.
    loaded.model = std::move(rules).TakeModel();
  }
  return loaded;
}

}  // namespace

std::string SupportedExtensions() { return "'.rules', '.fll', '.fis', '.fcl'"; }

LoadedModel LoadRulesText(const std::string& text, const std::string& name, bool keep_parse_tree) {
  return FromRulesFile(fis::ParseRules(text, name), name, keep_parse_tree);
}

LoadedModel LoadModelFile(const std::string& path, bool keep_parse_tree) {
  const std::string name = DisplayName(path);
  if (path == "-") {
    std::string text, error;
    if (!ReadWholeFile(path, &text, &error)) {
      LoadedModel loaded;
      loaded.name = name;
      loaded.diagnostics.push_back(FileError(name, "cannot read standard input"));
      return loaded;
    }
    return LoadRulesText(text, name, keep_parse_tree);
  }
  const std::string extension = Extension(path);
  if (extension == ".rules") return FromRulesFile(fis::ReadRulesFile(path), name, keep_parse_tree);
  if (fis::FormatFromPath(path)) {
    fis::ImportResult imported = fis::LoadModel(path);
    LoadedModel loaded;
    loaded.name = name;
    loaded.ok = imported.ok;
    loaded.model = std::move(imported.model);
    loaded.diagnostics = std::move(imported.diagnostics);
    return loaded;
  }

  LoadedModel loaded;
  loaded.name = name;
  loaded.diagnostics.push_back(FileError(name, "unsupported file type '" + extension +
                                                   "' (supported: " + SupportedExtensions() + ")"));
  return loaded;
}

std::optional<fis::Program> CompileModel(const fis::Model& model,
                                         std::vector<fis::Diagnostic>* diagnostics) {
  fis::CompileResult result = fis::Compile(model);
  diagnostics->insert(diagnostics->end(), result.diagnostics.begin(), result.diagnostics.end());
  if (!result.ok) return std::nullopt;
  return std::move(result.program);
}

void PrintDiagnostics(const std::vector<fis::Diagnostic>& diagnostics, bool errors_only,
                      std::FILE* out) {
  for (const fis::Diagnostic& diagnostic : diagnostics) {
    if (errors_only && diagnostic.severity != fis::Severity::kError) continue;
    std::fputs(diagnostic.Format().c_str(), out);
  }
}

std::optional<LoadedProgram> LoadAndCompile(const std::string& path) {
  LoadedModel loaded = LoadModelFile(path);
  if (!loaded.ok) {
    PrintDiagnostics(loaded.diagnostics, /*errors_only=*/true, stderr);
    return std::nullopt;
  }
  std::vector<fis::Diagnostic> compile_diagnostics;
  std::optional<fis::Program> program = CompileModel(loaded.model, &compile_diagnostics);
  if (!program) {
    PrintDiagnostics(compile_diagnostics, /*errors_only=*/true, stderr);
    return std::nullopt;
  }
  return LoadedProgram{std::move(loaded), std::move(*program)};
}

}  // namespace terrafis::cli

namespace terrafis::cli {

fis::Model SingleSystemModel(const fis::Model& model, std::size_t index) {
  fis::Model single;
  single.source_name = model.source_name;
  single.systems.push_back(model.systems.at(index));
  return single;
}

std::vector<double> Linspace(double min, double max, int count) {
  std::vector<double> values(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    // Computed from both ends so that the last value is exactly `max`.
    const double t = static_cast<double>(i) / (count - 1);
    values[i] = i == count - 1 ? max : min + t * (max - min);
  }
  return values;
}

}  // namespace terrafis::cli
