// terrafis-terrain's side of the split (terrain_binary.h): it holds every command itself, so it
// hands nothing over.
#include "terrain_binary.h"

namespace terrafis::cli {

int HandOverTerrainCommand(int, char**) { return -1; }

}  // namespace terrafis::cli
