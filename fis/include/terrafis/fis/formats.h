// The file formats terrafis reads and writes (.rules, fuzzylite's .fll, MATLAB/Octave .fis and
// IEC 61131-7 .fcl), chosen by extension or by name, behind one load/save interface.
//
// Every reader produces the shared `Model` and reports problems as `file:line:col: error: …`
// diagnostics; every writer refuses, with a message that names the construct, a model its format
// cannot hold (rather than writing a file that evaluates differently).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "terrafis/fis/diagnostic.h"
#include "terrafis/fis/model.h"

namespace terrafis::fis {

enum class Format { kRules, kFll, kFis, kFcl };

// "rules", "fll", "fis", "fcl".
const char* ToString(Format format);
// The format named `name` ("rules", "fll", "fis", "fcl", case-insensitive, a leading dot allowed).
std::optional<Format> ParseFormat(std::string_view name);
// The format a path's extension names; nullopt for an unknown or missing extension.
std::optional<Format> FormatFromPath(std::string_view path);

// What a reader gives: the model is meaningful only when ok (no error diagnostics).
struct ImportResult {
  bool ok = false;
  Model model;
  std::vector<Diagnostic> diagnostics;
};

// Options of the exporters.
struct WriteOptions {
  // An integral defuzzifier marked exact (resolution 0) is terrafis' own; the other formats need a
  // sample count. 0 refuses such a model; N > 0 writes it with N samples instead (the written
  // file then evaluates like the model switched to `resolution N`, not like the exact model).
  int exact_resolution = 0;
  bool IsValid(std::string* why) const;
};

// What a writer gives: `text` when ok, otherwise `error`, one line saying what the format cannot
// hold and where ("system 'dimmer', output 'power': …").
struct WriteResult {
  bool ok = false;
  std::string text;
  std::string error;
};

// Reads `text` in `format`; `name` is used in diagnostics. Never throws on bad input.
ImportResult ParseModel(std::string_view text, std::string name, Format format);
// Writes `model` in `format`.
WriteResult WriteModel(const Model& model, Format format, const WriteOptions& options = {});

// Reads the file at `path`; the format is `format` when given, otherwise the extension's. An
// unreadable file or an unknown extension gives a single error diagnostic.
ImportResult LoadModel(const std::string& path, std::optional<Format> format = std::nullopt);

// Writes `model` to `path` atomically (a temporary file beside it, then a rename), so that a
// refused model or a failed write never leaves a half-written or clobbered file.
struct SaveResult {
  bool ok = false;
  std::string error;
};
SaveResult SaveModel(const Model& model, const std::string& path,
                     std::optional<Format> format = std::nullopt, const WriteOptions& options = {});

// `terrafis convert IN OUT [--from X] [--to Y] [--resolution N]`: reads IN, writes OUT. Prints
// diagnostics and errors to `err`; returns the process exit code (0 ok, 1 bad input or refused
// model, 2 bad usage such as an unknown format name).
struct ConvertOptions {
  std::string input_path;
  std::string output_path;
  std::string from;  // empty: by extension
  std::string to;    // empty: by extension
  int exact_resolution = 0;
  bool IsValid(std::string* why) const;
};
int RunConvert(const ConvertOptions& options, std::string* err);

}  // namespace terrafis::fis
