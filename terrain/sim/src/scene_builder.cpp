// Geometry of a world for the renderer: the heightfield patch and a coarse skirt out to the
// horizon, rocks as noise-displaced partly buried ellipsoids, boxes, cylinders, walls, trees, a
// ring of distant hills and a sky dome. Batches are ordered so that early depth rejection culls
// most of what is hidden: objects, then the ground they stand on, then backdrop and sky.
#include "scene_builder.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>

#include "noise.h"
#include "textures.h"

namespace terrafis::terrain::detail {
namespace {

using Eigen::Vector3f;
constexpr float kPi = std::numbers::pi_v<float>;

Vertex MakeVertex(const Vector3f& p, const Vector3f& n, float u, float v, const Vector3f& color,
                  std::uint32_t label, const Vector3f& weights = Vector3f(1, 0, 0)) {
  Vertex vx{};
  for (int k = 0; k < 3; ++k) {
    vx.position[k] = p[k];
    vx.normal[k] = n[k];
    vx.color[k] = color[k];
    vx.weights[k] = weights[k];
  }
  vx.uv[0] = u;
  vx.uv[1] = v;
  vx.label = label;
  return vx;
}

void AddTri(MeshBatch* b, std::uint32_t a, std::uint32_t c, std::uint32_t d) {
  b->indices.insert(b->indices.end(), {a, c, d});
}

// Recomputes smooth normals of the vertices [first, end) from their triangles [first_index, end).
void SmoothNormals(MeshBatch* b, std::size_t first_vertex, std::size_t first_index) {
  for (std::size_t v = first_vertex; v < b->vertices.size(); ++v)
    for (float& n : b->vertices[v].normal) n = 0;
  for (std::size_t i = first_index; i + 2 < b->indices.size(); i += 3) {
    Vertex& A = b->vertices[b->indices[i]];
    Vertex& B = b->vertices[b->indices[i + 1]];
    Vertex& C = b->vertices[b->indices[i + 2]];
    const Vector3f pa(A.position), pb(B.position), pc(C.position);
    const Vector3f n = (pb - pa).cross(pc - pa);
    for (Vertex* v : {&A, &B, &C})
      for (int k = 0; k < 3; ++k) v->normal[k] += n[k];
  }
  for (std::size_t v = first_vertex; v < b->vertices.size(); ++v) {
    Vector3f n(b->vertices[v].normal);
    n = n.norm() > 0 ? n.normalized() : Vector3f(0, 0, 1);
    for (int k = 0; k < 3; ++k) b->vertices[v].normal[k] = n[k];
  }
}

struct UnitSphere {
  std::vector<Vector3f> points;
  std::vector<std::array<std::uint32_t, 3>> faces;
};

UnitSphere Icosphere(int level) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  UnitSphere s;
  s.points = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
              {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : s.points) p.normalize();
  s.faces = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
             {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
             {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      s.points.push_back((s.points[a] + s.points[b]).normalized());
      const auto idx = static_cast<std::uint32_t>(s.points.size() - 1);
      mid[key] = idx;
      return idx;
    };
    std::vector<std::array<std::uint32_t, 3>> next;
    for (const auto& f : s.faces) {
      const auto a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      next.push_back({f[0], a, c});
      next.push_back({f[1], b, a});
      next.push_back({f[2], c, b});
      next.push_back({a, b, c});
    }
    s.faces = std::move(next);
  }
  return s;
}

const UnitSphere& SphereLevel(int level) {
  static const std::array<UnitSphere, 4> spheres = {Icosphere(0), Icosphere(1), Icosphere(2),
                                                    Icosphere(3)};
  return spheres[level];
}

float Noise3(const Vector3f& p, std::uint32_t seed) {
  // Sum of three planar noises: cheap and smooth enough for a rock outline.
  return (ValueNoise(p.x(), p.y(), seed) + ValueNoise(p.y() + 17.3f, p.z(), seed + 1) +
          ValueNoise(p.z() - 5.1f, p.x(), seed + 2)) /
         3.0f;
}

// Projected size (pixels across) above which an icosphere level is worth drawing: level 3 for
// objects over 150 px, 2 over 50 px, 1 over 18 px, else 0 (20 faces).
constexpr float kLevelMinPixels[4] = {0, 18, 50, 150};

// Appends one level of a rock (an icosphere level displaced by the rock's own noise) to the batch
// and returns its index range. Faces entirely below the ground are left out: a third of every
// rock is buried and nobody sees it.
std::pair<std::uint32_t, std::uint32_t> AddRockLevel(MeshBatch* b, const World& world,
                                                     const Rock& r, int level, float z_center,
                                                     std::uint32_t label, const Vector3f& tint) {
  const UnitSphere& s = SphereLevel(level);
  const std::size_t first_v = b->vertices.size(), first_i = b->indices.size();
  const float ax = static_cast<float>(0.5 * r.diameter * std::sqrt(r.elongation));
  const float ay = static_cast<float>(0.5 * r.diameter / std::sqrt(r.elongation));
  constexpr float kBuried = 0.3f;
  const float c = static_cast<float>(r.height) / (2.0f * (1.0f - kBuried));
  const float cy = std::cos(static_cast<float>(r.yaw)), sy = std::sin(static_cast<float>(r.yaw));
  const Vector3f base = r.position.cast<float>();
  std::vector<bool> buried(s.points.size());
  for (std::size_t k = 0; k < s.points.size(); ++k) {
    const Vector3f& d = s.points[k];
    const float bump =
        1.0f + 0.22f * Noise3(d * 1.8f, r.shape_seed) + 0.07f * Noise3(d * 5.0f, r.shape_seed + 9);
    const Vector3f p(d.x() * ax * bump, d.y() * ay * bump, d.z() * c * bump);
    const Vector3f w(base.x() + cy * p.x() - sy * p.y(), base.y() + sy * p.x() + cy * p.y(),
                     base.z() + z_center + p.z());
    // Darker towards the ground: the contact shadow a rock casts on itself.
    const float above = (w.z() - base.z()) / std::max(0.01f, static_cast<float>(r.height));
    const float ao = 0.55f + 0.45f * Smoothstep(-0.1f, 0.8f, above);
    const Vector3f uvw = w / 0.5f;
    b->vertices.push_back(MakeVertex(w, Vector3f(0, 0, 1), uvw.x() + 0.6f * uvw.z(),
                                     uvw.y() - 0.6f * uvw.z(), tint * ao, label));
    buried[k] = w.z() < world.GroundHeight(w.x(), w.y()) - 0.01f;
  }
  for (const auto& f : s.faces) {
    if (buried[f[0]] && buried[f[1]] && buried[f[2]]) continue;
    AddTri(b, static_cast<std::uint32_t>(first_v + f[0]),
           static_cast<std::uint32_t>(first_v + f[1]), static_cast<std::uint32_t>(first_v + f[2]));
  }
  SmoothNormals(b, first_v, first_i);
  return {static_cast<std::uint32_t>(first_i),
          static_cast<std::uint32_t>(b->indices.size() - first_i)};
}

// A rock as a noise-displaced, partly buried ellipsoid, with levels of detail from its finest
// icosphere level (by diameter) down to the 20-face one.
void AddRock(MeshBatch* b, const World& world, const Rock& r, std::uint32_t label,
             const Vector3f& tint) {
  const int finest = r.diameter < 0.2 ? 1 : (r.diameter < 0.6 ? 2 : 3);
  // Scale vertically so that the highest point of the finest level is exactly `height` above the
  // ground (ground truth); coarser levels use the same placement.
  const UnitSphere& s = SphereLevel(finest);
  constexpr float kBuried = 0.3f;
  const float c = static_cast<float>(r.height) / (2.0f * (1.0f - kBuried));
  float top = -1e9f;
  for (const Vector3f& d : s.points) {
    const float bump =
        1.0f + 0.22f * Noise3(d * 1.8f, r.shape_seed) + 0.07f * Noise3(d * 5.0f, r.shape_seed + 9);
    top = std::max(top, d.z() * c * bump);
  }
  const float z_center = static_cast<float>(r.height) - top;
  LodObject o;
  for (int k = 0; k < 3; ++k) o.center[k] = static_cast<float>(r.position[k]);
  o.center[2] += 0.5f * static_cast<float>(r.height);
  o.size = static_cast<float>(r.diameter);
  for (int level = finest; level >= 0; --level) {
    const auto [first, count] = AddRockLevel(b, world, r, level, z_center, label, tint);
    o.first_index[o.levels] = first;
    o.index_count[o.levels] = count;
    o.min_pixels[o.levels] = kLevelMinPixels[level];
    ++o.levels;
  }
  b->lod_objects.push_back(o);
}

void AddQuad(MeshBatch* b, const Vector3f& p0, const Vector3f& p1, const Vector3f& p2,
             const Vector3f& p3, float u_len, float v_len, const Vector3f& color,
             std::uint32_t label) {
  const Vector3f n = (p1 - p0).cross(p3 - p0).normalized();
  const auto i = static_cast<std::uint32_t>(b->vertices.size());
  b->vertices.push_back(MakeVertex(p0, n, 0, 0, color, label));
  b->vertices.push_back(MakeVertex(p1, n, u_len, 0, color, label));
  b->vertices.push_back(MakeVertex(p2, n, u_len, v_len, color, label));
  b->vertices.push_back(MakeVertex(p3, n, 0, v_len, color, label));
  AddTri(b, i, i + 1, i + 2);
  AddTri(b, i, i + 2, i + 3);
}

// Oriented box standing on z0 (walls too); the sides go 0.3 m below ground so slopes leave no gap.
void AddBox(MeshBatch* b, const Obstacle& o, const Vector3f& color, std::uint32_t label,
            float tex_m) {
  const float c = std::cos(static_cast<float>(o.yaw)), s = std::sin(static_cast<float>(o.yaw));
  const float hx = static_cast<float>(o.half_x), hy = static_cast<float>(o.half_y);
  const float z0 = static_cast<float>(o.base_z) - 0.3f,
              z1 = static_cast<float>(o.base_z + o.height);
  auto corner = [&](float u, float v, float z) {
    return Vector3f(static_cast<float>(o.center.x()) + c * u - s * v,
                    static_cast<float>(o.center.y()) + s * u + c * v, z);
  };
  const std::array<std::pair<float, float>, 4> ring = {
      {{hx, -hy}, {hx, hy}, {-hx, hy}, {-hx, -hy}}};
  for (int k = 0; k < 4; ++k) {
    const auto [u0, v0] = ring[k];
    const auto [u1, v1] = ring[(k + 1) % 4];
    const float len = std::hypot(u1 - u0, v1 - v0);
    AddQuad(b, corner(u0, v0, z0), corner(u1, v1, z0), corner(u1, v1, z1), corner(u0, v0, z1),
            len / tex_m, (z1 - z0) / tex_m, color, label);
  }
  AddQuad(b, corner(hx, -hy, z1), corner(hx, hy, z1), corner(-hx, hy, z1), corner(-hx, -hy, z1),
          2 * hy / tex_m, 2 * hx / tex_m, color * 1.05f, label);
}

void AddCylinder(MeshBatch* b, float x, float y, float z0, float z1, float r0, float r1,
                 int segments, const Vector3f& color, std::uint32_t label, float tex_m, bool cap) {
  const auto first = static_cast<std::uint32_t>(b->vertices.size());
  const float circumference = 2 * kPi * r0;
  for (int k = 0; k <= segments; ++k) {
    const float a = 2 * kPi * k / segments;
    const Vector3f n(std::cos(a), std::sin(a), 0);
    const float u = circumference / tex_m * k / segments;
    b->vertices.push_back(
        MakeVertex(Vector3f(x + r0 * n.x(), y + r0 * n.y(), z0), n, u, 0, color, label));
    b->vertices.push_back(MakeVertex(Vector3f(x + r1 * n.x(), y + r1 * n.y(), z1), n, u,
                                     (z1 - z0) / tex_m, color, label));
  }
  for (int k = 0; k < segments; ++k) {
    const std::uint32_t i = first + 2 * k;
    AddTri(b, i, i + 2, i + 3);
    AddTri(b, i, i + 3, i + 1);
  }
  if (cap) {
    const auto center = static_cast<std::uint32_t>(b->vertices.size());
    b->vertices.push_back(MakeVertex(Vector3f(x, y, z1), Vector3f(0, 0, 1), 0, 0, color, label));
    for (int k = 0; k <= segments; ++k) {
      const float a = 2 * kPi * k / segments;
      b->vertices.push_back(MakeVertex(Vector3f(x + r1 * std::cos(a), y + r1 * std::sin(a), z1),
                                       Vector3f(0, 0, 1), r1 * std::cos(a) / tex_m,
                                       r1 * std::sin(a) / tex_m, color, label));
    }
    for (int k = 0; k < segments; ++k) AddTri(b, center, center + 1 + k, center + 2 + k);
  }
}

void AddBlob(MeshBatch* b, const Vector3f& c, const Vector3f& radii, std::uint32_t seed, int level,
             const Vector3f& color, std::uint32_t label, float tex_m) {
  const UnitSphere& s = SphereLevel(level);
  const std::size_t first_v = b->vertices.size(), first_i = b->indices.size();
  for (const Vector3f& d : s.points) {
    const float bump = 1.0f + 0.3f * Noise3(d * 2.5f, seed);
    const Vector3f p = c + Vector3f(d.x() * radii.x(), d.y() * radii.y(), d.z() * radii.z()) * bump;
    const float shade = 0.6f + 0.4f * (0.5f + 0.5f * d.z());
    b->vertices.push_back(
        MakeVertex(p, d, (p.x() + p.z()) / tex_m, (p.y() - p.z()) / tex_m, color * shade, label));
  }
  for (const auto& f : s.faces)
    AddTri(b, static_cast<std::uint32_t>(first_v + f[0]),
           static_cast<std::uint32_t>(first_v + f[1]), static_cast<std::uint32_t>(first_v + f[2]));
  SmoothNormals(b, first_v, first_i);
}

}  // namespace

RenderScene BuildRenderScene(const World& world) {
  const Scenario& sc = world.scenario();
  const bool mars = sc.lighting.mars;
  const auto seed = static_cast<std::uint32_t>(world.seed() ^ (world.seed() >> 32));
  RenderScene scene;
  scene.textures = MakeWorldTextures(seed, mars);
  const Vector3f ground_tint = mars ? Vector3f(1.0f, 0.9f, 0.85f) : Vector3f(1, 1, 1);
  const std::uint32_t ground_label = LabelImage::Encode(PixelClass::kGround, 0);

  // 1. Terrain patch, triangulated exactly as World::GroundHeight interpolates.
  MeshBatch terrain;
  terrain.textures[0] = kTexGrass;
  terrain.textures[1] = kTexGravel;
  terrain.textures[2] = kTexSand;
  terrain.macro_texture = kTexMacro;
  const float tex = static_cast<float>(sc.terrain.texture_scale);
  const int nx = world.grid_nx(), ny = world.grid_ny();
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const float x = static_cast<float>(world.grid_x0() + i * world.resolution());
      const float y = static_cast<float>(world.grid_y0() + j * world.resolution());
      const float z = static_cast<float>(world.GridHeight(i, j));
      const int il = std::max(i - 1, 0), ir = std::min(i + 1, nx), jd = std::max(j - 1, 0),
                ju = std::min(j + 1, ny);
      const float dzdx = static_cast<float>((world.GridHeight(ir, j) - world.GridHeight(il, j)) /
                                            ((ir - il) * world.resolution()));
      const float dzdy = static_cast<float>((world.GridHeight(i, ju) - world.GridHeight(i, jd)) /
                                            ((ju - jd) * world.resolution()));
      const Vector3f n = Vector3f(-dzdx, -dzdy, 1).normalized();
      // Slight per-vertex brightness variation breaks up the texture repeats.
      const float vary = 0.88f + 0.24f * (0.5f + 0.5f * Fbm(x / 3.0f, y / 3.0f, 3, seed + 55));
      terrain.vertices.push_back(MakeVertex(Vector3f(x, y, z), n, x / tex, y / tex,
                                            ground_tint * vary, ground_label,
                                            world.GridMaterial(i, j)));
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const auto a = static_cast<std::uint32_t>(j * (nx + 1) + i);
      const std::uint32_t b = a + 1, c = a + nx + 1, d = a + nx + 2;
      AddTri(&terrain, a, b, d);
      AddTri(&terrain, a, d, c);
    }
  }
  terrain.casts_shadow = true;

  // 2. Rocks.
  MeshBatch rocks;
  rocks.textures[0] = kTexRock;
  for (std::size_t k = 0; k < world.rocks().size(); ++k) {
    const Rock& r = world.rocks()[k];
    const float t = 0.8f + 0.4f * HashUnit(static_cast<int>(k), 3, seed);
    const Vector3f tint =
        mars ? Vector3f(1.0f, 0.85f, 0.75f) * t : Vector3f(t, t * 0.98f, t * 0.95f);
    AddRock(&rocks, world, r, LabelImage::Encode(PixelClass::kRock, static_cast<std::uint32_t>(k)),
            tint);
  }
  rocks.casts_shadow = true;
  if (!rocks.vertices.empty()) scene.batches.push_back(std::move(rocks));

  // 3. Obstacles: concrete boxes and walls, painted cylinders, trees (bark + foliage).
  MeshBatch concrete, bark, foliage;
  concrete.textures[0] = kTexConcrete;
  bark.textures[0] = kTexBark;
  foliage.textures[0] = kTexFoliage;
  for (std::size_t k = 0; k < world.obstacles().size(); ++k) {
    const Obstacle& o = world.obstacles()[k];
    const std::uint32_t label =
        LabelImage::Encode(PixelClass::kObstacle, static_cast<std::uint32_t>(k));
    const float t = 0.85f + 0.3f * HashUnit(static_cast<int>(k), 5, seed);
    const float x = static_cast<float>(o.center.x()), y = static_cast<float>(o.center.y());
    const float z0 = static_cast<float>(o.base_z) - 0.3f,
                z1 = static_cast<float>(o.base_z + o.height);
    switch (o.type) {
      case ObstacleType::kBox:
        AddBox(&concrete, o, Vector3f(0.95f, 0.85f, 0.7f) * t, label, 1.0f);
        break;
      case ObstacleType::kWall:
        AddBox(&concrete, o, Vector3f(0.9f, 0.88f, 0.85f) * t, label, 1.5f);
        break;
      case ObstacleType::kCylinder: {
        // Painted drums/posts: a few colours so they stand out like the paper's obstacles.
        static const Vector3f paints[3] = {
            {0.75f, 0.25f, 0.15f}, {0.25f, 0.35f, 0.6f}, {0.8f, 0.65f, 0.2f}};
        AddCylinder(&concrete, x, y, z0, z1, static_cast<float>(o.radius),
                    static_cast<float>(o.radius), 20, paints[k % 3] * (1.4f * t), label, 1.0f,
                    true);
        break;
      }
      case ObstacleType::kTree: {
        const float r = static_cast<float>(o.radius);
        const float trunk_top = static_cast<float>(o.base_z + 0.55 * o.height);
        AddCylinder(&bark, x, y, z0, trunk_top + 0.3f * static_cast<float>(o.height), r, 0.5f * r,
                    12, Vector3f(1, 1, 1) * t, label, 0.8f, false);
        const float cr = static_cast<float>(o.canopy_radius);
        const float cz = static_cast<float>(o.base_z + 0.7 * o.height);
        // The canopy: three blobs, at two levels of detail (320 faces each when the crown spans
        // over 120 pixels, 80 otherwise).
        LodObject lod;
        lod.center[0] = x;
        lod.center[1] = y;
        lod.center[2] = cz;
        lod.size = 2 * cr;
        lod.levels = 2;
        lod.min_pixels[0] = 120;
        for (int level = 0; level < 2; ++level) {
          lod.first_index[level] = static_cast<std::uint32_t>(foliage.indices.size());
          for (int blob = 0; blob < 3; ++blob) {
            const float a = 2 * kPi * (blob + HashUnit(static_cast<int>(k), blob, seed)) / 3;
            const Vector3f off(0.4f * cr * std::cos(a), 0.4f * cr * std::sin(a),
                               (blob == 0 ? 0.25f : -0.05f) * cr);
            const Vector3f radii(0.75f * cr, 0.75f * cr, 0.6f * cr);
            AddBlob(&foliage, Vector3f(x, y, cz) + off, radii,
                    seed + static_cast<std::uint32_t>(k * 7 + blob), 2 - level,
                    Vector3f(1, 1, 1) * t, label, 0.7f);
          }
          lod.index_count[level] =
              static_cast<std::uint32_t>(foliage.indices.size()) - lod.first_index[level];
        }
        foliage.lod_objects.push_back(lod);
        break;
      }
    }
  }
  for (MeshBatch* b : {&concrete, &bark, &foliage}) {
    b->casts_shadow = true;
    // Foliage blobs have LOD objects; trunks and boxes are few triangles and drawn whole. Objects
    // without LOD in a LOD batch would not be drawn, so every canopy has one.
    if (!b->vertices.empty()) scene.batches.push_back(std::move(*b));
  }

  // The terrain after rocks and obstacles: what stands on the ground hides the ground behind it,
  // and early depth rejection then skips shading those ground pixels. Triangles of one ground
  // cover only (most of them: material boundaries are narrow) go into a batch per material that
  // samples one texture instead of blending three.
  {
    MeshBatch pure[3];
    for (int m = 0; m < 3; ++m) {
      pure[m].vertices = terrain.vertices;
      pure[m].textures[0] = terrain.textures[m];
      pure[m].macro_texture = terrain.macro_texture;
      pure[m].casts_shadow = true;
    }
    std::vector<std::uint32_t> mixed;
    auto only = [&](std::uint32_t v) {
      const float* w = terrain.vertices[v].weights;
      for (int m = 0; m < 3; ++m)
        if (w[m] > 0.999f) return m;
      return -1;
    };
    for (std::size_t i = 0; i + 2 < terrain.indices.size(); i += 3) {
      const std::uint32_t a = terrain.indices[i], b = terrain.indices[i + 1],
                          c = terrain.indices[i + 2];
      const int m = only(a);
      if (m >= 0 && only(b) == m && only(c) == m)
        pure[m].indices.insert(pure[m].indices.end(), {a, b, c});
      else
        mixed.insert(mixed.end(), {a, b, c});
    }
    for (MeshBatch& b : pure)
      if (!b.indices.empty()) scene.batches.push_back(std::move(b));
    terrain.indices = std::move(mixed);
    if (!terrain.indices.empty()) scene.batches.push_back(std::move(terrain));
  }

  // 4. Skirt: coarse ground from the patch to the hills, 5 cm below the patch where they overlap.
  const float far = static_cast<float>(sc.backdrop.distance);
  {
    MeshBatch skirt;
    skirt.textures[0] = kTexGrass;
    skirt.textures[1] = kTexGravel;
    skirt.textures[2] = kTexSand;
    skirt.macro_texture = kTexMacro;
    Vector3f w = Vector3f::Zero();
    w[static_cast<int>(sc.terrain.material)] = 1;
    const std::uint32_t label = LabelImage::Encode(PixelClass::kGround, 1);
    const int rings = 16, segs = 64;
    const float r0 = 0.3f * static_cast<float>(std::min(sc.terrain.size_x, sc.terrain.size_y));
    const auto first = static_cast<std::uint32_t>(skirt.vertices.size());
    for (int ri = 0; ri <= rings; ++ri) {
      const float rr = r0 * std::pow((far * 1.02f) / r0, static_cast<float>(ri) / rings);
      for (int si = 0; si <= segs; ++si) {
        const float a = 2 * kPi * si / segs;
        const float x = rr * std::cos(a), y = rr * std::sin(a);
        // Continue the patch's large-scale shape: its height at the nearest patch point plus the
        // world's incline beyond it.
        const double cx =
            std::clamp<double>(x, world.grid_x0(), world.grid_x0() + nx * world.resolution());
        const double cyy =
            std::clamp<double>(y, world.grid_y0(), world.grid_y0() + ny * world.resolution());
        const double az = sc.terrain.slope_azimuth_deg * std::numbers::pi / 180;
        const double incline = std::tan(sc.terrain.slope_deg * std::numbers::pi / 180) *
                               ((x - cx) * std::cos(az) + (y - cyy) * std::sin(az));
        // Under the patch the skirt sinks away so that it never pokes through dips and bumps.
        const double inside =
            std::min({x - world.grid_x0(), world.grid_x0() + nx * world.resolution() - x,
                      y - world.grid_y0(), world.grid_y0() + ny * world.resolution() - y});
        const float sink = 0.05f + 1.0f * Smoothstep(0.0f, 4.0f, static_cast<float>(inside));
        const float z = static_cast<float>(world.GroundHeight(cx, cyy) + incline) - sink;
        const float vary = 0.85f + 0.25f * (0.5f + 0.5f * Fbm(x / 25.0f, y / 25.0f, 3, seed + 56));
        skirt.vertices.push_back(MakeVertex(Vector3f(x, y, z), Vector3f(0, 0, 1), x / tex, y / tex,
                                            ground_tint * vary, label, w));
      }
    }
    for (int ri = 0; ri < rings; ++ri)
      for (int si = 0; si < segs; ++si) {
        const std::uint32_t a = first + ri * (segs + 1) + si, b = a + 1, c = a + segs + 1,
                            d = c + 1;
        // Counter-clockwise seen from above, so the smoothed normals point up.
        AddTri(&skirt, a, d, b);
        AddTri(&skirt, a, c, d);
      }
    SmoothNormals(&skirt, 0, 0);
    scene.batches.push_back(std::move(skirt));
  }

  // 5. Distant hills: a ring with a noisy silhouette, coloured by aerial perspective (unlit).
  const float sun_az = static_cast<float>(sc.lighting.sun_azimuth_deg * std::numbers::pi / 180);
  if (sc.backdrop.enabled) {
    MeshBatch hills;
    hills.unlit = true;
    hills.fog = false;
    hills.textures[0] = kTexBackdrop;
    const std::uint32_t label = LabelImage::Encode(PixelClass::kBackdrop, 0);
    const int segs = 360;
    const float hmax = static_cast<float>(sc.backdrop.height);
    const Vector3f low = mars ? Vector3f(0.55f, 0.38f, 0.28f) : Vector3f(0.42f, 0.50f, 0.45f);
    const Vector3f high = mars ? Vector3f(0.72f, 0.55f, 0.42f) : Vector3f(0.60f, 0.67f, 0.74f);
    for (int si = 0; si <= segs; ++si) {
      const float a = 2 * kPi * si / segs;
      const float u = static_cast<float>(si) / segs;
      // Ridges of several sizes plus a few taller peaks, so the skyline is not a flat wall.
      const float ridge =
          0.15f + 0.85f * (0.5f + 0.5f * Fbm(u * 16, 0.5f, 6, seed + 77, 16, 0.55f));
      const float peaks = std::pow(0.5f + 0.5f * Fbm(u * 5, 2.5f, 3, seed + 79, 5), 3.0f);
      const float base_r = far * (1.0f + 0.15f * Fbm(u * 6, 1.5f, 2, seed + 78, 6));
      const float x = base_r * std::cos(a), y = base_r * std::sin(a);
      const double cx =
          std::clamp<double>(x, world.grid_x0(), world.grid_x0() + nx * world.resolution());
      const double cyy =
          std::clamp<double>(y, world.grid_y0(), world.grid_y0() + ny * world.resolution());
      const double az = sc.terrain.slope_azimuth_deg * std::numbers::pi / 180;
      const float ground = static_cast<float>(
          world.GroundHeight(cx, cyy) + std::tan(sc.terrain.slope_deg * std::numbers::pi / 180) *
                                            ((x - cx) * std::cos(az) + (y - cyy) * std::sin(az)));
      // Hills facing the sun are a little lighter.
      const float lit = 0.9f + 0.15f * std::cos(a - sun_az);
      const Vector3f n(-std::cos(a), -std::sin(a), 0);
      hills.vertices.push_back(
          MakeVertex(Vector3f(x, y, ground - 10), n, u * 40, 0, low * lit, label));
      hills.vertices.push_back(MakeVertex(Vector3f(x, y, ground + hmax * (ridge + 1.6f * peaks)), n,
                                          u * 40, 3, high * lit, label));
    }
    for (int si = 0; si < segs; ++si) {
      const auto i = static_cast<std::uint32_t>(2 * si);
      AddTri(&hills, i, i + 2, i + 3);
      AddTri(&hills, i, i + 3, i + 1);
    }
    scene.batches.push_back(std::move(hills));
  }

  // 6. Sky dome (label: sky), drawn last.
  {
    MeshBatch sky;
    sky.unlit = true;
    sky.fog = false;
    const std::uint32_t label = LabelImage::Encode(PixelClass::kSky, 0);
    const Vector3f zenith = mars ? Vector3f(0.62f, 0.48f, 0.36f) : Vector3f(0.30f, 0.50f, 0.82f);
    const Vector3f horizon = mars ? Vector3f(0.85f, 0.70f, 0.55f) : Vector3f(0.78f, 0.84f, 0.92f);
    const float R = far * 3.0f;
    const int rings = 12, segs = 48;
    for (int ri = 0; ri <= rings; ++ri) {
      const float el = -0.2f + (kPi / 2 + 0.2f) * ri / rings;
      const float t = std::pow(std::max(0.0f, std::sin(std::max(el, 0.0f))), 0.6f);
      for (int si = 0; si <= segs; ++si) {
        const float a = 2 * kPi * si / segs;
        const Vector3f d(std::cos(el) * std::cos(a), std::cos(el) * std::sin(a), std::sin(el));
        // A brighter glow towards the sun.
        const float glow = 0.12f * std::max(0.0f, std::cos(a - sun_az)) * (1 - t);
        sky.vertices.push_back(MakeVertex(
            d * R, -d, 0, 0, horizon + (zenith - horizon) * t + Vector3f(glow, glow, glow * 0.6f),
            label));
      }
    }
    for (int ri = 0; ri < rings; ++ri)
      for (int si = 0; si < segs; ++si) {
        const auto a = static_cast<std::uint32_t>(ri * (segs + 1) + si);
        const std::uint32_t b = a + 1, c = a + segs + 1, d = c + 1;
        AddTri(&sky, a, d, b);
        AddTri(&sky, a, c, d);
      }
    scene.batches.push_back(std::move(sky));
    scene.infinity_beyond = 0.5 * R;
  }

  // Sun shadows over the terrain patch, from the ground's lowest point to the tallest obstacle.
  {
    double z_lo = 1e30, z_hi = -1e30;
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        z_lo = std::min(z_lo, world.GridHeight(i, j));
        z_hi = std::max(z_hi, world.GridHeight(i, j));
      }
    double top = 1.0;
    for (const Obstacle& o : world.obstacles())
      top = std::max(top, o.height + 0.5 * o.canopy_radius);
    for (const Rock& r : world.rocks()) top = std::max(top, r.height);
    scene.shadows = sc.lighting.shadows;
    const float b[6] = {static_cast<float>(world.grid_x0()),
                        static_cast<float>(world.grid_x0() + nx * world.resolution()),
                        static_cast<float>(world.grid_y0()),
                        static_cast<float>(world.grid_y0() + ny * world.resolution()),
                        static_cast<float>(z_lo - 0.5),
                        static_cast<float>(z_hi + top)};
    std::copy(b, b + 6, scene.shadow_bounds);
    // About 3 cm per texel on a 60 m patch.
    scene.shadow_map_size = 2048;
  }

  // Lighting.
  SceneLighting& L = scene.lighting;
  const float el = static_cast<float>(sc.lighting.sun_elevation_deg * std::numbers::pi / 180);
  L.sun_direction =
      Vector3f(std::cos(el) * std::cos(sun_az), std::cos(el) * std::sin(sun_az), std::sin(el));
  const float I = static_cast<float>(sc.lighting.sun_intensity);
  const float A = static_cast<float>(sc.lighting.ambient);
  L.sun_color = (mars ? Vector3f(1.0f, 0.9f, 0.8f) : Vector3f(1.0f, 0.96f, 0.88f)) * I;
  L.sky_ambient = (mars ? Vector3f(0.75f, 0.6f, 0.5f) : Vector3f(0.55f, 0.62f, 0.75f)) * A;
  L.ground_ambient = (mars ? Vector3f(0.55f, 0.4f, 0.3f) : Vector3f(0.4f, 0.4f, 0.3f)) * A;
  L.fog_color = mars ? Vector3f(0.8f, 0.65f, 0.5f) : Vector3f(0.74f, 0.8f, 0.88f);
  L.haze = static_cast<float>(sc.lighting.haze);
  return scene;
}

}  // namespace terrafis::terrain::detail
