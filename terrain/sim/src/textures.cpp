// Procedural ground, rock, bark, foliage and concrete textures. Each is built from periodic noise
// (lattice coordinates wrap at the texture size) so that it tiles without seams.
#include "textures.h"

#include <algorithm>
#include <cmath>

#include "noise.h"

namespace terrafis::terrain::detail {
namespace {

struct Rgb {
  float r, g, b;
};
Rgb Mix(Rgb a, Rgb b, float t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}
Rgb Scale(Rgb a, float s) { return {a.r * s, a.g * s, a.b * s}; }

class Canvas {
 public:
  explicit Canvas(int size)
      : size_(size), px_(static_cast<std::size_t>(size) * size, Rgb{0, 0, 0}) {}
  int size() const { return size_; }
  Rgb& At(int x, int y) {
    return px_[static_cast<std::size_t>(Wrap(y, size_)) * size_ + Wrap(x, size_)];
  }
  TextureImage ToTexture() const {
    TextureImage t;
    t.width = t.height = size_;
    t.rgba.resize(px_.size() * 4);
    for (std::size_t i = 0; i < px_.size(); ++i) {
      auto q = [](float v) {
        return static_cast<std::uint8_t>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
      };
      t.rgba[4 * i] = q(px_[i].r);
      t.rgba[4 * i + 1] = q(px_[i].g);
      t.rgba[4 * i + 2] = q(px_[i].b);
      t.rgba[4 * i + 3] = 255;
    }
    return t;
  }

 private:
  int size_;
  std::vector<Rgb> px_;
};

// Tileable fbm over a texture: `cells` lattice cells across the tile at the base octave.
float TileFbm(int x, int y, int size, int cells, int octaves, std::uint32_t seed,
              float gain = 0.5f) {
  const float s = static_cast<float>(cells) / size;
  return Fbm(x * s, y * s, octaves, seed, cells, gain);
}

// Grass seen from above and at grazing angles: soil underneath, thousands of short blades of varied
// green drawn as wrapped strokes, a little dry straw.
TextureImage Grass(std::uint32_t seed, int size) {
  Canvas c(size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const float n = TileFbm(x, y, size, 8, 4, seed);
      c.At(x, y) = Mix(Rgb{0.20f, 0.17f, 0.10f}, Rgb{0.16f, 0.24f, 0.08f}, 0.5f + 0.5f * n);
    }
  const int blades = size * size / 10;
  std::uint32_t h = seed * 2654435761u + 1;
  auto rnd = [&]() {
    h = Hash(h + 0x9E3779B9u);
    return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
  };
  for (int b = 0; b < blades; ++b) {
    const float x0 = rnd() * size, y0 = rnd() * size;
    const float ang = rnd() * 6.2831853f;
    const float len = 4 + rnd() * 9;
    const float patch =
        0.5f + 0.5f * TileFbm(static_cast<int>(x0), static_cast<int>(y0), size, 4, 2, seed + 7);
    Rgb col = Mix(Rgb{0.18f, 0.36f, 0.08f}, Rgb{0.42f, 0.55f, 0.16f}, rnd());
    if (rnd() < 0.08f + 0.15f * patch) col = Mix(col, Rgb{0.62f, 0.58f, 0.32f}, 0.7f);  // dry blade
    col = Scale(col, 0.7f + 0.5f * rnd());
    const float dx = std::cos(ang), dy = std::sin(ang);
    for (float t = 0; t < len; t += 0.7f) {
      const float shade = 0.75f + 0.35f * (t / len);  // tips catch more light
      c.At(static_cast<int>(std::floor(x0 + dx * t)), static_cast<int>(std::floor(y0 + dy * t))) =
          Scale(col, shade);
    }
  }
  return c.ToTexture();
}

// Gravel: Worley pebbles with individual tints, rounded shading and dark gaps.
TextureImage Gravel(std::uint32_t seed, int size, Rgb tint) {
  Canvas c(size);
  const int cells = 40;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      float f1, f2;
      std::uint32_t id;
      Worley(x * static_cast<float>(cells) / size, y * static_cast<float>(cells) / size, seed,
             cells, &f1, &f2, &id);
      float g1, g2;
      std::uint32_t id2;
      Worley(x * 3.0f * cells / size, y * 3.0f * cells / size, seed + 5, cells * 3, &g1, &g2, &id2);
      const float edge = Smoothstep(0.0f, 0.18f, f2 - f1);
      const float fine_edge = Smoothstep(0.0f, 0.15f, g2 - g1);
      const float hue = static_cast<float>(id & 0xFF) / 255.0f;
      const float bright = 0.55f + 0.45f * static_cast<float>((id >> 8) & 0xFF) / 255.0f;
      Rgb stone = Mix(Rgb{0.50f, 0.48f, 0.45f}, Rgb{0.62f, 0.52f, 0.40f}, hue);
      stone = Mix(stone, Rgb{0.35f, 0.34f, 0.33f}, static_cast<float>((id >> 16) & 0xFF) / 400.0f);
      const float dome = 1.0f - 0.45f * f1;
      const float grain = 0.9f + 0.1f * TileFbm(x, y, size, 64, 2, seed + 3);
      Rgb col = Scale(stone, bright * dome * grain);
      const float small_bright = 0.6f + 0.4f * static_cast<float>(id2 & 0xFF) / 255.0f;
      col = Mix(Scale(Rgb{0.45f, 0.42f, 0.38f}, small_bright * fine_edge), col, edge);
      c.At(x, y) = Rgb{col.r * tint.r, col.g * tint.g, col.b * tint.b};
    }
  return c.ToTexture();
}

// Sand: fine grain, faint wind ripples (integer wave vectors keep them periodic), darker speckles.
TextureImage Sand(std::uint32_t seed, int size, Rgb base) {
  Canvas c(size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const float warp = 0.8f * TileFbm(x, y, size, 4, 3, seed + 11);
      const float ripple = std::sin(6.2831853f * (7.0f * x + 3.0f * y) / size + 3.0f * warp);
      const float grain = HashUnit(x, y, seed) - 0.5f;
      const float blotch = TileFbm(x, y, size, 8, 4, seed + 2);
      float v = 0.85f + 0.06f * ripple + 0.22f * grain + 0.10f * blotch;
      if (HashUnit(x, y, seed + 99) < 0.02f) v *= 0.6f;
      c.At(x, y) = Scale(base, v);
    }
  return c.ToTexture();
}

// Rock surface: layered noise, ridged cracks, lichen-like speckles.
TextureImage RockTex(std::uint32_t seed, int size, Rgb a, Rgb b) {
  Canvas c(size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const float n = TileFbm(x, y, size, 6, 5, seed);
      const float ridge = 1.0f - std::abs(TileFbm(x, y, size, 4, 3, seed + 1));
      const float crack = Smoothstep(0.92f, 0.99f, ridge);
      const float grain = HashUnit(x, y, seed + 4) - 0.5f;
      Rgb col = Mix(a, b, 0.5f + 0.5f * n);
      col = Scale(col, (1.0f - 0.55f * crack) * (0.92f + 0.2f * grain));
      c.At(x, y) = col;
    }
  return c.ToTexture();
}

TextureImage Bark(std::uint32_t seed, int size) {
  Canvas c(size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      // Stretched noise: many cells across, few along the trunk.
      const float n = Fbm(x * 32.0f / size, y * 4.0f / size, 4, seed, 32);
      const float furrow = Smoothstep(0.1f, 0.5f, std::abs(n));
      c.At(x, y) = Mix(Rgb{0.12f, 0.09f, 0.06f}, Rgb{0.38f, 0.30f, 0.22f}, furrow);
    }
  return c.ToTexture();
}

TextureImage Foliage(std::uint32_t seed, int size) {
  Canvas c(size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      float f1, f2;
      std::uint32_t id;
      Worley(x * 32.0f / size, y * 32.0f / size, seed, 32, &f1, &f2, &id);
      const float leaf = Smoothstep(0.55f, 0.2f, f1);
      const float tone = static_cast<float>(id & 0xFF) / 255.0f;
      Rgb col = Mix(Rgb{0.10f, 0.22f, 0.06f}, Rgb{0.28f, 0.45f, 0.12f}, tone);
      c.At(x, y) = Mix(Rgb{0.04f, 0.08f, 0.03f}, col, leaf);
    }
  return c.ToTexture();
}

TextureImage Concrete(std::uint32_t seed, int size) {
  Canvas c(size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const float n = TileFbm(x, y, size, 4, 5, seed);
      const float stain = Smoothstep(0.2f, 0.6f, TileFbm(x, y, size, 3, 3, seed + 8));
      const float grain = HashUnit(x, y, seed + 1) - 0.5f;
      Rgb col = Scale(Rgb{0.62f, 0.60f, 0.56f}, 0.85f + 0.12f * n + 0.12f * grain);
      c.At(x, y) = Mix(col, Rgb{0.40f, 0.38f, 0.33f}, 0.5f * stain);
    }
  return c.ToTexture();
}

// Distant hills: soft banded noise; colour comes from the vertices, this only adds structure.
TextureImage BackdropTex(std::uint32_t seed, int size) {
  Canvas c(size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const float n = TileFbm(x, y, size, 16, 5, seed);
      c.At(x, y) = Scale(Rgb{1, 1, 1}, 0.82f + 0.18f * n);
    }
  return c.ToTexture();
}

// Gray blotches over several octaves, around 0.5: multiplies the ground's albedo by 0.7..1.3.
TextureImage Macro(std::uint32_t seed, int size) {
  Canvas c(size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const float n = TileFbm(x, y, size, 6, 5, seed, 0.6f);
      const float v = std::clamp(0.5f + 0.55f * n, 0.0f, 1.0f);
      c.At(x, y) = Rgb{v, v, v};
    }
  return c.ToTexture();
}

}  // namespace

std::vector<TextureImage> MakeWorldTextures(std::uint32_t seed, bool mars) {
  std::vector<TextureImage> t(kTexCount);
  t[kTexGrass] = Grass(seed + 1, 512);
  t[kTexGravel] = Gravel(seed + 2, 512, mars ? Rgb{1.15f, 0.82f, 0.62f} : Rgb{1, 1, 1});
  t[kTexSand] = Sand(seed + 3, 512, mars ? Rgb{0.72f, 0.45f, 0.28f} : Rgb{0.78f, 0.70f, 0.52f});
  t[kTexRock] = mars ? RockTex(seed + 4, 256, Rgb{0.35f, 0.22f, 0.15f}, Rgb{0.62f, 0.42f, 0.30f})
                     : RockTex(seed + 4, 256, Rgb{0.33f, 0.32f, 0.30f}, Rgb{0.62f, 0.60f, 0.55f});
  t[kTexBark] = Bark(seed + 5, 256);
  t[kTexFoliage] = Foliage(seed + 6, 256);
  t[kTexConcrete] = Concrete(seed + 7, 256);
  t[kTexBackdrop] = BackdropTex(seed + 8, 256);
  t[kTexMacro] = Macro(seed + 9, 256);
  return t;
}

}  // namespace terrafis::terrain::detail
