// The subcommand registry of the terrafis CLI: every subcommand lives in its own *_command.cpp and
// registers itself with TERRAFIS_REGISTER_COMMAND, so adding a subcommand means adding one file.
//
// Exit codes shared by every subcommand: 0 ok, 1 bad input (a file, a CSV row, a value), 2 usage
// (unknown option, missing argument, contradictory flags).
#pragma once

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace terrafis::cli {

enum ExitCode : int { kExitOk = 0, kExitBadInput = 1, kExitUsage = 2 };

// Thrown by a command for a usage mistake CLI11 cannot see (e.g. `--explain` with many rows);
// main() prints it like a parse error and exits with kExitUsage.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Thrown for bad input that has no source position; main() prints "terrafis: error: <what>" and
// exits with kExitBadInput. Errors with a position are printed as diagnostics by the command.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Command {
 public:
  virtual ~Command() = default;
  // Declares the command's options and positionals on its CLI11 subcommand.
  virtual void Setup(CLI::App& app) = 0;
  // Runs after a successful parse; returns an ExitCode.
  virtual int Run() = 0;
};

struct CommandInfo {
  std::string name;
  std::string summary;  // one line, shown in `terrafis --help`
  std::function<std::unique_ptr<Command>()> make;
};

// Adds a command to the registry; returns true so it can initialise a namespace-scope constant.
bool RegisterCommand(CommandInfo info);
// Every registered command, sorted by name.
std::vector<const CommandInfo*> RegisteredCommands();

}  // namespace terrafis::cli

// Registers `Class` (a Command with a default constructor) as subcommand `name`; use it inside
// namespace terrafis::cli, after the class.
#define TERRAFIS_REGISTER_COMMAND(Class, name, summary)                                        \
  namespace {                                                                                  \
  [[maybe_unused]] const bool registered_##Class = ::terrafis::cli::RegisterCommand(           \
      {name, summary, [] { return std::unique_ptr<::terrafis::cli::Command>(new Class()); }}); \
  }
