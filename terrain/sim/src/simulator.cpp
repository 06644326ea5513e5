// The simulator: world + robot + camera rig + renderer, per-frame ground truth, route following and
// the `terrafis sim render` job.
#include "terrafis/sim/simulator.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>

#include "scene_builder.h"
#include "terrafis/terrain/atomic_file.h"

namespace terrafis::terrain {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

// Least-squares plane z = a x + b y + c through points; slope in degrees, NaN if under-determined.
double PlaneSlopeDeg(const std::vector<Eigen::Vector3d>& pts) {
  if (pts.size() < 3) return std::numeric_limits<double>::quiet_NaN();
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  for (const auto& p : pts) {
    const Eigen::Vector3d q(p.x() - mean.x(), p.y() - mean.y(), 1);
    A += q * q.transpose();
    rhs += q * (p.z() - mean.z());
  }
  const Eigen::Vector3d s = A.ldlt().solve(rhs);
  if (!s.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  return std::atan(std::hypot(s.x(), s.y())) / kDeg;
}

}  // namespace

bool SimulatorOptions::IsValid(std::string* why) const {
  if (!(truth_range > 0)) {
    if (why) *why = "truth_range must be > 0";
    return false;
  }
  return true;
}

struct Simulator::Impl {
  World world;
  std::unique_ptr<Robot> robot;
  CameraRig rig;
  std::vector<CameraRig> rigs;  // rigs[0] == rig
  SimulatorOptions options;
  std::unique_ptr<Renderer> renderer;
  RenderScene scene;  // kept for the level-of-detail triangle counts (geometry only on the CPU)
  std::size_t triangles = 0;
  int frame = 0;
  bool collided_since_render = false;
};

Simulator::Simulator() : impl_(std::make_unique<Impl>()) {}
Simulator::~Simulator() = default;

std::unique_ptr<Simulator> Simulator::Create(const Scenario& scenario, std::uint64_t seed,
                                             const SimulatorOptions& options, std::string* error) {
  auto renderer = CreateOsMesaRenderer(error);
  if (!renderer) return nullptr;
  return CreateWithRenderer(scenario, seed, options, std::move(renderer), error);
}

std::unique_ptr<Simulator> Simulator::CreateWithRenderer(const Scenario& scenario,
                                                         std::uint64_t seed,
                                                         const SimulatorOptions& options,
                                                         std::unique_ptr<Renderer> renderer,
                                                         std::string* error) {
  std::string why;
  if (!options.IsValid(&why)) {
    if (error) *error = why;
    return nullptr;
  }
  std::unique_ptr<Simulator> sim(new Simulator);
  Impl& m = *sim->impl_;
  if (!World::Build(scenario, seed, &m.world, error)) return nullptr;
  m.options = options;
  m.rigs = CameraRigsFromSpec(scenario.camera);
  m.rig = m.rigs.front();
  m.robot = std::make_unique<Robot>(scenario.robot, &m.world, seed);
  m.renderer = std::move(renderer);
  RenderScene scene = detail::BuildRenderScene(m.world);
  m.triangles = scene.TriangleCount();
  if (!m.renderer->SetScene(scene, error)) return nullptr;
  // Only the LOD bookkeeping is needed later; drop the textures and vertex data.
  scene.textures.clear();
  for (MeshBatch& b : scene.batches) {
    if (b.lod_objects.empty()) {
      const std::size_t n = b.indices.size();
      b.indices.assign(n, 0);
    }
    b.vertices.clear();
  }
  m.scene = std::move(scene);
  return sim;
}

StepResult Simulator::Step(const DriveCommand& command, double dt) {
  const StepResult r = impl_->robot->Step(command, dt);
  if (r.collided) impl_->collided_since_render = true;
  return r;
}

const World& Simulator::world() const { return impl_->world; }
Robot& Simulator::robot() { return *impl_->robot; }
const CameraRig& Simulator::rig() const { return impl_->rig; }
int Simulator::rig_count() const { return static_cast<int>(impl_->rigs.size()); }
const CameraRig& Simulator::rig(int index) const { return impl_->rigs.at(index); }
Renderer& Simulator::renderer() { return *impl_->renderer; }
std::size_t Simulator::triangle_count() const { return impl_->triangles; }
std::size_t Simulator::drawn_triangle_count() const {
  return impl_->scene.TrianglesDrawn(ViewFor(0));
}
std::size_t Simulator::TrianglesDrawnFor(const RenderView& view) const {
  return impl_->scene.TrianglesDrawn(view);
}
std::unique_ptr<Renderer> Simulator::ReleaseRenderer() { return std::move(impl_->renderer); }
int Simulator::frame_index() const { return impl_->frame; }

RenderView Simulator::ViewFor(int index) const { return ViewForRig(0, index); }

RenderView Simulator::ViewForRig(int rig, int camera) const {
  const CameraRig& r = impl_->rigs.at(rig);
  RenderView v;
  v.camera = r.camera;
  v.world_from_camera = impl_->robot->pose().WorldFromBody() * r.BodyFromCamera(camera);
  return v;
}

bool Simulator::Render(Frame* frame, std::string* error) {
  if (!impl_->renderer) {
    if (error) *error = "the simulator's renderer was released";
    return false;
  }
  if (!RenderRig(0, frame, error)) return false;
  ++impl_->frame;
  impl_->collided_since_render = false;
  return true;
}

bool Simulator::RenderRigs(std::vector<Frame>* frames, std::string* error) {
  if (!impl_->renderer) {
    if (error) *error = "the simulator's renderer was released";
    return false;
  }
  frames->assign(impl_->rigs.size(), Frame());
  for (int k = 0; k < rig_count(); ++k)
    if (!RenderRig(k, &(*frames)[k], error)) return false;
  ++impl_->frame;
  impl_->collided_since_render = false;
  return true;
}

bool Simulator::RenderRig(int rig, Frame* frame, std::string* error) {
  Impl& m = *impl_;
  const CameraRig& cam_rig = m.rigs[rig];
  RenderRequest req;
  req.color = true;
  req.depth = m.options.depth;
  req.labels = m.options.labels;
  const int views = (cam_rig.IsStereo() && m.options.right_view) ? 2 : 1;
  *frame = Frame();
  for (int i = 0; i < views; ++i) {
    RenderRequest r = req;
    if (i == 1) r.depth = r.labels = false;  // truth comes from the left view
    if (!m.renderer->Render(ViewForRig(rig, i), r, &frame->views[i], error)) return false;
  }
  FrameTruth& t = frame->truth;
  t.rig = rig;
  t.frame = m.frame;
  t.time = m.robot->time();
  t.pose = m.robot->pose();
  t.odometry = m.robot->odometry();
  t.imu = m.robot->imu();
  for (int i = 0; i < 2; ++i) t.world_from_camera[i] = ViewForRig(rig, i).world_from_camera;
  t.slope_under_robot_deg =
      std::acos(std::clamp(std::cos(t.pose.pitch) * std::cos(t.pose.roll), -1.0, 1.0)) / kDeg;
  t.collided = m.collided_since_render;
  t.obstacle_clearance = m.world.ClearanceTo(t.pose.x, t.pose.y) - m.robot->FootprintRadius();

  const RenderOutput& left = frame->views[0];
  const PinholeCamera& cam = cam_rig.camera;
  // Visible ground within range → world points → plane fits for the whole view and each third.
  if (!left.depth.depth.empty() && !left.labels.labels.empty()) {
    std::vector<Eigen::Vector3d> all, sector[3];
    const Eigen::Isometry3d& wc = t.world_from_camera[0];
    const int step = 4;
    for (int y = 0; y < left.depth.height; y += step) {
      for (int x = 0; x < left.depth.width; x += step) {
        const std::uint32_t lab = left.labels.At(x, y);
        if (LabelImage::ClassOf(lab) != PixelClass::kGround) continue;
        const float z = left.depth.At(x, y);
        if (!std::isfinite(z)) continue;
        const Eigen::Vector3d pc = cam.PixelRay(x, y) * z;
        if (pc.norm() > m.options.truth_range) continue;
        const Eigen::Vector3d pw = wc * pc;
        all.push_back(pw);
        sector[std::min(2, 3 * x / left.depth.width)].push_back(pw);
      }
    }
    t.view_slope_deg =
        all.size() >= 200 ? PlaneSlopeDeg(all) : std::numeric_limits<double>::quiet_NaN();
    for (int s = 0; s < 3; ++s) {
      t.sector_ground_points[s] = static_cast<int>(sector[s].size());
      t.sector_slope_deg[s] = sector[s].size() >= 200 ? PlaneSlopeDeg(sector[s])
                                                      : std::numeric_limits<double>::quiet_NaN();
    }
    // Visible rocks: pixel counts and boxes from the label image.
    std::vector<int> slot(m.world.rocks().size(), -1);
    for (int y = 0; y < left.labels.height; ++y) {
      for (int x = 0; x < left.labels.width; ++x) {
        const std::uint32_t lab = left.labels.At(x, y);
        if (LabelImage::ClassOf(lab) != PixelClass::kRock) continue;
        const std::uint32_t idx = LabelImage::IndexOf(lab);
        if (idx >= slot.size()) continue;
        if (slot[idx] < 0) {
          slot[idx] = static_cast<int>(t.rocks.size());
          RockTruth r;
          r.index = static_cast<int>(idx);
          const Rock& rock = m.world.rocks()[idx];
          r.diameter = rock.diameter;
          r.height = rock.height;
          r.distance = (rock.position - wc.translation()).norm();
          r.bbox[0] = r.bbox[2] = x;
          r.bbox[1] = r.bbox[3] = y;
          t.rocks.push_back(r);
        }
        RockTruth& r = t.rocks[slot[idx]];
        ++r.pixels;
        r.bbox[0] = std::min(r.bbox[0], x);
        r.bbox[1] = std::min(r.bbox[1], y);
        r.bbox[2] = std::max(r.bbox[2], x);
        r.bbox[3] = std::max(r.bbox[3], y);
      }
    }
    std::sort(t.rocks.begin(), t.rocks.end(),
              [](const RockTruth& a, const RockTruth& b) { return a.index < b.index; });
  }
  return true;
}

DriveCommand FollowRoute(const Pose& pose, const std::vector<std::pair<double, double>>& route,
                         double speed, double max_turn_rate, std::size_t* next, double lookahead,
                         double tolerance) {
  while (*next < route.size()) {
    const auto [wx, wy] = route[*next];
    const double d = std::hypot(wx - pose.x, wy - pose.y);
    const bool last = *next + 1 == route.size();
    if (d > (last ? tolerance : lookahead)) break;
    ++*next;
  }
  if (*next >= route.size()) return {};
  const auto [wx, wy] = route[*next];
  const double heading = std::atan2(wy - pose.y, wx - pose.x);
  double err = heading - pose.yaw;
  while (err > std::numbers::pi) err -= 2 * std::numbers::pi;
  while (err < -std::numbers::pi) err += 2 * std::numbers::pi;
  // Pure pursuit: curvature 2 sin(err) / L; slow down for sharp turns.
  const double L = std::max(lookahead, std::hypot(wx - pose.x, wy - pose.y));
  double v = speed * std::max(0.2, std::cos(err));
  double w = std::clamp(2 * v * std::sin(err) / L, -max_turn_rate, max_turn_rate);
  if (std::abs(err) > std::numbers::pi / 2) {
    v = 0;
    w = err > 0 ? max_turn_rate : -max_turn_rate;
  }
  return {v, w};
}

namespace {
nlohmann::json PoseJson(const Pose& p) {
  return {{"x", p.x},
          {"y", p.y},
          {"z", p.z},
          {"yaw_deg", p.yaw / kDeg},
          {"pitch_deg", p.pitch / kDeg},
          {"roll_deg", p.roll / kDeg}};
}
nlohmann::json NumberOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
nlohmann::json MatrixJson(const Eigen::Isometry3d& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  return rows;
}
}  // namespace

std::string FrameTruthJson(const FrameTruth& t) {
  nlohmann::json j;
  j["frame"] = t.frame;
  j["time"] = t.time;
  j["pose"] = PoseJson(t.pose);
  j["odometry"] = PoseJson(t.odometry);
  j["imu"] = {{"roll_deg", t.imu.roll / kDeg},
              {"pitch_deg", t.imu.pitch / kDeg},
              {"yaw_deg", t.imu.yaw / kDeg},
              {"roll_rate_dps", t.imu.roll_rate / kDeg},
              {"pitch_rate_dps", t.imu.pitch_rate / kDeg},
              {"yaw_rate_dps", t.imu.yaw_rate / kDeg}};
  j["world_from_camera"] = MatrixJson(t.world_from_camera[0]);
  j["world_from_camera_right"] = MatrixJson(t.world_from_camera[1]);
  j["slope_under_robot_deg"] = t.slope_under_robot_deg;
  j["view_slope_deg"] = NumberOrNull(t.view_slope_deg);
  j["sector_slope_deg"] = {NumberOrNull(t.sector_slope_deg[0]), NumberOrNull(t.sector_slope_deg[1]),
                           NumberOrNull(t.sector_slope_deg[2])};
  j["sector_ground_points"] = t.sector_ground_points;
  j["collided"] = t.collided;
  j["obstacle_clearance"] = NumberOrNull(t.obstacle_clearance);
  j["rig"] = t.rig;
  nlohmann::json rocks = nlohmann::json::array();
  for (const RockTruth& r : t.rocks)
    rocks.push_back({{"index", r.index},
                     {"diameter", r.diameter},
                     {"height", r.height},
                     {"distance", r.distance},
                     {"pixels", r.pixels},
                     {"bbox", {r.bbox[0], r.bbox[1], r.bbox[2], r.bbox[3]}}});
  j["rocks"] = rocks;
  return j.dump();
}

std::string WorldJson(const World& w) {
  nlohmann::json j;
  const Scenario& s = w.scenario();
  j["scenario"] = s.name;
  j["seed"] = w.seed();
  j["terrain"] = {{"x_min", w.grid_x0()},
                  {"y_min", w.grid_y0()},
                  {"x_max", w.grid_x0() + w.grid_nx() * w.resolution()},
                  {"y_max", w.grid_y0() + w.grid_ny() * w.resolution()},
                  {"resolution", w.resolution()}};
  nlohmann::json rocks = nlohmann::json::array();
  for (const Rock& r : w.rocks())
    rocks.push_back({r.position.x(), r.position.y(), r.position.z(), r.diameter, r.height});
  j["rocks_columns"] = {"x", "y", "z", "diameter", "height"};
  j["rocks"] = rocks;
  nlohmann::json obs = nlohmann::json::array();
  static const char* names[] = {"box", "cylinder", "tree", "wall"};
  for (const Obstacle& o : w.obstacles())
    obs.push_back({{"type", names[static_cast<int>(o.type)]},
                   {"x", o.center.x()},
                   {"y", o.center.y()},
                   {"yaw_deg", o.yaw / kDeg},
                   {"half_x", o.half_x},
                   {"half_y", o.half_y},
                   {"radius", o.radius},
                   {"height", o.height}});
  j["obstacles"] = obs;
  if (s.goal.enabled) j["goal"] = {{"x", s.goal.x}, {"y", s.goal.y}, {"radius", s.goal.radius}};
  nlohmann::json route = nlohmann::json::array();
  for (const auto& [x, y] : s.drive.route) route.push_back({x, y});
  j["route"] = route;
  return j.dump(1);
}

bool RenderJobOptions::IsValid(std::string* why) const {
  if (scenario.empty() || out_dir.empty()) {
    if (why) *why = "a scenario and an output directory are required";
    return false;
  }
  if (frames < -1 || frames > 100000) {
    if (why) *why = "frames must be in [0, 100000]";
    return false;
  }
  return true;
}

bool RunRenderJob(const RenderJobOptions& o, std::string* summary, std::string* error) {
  namespace fs = std::filesystem;
  std::string why;
  if (!o.IsValid(&why)) {
    if (error) *error = why;
    return false;
  }
  Scenario sc;
  if (!LoadScenario(ResolveScenarioPath(o.scenario), &sc, error)) return false;
  const std::uint64_t seed = o.seed ? o.seed : sc.seed;
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) {
    if (error) *error = o.out_dir + ": cannot create directory: " + ec.message();
    return false;
  }
  SimulatorOptions so;
  so.depth = true;
  so.labels = true;
  auto sim = Simulator::Create(sc, seed, so, error);
  if (!sim) return false;
  // Several rigs: every file name starts with the rig's name (rig0_, rig1_, ... when unnamed);
  // calibration.yaml stays the first rig's.
  const int rigs = sim->rig_count();
  std::vector<std::string> prefix(rigs);
  if (rigs > 1)
    for (int k = 0; k < rigs; ++k)
      prefix[k] = (sim->rig(k).name.empty() ? "rig" + std::to_string(k) : sim->rig(k).name) + "_";
  const fs::path dir(o.out_dir);
  if (!sim->rig().WriteCalibration((dir / "calibration.yaml").string(), error)) return false;
  if (rigs > 1)
    for (int k = 0; k < rigs; ++k)
      if (!sim->rig(k).WriteCalibration((dir / (prefix[k] + "calibration.yaml")).string(), error))
        return false;
  if (!WriteFileAtomically((dir / "world.json").string(), WorldJson(sim->world()), error))
    return false;
  const int frames = o.frames >= 0 ? o.frames : sc.drive.frames;
  std::vector<std::string> truth(rigs);
  std::size_t next = 0;
  int collisions = 0;
  char name[64];
  std::vector<Frame> rig_frames;
  for (int f = 0; f < frames; ++f) {
    if (!sim->RenderRigs(&rig_frames, error)) return false;
    for (int k = 0; k < rigs; ++k) {
      const Frame& frame = rig_frames[k];
      const std::string& p = prefix[k];
      std::snprintf(name, sizeof name, "left_%06d.png", f);
      if (!WritePng(frame.views[0].color, (dir / (p + name)).string(), error)) return false;
      if (!frame.views[1].color.Empty()) {
        std::snprintf(name, sizeof name, "right_%06d.png", f);
        if (!WritePng(frame.views[1].color, (dir / (p + name)).string(), error)) return false;
      }
      if (o.write_depth) {
        std::snprintf(name, sizeof name, "depth_%06d.png", f);
        if (!WriteDepthPng(frame.views[0].depth, (dir / (p + name)).string(), error)) return false;
      }
      if (o.write_labels) {
        // Rock mask: 16-bit, rock index + 1 per pixel (0 = no rock).
        std::snprintf(name, sizeof name, "rocks_%06d.png", f);
        if (!WriteInstanceMaskPng(frame.views[0].labels, PixelClass::kRock,
                                  (dir / (p + name)).string(), error))
          return false;
      }
      truth[k] += FrameTruthJson(frame.truth) + "\n";
    }
    DriveCommand cmd{sc.drive.speed, sc.drive.turn_rate_deg * kDeg};
    if (!sc.drive.route.empty()) {
      cmd = FollowRoute(sim->robot().pose(), sc.drive.route, sc.drive.speed,
                        sc.robot.max_turn_rate_deg * kDeg, &next);
    }
    if (sim->Step(cmd, sc.drive.dt).collided) ++collisions;
  }
  for (int k = 0; k < rigs; ++k)
    if (!WriteFileAtomically((dir / (prefix[k] + "truth.jsonl")).string(), truth[k], error))
      return false;
  if (summary) {
    *summary = "rendered " + std::to_string(frames) + " frames of '" + sc.name + "' (seed " +
               std::to_string(seed) + ", " + std::to_string(sim->triangle_count()) +
               " triangles, " + std::to_string(sim->world().rocks().size()) + " rocks, " +
               std::to_string(sim->world().obstacles().size()) + " obstacles, " +
               std::to_string(collisions) + " blocked steps) into " + o.out_dir;
  }
  return true;
}

}  // namespace terrafis::terrain
