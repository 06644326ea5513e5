// Rendering interface of the simulator. A RenderScene is plain geometry and textures; a Renderer
// draws it from a camera into colour, metric depth and per-pixel labels. The one back end today is
// headless OpenGL through Mesa's OSMesa (llvmpipe); the interface leaves room for an EGL
// surfaceless back end (OSMesa is gone from Mesa 25.1 on) without touching callers.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "terrafis/terrain/camera.h"
#include "terrafis/terrain/image.h"

namespace terrafis::terrain {

struct RenderView;

struct TextureImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // top row first; must tile seamlessly
};

struct Vertex {
  float position[3];
  float normal[3];
  float uv[2];
  float color[3];       // tint multiplied with the textures
  float weights[3];     // blend of the batch's three textures (ground cover); sums to 1
  std::uint32_t label;  // LabelImage::Encode(class, index)
};

// An object drawn at one of several levels of detail, chosen per view from its projected size:
// level k (finest first) is used while the object spans at least `min_pixels[k]` pixels (fy ·
// size / distance), the coarsest level otherwise. Each level is a range of the batch's indices.
struct LodObject {
  float center[3] = {0, 0, 0};
  float size = 0;  // metres (e.g. a rock's diameter)
  int levels = 0;  // 1..4
  std::uint32_t first_index[4] = {0, 0, 0, 0};
  std::uint32_t index_count[4] = {0, 0, 0, 0};
  float min_pixels[4] = {0, 0, 0, 0};
  // The level drawn from a camera at `eye` with vertical focal length `fy` (pixels).
  int LevelFor(const Eigen::Vector3f& eye, double fy) const;
};

struct MeshBatch {
  std::vector<Vertex> vertices;
  std::vector<std::uint32_t> indices;  // triangles
  int textures[3] = {-1, -1, -1};      // indices into RenderScene::textures; -1 = white
  int macro_texture = -1;              // large-scale brightness variation of blended batches
  float uv_scale = 1;                  // texture repeats per uv unit
  bool unlit = false;                  // sky and backdrop: colour only, no sun shading
  bool fog = true;
  // When non-empty, only these objects' index ranges are drawn, one level each per view.
  std::vector<LodObject> lod_objects;
  bool casts_shadow = false;  // drawn into the sun's shadow map (coarsest level of LOD objects)
  // Triangles drawn from a camera at `eye` (all of them unless the batch has LOD objects).
  std::size_t TrianglesFrom(const Eigen::Vector3f& eye, double fy) const;
};

struct SceneLighting {
  Eigen::Vector3f sun_direction{0.4f, 0.4f, 0.8f};  // unit vector towards the sun (world)
  Eigen::Vector3f sun_color{1.0f, 0.96f, 0.88f};
  Eigen::Vector3f sky_ambient{0.45f, 0.5f, 0.6f};
  Eigen::Vector3f ground_ambient{0.3f, 0.28f, 0.22f};
  Eigen::Vector3f fog_color{0.75f, 0.8f, 0.88f};
  float haze = 0.004f;  // fog density per metre
  Eigen::Vector3f sky_zenith{0.3f, 0.5f, 0.85f};
  Eigen::Vector3f sky_horizon{0.75f, 0.82f, 0.92f};
};

struct RenderScene {
  std::vector<TextureImage> textures;
  std::vector<MeshBatch> batches;
  SceneLighting lighting;
  // Depth at or beyond this distance (the sky dome) is reported as +infinity; 0 = never.
  double infinity_beyond = 0;
  // Triangles stored in the scene (every level of every LOD object).
  std::size_t TriangleCount() const;
  // Triangles drawn for one view (the LOD levels it selects): the per-frame cost of the scene.
  std::size_t TrianglesDrawn(const RenderView& view) const;
  // Sun shadows from a shadow map rendered once per scene (the sun does not move) over this
  // ground rectangle [x_min, x_max, y_min, y_max] and height range [z_min, z_max]; casters are the
  // batches with `casts_shadow`. Disabled when `shadows` is false or the rectangle is empty.
  bool shadows = false;
  float shadow_bounds[6] = {0, 0, 0, 0, 0, 0};
  int shadow_map_size = 2048;
};

// A camera looking at the scene. Distortion in `camera` is applied to the output (the renderer
// draws a wider pinhole image and resamples it), so every output follows the camera model.
struct RenderView {
  PinholeCamera camera;
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();  // OpenCV camera axes
  double near_plane = 0.05, far_plane = 3000;
};

struct RenderRequest {
  bool color = true;
  bool depth = false;
  bool labels = false;
};

struct RenderOutput {
  Image8 color;  // RGB
  DepthImage depth;
  LabelImage labels;
  std::size_t triangles_drawn = 0;  // after level-of-detail selection
};

class Renderer {
 public:
  virtual ~Renderer() = default;
  // Uploads a scene (replaces the previous one).
  virtual bool SetScene(const RenderScene& scene, std::string* error) = 0;
  virtual bool Render(const RenderView& view, const RenderRequest& request, RenderOutput* output,
                      std::string* error) = 0;
  // e.g. "OSMesa: llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 (Compatibility Profile)
  // Mesa 22.3.6".
  virtual std::string Describe() const = 0;
};

// Creates the OSMesa (software OpenGL) renderer; nullptr plus a reason when no context can be made.
// Also raises glibc's mmap/trim thresholds (mallopt) for the whole process: with an llvmpipe
// context current, large allocations otherwise go through mmap and page faults slow image
// processing ≈5×.
std::unique_ptr<Renderer> CreateOsMesaRenderer(std::string* error);

}  // namespace terrafis::terrain
