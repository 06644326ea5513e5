// OpenGL implementation of the Renderer interface. The drawing code (shaders, buffers, projection
// from camera intrinsics, readback, lens distortion) only needs a current GL context of the right
// size; the OSMesa back end below provides one in software (llvmpipe). An EGL surfaceless back end
// would replace OsMesaContext only.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>
#include <malloc.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "terrafis/sim/renderer.h"

namespace terrafis::terrain {

std::size_t RenderScene::TriangleCount() const {
  std::size_t n = 0;
  for (const auto& b : batches) n += b.indices.size() / 3;
  return n;
}

int LodObject::LevelFor(const Eigen::Vector3f& eye, double fy) const {
  const float d = (Eigen::Vector3f(center[0], center[1], center[2]) - eye).norm();
  const double pixels = fy * size / std::max(d, 1e-3f);
  for (int k = 0; k + 1 < levels; ++k)
    if (pixels >= min_pixels[k]) return k;
  return std::max(levels - 1, 0);
}

std::size_t MeshBatch::TrianglesFrom(const Eigen::Vector3f& eye, double fy) const {
  if (lod_objects.empty()) return indices.size() / 3;
  std::size_t n = 0;
  for (const LodObject& o : lod_objects) n += o.index_count[o.LevelFor(eye, fy)] / 3;
  return n;
}

std::size_t RenderScene::TrianglesDrawn(const RenderView& view) const {
  const Eigen::Vector3f eye = view.world_from_camera.translation().cast<float>();
  std::size_t n = 0;
  for (const auto& b : batches) n += b.TrianglesFrom(eye, view.camera.fy);
  return n;
}

namespace {

// A current GL context with a default framebuffer of a given size.
class GlContext {
 public:
  virtual ~GlContext() = default;
  virtual bool MakeCurrent(int width, int height, std::string* error) = 0;
  // The colour buffer in client memory (RGBA, bottom row first) when the back end renders into it,
  // else nullptr (read with glReadPixels).
  virtual const std::uint8_t* ColorBuffer() const = 0;
  virtual std::string Name() const = 0;
};

class OsMesaContext : public GlContext {
 public:
  static std::unique_ptr<OsMesaContext> Create(std::string* error) {
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_STENCIL_BITS,
                           0,
                           OSMESA_ACCUM_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_COMPAT_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           0,
                           0};
    OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx) {
      if (error) *error = "OSMesa: cannot create an OpenGL compatibility-profile context";
      return nullptr;
    }
    auto c = std::unique_ptr<OsMesaContext>(new OsMesaContext);
    c->ctx_ = ctx;
    return c;
  }
  ~OsMesaContext() override {
    if (ctx_) OSMesaDestroyContext(ctx_);
  }
  bool MakeCurrent(int width, int height, std::string* error) override {
    if (width == width_ && height == height_ && OSMesaGetCurrentContext() == ctx_) return true;
    buffer_.assign(static_cast<std::size_t>(width) * height * 4, 0);
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, width, height)) {
      if (error) *error = "OSMesa: cannot make the context current";
      return false;
    }
    width_ = width;
    height_ = height;
    return true;
  }
  const std::uint8_t* ColorBuffer() const override { return buffer_.data(); }
  std::string Name() const override { return "OSMesa"; }

 private:
  OsMesaContext() = default;
  OSMesaContext ctx_ = nullptr;
  std::vector<std::uint8_t> buffer_;
  int width_ = 0, height_ = 0;
};

// Shader bodies; Variant() prepends the version and the per-batch constants (u_ntex, u_mode,
// u_fog, u_shadows) so that the GLSL compiler drops the branches a batch does not take: llvmpipe
// otherwise runs every branch under an execution mask and pays for all texture lookups.
const char* kVertexShader = R"(
in vec3 a_pos;
in vec3 a_normal;
in vec2 a_uv;
in vec3 a_color;
in vec3 a_weights;
in vec4 a_label;
uniform mat4 u_mvp;
uniform vec4 u_depth_row;
uniform mat4 u_shadow_mvp;
out vec3 v_pos;
out vec3 v_normal;
out vec2 v_uv;
out vec3 v_color;
out vec3 v_weights;
out float v_depth;
out vec3 v_shadow;
flat out vec4 v_label;
void main() {
  v_pos = a_pos;
  v_normal = a_normal;
  v_uv = a_uv;
  v_color = a_color;
  v_weights = a_weights;
  v_label = a_label;
  // Depth along the optical axis is affine in the world position, so perspective-correct
  // interpolation gives it exactly per pixel (no depth-buffer decoding).
  v_depth = dot(u_depth_row, vec4(a_pos, 1.0));
  // Normal offset: look the shadow map up a few centimetres off the surface, so that a surface
  // does not shadow itself (acne) at grazing sun angles.
  v_shadow = u_shadows ? (u_shadow_mvp * vec4(a_pos + 0.04 * a_normal, 1.0)).xyz * 0.5 + 0.5
                       : vec3(0.0);
  gl_Position = u_mvp * vec4(a_pos, 1.0);
}
)";

// One pass writes colour, labels and metric depth (three render targets). Lit mode: Lambert sun
// (with the shadow map's 2x2 filtered lookup) + hemispherical sky/ground ambient, textures blended
// by the vertex weights, exponential haze. Mode 1: unlit colour; mode 2: labels and depth only.
const char* kFragmentShader = R"(
in vec3 v_pos;
in vec3 v_normal;
in vec2 v_uv;
in vec3 v_color;
in vec3 v_weights;
in float v_depth;
in vec3 v_shadow;
flat in vec4 v_label;
uniform sampler2D u_tex0;
uniform sampler2D u_tex1;
uniform sampler2D u_tex2;
uniform sampler2D u_macro;
uniform sampler2DShadow u_shadow_map;
uniform float u_uv_scale;
uniform vec3 u_eye;
uniform vec3 u_sun_dir;
uniform vec3 u_sun_color;
uniform vec3 u_sky_ambient;
uniform vec3 u_ground_ambient;
uniform vec3 u_fog_color;
uniform float u_haze;
out vec4 frag;
out vec4 label_out;
out float depth_out;
void main() {
  label_out = v_label;
  depth_out = v_depth;
  if (u_mode == 2) { frag = vec4(0.0); return; }
  vec2 uv = v_uv * u_uv_scale;
  vec3 albedo;
  if (u_ntex == 0) albedo = vec3(1.0);
  else if (u_ntex == 1) albedo = texture(u_tex0, uv).rgb;
  else if (u_ntex == 2)  // one ground cover with the coarse variation below
    albedo = texture(u_tex0, uv).rgb * (0.7 + 0.6 * texture(u_macro, uv * 0.137 + vec2(0.31, 0.67)).r);
  else {
    albedo = v_weights.x * texture(u_tex0, uv).rgb + v_weights.y * texture(u_tex1, uv).rgb +
             v_weights.z * texture(u_tex2, uv).rgb;
    // Coarse brightness variation from a fourth texture, sampled at a large scale: it hides the
    // repeats and keeps structure in the distance where the fine texture has blurred out.
    albedo *= 0.7 + 0.6 * texture(u_macro, uv * 0.137 + vec2(0.31, 0.67)).r;
  }
  albedo *= v_color;
  vec3 c;
  if (u_mode == 1) c = albedo;
  else {
    vec3 n = normalize(v_normal);
    float sun = max(dot(n, u_sun_dir), 0.0);
    if (u_shadows && sun > 0.0 && all(greaterThan(v_shadow, vec3(0.0))) &&
        all(lessThan(v_shadow, vec3(1.0))))
      sun *= texture(u_shadow_map, v_shadow);
    vec3 amb = mix(u_ground_ambient, u_sky_ambient, 0.5 + 0.5 * n.z);
    c = albedo * (u_sun_color * sun + amb);
  }
  if (u_fog) {
    float d = length(v_pos - u_eye);
    c = mix(u_fog_color, c, exp(-u_haze * d));
  }
  frag = vec4(c, 1.0);
}
)";

// Depth-only program of the shadow-map pass.
const char* kShadowVertexShader = R"(#version 130
in vec3 a_pos;
uniform mat4 u_mvp;
void main() { gl_Position = u_mvp * vec4(a_pos, 1.0); }
)";
const char* kShadowFragmentShader = R"(#version 130
void main() {}
)";

struct GpuBatch {
  GLuint vbo = 0, ibo = 0;
  GLsizei count = 0;
  int textures[4] = {-1, -1, -1, -1};
  int ntex = 0;
  float uv_scale = 1;
  bool unlit = false, fog = true, casts_shadow = false;
  // Level-of-detail objects: the static index buffer holds every level; `lod_ibo` holds the ranges
  // selected for the current view, rebuilt only when the selection changes.
  std::vector<LodObject> lod;
  std::vector<std::uint32_t> all_indices;  // copy of the static indices (LOD batches only)
  std::vector<int> selected;               // level per object of `lod_ibo`
  GLuint lod_ibo = 0;
  GLsizei lod_count = 0;
};

struct Uniforms {
  GLint mvp, tex[3], macro, uv_scale, eye, sun_dir, sun_color, sky_ambient, ground_ambient,
      fog_color, haze, depth_row, shadow_mvp, shadow_map;
};

// Compile-time constants of a shader variant.
struct VariantKey {
  int ntex = 0;  // 0, 1, 2 (one texture + coarse variation) or 3 (three blended + variation)
  int mode = 0;  // 0 lit, 1 unlit, 2 labels and depth only
  bool fog = true, shadows = false;
  int Code() const { return ntex | (mode << 2) | (fog ? 16 : 0) | (shadows ? 32 : 0); }
};

struct ShaderProgram {
  GLuint id = 0;
  Uniforms u{};
};

// Canvas and resampling maps for a distorted camera: the pinhole image is drawn larger and
// resampled so that every output pixel follows the distortion model.
struct DistortionCache {
  PinholeCamera camera;
  bool valid = false;
  PinholeCamera canvas;
  cv::Mat map_x, map_y;
};

bool SameCamera(const PinholeCamera& a, const PinholeCamera& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.k1 == b.k1 && a.k2 == b.k2 && a.p1 == b.p1 &&
         a.p2 == b.p2 && a.k3 == b.k3;
}

// Light's view-projection for the shadow map: orthographic along the sun direction, fitted to the
// shadowed box.
Eigen::Matrix4f SunMatrix(const Eigen::Vector3f& sun, const float b[6]) {
  const Eigen::Vector3f center(0.5f * (b[0] + b[1]), 0.5f * (b[2] + b[3]), 0.5f * (b[4] + b[5]));
  const Eigen::Vector3f back = sun.normalized();  // light view's +z points towards the sun
  const Eigen::Vector3f up0 =
      std::abs(back.z()) > 0.95f ? Eigen::Vector3f(1, 0, 0) : Eigen::Vector3f(0, 0, 1);
  const Eigen::Vector3f right = up0.cross(back).normalized();
  const Eigen::Vector3f up = back.cross(right);
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();
  view.block<1, 3>(0, 0) = right.transpose();
  view.block<1, 3>(1, 0) = up.transpose();
  view.block<1, 3>(2, 0) = back.transpose();
  view.block<3, 1>(0, 3) = -(view.block<3, 3>(0, 0) * center);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = -lo;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector4f p(b[k & 1], b[2 + ((k >> 1) & 1)], b[4 + ((k >> 2) & 1)], 1);
    const Eigen::Vector3f q = (view * p).head<3>();
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  hi.z() += 1;  // casters slightly above the box (treetops) still cast
  Eigen::Matrix4f ortho = Eigen::Matrix4f::Identity();
  ortho(0, 0) = 2 / (hi.x() - lo.x());
  ortho(0, 3) = -(hi.x() + lo.x()) / (hi.x() - lo.x());
  ortho(1, 1) = 2 / (hi.y() - lo.y());
  ortho(1, 3) = -(hi.y() + lo.y()) / (hi.y() - lo.y());
  // Eye looks down -z: near = -hi.z, far = -lo.z.
  ortho(2, 2) = -2 / (hi.z() - lo.z());
  ortho(2, 3) = (hi.z() + lo.z()) / (hi.z() - lo.z());
  return ortho * view;
}

class GlRenderer : public Renderer {
 public:
  explicit GlRenderer(std::unique_ptr<GlContext> context) : context_(std::move(context)) {}
  ~GlRenderer() override {
    // Another renderer's context may be current: GL names are per context.
    if (!context_->MakeCurrent(64, 64, nullptr)) return;
    Release();
    ReleaseTargets();
    for (auto& [code, p] : programs_) glDeleteProgram(p.id);
    if (shadow_program_) glDeleteProgram(shadow_program_);
  }

  bool Init(std::string* error) {
    if (!context_->MakeCurrent(64, 64, error)) return false;
    const char* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    describe_ = context_->Name() + ": " + (renderer ? renderer : "?") + ", OpenGL " +
                (version ? version : "?");
    // The common variants up front, so that a broken shader shows at creation.
    if (!Variant({3, 0, true, false}, error) || !Variant({0, 1, false, false}, error)) return false;
    shadow_program_ = Link(kShadowVertexShader, kShadowFragmentShader, {}, error);
    if (!shadow_program_) return false;
    shadow_u_mvp_ = glGetUniformLocation(shadow_program_, "u_mvp");
    glGetError();
    return true;
  }

  std::string Describe() const override { return describe_; }

  bool SetScene(const RenderScene& scene, std::string* error) override {
    if (!context_->MakeCurrent(64, 64, error)) return false;
    Release();
    lighting_ = scene.lighting;
    infinity_beyond_ = scene.infinity_beyond;
    for (const TextureImage& t : scene.textures) {
      GLuint id = 0;
      glGenTextures(1, &id);
      glBindTexture(GL_TEXTURE_2D, id);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, t.width, t.height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                   t.rgba.data());
      glGenerateMipmap(GL_TEXTURE_2D);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
      // No anisotropic filtering: llvmpipe's costs 25-50x the frame time even at 2x. The shader's
      // coarse-scale texture keeps the distant ground structured instead.
      textures_.push_back(id);
    }
    for (const MeshBatch& b : scene.batches) {
      if (b.indices.empty()) continue;
      GpuBatch g;
      glGenBuffers(1, &g.vbo);
      glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(b.vertices.size() * sizeof(Vertex)),
                   b.vertices.data(), GL_STATIC_DRAW);
      glGenBuffers(1, &g.ibo);
      glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ibo);
      glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                   static_cast<GLsizeiptr>(b.indices.size() * sizeof(std::uint32_t)),
                   b.indices.data(), GL_STATIC_DRAW);
      g.count = static_cast<GLsizei>(b.indices.size());
      for (int k = 0; k < 3; ++k) {
        g.textures[k] = b.textures[k];
        if (b.textures[k] >= 0) g.ntex = k + 1;
      }
      g.textures[3] = b.macro_texture;
      g.uv_scale = b.uv_scale;
      g.unlit = b.unlit;
      g.fog = b.fog;
      g.casts_shadow = b.casts_shadow;
      if (!b.lod_objects.empty()) {
        g.lod = b.lod_objects;
        g.all_indices = b.indices;
        glGenBuffers(1, &g.lod_ibo);
      }
      batches_.push_back(std::move(g));
    }
    for (const GpuBatch& g : batches_)
      for (int mode : {0, 2})
        if (!Variant(KeyFor(g, mode, true), error) || !Variant(KeyFor(g, mode, false), error))
          return false;
    shadows_ = scene.shadows && scene.shadow_bounds[1] > scene.shadow_bounds[0] &&
               scene.shadow_bounds[3] > scene.shadow_bounds[2] && scene.shadow_map_size > 0;
    if (shadows_ && !BuildShadowMap(scene, error)) return false;
    const GLenum err = glGetError();
    if (err != GL_NO_ERROR) {
      if (error) *error = "OpenGL error " + std::to_string(err) + " while uploading the scene";
      return false;
    }
    return true;
  }

  bool Render(const RenderView& view, const RenderRequest& request, RenderOutput* out,
              std::string* error) override {
    std::string why;
    if (!view.camera.IsValid(&why)) {
      if (error) *error = "invalid camera: " + why;
      return false;
    }
    PinholeCamera canvas = view.camera;
    DistortionCache* dist = nullptr;
    if (view.camera.HasDistortion()) {
      dist = &Distortion(view.camera);
      canvas = dist->canvas;
    }
    if (!context_->MakeCurrent(64, 64, error)) return false;
    const int W = canvas.width, H = canvas.height;
    if (!EnsureTargets(W, H, error)) return false;
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glViewport(0, 0, W, H);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);

    const Eigen::Matrix4f mvp = ProjectionMatrix(canvas, view.near_plane, view.far_plane) *
                                ViewMatrix(view.world_from_camera);
    const Eigen::Vector3f eye = view.world_from_camera.translation().cast<float>();
    // Row of world → camera giving the depth along the optical axis (OpenCV z).
    const Eigen::Matrix4d cam_from_world = view.world_from_camera.inverse().matrix();
    const Eigen::Vector4f depth_row = cam_from_world.row(2).transpose().cast<float>();

    // Only the targets asked for are written: every skipped one saves llvmpipe a store per
    // fragment.
    GLenum bufs[3] = {GL_NONE, GL_NONE, GL_NONE};
    if (request.color) bufs[0] = GL_COLOR_ATTACHMENT0;
    if (request.labels) bufs[1] = GL_COLOR_ATTACHMENT1;
    if (request.depth) bufs[2] = GL_COLOR_ATTACHMENT2;
    glDrawBuffers(3, bufs);
    const float sky[4] = {lighting_.sky_horizon.x(), lighting_.sky_horizon.y(),
                          lighting_.sky_horizon.z(), 1};
    const float zero[4] = {0, 0, 0, 0};
    const float far_depth[4] = {std::numeric_limits<float>::infinity(), 0, 0, 0};
    if (request.color) glClearBufferfv(GL_COLOR, 0, sky);
    if (request.labels) glClearBufferfv(GL_COLOR, 1, zero);  // label 0 = sky
    if (request.depth) glClearBufferfv(GL_COLOR, 2, far_depth);
    glClear(GL_DEPTH_BUFFER_BIT);
    out->triangles_drawn = Draw(mvp, eye, depth_row, view.camera.fy, request.color ? 0 : 2);

    cv::Mat color, depth, labels;  // canvas-sized, top row first (the projection flips rows)
    if (request.color) {
      color.create(H, W, CV_8UC3);
      glReadBuffer(GL_COLOR_ATTACHMENT0);
      glPixelStorei(GL_PACK_ALIGNMENT, 1);
      glReadPixels(0, 0, W, H, GL_RGB, GL_UNSIGNED_BYTE, color.data);
    }
    if (request.labels) {
      // The label's little-endian bytes went in as (r, g, b, a).
      labels.create(H, W, CV_32SC1);
      glReadBuffer(GL_COLOR_ATTACHMENT1);
      glPixelStorei(GL_PACK_ALIGNMENT, 4);
      glReadPixels(0, 0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, labels.data);
    }
    if (request.depth) {
      depth.create(H, W, CV_32FC1);
      glReadBuffer(GL_COLOR_ATTACHMENT2);
      glPixelStorei(GL_PACK_ALIGNMENT, 4);
      glReadPixels(0, 0, W, H, GL_RED, GL_FLOAT, depth.data);
      // The sky dome and anything beyond it count as infinitely far.
      const float beyond =
          static_cast<float>(infinity_beyond_ > 0 ? infinity_beyond_ : view.far_plane);
      const float inf = std::numeric_limits<float>::infinity();
      float* d = depth.ptr<float>();
      for (std::size_t k = 0, n = depth.total(); k < n; ++k)
        if (!(d[k] < beyond)) d[k] = inf;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    const GLenum err = glGetError();
    if (err != GL_NO_ERROR) {
      if (error) *error = "OpenGL error " + std::to_string(err) + " while rendering";
      return false;
    }
    if (dist) {
      if (!color.empty())
        cv::remap(color, color, dist->map_x, dist->map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      if (!depth.empty())
        cv::remap(depth, depth, dist->map_x, dist->map_y, cv::INTER_NEAREST, cv::BORDER_REPLICATE);
      if (!labels.empty())
        cv::remap(labels, labels, dist->map_x, dist->map_y, cv::INTER_NEAREST,
                  cv::BORDER_REPLICATE);
    }
    const std::size_t drawn = out->triangles_drawn;
    *out = RenderOutput();
    out->triangles_drawn = drawn;
    if (!color.empty()) {
      out->color.width = color.cols;
      out->color.height = color.rows;
      out->color.channels = 3;
      out->color.pixels.assign(color.data, color.data + color.total() * 3);
    }
    if (!depth.empty()) {
      out->depth.width = depth.cols;
      out->depth.height = depth.rows;
      out->depth.depth.assign(depth.ptr<float>(), depth.ptr<float>() + depth.total());
    }
    if (!labels.empty()) {
      out->labels.width = labels.cols;
      out->labels.height = labels.rows;
      out->labels.labels.resize(labels.total());
      std::memcpy(out->labels.labels.data(), labels.data, labels.total() * 4);
    }
    return true;
  }

 private:
  // The program for a variant, compiled on first use.
  const ShaderProgram* Variant(const VariantKey& key, std::string* error) {
    auto it = programs_.find(key.Code());
    if (it != programs_.end()) return &it->second;
    const std::string defines = "#version 130\n#define u_ntex " + std::to_string(key.ntex) +
                                "\n#define u_mode " + std::to_string(key.mode) +
                                "\n#define u_fog " + (key.fog ? "true" : "false") +
                                "\n#define u_shadows " + (key.shadows ? "true" : "false") + "\n";
    const std::string vs = defines + kVertexShader, fs = defines + kFragmentShader;
    ShaderProgram p;
    p.id = Link(vs.c_str(), fs.c_str(), {"frag", "label_out", "depth_out"}, error);
    if (!p.id) return nullptr;
    auto loc = [&](const char* n) { return glGetUniformLocation(p.id, n); };
    p.u = {loc("u_mvp"),
           {loc("u_tex0"), loc("u_tex1"), loc("u_tex2")},
           loc("u_macro"),
           loc("u_uv_scale"),
           loc("u_eye"),
           loc("u_sun_dir"),
           loc("u_sun_color"),
           loc("u_sky_ambient"),
           loc("u_ground_ambient"),
           loc("u_fog_color"),
           loc("u_haze"),
           loc("u_depth_row"),
           loc("u_shadow_mvp"),
           loc("u_shadow_map")};
    return &programs_.emplace(key.Code(), p).first->second;
  }

  static VariantKey KeyFor(const GpuBatch& b, int mode, bool shadows) {
    VariantKey k;
    k.ntex = b.ntex >= 2 ? 3 : (b.ntex == 1 && b.textures[3] >= 0 ? 2 : b.ntex);
    k.mode = mode == 2 ? 2 : (b.unlit ? 1 : 0);
    k.fog = b.fog && k.mode != 2;
    k.shadows = shadows && k.mode == 0;
    return k;
  }

  GLuint Compile(GLenum type, const char* src, std::string* error) {
    GLuint s = glCreateShader(type);
    glShaderSource(s, 1, &src, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048];
      glGetShaderInfoLog(s, sizeof log, nullptr, log);
      if (error) *error = std::string("OpenGL: shader compile failed: ") + log;
      glDeleteShader(s);
      return 0;
    }
    return s;
  }

  GLuint Link(const char* vs_src, const char* fs_src, std::vector<const char*> outputs,
              std::string* error) {
    GLuint vs = Compile(GL_VERTEX_SHADER, vs_src, error);
    GLuint fs = vs ? Compile(GL_FRAGMENT_SHADER, fs_src, error) : 0;
    if (!vs || !fs) return 0;
    GLuint program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    const char* names[] = {"a_pos", "a_normal", "a_uv", "a_color", "a_weights", "a_label"};
    for (GLuint i = 0; i < 6; ++i) glBindAttribLocation(program, i, names[i]);
    for (GLuint i = 0; i < outputs.size(); ++i) glBindFragDataLocation(program, i, outputs[i]);
    glLinkProgram(program);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048];
      glGetProgramInfoLog(program, sizeof log, nullptr, log);
      if (error) *error = std::string("OpenGL: shader link failed: ") + log;
      glDeleteProgram(program);
      return 0;
    }
    return program;
  }

  void Release() {
    for (auto& b : batches_) {
      glDeleteBuffers(1, &b.vbo);
      glDeleteBuffers(1, &b.ibo);
      if (b.lod_ibo) glDeleteBuffers(1, &b.lod_ibo);
    }
    batches_.clear();
    if (!textures_.empty())
      glDeleteTextures(static_cast<GLsizei>(textures_.size()), textures_.data());
    textures_.clear();
    if (shadow_tex_) glDeleteTextures(1, &shadow_tex_);
    shadow_tex_ = 0;
    shadows_ = false;
  }

  void ReleaseTargets() {
    if (fbo_) glDeleteFramebuffers(1, &fbo_);
    if (!rbo_.empty()) glDeleteRenderbuffers(static_cast<GLsizei>(rbo_.size()), rbo_.data());
    fbo_ = 0;
    rbo_.clear();
    target_w_ = target_h_ = 0;
  }

  // Off-screen framebuffer: colour (RGBA8), labels (RGBA8), metric depth (R32F), depth buffer.
  bool EnsureTargets(int W, int H, std::string* error) {
    if (fbo_ && W == target_w_ && H == target_h_) return true;
    ReleaseTargets();
    glGenFramebuffers(1, &fbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    rbo_.assign(4, 0);
    glGenRenderbuffers(4, rbo_.data());
    const GLenum formats[4] = {GL_RGBA8, GL_RGBA8, GL_R32F, GL_DEPTH_COMPONENT24};
    const GLenum attach[4] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2,
                              GL_DEPTH_ATTACHMENT};
    for (int k = 0; k < 4; ++k) {
      glBindRenderbuffer(GL_RENDERBUFFER, rbo_[k]);
      glRenderbufferStorage(GL_RENDERBUFFER, formats[k], W, H);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, attach[k], GL_RENDERBUFFER, rbo_[k]);
    }
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      if (error)
        *error = "OpenGL: off-screen framebuffer incomplete (" + std::to_string(status) + ")";
      ReleaseTargets();
      return false;
    }
    target_w_ = W;
    target_h_ = H;
    return true;
  }

  // The sun does not move, so its shadow map is rendered once per scene and every frame only
  // looks it up.
  bool BuildShadowMap(const RenderScene& scene, std::string* error) {
    const int S = scene.shadow_map_size;
    shadow_mvp_ = SunMatrix(lighting_.sun_direction, scene.shadow_bounds);
    glGenTextures(1, &shadow_tex_);
    glBindTexture(GL_TEXTURE_2D, shadow_tex_);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, S, S, 0, GL_DEPTH_COMPONENT, GL_FLOAT,
                 nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    GLuint fbo = 0;
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, shadow_tex_, 0);
    glDrawBuffer(GL_NONE);
    glReadBuffer(GL_NONE);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      glDeleteFramebuffers(1, &fbo);
      if (error)
        *error = "OpenGL: shadow-map framebuffer incomplete (" + std::to_string(status) + ")";
      return false;
    }
    glViewport(0, 0, S, S);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glClear(GL_DEPTH_BUFFER_BIT);
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.5f, 4.0f);
    glUseProgram(shadow_program_);
    glUniformMatrix4fv(shadow_u_mvp_, 1, GL_FALSE, shadow_mvp_.data());
    glEnableVertexAttribArray(0);
    GLuint tmp_ibo = 0;
    for (GpuBatch& b : batches_) {
      if (!b.casts_shadow) continue;
      glBindBuffer(GL_ARRAY_BUFFER, b.vbo);
      glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                            reinterpret_cast<void*>(offsetof(Vertex, position)));
      if (b.lod.empty()) {
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, b.ibo);
        glDrawElements(GL_TRIANGLES, b.count, GL_UNSIGNED_INT, nullptr);
        continue;
      }
      // The coarsest level casts: finer surfaces drawn later lie on or outside it, so they never
      // fall into their own shadow.
      std::vector<std::uint32_t> idx;
      for (const LodObject& o : b.lod) {
        const int l = o.levels - 1;
        idx.insert(idx.end(), b.all_indices.begin() + o.first_index[l],
                   b.all_indices.begin() + o.first_index[l] + o.index_count[l]);
      }
      if (!tmp_ibo) glGenBuffers(1, &tmp_ibo);
      glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, tmp_ibo);
      glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * 4), idx.data(),
                   GL_STREAM_DRAW);
      glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(idx.size()), GL_UNSIGNED_INT, nullptr);
    }
    glDisableVertexAttribArray(0);
    glDisable(GL_POLYGON_OFFSET_FILL);
    glFinish();
    if (tmp_ibo) glDeleteBuffers(1, &tmp_ibo);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteFramebuffers(1, &fbo);
    return true;
  }

  // OpenCV intrinsics → GL clip space. OpenCV puts pixel centres at integer coordinates, GL at
  // half-integers, hence the +0.5. Image row 0 goes to window row 0, so that glReadPixels returns
  // the picture top row first and no flip is needed.
  static Eigen::Matrix4f ProjectionMatrix(const PinholeCamera& c, double n, double f) {
    Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
    P(0, 0) = 2 * c.fx / c.width;
    P(0, 2) = 1 - 2 * (c.cx + 0.5) / c.width;
    P(1, 1) = -2 * c.fy / c.height;
    P(1, 2) = 1 - 2 * (c.cy + 0.5) / c.height;
    P(2, 2) = -(f + n) / (f - n);
    P(2, 3) = -2 * f * n / (f - n);
    P(3, 2) = -1;
    return P.cast<float>();
  }
  // World → GL eye (x right, y up, z backwards) via the OpenCV camera frame.
  static Eigen::Matrix4f ViewMatrix(const Eigen::Isometry3d& world_from_camera) {
    Eigen::Matrix4d flip = Eigen::Matrix4d::Identity();
    flip(1, 1) = -1;
    flip(2, 2) = -1;
    return (flip * world_from_camera.inverse().matrix()).cast<float>();
  }

  // Index buffer of a LOD batch for this view: the chosen level of each object.
  GLsizei SelectLod(GpuBatch& b, const Eigen::Vector3f& eye, double fy) {
    bool same = b.selected.size() == b.lod.size();
    if (!same) b.selected.assign(b.lod.size(), -1);
    std::vector<int> levels(b.lod.size());
    for (std::size_t k = 0; k < b.lod.size(); ++k) {
      levels[k] = b.lod[k].LevelFor(eye, fy);
      if (levels[k] != b.selected[k]) same = false;
    }
    if (same) return b.lod_count;
    std::vector<std::uint32_t> idx;
    idx.reserve(b.all_indices.size() / 2);
    for (std::size_t k = 0; k < b.lod.size(); ++k) {
      const LodObject& o = b.lod[k];
      const int l = levels[k];
      idx.insert(idx.end(), b.all_indices.begin() + o.first_index[l],
                 b.all_indices.begin() + o.first_index[l] + o.index_count[l]);
    }
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, b.lod_ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * 4), idx.data(),
                 GL_STREAM_DRAW);
    b.selected = std::move(levels);
    b.lod_count = static_cast<GLsizei>(idx.size());
    return b.lod_count;
  }

  // Draws every batch into the bound framebuffer; returns the number of triangles drawn.
  std::size_t Draw(const Eigen::Matrix4f& mvp, const Eigen::Vector3f& eye,
                   const Eigen::Vector4f& depth_row, double fy, int mode) {
    glActiveTexture(GL_TEXTURE4);
    glBindTexture(GL_TEXTURE_2D, shadows_ ? shadow_tex_ : 0);
    const ShaderProgram* current = nullptr;
    auto use = [&](const ShaderProgram* p) {
      if (p == current) return;
      current = p;
      const Uniforms& u = p->u;
      glUseProgram(p->id);
      glUniformMatrix4fv(u.mvp, 1, GL_FALSE, mvp.data());
      glUniform4fv(u.depth_row, 1, depth_row.data());
      for (int k = 0; k < 3; ++k) glUniform1i(u.tex[k], k);
      glUniform1i(u.macro, 3);
      glUniform1i(u.shadow_map, 4);
      glUniformMatrix4fv(u.shadow_mvp, 1, GL_FALSE, shadow_mvp_.data());
      glUniform3fv(u.eye, 1, eye.data());
      glUniform3fv(u.sun_dir, 1, lighting_.sun_direction.data());
      glUniform3fv(u.sun_color, 1, lighting_.sun_color.data());
      glUniform3fv(u.sky_ambient, 1, lighting_.sky_ambient.data());
      glUniform3fv(u.ground_ambient, 1, lighting_.ground_ambient.data());
      glUniform3fv(u.fog_color, 1, lighting_.fog_color.data());
      glUniform1f(u.haze, lighting_.haze);
    };
    const GLsizei stride = sizeof(Vertex);
    for (GLuint i = 0; i < 6; ++i) glEnableVertexAttribArray(i);
    std::size_t triangles = 0;
    for (GpuBatch& b : batches_) {
      GLsizei count = b.count;
      if (!b.lod.empty()) {
        count = SelectLod(b, eye, fy);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, b.lod_ibo);
      } else {
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, b.ibo);
      }
      triangles += static_cast<std::size_t>(count) / 3;
      glBindBuffer(GL_ARRAY_BUFFER, b.vbo);
      glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride,
                            reinterpret_cast<void*>(offsetof(Vertex, position)));
      glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                            reinterpret_cast<void*>(offsetof(Vertex, normal)));
      glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride,
                            reinterpret_cast<void*>(offsetof(Vertex, uv)));
      glVertexAttribPointer(3, 3, GL_FLOAT, GL_FALSE, stride,
                            reinterpret_cast<void*>(offsetof(Vertex, color)));
      glVertexAttribPointer(4, 3, GL_FLOAT, GL_FALSE, stride,
                            reinterpret_cast<void*>(offsetof(Vertex, weights)));
      glVertexAttribPointer(5, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride,
                            reinterpret_cast<void*>(offsetof(Vertex, label)));
      if (mode != 2) {
        for (int k = 0; k < 4; ++k) {
          glActiveTexture(GL_TEXTURE0 + k);
          glBindTexture(GL_TEXTURE_2D, b.textures[k] >= 0 ? textures_[b.textures[k]] : 0);
        }
      }
      const ShaderProgram* p = Variant(KeyFor(b, mode, shadows_), nullptr);
      if (!p) continue;  // every variant of the scene was compiled in SetScene
      use(p);
      glUniform1f(p->u.uv_scale, b.uv_scale);
      if (count > 0) glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr);
    }
    for (GLuint i = 0; i < 6; ++i) glDisableVertexAttribArray(i);
    glFinish();
    return triangles;
  }

  DistortionCache& Distortion(const PinholeCamera& cam) {
    if (dist_.valid && SameCamera(dist_.camera, cam)) return dist_;
    const cv::Matx33d K(cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
    const cv::Mat D = (cv::Mat_<double>(1, 5) << cam.k1, cam.k2, cam.p1, cam.p2, cam.k3);
    std::vector<cv::Point2f> pts;
    pts.reserve(static_cast<std::size_t>(cam.width) * cam.height);
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x)
        pts.emplace_back(static_cast<float>(x), static_cast<float>(y));
    std::vector<cv::Point2f> und;
    // Pinhole pixel (same K) seen by each distorted output pixel.
    cv::undistortPoints(pts, und, K, D, cv::noArray(), K);
    float minx = 0, miny = 0, maxx = static_cast<float>(cam.width - 1),
          maxy = static_cast<float>(cam.height - 1);
    for (const auto& p : und) {
      minx = std::min(minx, p.x);
      miny = std::min(miny, p.y);
      maxx = std::max(maxx, p.x);
      maxy = std::max(maxy, p.y);
    }
    const int ox = static_cast<int>(std::floor(minx)) - 2,
              oy = static_cast<int>(std::floor(miny)) - 2;
    dist_.canvas = cam;
    dist_.canvas.k1 = dist_.canvas.k2 = dist_.canvas.p1 = dist_.canvas.p2 = dist_.canvas.k3 = 0;
    dist_.canvas.cx = cam.cx - ox;
    dist_.canvas.cy = cam.cy - oy;
    dist_.canvas.width = std::min(3 * cam.width, static_cast<int>(std::ceil(maxx)) + 3 - ox);
    dist_.canvas.height = std::min(3 * cam.height, static_cast<int>(std::ceil(maxy)) + 3 - oy);
    dist_.map_x.create(cam.height, cam.width, CV_32FC1);
    dist_.map_y.create(cam.height, cam.width, CV_32FC1);
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        const cv::Point2f& p = und[static_cast<std::size_t>(y) * cam.width + x];
        dist_.map_x.at<float>(y, x) = p.x - ox;
        dist_.map_y.at<float>(y, x) = p.y - oy;
      }
    dist_.camera = cam;
    dist_.valid = true;
    return dist_;
  }

  std::unique_ptr<GlContext> context_;
  std::string describe_;
  std::map<int, ShaderProgram> programs_;
  GLuint shadow_program_ = 0;
  GLint shadow_u_mvp_ = -1;
  std::vector<GLuint> textures_;
  std::vector<GpuBatch> batches_;
  SceneLighting lighting_;
  double infinity_beyond_ = 0;
  GLuint fbo_ = 0;
  std::vector<GLuint> rbo_;
  int target_w_ = 0, target_h_ = 0;
  bool shadows_ = false;
  GLuint shadow_tex_ = 0;
  Eigen::Matrix4f shadow_mvp_ = Eigen::Matrix4f::Identity();
  DistortionCache dist_;
};

}  // namespace

std::unique_ptr<Renderer> CreateOsMesaRenderer(std::string* error) {
  // Keep large buffers on the heap instead of fresh mmaps: with llvmpipe's threads around, every
  // new mapping page-faults and image processing in the same process ran ≈5× slower without this.
  mallopt(M_MMAP_THRESHOLD, 64 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
  auto ctx = OsMesaContext::Create(error);
  if (!ctx) return nullptr;
  auto r = std::make_unique<GlRenderer>(std::move(ctx));
  if (!r->Init(error)) return nullptr;
  return r;
}

}  // namespace terrafis::terrain
