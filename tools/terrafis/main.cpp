// terrafis command-line entry point: builds one CLI11 subcommand per registered Command, parses the
// arguments, runs the chosen command and maps every failure to the shared exit codes.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "command.h"
#include "terrafis/fis/diagnostic.h"
#include "terrain_binary.h"

namespace {

using terrafis::cli::Command;
using terrafis::cli::kExitBadInput;
using terrafis::cli::kExitOk;
using terrafis::cli::kExitUsage;

int RunMain(int argc, char** argv) {
  CLI::App app{"terrafis: design, check, evaluate and plot fuzzy systems (.rules files)",
               "terrafis"};
  app.set_version_flag("--version", std::string("terrafis ") + TERRAFIS_VERSION);
  app.require_subcommand(1);
  const std::string exit_codes = "Exit codes: 0 ok, 1 bad input, 2 usage.";
  app.footer(exit_codes + "\nRun 'terrafis COMMAND --help' for a command's options.");

  struct Entry {
    CLI::App* app;
    std::unique_ptr<Command> command;
  };
  std::vector<Entry> entries;
  for (const terrafis::cli::CommandInfo* info : terrafis::cli::RegisteredCommands()) {
    CLI::App* sub = app.add_subcommand(info->name, info->summary);
    std::unique_ptr<Command> command = info->make();
    sub->footer("");  // not the top-level footer: each command has its own
    command->Setup(*sub);
    // The summary is the one line `terrafis --help` lists; a command's longer text is its footer
    // (a command that set a long description gets it moved there).
    std::string footer = sub->get_footer();
    if (sub->get_description() != info->summary) {
      footer = footer.empty() ? sub->get_description() : sub->get_description() + "\n\n" + footer;
      sub->description(info->summary);
    }
    sub->footer(footer.empty() ? exit_codes : footer + "\n\n" + exit_codes);
    entries.push_back({sub, std::move(command)});
  }

  // The top level has options only (--help, --version), so its first word that is not an option
  // names the command; CLI11 would take a misspelt one for a stray argument ("A subcommand is
  // required"), or show the top-level help for `terrafis nosuch --help` and succeed.
  for (int i = 1; i < argc; ++i) {
    if (argv[i][0] == '-') continue;
    std::vector<std::string> names;
    for (const Entry& entry : entries) names.push_back(entry.app->get_name());
    if (std::find(names.begin(), names.end(), argv[i]) != names.end()) break;
    const std::string suggestion = terrafis::fis::ClosestMatch(argv[i], names);
    const std::string did_you_mean =
        suggestion.empty() ? std::string() : "; did you mean '" + suggestion + "'?";
    std::fprintf(stderr,
                 "terrafis: error: unknown command '%s'%s\nRun 'terrafis --help' for the list.\n",
                 argv[i], did_you_mean.c_str());
    return kExitUsage;
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitUsage;
  }

  for (Entry& entry : entries) {
    if (!entry.app->parsed()) continue;
    try {
      return entry.command->Run();
    } catch (const terrafis::cli::UsageError& e) {
      std::fprintf(stderr, "terrafis %s: error: %s\nRun with --help for more information.\n",
                   entry.app->get_name().c_str(), e.what());
      return kExitUsage;
    } catch (const terrafis::cli::InputError& e) {
      std::fprintf(stderr, "terrafis %s: error: %s\n", entry.app->get_name().c_str(), e.what());
      return kExitBadInput;
    }
  }
  return kExitUsage;  // unreachable: require_subcommand(1) guarantees one parsed subcommand
}

// A command runs once and exits, so memory it frees is better kept for its next allocations than
// handed back to the system: with glibc's defaults every large block (the tokens of a big .rules
// file, a growing arena) is its own mapping and the memory that replaces it is faulted in again,
// page by page (a fifth of the page faults of checking 100 000 rules).
void KeepFreedMemory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest; blocks above it are still mapped
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

}  // namespace

int main(int argc, char** argv) {
  KeepFreedMemory();
  terrafis::cli::SetProcessArguments(argc, argv);
  if (const int handed_over = terrafis::cli::HandOverTerrainCommand(argc, argv); handed_over >= 0) {
    return handed_over;
  }
  try {
    return RunMain(argc, argv);
  } catch (const std::exception& e) {
    // Anything unexpected (out of memory, an I/O failure) still ends with a message, not abort().
    std::fprintf(stderr, "terrafis: error: %s\n", e.what());
    return kExitBadInput;
  }
}
