// The fis-only `terrafis` binary's side of the split (terrain_binary.h): it lists the terrain
// commands in `terrafis --help` and hands them, and `tune` on a set of stereo pairs, over to
// terrafis-terrain beside it by exec, with the same arguments.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

#include "command.h"
#include "terrain_binary.h"
#include "tune_set.h"

namespace terrafis::cli {
namespace {

// Stands in for a terrain command in `terrafis --help`. It never runs in practice (main() hands
// the arguments over before parsing them); if CLI11 ever routes to it, it hands over too.
class HandedOverCommand : public Command {
 public:
  void Setup(CLI::App&) override {}
  int Run() override {
    std::string error;
    ExecTerrainBinary(&error);
    throw InputError(error);
  }
};

const bool registered_terrain_commands = [] {
  for (const TerrainCommandSummary& command : kTerrainCommands) {
    RegisterCommand({command.name, command.summary,
                     [] { return std::unique_ptr<Command>(new HandedOverCommand()); }});
  }
  return true;
}();

bool IsTerrainCommand(const char* word) {
  for (const TerrainCommandSummary& command : kTerrainCommands) {
    if (std::strcmp(word, command.name) == 0) return true;
  }
  return false;
}

}  // namespace

void ExecTerrainBinary(std::string* error) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // Beside this binary: in the build tree and in an installed prefix alike.
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) {
    *error = "cannot find " + std::string(kTerrainBinaryName) + ": /proc/self/exe: " + ec.message();
    return;
  }
  const std::string path = (self.parent_path() / kTerrainBinaryName).string();
  std::fflush(nullptr);
  std::vector<char*> argv = ProcessArguments();
  argv.push_back(nullptr);
  execv(path.c_str(), argv.data());
  *error = "cannot run " + path + ": " + std::strerror(errno);
}

int HandOverTerrainCommand(int argc, char** argv) {
  // The top level has options only (--help, --version), so the first word that is not an option
  // is the command.
  for (int i = 1; i < argc; ++i) {
    if (argv[i][0] == '-') continue;
    if (!IsTerrainCommand(argv[i])) return -1;
    std::string error;
    ExecTerrainBinary(&error);
    std::fprintf(stderr, "terrafis: error: %s\n", error.c_str());
    return kExitBadInput;
  }
  return -1;
}

bool LoadStereoTuneSet(tuner::LabeledSet, const std::vector<std::string>&, const TuneSetOptions&,
                       tuner::LabeledSet*, TuneSetInfo*) {
  // Extracting features needs the stereo assessment (OpenCV, PCL): the run starts again in
  // terrafis-terrain, which reads the same files and prints everything itself.
  std::string error;
  ExecTerrainBinary(&error);
  std::fprintf(stderr, "error: %s\n", error.c_str());
  return false;
}

}  // namespace terrafis::cli
