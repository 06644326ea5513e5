// Loading a fuzzy system file for the CLI: picks the reader by extension and collects every
// diagnostic, so that check, eval, plot and demo accept the same files in the same way.
#pragma once

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "terrafis/fis/diagnostic.h"
#include "terrafis/fis/model.h"
#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"

namespace terrafis::cli {

struct LoadedModel {
  std::string name;  // as shown in messages
  bool ok = false;   // read and checked without errors
  fis::Model model;
  std::vector<fis::Diagnostic> diagnostics;  // errors and warnings, in order
  // The parse tree, for .rules files read with keep_parse_tree only (its model() is `model`).
  std::optional<fis::RulesFile> rules;
};

// The file extensions LoadModelFile understands, for messages ("'.rules'").
std::string SupportedExtensions();

// Reads `path` ("-" = a .rules text on standard input) with the reader its extension names.
// `keep_parse_tree` keeps a .rules file's tree in `rules` (for fmt); without it the tree is freed
// at once, which matters for a large rule base.
LoadedModel LoadModelFile(const std::string& path, bool keep_parse_tree = false);

// Loads from text already in memory (an embedded default); `name` is used in messages.
LoadedModel LoadRulesText(const std::string& text, const std::string& name,
                          bool keep_parse_tree = false);

// Compiles a checked model; on failure appends the compiler's diagnostics and returns nullopt.
std::optional<fis::Program> CompileModel(const fis::Model& model,
                                         std::vector<fis::Diagnostic>* diagnostics);

// Prints diagnostics with Diagnostic::Format(); with `errors_only`, warnings and notes are skipped.
void PrintDiagnostics(const std::vector<fis::Diagnostic>& diagnostics, bool errors_only,
                      std::FILE* out);

// Loads and compiles, printing errors to stderr; nullopt (after printing) on any error.
struct LoadedProgram {
  LoadedModel loaded;
  fis::Program program;
};
std::optional<LoadedProgram> LoadAndCompile(const std::string& path);

}  // namespace terrafis::cli

namespace terrafis::cli {

// A model holding only system `index` of `model`, so that one system of a chained file can be
// evaluated (and plotted) on its own inputs: chained inputs become external inputs.
fis::Model SingleSystemModel(const fis::Model& model, std::size_t index);

// `count` evenly spaced values from `min` to `max`, both included (count >= 2).
std::vector<double> Linspace(double min, double max, int count);

}  // namespace terrafis::cli
