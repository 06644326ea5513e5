// `terrafis export FILE [--c OUT.h] [--cpp OUT.hpp] [--program OUT.tfp] [--float] [--prefix NAME]`:
// deploys a system to the robot as a self-contained C99 or C++17 header, or as a program image
// for the runtime loader (fis/runtime/terrafis_runtime.h). Every output is written atomically.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "command.h"
#include "files.h"
#include "model_file.h"
#include "terrafis/fis/export.h"

namespace terrafis::cli {
namespace {

class ExportCommand : public Command {
 public:
  void Setup(CLI::App& app) override {
    app.description(
        "Export a checked fuzzy system for deployment: --c writes one C99 header (no allocation, "
        "nothing beyond <math.h>), --cpp a C++17 header, --program a compact image that the "
        "header-only runtime (terrafis/runtime/terrafis_runtime.h) loads at start-up. The "
        "generated code evaluates exactly like the engine; a construct that cannot be exported "
        "is an error.");
    app.add_option("FILE", file_, "the system file")->required();
    app.add_option("--c", c_out_, "write a C99 header");
    app.add_option("--cpp", cpp_out_, "write a C++17 header");
    app.add_option("--program", program_out_, "write a program image (.tfp) for the runtime");
    app.add_flag("--float", single_, "generate single-precision code (--c/--cpp)");
    app.add_option("--prefix", prefix_,
                   "prefix of the generated names (C) or namespace (C++); default: the file name");
  }

  int Run() override {
    if (c_out_.empty() && cpp_out_.empty() && program_out_.empty())
      throw UsageError("nothing to write: give --c, --cpp or --program");
    if (single_ && c_out_.empty() && cpp_out_.empty())
      throw UsageError("--float applies to --c and --cpp only (program images are double)");
    fis::ExportOptions options;
    options.prefix = prefix_;
    std::string why;
    if (!options.IsValid(&why)) throw UsageError(why);

    LoadedModel loaded = LoadModelFile(file_, /*keep_parse_tree=*/true);
    if (!loaded.ok) {
      PrintDiagnostics(loaded.diagnostics, /*errors_only=*/true, stderr);
      return kExitBadInput;
    }
    // Only what the engine accepts is exported, so that the two can never disagree.
    std::vector<fis::Diagnostic> diagnostics;
    if (!CompileModel(loaded.model, &diagnostics)) {
      PrintDiagnostics(diagnostics, /*errors_only=*/true, stderr);
      return kExitBadInput;
    }
    std::string text, error;
    if (file_ != "-" && !ReadWholeFile(file_, &text, &error)) throw InputError(error);
    if (file_ == "-" && loaded.rules) text = loaded.rules->text();
    options.source_name = loaded.name;
    options.source_text = text;
    options.tool_version = TERRAFIS_VERSION;
    options.single_precision = single_;

    bool ok = true;
    auto emit = [&](const std::string& path, fis::ExportLanguage language) {
      options.language = language;
      fis::ExportResult result = fis::ExportSource(loaded.model, options);
      ok = Write(path, result, result.text) && ok;
    };
    if (!c_out_.empty()) emit(c_out_, fis::ExportLanguage::kC);
    if (!cpp_out_.empty()) emit(cpp_out_, fis::ExportLanguage::kCpp);
    if (!program_out_.empty()) {
      fis::ExportResult result = fis::ExportProgramImage(loaded.model, options);
      ok = Write(program_out_, result, std::string(result.bytes.begin(), result.bytes.end())) && ok;
    }
    return ok ? kExitOk : kExitBadInput;
  }

 private:
  static bool Write(const std::string& path, const fis::ExportResult& result,
                    const std::string& content) {
    if (!result.ok) {
      PrintDiagnostics(result.diagnostics, /*errors_only=*/true, stderr);
      return false;
    }
    std::string error;
    if (!WriteFileAtomically(path, content, &error)) {
      std::fprintf(stderr, "terrafis: error: %s\n", error.c_str());
      return false;
    }
    return true;
  }

  std::string file_, c_out_, cpp_out_, program_out_, prefix_;
  bool single_ = false;
};

}  // namespace

TERRAFIS_REGISTER_COMMAND(ExportCommand, "export",
                          "export a system as a C/C++ header or a runtime program image")

}  // namespace terrafis::cli
