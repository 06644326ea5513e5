// The split of the CLI into two binaries. `terrafis` holds the fis-only commands (check, eval,
// convert, fmt, plot, export, tune on a features CSV) and links neither OpenCV nor PCL nor OSMesa,
// so that it starts in milliseconds; `terrafis-terrain`, installed beside it, holds every command.
// `terrafis` hands a terrain command (and `tune` on a set of stereo pairs) over to
// `terrafis-terrain` by exec with the same arguments, so the user sees one tool.
#pragma once

#include <string>
#include <vector>

namespace terrafis::cli {

// The one-line summaries of the commands that live in terrafis-terrain only: registered there by
// the commands themselves and listed by `terrafis --help` from here, so each is written once.
inline constexpr char kDemoSummary[] = "evaluate the traversability system on a grid";
inline constexpr char kFollowSummary[] =
    "teach-and-replay path following (funnel lane) on frames or in the sim";
inline constexpr char kLabelSummary[] =
    "rate a labelled set's images on a local web page (the expert's DOP)";
inline constexpr char kMotionSummary[] =
    "monocular motion scoring and fuzzy steering over recorded frames";
inline constexpr char kSimSummary[] = "render simulated outdoor scenes with ground truth";
inline constexpr char kTerrainSummary[] =
    "stereo terrain assessment of one pair or three rigs (Howard et al. 2001)";

struct TerrainCommandSummary {
  const char* name;
  const char* summary;
};
inline constexpr TerrainCommandSummary kTerrainCommands[] = {
    {"demo", kDemoSummary},     {"follow", kFollowSummary}, {"label", kLabelSummary},
    {"motion", kMotionSummary}, {"sim", kSimSummary},       {"terrain", kTerrainSummary},
};

// The file name of the binary that holds every command.
inline constexpr char kTerrainBinaryName[] = "terrafis-terrain";

// Kept by main() for a hand-over: the arguments the process was started with.
void SetProcessArguments(int argc, char** argv);
const std::vector<char*>& ProcessArguments();

// In `terrafis`: when the arguments name a terrain command, replaces the process by
// terrafis-terrain (never returns on success) and returns kExitBadInput after printing why it
// could not; returns -1 when the command is a fis one. In `terrafis-terrain`: always -1.
int HandOverTerrainCommand(int argc, char** argv);

// In `terrafis`: replaces the process by terrafis-terrain with the process's arguments; returns
// only if that failed, with the reason in `error`. Not defined in `terrafis-terrain`.
void ExecTerrainBinary(std::string* error);

}  // namespace terrafis::cli
