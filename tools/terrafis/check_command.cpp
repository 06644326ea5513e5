// `terrafis check FILE…`: reads, checks and compiles each file and prints every error, warning and
// note; exits 1 when any file has an error (warnings alone exit 0).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "command.h"
#include "model_file.h"

namespace terrafis::cli {
namespace {

class CheckCommand : public Command {
 public:
  void Setup(CLI::App& app) override {
    app.footer(
        "Check fuzzy system files: print every error and warning as 'file:line:col: severity: "
        "message' with the source line and a caret. Exit 1 if any file has an error.");
    app.add_option(
           "FILE", files_,
           "files to check (" + SupportedExtensions() + "; '-' reads .rules from standard input)")
        ->required();
  }

  int Run() override {
    bool any_error = false;
    for (const std::string& path : files_) {
      LoadedModel loaded = LoadModelFile(path);
      std::vector<fis::Diagnostic> diagnostics = loaded.diagnostics;
      // A file can be well-formed and still use something the compiler cannot translate.
      if (loaded.ok && !CompileModel(loaded.model, &diagnostics)) any_error = true;
      if (!loaded.ok) any_error = true;
      PrintDiagnostics(diagnostics, /*errors_only=*/false, stdout);
    }
    return any_error ? kExitBadInput : kExitOk;
  }

 private:
  std::vector<std::string> files_;
};

}  // namespace

TERRAFIS_REGISTER_COMMAND(CheckCommand, "check", "check files and print every diagnostic")

}  // namespace terrafis::cli
