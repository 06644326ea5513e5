// Deployment of a checked model onto a robot without the toolkit.
//
// Two forms: ExportSource() writes one self-contained C99 header (or a C++17 header) that needs
// nothing beyond <math.h>, allocates nothing and has no mutable globals; ExportProgramImage()
// writes the compact binary program (.tfp, fis/runtime/FORMAT.md) that
// fis/runtime/terrafis_runtime.h loads at start-up. Both evaluate exactly like the engine
// (program.h); a construct that cannot be exported is reported as an error, never replaced by
// something that evaluates differently.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "terrafis/fis/diagnostic.h"
#include "terrafis/fis/model.h"

namespace terrafis::fis {

enum class ExportLanguage { kC, kCpp };

struct ExportOptions {
  ExportLanguage language = ExportLanguage::kC;
  bool single_precision = false;  // float instead of double (generated source only)
  // Prefix of every generated name (C) or the namespace (C++); a C identifier. Empty: derived
  // from the file name.
  std::string prefix;
  std::string source_name;   // recorded in the header comment
  std::string source_text;   // hashed (FNV-1a 64) into the header comment / image
  std::string tool_version;  // recorded in the header comment

  bool IsValid(std::string* why) const;
};

struct ExportResult {
  bool ok = false;
  std::string text;                     // the header (ExportSource)
  std::vector<std::uint8_t> bytes;      // the .tfp image (ExportProgramImage)
  std::vector<Diagnostic> diagnostics;  // why not, when !ok
};

// One self-contained C99 (or C++17) header for the whole model.
ExportResult ExportSource(const Model& model, const ExportOptions& options);

// The compact program image for the runtime loader (double precision).
ExportResult ExportProgramImage(const Model& model, const ExportOptions& options);

// The prefix ExportOptions uses when none is given: the file's base name as a C identifier.
std::string DefaultExportPrefix(std::string_view source_name);

// FNV-1a, 64 bit: the hash recorded with every export.
std::uint64_t Fnv1a64(std::string_view bytes);

// The full text of fis/runtime/terrafis_runtime.h as this library generates it (the checked-in
// header must equal it; a test keeps the two in step).
std::string RuntimeHeaderText();

// The version of the .tfp format this library writes and the runtime reads.
inline constexpr std::uint32_t kProgramImageVersion = 1;

}  // namespace terrafis::fis
