// Procedural, seeded, seamlessly tiling textures for the simulated world (internal).
#pragma once

#include <cstdint>
#include <vector>

#include "terrafis/sim/renderer.h"

namespace terrafis::terrain::detail {

// Texture slots of a world's RenderScene, in this order.
enum TextureSlot : int {
  kTexGrass = 0,
  kTexGravel,
  kTexSand,
  kTexRock,
  kTexBark,
  kTexFoliage,
  kTexConcrete,
  kTexBackdrop,
  kTexMacro,
  kTexCount
};

// All textures of a world. Every texture wraps exactly at its edges (periodic noise), so repeats
// leave no seams that a corner detector would pick up.
std::vector<TextureImage> MakeWorldTextures(std::uint32_t seed, bool mars);

}  // namespace terrafis::terrain::detail
