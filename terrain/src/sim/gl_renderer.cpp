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
#include <cstdlib>
#include <cstring>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "terrafis/terrain/renderer.h"

namespace terrafis::terrain {

std::size_t RenderScene::TriangleCount() const {
  std::size_t n = 0;
  for (const auto& b : batches) n += b.indices.size() / 3;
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
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                           OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_COMPAT_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 0, 0};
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

const char* kVertexShader = R"(#version 130
in vec3 a_pos;
in vec3 a_normal;
in vec2 a_uv;
in vec3 a_color;
in vec3 a_weights;
in vec4 a_label;
uniform mat4 u_mvp;
out vec3 v_pos;
out vec3 v_normal;
out vec2 v_uv;
out vec3 v_color;
out vec3 v_weights;
flat out vec4 v_label;
void main() {
  v_pos = a_pos;
  v_normal = a_normal;
  v_uv = a_uv;
  v_color = a_color;
  v_weights = a_weights;
  v_label = a_label;
  gl_Position = u_mvp * vec4(a_pos, 1.0);
}
)";

// Lit mode: Lambert sun + hemispherical sky/ground ambient, textures blended by the vertex weights,
// each ground texture sampled at two scales so that repeats do not show, exponential haze.
const char* kFragmentShader = R"(#version 130
in vec3 v_pos;
in vec3 v_normal;
in vec2 v_uv;
in vec3 v_color;
in vec3 v_weights;
flat in vec4 v_label;
uniform sampler2D u_tex0;
uniform sampler2D u_tex1;
uniform sampler2D u_tex2;
uniform sampler2D u_macro;
uniform int u_ntex;
uniform int u_mode;
uniform bool u_fog;
uniform float u_uv_scale;
uniform vec3 u_eye;
uniform vec3 u_sun_dir;
uniform vec3 u_sun_color;
uniform vec3 u_sky_ambient;
uniform vec3 u_ground_ambient;
uniform vec3 u_fog_color;
uniform float u_haze;
out vec4 frag;
void main() {
  if (u_mode == 2) { frag = v_label; return; }
  vec2 uv = v_uv * u_uv_scale;
  vec3 albedo;
  if (u_ntex == 0) albedo = vec3(1.0);
  else if (u_ntex == 1) albedo = texture(u_tex0, uv).rgb;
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

struct GpuBatch {
  GLuint vbo = 0, ibo = 0;
  GLsizei count = 0;
  int textures[4] = {-1, -1, -1, -1};
  int ntex = 0;
  float uv_scale = 1;
  bool unlit = false, fog = true;
};

struct Uniforms {
  GLint mvp, tex[3], macro, ntex, mode, fog, uv_scale, eye, sun_dir, sun_color, sky_ambient, ground_ambient,
      fog_color, haze;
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
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy && a.cx == b.cx &&
         a.cy == b.cy && a.k1 == b.k1 && a.k2 == b.k2 && a.p1 == b.p1 && a.p2 == b.p2 && a.k3 == b.k3;
}

class GlRenderer : public Renderer {
 public:
  explicit GlRenderer(std::unique_ptr<GlContext> context) : context_(std::move(context)) {}
  ~GlRenderer() override { Release(); }

  bool Init(std::string* error) {
    if (!context_->MakeCurrent(64, 64, error)) return false;
    const char* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    describe_ = context_->Name() + ": " + (renderer ? renderer : "?") + ", OpenGL " + (version ? version : "?");
    program_ = glCreateProgram();
    GLuint vs = Compile(GL_VERTEX_SHADER, kVertexShader, error);
    GLuint fs = vs ? Compile(GL_FRAGMENT_SHADER, kFragmentShader, error) : 0;
    if (!vs || !fs) return false;
    glAttachShader(program_, vs);
    glAttachShader(program_, fs);
    const char* names[] = {"a_pos", "a_normal", "a_uv", "a_color", "a_weights", "a_label"};
    for (GLuint i = 0; i < 6; ++i) glBindAttribLocation(program_, i, names[i]);
    glBindFragDataLocation(program_, 0, "frag");
    glLinkProgram(program_);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(program_, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048];
      glGetProgramInfoLog(program_, sizeof log, nullptr, log);
      if (error) *error = std::string("OpenGL: shader link failed: ") + log;
      return false;
    }
    auto loc = [&](const char* n) { return glGetUniformLocation(program_, n); };
    u_ = {loc("u_mvp"), {loc("u_tex0"), loc("u_tex1"), loc("u_tex2")}, loc("u_macro"), loc("u_ntex"), loc("u_mode"), loc("u_fog"),
          loc("u_uv_scale"), loc("u_eye"), loc("u_sun_dir"), loc("u_sun_color"), loc("u_sky_ambient"),
          loc("u_ground_ambient"), loc("u_fog_color"), loc("u_haze")};
    const char* ext = reinterpret_cast<const char*>(glGetString(GL_EXTENSIONS));
    GLint n_ext = 0;
    glGetIntegerv(GL_NUM_EXTENSIONS, &n_ext);
    for (GLint i = 0; i < n_ext; ++i) {
      const char* e = reinterpret_cast<const char*>(glGetStringi(GL_EXTENSIONS, i));
      if (e && std::strcmp(e, "GL_EXT_texture_filter_anisotropic") == 0) anisotropic_ = true;
    }
    (void)ext;
    glGetError();
    return true;
  }

  std::string Describe() const override { return describe_; }

  bool SetScene(const RenderScene& scene, std::string* error) override {
    if (!context_->MakeCurrent(std::max(width_, 64), std::max(height_, 64), error)) return false;
    Release();
    lighting_ = scene.lighting;
    infinity_beyond_ = scene.infinity_beyond;
    for (const TextureImage& t : scene.textures) {
      GLuint id = 0;
      glGenTextures(1, &id);
      glBindTexture(GL_TEXTURE_2D, id);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, t.width, t.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, t.rgba.data());
      glGenerateMipmap(GL_TEXTURE_2D);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
      // Ground seen at grazing angles stays sharp (and textured for stereo matching).
      if (anisotropic_ && std::getenv("TERRAFIS_ANISO")) glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_MAX_ANISOTROPY_EXT, std::atof(std::getenv("TERRAFIS_ANISO")));
      if (std::getenv("TERRAFIS_LODBIAS")) glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_LOD_BIAS, std::atof(std::getenv("TERRAFIS_LODBIAS")));
      textures_.push_back(id);
    }
    for (const MeshBatch& b : scene.batches) {
      if (b.indices.empty()) continue;
      GpuBatch g;
      glGenBuffers(1, &g.vbo);
      glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(b.vertices.size() * sizeof(Vertex)), b.vertices.data(), GL_STATIC_DRAW);
      glGenBuffers(1, &g.ibo);
      glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ibo);
      glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(b.indices.size() * sizeof(std::uint32_t)), b.indices.data(), GL_STATIC_DRAW);
      g.count = static_cast<GLsizei>(b.indices.size());
      for (int k = 0; k < 3; ++k) {
        g.textures[k] = b.textures[k];
        if (b.textures[k] >= 0) g.ntex = k + 1;
      }
      g.textures[3] = b.macro_texture;
      g.uv_scale = b.uv_scale;
      g.unlit = b.unlit;
      g.fog = b.fog;
      batches_.push_back(g);
    }
    const GLenum err = glGetError();
    if (err != GL_NO_ERROR) {
      if (error) *error = "OpenGL error " + std::to_string(err) + " while uploading the scene";
      return false;
    }
    return true;
  }

  bool Render(const RenderView& view, const RenderRequest& request, RenderOutput* out, std::string* error) override {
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
    if (!context_->MakeCurrent(canvas.width, canvas.height, error)) return false;
    width_ = canvas.width;
    height_ = canvas.height;
    const int W = canvas.width, H = canvas.height;
    glViewport(0, 0, W, H);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);

    const Eigen::Matrix4f mvp = ProjectionMatrix(canvas, view.near_plane, view.far_plane) * ViewMatrix(view.world_from_camera);
    const Eigen::Vector3f eye = view.world_from_camera.translation().cast<float>();

    cv::Mat color, depth, labels;  // canvas-sized, top row first
    if (request.color || request.depth) {
      Draw(mvp, eye, /*mode=*/0);
      if (request.color) color = ReadColor(W, H);
      if (request.depth) depth = ReadDepth(W, H, view.near_plane, view.far_plane);
    }
    if (request.labels) {
      Draw(mvp, eye, /*mode=*/2);
      labels = ReadLabels(W, H);
    }
    const GLenum err = glGetError();
    if (err != GL_NO_ERROR) {
      if (error) *error = "OpenGL error " + std::to_string(err) + " while rendering";
      return false;
    }
    if (dist) {
      if (!color.empty()) cv::remap(color, color, dist->map_x, dist->map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      if (!depth.empty()) cv::remap(depth, depth, dist->map_x, dist->map_y, cv::INTER_NEAREST, cv::BORDER_REPLICATE);
      if (!labels.empty()) cv::remap(labels, labels, dist->map_x, dist->map_y, cv::INTER_NEAREST, cv::BORDER_REPLICATE);
    }
    *out = RenderOutput();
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

  void Release() {
    for (auto& b : batches_) {
      glDeleteBuffers(1, &b.vbo);
      glDeleteBuffers(1, &b.ibo);
    }
    batches_.clear();
    if (!textures_.empty()) glDeleteTextures(static_cast<GLsizei>(textures_.size()), textures_.data());
    textures_.clear();
  }

  // OpenCV intrinsics → GL clip space. OpenCV puts pixel centres at integer coordinates, GL at
  // half-integers, hence the +0.5; rows are flipped because GL's window origin is at the bottom.
  static Eigen::Matrix4f ProjectionMatrix(const PinholeCamera& c, double n, double f) {
    Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
    P(0, 0) = 2 * c.fx / c.width;
    P(0, 2) = 1 - 2 * (c.cx + 0.5) / c.width;
    P(1, 1) = 2 * c.fy / c.height;
    P(1, 2) = 2 * (c.cy + 0.5) / c.height - 1;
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

  void Draw(const Eigen::Matrix4f& mvp, const Eigen::Vector3f& eye, int mode) {
    if (mode == 2) glClearColor(0, 0, 0, 0);  // label 0 = sky
    else glClearColor(lighting_.sky_horizon.x(), lighting_.sky_horizon.y(), lighting_.sky_horizon.z(), 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glUseProgram(program_);
    glUniformMatrix4fv(u_.mvp, 1, GL_FALSE, mvp.data());
    for (int k = 0; k < 3; ++k) glUniform1i(u_.tex[k], k);
    glUniform1i(u_.macro, 3);
    glUniform3fv(u_.eye, 1, eye.data());
    glUniform3fv(u_.sun_dir, 1, lighting_.sun_direction.data());
    glUniform3fv(u_.sun_color, 1, lighting_.sun_color.data());
    glUniform3fv(u_.sky_ambient, 1, lighting_.sky_ambient.data());
    glUniform3fv(u_.ground_ambient, 1, lighting_.ground_ambient.data());
    glUniform3fv(u_.fog_color, 1, lighting_.fog_color.data());
    glUniform1f(u_.haze, lighting_.haze);
    const GLsizei stride = sizeof(Vertex);
    for (GLuint i = 0; i < 6; ++i) glEnableVertexAttribArray(i);
    for (const GpuBatch& b : batches_) {
      glBindBuffer(GL_ARRAY_BUFFER, b.vbo);
      glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, b.ibo);
      glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, position)));
      glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, normal)));
      glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, uv)));
      glVertexAttribPointer(3, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, color)));
      glVertexAttribPointer(4, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, weights)));
      glVertexAttribPointer(5, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride, reinterpret_cast<void*>(offsetof(Vertex, label)));
      if (mode != 2) {
        for (int k = 0; k < 4; ++k) {
          glActiveTexture(GL_TEXTURE0 + k);
          glBindTexture(GL_TEXTURE_2D, b.textures[k] >= 0 ? textures_[b.textures[k]] : 0);
        }
      }
      glUniform1i(u_.ntex, b.ntex);
      glUniform1i(u_.mode, mode == 2 ? 2 : (b.unlit ? 1 : 0));
      glUniform1i(u_.fog, b.fog ? 1 : 0);
      glUniform1f(u_.uv_scale, b.uv_scale);
      glDrawElements(GL_TRIANGLES, b.count, GL_UNSIGNED_INT, nullptr);
    }
    for (GLuint i = 0; i < 6; ++i) glDisableVertexAttribArray(i);
    glFinish();
  }

  // Colour as RGB, rows flipped to top-down (the framebuffer's first row is the bottom one).
  cv::Mat ReadColor(int W, int H) {
    const std::uint8_t* src = context_->ColorBuffer();
    std::vector<std::uint8_t> tmp;
    if (!src) {
      tmp.resize(static_cast<std::size_t>(W) * H * 4);
      glReadPixels(0, 0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, tmp.data());
      src = tmp.data();
    }
    cv::Mat out(H, W, CV_8UC3);
    for (int y = 0; y < H; ++y) {
      const std::uint8_t* s = src + static_cast<std::size_t>(H - 1 - y) * W * 4;
      std::uint8_t* d = out.ptr<std::uint8_t>(y);
      for (int x = 0; x < W; ++x) {
        d[3 * x] = s[4 * x];
        d[3 * x + 1] = s[4 * x + 1];
        d[3 * x + 2] = s[4 * x + 2];
      }
    }
    return out;
  }

  cv::Mat ReadLabels(int W, int H) {
    const std::uint8_t* src = context_->ColorBuffer();
    std::vector<std::uint8_t> tmp;
    if (!src) {
      tmp.resize(static_cast<std::size_t>(W) * H * 4);
      glReadPixels(0, 0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, tmp.data());
      src = tmp.data();
    }
    cv::Mat out(H, W, CV_32SC1);
    for (int y = 0; y < H; ++y) {
      const std::uint8_t* s = src + static_cast<std::size_t>(H - 1 - y) * W * 4;
      auto* d = out.ptr<std::uint32_t>(y);
      // The label's little-endian bytes went in as (r, g, b, a).
      for (int x = 0; x < W; ++x)
        d[x] = static_cast<std::uint32_t>(s[4 * x]) | (static_cast<std::uint32_t>(s[4 * x + 1]) << 8) |
               (static_cast<std::uint32_t>(s[4 * x + 2]) << 16) | (static_cast<std::uint32_t>(s[4 * x + 3]) << 24);
    }
    return out;
  }

  // Depth buffer → metric depth along the optical axis.
  cv::Mat ReadDepth(int W, int H, double n, double f) {
    std::vector<float> raw(static_cast<std::size_t>(W) * H);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glReadPixels(0, 0, W, H, GL_DEPTH_COMPONENT, GL_FLOAT, raw.data());
    cv::Mat out(H, W, CV_32FC1);
    const float inf = std::numeric_limits<float>::infinity();
    const double beyond = infinity_beyond_ > 0 ? infinity_beyond_ : f;
    for (int y = 0; y < H; ++y) {
      const float* s = raw.data() + static_cast<std::size_t>(H - 1 - y) * W;
      float* d = out.ptr<float>(y);
      for (int x = 0; x < W; ++x) {
        if (s[x] >= 1.0f) {
          d[x] = inf;
          continue;
        }
        const double z_ndc = 2.0 * s[x] - 1.0;
        const double z = 2.0 * f * n / (f + n - z_ndc * (f - n));
        d[x] = z >= beyond ? inf : static_cast<float>(z);
      }
    }
    return out;
  }

  DistortionCache& Distortion(const PinholeCamera& cam) {
    if (dist_.valid && SameCamera(dist_.camera, cam)) return dist_;
    const cv::Matx33d K(cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
    const cv::Mat D = (cv::Mat_<double>(1, 5) << cam.k1, cam.k2, cam.p1, cam.p2, cam.k3);
    std::vector<cv::Point2f> pts;
    pts.reserve(static_cast<std::size_t>(cam.width) * cam.height);
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) pts.emplace_back(static_cast<float>(x), static_cast<float>(y));
    std::vector<cv::Point2f> und;
    // Pinhole pixel (same K) seen by each distorted output pixel.
    cv::undistortPoints(pts, und, K, D, cv::noArray(), K);
    float minx = 0, miny = 0, maxx = static_cast<float>(cam.width - 1), maxy = static_cast<float>(cam.height - 1);
    for (const auto& p : und) {
      minx = std::min(minx, p.x);
      miny = std::min(miny, p.y);
      maxx = std::max(maxx, p.x);
      maxy = std::max(maxy, p.y);
    }
    const int ox = static_cast<int>(std::floor(minx)) - 2, oy = static_cast<int>(std::floor(miny)) - 2;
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
  GLuint program_ = 0;
  Uniforms u_{};
  bool anisotropic_ = false;
  std::vector<GLuint> textures_;
  std::vector<GpuBatch> batches_;
  SceneLighting lighting_;
  double infinity_beyond_ = 0;
  int width_ = 0, height_ = 0;
  DistortionCache dist_;
};

}  // namespace

std::unique_ptr<Renderer> CreateOsMesaRenderer(std::string* error) {
  // Keep large buffers on the heap instead of fresh mmaps: with llvmpipe's threads around, every new
  // mapping page-faults and image processing in the same process ran ≈5× slower without this.
  mallopt(M_MMAP_THRESHOLD, 64 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
  auto ctx = OsMesaContext::Create(error);
  if (!ctx) return nullptr;
  auto r = std::make_unique<GlRenderer>(std::move(ctx));
  if (!r->Init(error)) return nullptr;
  return r;
}

}  // namespace terrafis::terrain
