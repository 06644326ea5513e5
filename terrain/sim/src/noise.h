// Seeded hash noise shared by the world generator and the procedural textures (internal).
// Everything is integer-hash based, so results do not depend on a random engine's implementation.
#pragma once

#include <cmath>
#include <cstdint>

namespace terrafis::terrain::detail {

inline std::uint32_t Hash(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}
inline std::uint32_t Hash3(std::int32_t a, std::int32_t b, std::uint32_t seed) {
  return Hash(static_cast<std::uint32_t>(a) * 0x9E3779B1U ^
              Hash(static_cast<std::uint32_t>(b) + 0x85ebca6bU + Hash(seed)));
}
// Uniform in [0, 1).
inline float HashUnit(std::int32_t a, std::int32_t b, std::uint32_t seed) {
  return static_cast<float>(Hash3(a, b, seed) >> 8) * (1.0f / 16777216.0f);
}
inline float Quintic(float t) { return t * t * t * (t * (t * 6 - 15) + 10); }
inline int Wrap(int i, int period) {
  if (period <= 0) return i;
  const int m = i % period;
  return m < 0 ? m + period : m;
}

// Value noise in [-1, 1]; with period > 0 it repeats every `period` lattice units (tileable).
inline float ValueNoise(float x, float y, std::uint32_t seed, int period = 0) {
  const float fx = std::floor(x), fy = std::floor(y);
  const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  const float tx = Quintic(x - fx), ty = Quintic(y - fy);
  auto v = [&](int i, int j) { return HashUnit(Wrap(i, period), Wrap(j, period), seed); };
  const float a = v(ix, iy), b = v(ix + 1, iy), c = v(ix, iy + 1), d = v(ix + 1, iy + 1);
  return 2.0f * ((a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty) - 1.0f;
}

// Fractal sum of octaves, roughly in [-1, 1]. Tileable when period > 0 (periods double per octave).
inline float Fbm(float x, float y, int octaves, std::uint32_t seed, int period = 0,
                 float gain = 0.5f) {
  float sum = 0, amp = 1, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * ValueNoise(x, y, seed + 131u * o, period);
    norm += amp;
    amp *= gain;
    x *= 2;
    y *= 2;
    if (period > 0) period *= 2;
  }
  return sum / norm;
}

// Distances to the nearest and second-nearest jittered cell point (Worley), tileable with period.
inline void Worley(float x, float y, std::uint32_t seed, int period, float* f1, float* f2,
                   std::uint32_t* cell_id) {
  const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
  float d1 = 1e9f, d2 = 1e9f;
  std::uint32_t id = 0;
  for (int j = -1; j <= 1; ++j) {
    for (int i = -1; i <= 1; ++i) {
      const int cx = ix + i, cy = iy + j;
      const int wx = Wrap(cx, period), wy = Wrap(cy, period);
      const float px = cx + HashUnit(wx, wy, seed);
      const float py = cy + HashUnit(wx, wy, seed ^ 0x5bd1e995U);
      const float d = std::hypot(px - x, py - y);
      if (d < d1) {
        d2 = d1;
        d1 = d;
        id = Hash3(wx, wy, seed);
      } else if (d < d2) {
        d2 = d;
      }
    }
  }
  *f1 = d1;
  *f2 = d2;
  if (cell_id) *cell_id = id;
}

inline float Smoothstep(float e0, float e1, float x) {
  float t = (x - e0) / (e1 - e0);
  t = t < 0 ? 0 : (t > 1 ? 1 : t);
  return t * t * (3 - 2 * t);
}

}  // namespace terrafis::terrain::detail
