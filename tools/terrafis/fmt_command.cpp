// `terrafis fmt FILE… [--in-place | --check]`: prints the canonical form of .rules files, rewrites
// them in place (atomically: temporary file + rename), or reports files not in canonical form.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "command.h"
#include "files.h"
#include "model_file.h"

namespace terrafis::cli {
namespace {

class FmtCommand : public Command {
 public:
  void Setup(CLI::App& app) override {
    app.footer(
        "Print the canonical form of a .rules file (comments kept; formatting twice changes "
        "nothing). A file with errors is not formatted: its errors are printed and the exit "
        "code is 1.");
    app.add_option("FILE", files_, "the .rules files ('-' reads standard input)")->required();
    CLI::Option* in_place =
        app.add_flag("-i,--in-place", in_place_, "rewrite each file instead of printing it");
    app.add_flag("--check", check_,
                 "print nothing but the files not in canonical form; exit 1 if there are any")
        ->excludes(in_place);
  }

  int Run() override {
    if (files_.size() > 1 && !in_place_ && !check_) {
      throw UsageError("several files need --in-place or --check");
    }
    bool failed = false;
    for (const std::string& path : files_) {
      if (in_place_ && path == "-") throw UsageError("--in-place cannot rewrite standard input");
      if (!FormatOne(path)) failed = true;
    }
    return failed ? kExitBadInput : kExitOk;
  }

 private:
  // Returns false on an error, or under --check when the file is not canonical.
  bool FormatOne(const std::string& path) {
    LoadedModel loaded = LoadModelFile(path, /*keep_parse_tree=*/true);
    if (!loaded.ok) {
      PrintDiagnostics(loaded.diagnostics, /*errors_only=*/true, stderr);
      return false;
    }
    if (!loaded.rules) {
      std::fprintf(stderr, "%s: error: fmt formats .rules files only\n", loaded.name.c_str());
      return false;
    }
    const std::string formatted = loaded.rules->Format();
    const bool canonical = formatted == loaded.rules->text();
    if (check_) {
      if (!canonical) std::printf("%s: not in canonical form\n", loaded.name.c_str());
      return canonical;
    }
    if (!in_place_) {
      std::fwrite(formatted.data(), 1, formatted.size(), stdout);
      return true;
    }
    if (canonical) return true;  // leave the file (and its modification time) alone
    std::string error;
    if (!WriteFileAtomically(path, formatted, &error)) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return false;
    }
    return true;
  }

  std::vector<std::string> files_;
  bool in_place_ = false;
  bool check_ = false;
};

}  // namespace

TERRAFIS_REGISTER_COMMAND(FmtCommand, "fmt", "print or rewrite .rules files in canonical form")

}  // namespace terrafis::cli
