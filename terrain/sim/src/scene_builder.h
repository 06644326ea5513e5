// Turns a World into renderable geometry (internal).
#pragma once

#include "terrafis/sim/renderer.h"
#include "terrafis/sim/world.h"

namespace terrafis::terrain::detail {

RenderScene BuildRenderScene(const World& world);

}  // namespace terrafis::terrain::detail
