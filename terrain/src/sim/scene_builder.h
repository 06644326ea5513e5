// Turns a World into renderable geometry (internal).
#pragma once

#include "terrafis/terrain/renderer.h"
#include "terrafis/terrain/world.h"

namespace terrafis::terrain::detail {

RenderScene BuildRenderScene(const World& world);

// Index of the terrain patch batch in the built scene, and of the rock batch (for tests).
constexpr int kTerrainBatch = 0;

}  // namespace terrafis::terrain::detail
