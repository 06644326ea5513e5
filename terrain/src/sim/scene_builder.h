// Turns a World into renderable geometry (internal).
#pragma once

#include "terrafis/terrain/renderer.h"
#include "terrafis/terrain/world.h"

namespace terrafis::terrain::detail {

RenderScene BuildRenderScene(const World& world);

}  // namespace terrafis::terrain::detail
