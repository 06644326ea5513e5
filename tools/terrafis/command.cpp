// The subcommand registry (see command.h) and the process's arguments (terrain_binary.h).
#include "command.h"

#include <algorithm>

#include "terrain_binary.h"

namespace terrafis::cli {
namespace {

// A function-local static, so that registration from other translation units' static
// initialisers does not depend on initialisation order.
std::vector<CommandInfo>& Registry() {
  static std::vector<CommandInfo> registry;
  return registry;
}

std::vector<char*>& Arguments() {
  static std::vector<char*> arguments;
  return arguments;
}

}  // namespace

void SetProcessArguments(int argc, char** argv) { Arguments().assign(argv, argv + argc); }

const std::vector<char*>& ProcessArguments() { return Arguments(); }

bool RegisterCommand(CommandInfo info) {
  Registry().push_back(std::move(info));
  return true;
}

std::vector<const CommandInfo*> RegisteredCommands() {
  std::vector<const CommandInfo*> commands;
  for (const CommandInfo& info : Registry()) commands.push_back(&info);
  std::sort(commands.begin(), commands.end(),
            [](const CommandInfo* a, const CommandInfo* b) { return a->name < b->name; });
  return commands;
}

}  // namespace terrafis::cli
