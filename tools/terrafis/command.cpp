// The subcommand registry (see command.h).
#include "command.h"

#include <algorithm>

namespace terrafis::cli {
namespace {

// A function-local static, so that registration from other translation units' static
// initialisers does not depend on initialisation order.
std::vector<CommandInfo>& Registry() {
  static std::vector<CommandInfo> registry;
  return registry;
}

}  // namespace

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
