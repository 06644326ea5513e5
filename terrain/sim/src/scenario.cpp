// Scenario files: YAML (yaml-cpp) → Scenario, with `file:line:col: error:` messages for unknown
// keys, wrong types and out-of-range values.
#include "terrafis/sim/scenario.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace terrafis::terrain {
namespace {

// Thrown while walking the YAML tree; carries the position of the offending node.
struct ScenarioError : std::runtime_error {
  ScenarioError(const YAML::Mark& m, const std::string& what) : std::runtime_error(what), mark(m) {}
  YAML::Mark mark;
};

class Reader {
 public:
  explicit Reader(const YAML::Node& node, const std::string& where) : node_(node), where_(where) {
    if (!node_.IsMap()) throw ScenarioError(node_.Mark(), where_ + " must be a mapping");
  }
  ~Reader() = default;

  template <typename T>
  void Get(const char* key, T* value) {
    seen_.insert(key);
    const YAML::Node n = std::as_const(node_)[key];
    if (!n) return;
    try {
      *value = n.as<T>();
    } catch (const YAML::Exception&) {
      throw ScenarioError(n.Mark(), "'" + where_ + "." + key + "' has the wrong type");
    }
  }
  YAML::Node Child(const char* key) {
    seen_.insert(key);
    return std::as_const(node_)[key];
  }
  // Every key of the mapping must have been read: a typo is an error, not silently ignored.
  void Finish() {
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (!seen_.count(key)) {
        throw ScenarioError(kv.first.Mark(), "unknown key '" + key + "' in " + where_);
      }
    }
  }

 private:
  YAML::Node node_;
  std::string where_;
  std::set<std::string> seen_;
};

GroundMaterial ParseMaterial(const YAML::Node& n) {
  const std::string s = n.as<std::string>();
  if (s == "grass") return GroundMaterial::kGrass;
  if (s == "gravel") return GroundMaterial::kGravel;
  if (s == "sand") return GroundMaterial::kSand;
  throw ScenarioError(n.Mark(), "unknown material '" + s + "' (grass, gravel, sand)");
}

ObstacleType ParseObstacleType(const YAML::Node& n) {
  if (!n) throw ScenarioError(n.Mark(), "obstacle without 'type'");
  const std::string s = n.as<std::string>();
  if (s == "box") return ObstacleType::kBox;
  if (s == "cylinder") return ObstacleType::kCylinder;
  if (s == "tree") return ObstacleType::kTree;
  if (s == "wall") return ObstacleType::kWall;
  throw ScenarioError(n.Mark(), "unknown obstacle type '" + s + "' (box, cylinder, tree, wall)");
}

void ReadRegion(Reader& r, const char* key, double region[4]) {
  const YAML::Node n = r.Child(key);
  if (!n) return;
  if (!n.IsSequence() || n.size() != 4) {
    throw ScenarioError(n.Mark(),
                        std::string("'") + key + "' must be [x_min, x_max, y_min, y_max]");
  }
  for (int i = 0; i < 4; ++i) region[i] = n[i].as<double>();
}

void ReadTerrain(const YAML::Node& node, TerrainSpec* t) {
  Reader r(node, "terrain");
  const YAML::Node size = r.Child("size");
  if (size) {
    if (!size.IsSequence() || size.size() != 2) {
      throw ScenarioError(size.Mark(), "'terrain.size' must be [x, y] in metres");
    }
    t->size_x = size[0].as<double>();
    t->size_y = size[1].as<double>();
  }
  r.Get("resolution", &t->resolution);
  r.Get("slope_deg", &t->slope_deg);
  r.Get("slope_azimuth_deg", &t->slope_azimuth_deg);
  r.Get("hill_amplitude", &t->hill_amplitude);
  r.Get("hill_wavelength", &t->hill_wavelength);
  r.Get("bump_amplitude", &t->bump_amplitude);
  r.Get("bump_wavelength", &t->bump_wavelength);
  r.Get("patch_fraction", &t->patch_fraction);
  r.Get("texture_scale", &t->texture_scale);
  if (const YAML::Node m = r.Child("material")) t->material = ParseMaterial(m);
  if (const YAML::Node m = r.Child("patch_material")) t->patch_material = ParseMaterial(m);
  if (const YAML::Node ramps = r.Child("ramps")) {
    for (const auto& rn : ramps) {
      Reader rr(rn, "terrain.ramps[]");
      RampSpec ramp;
      rr.Get("x", &ramp.x);
      rr.Get("y", &ramp.y);
      rr.Get("heading_deg", &ramp.heading_deg);
      rr.Get("length", &ramp.length);
      rr.Get("width", &ramp.width);
      rr.Get("angle_deg", &ramp.angle_deg);
      rr.Finish();
      t->ramps.push_back(ramp);
    }
  }
  r.Finish();
}

void ReadRocks(const YAML::Node& node, RockSpec* s) {
  Reader r(node, "rocks");
  r.Get("density", &s->density);
  r.Get("min_diameter", &s->min_diameter);
  r.Get("max_diameter", &s->max_diameter);
  r.Get("exponent", &s->exponent);
  r.Get("height_ratio", &s->height_ratio);
  r.Get("keep_clear", &s->keep_clear);
  ReadRegion(r, "region", s->region);
  if (const YAML::Node fixed = r.Child("fixed")) {
    for (const auto& fn : fixed) {
      Reader fr(fn, "rocks.fixed[]");
      RockSpec::Fixed f;
      fr.Get("x", &f.x);
      fr.Get("y", &f.y);
      fr.Get("diameter", &f.diameter);
      fr.Get("height", &f.height);
      fr.Finish();
      s->fixed.push_back(f);
    }
  }
  r.Finish();
}

void ReadObstacles(const YAML::Node& node, Scenario* s) {
  if (!node.IsSequence()) throw ScenarioError(node.Mark(), "'obstacles' must be a list");
  for (const auto& on : node) {
    Reader r(on, "obstacles[]");
    if (on["count"]) {
      RandomObstacleSpec ro;
      ro.type = ParseObstacleType(r.Child("type"));
      r.Get("count", &ro.count);
      r.Get("radius_min", &ro.radius_min);
      r.Get("radius_max", &ro.radius_max);
      r.Get("height_min", &ro.height_min);
      r.Get("height_max", &ro.height_max);
      r.Get("min_spacing", &ro.min_spacing);
      r.Get("keep_clear", &ro.keep_clear);
      ReadRegion(r, "region", ro.region);
      r.Finish();
      s->random_obstacles.push_back(ro);
      continue;
    }
    ObstacleSpec o;
    o.type = ParseObstacleType(r.Child("type"));
    r.Get("x", &o.x);
    r.Get("y", &o.y);
    r.Get("yaw_deg", &o.yaw_deg);
    r.Get("size_x", &o.size_x);
    r.Get("size_y", &o.size_y);
    r.Get("radius", &o.radius);
    r.Get("height", &o.height);
    r.Get("x2", &o.x2);
    r.Get("y2", &o.y2);
    r.Get("thickness", &o.thickness);
    r.Finish();
    s->obstacles.push_back(o);
  }
}

void ReadAll(const YAML::Node& root, Scenario* s) {
  Reader r(root, "scenario");
  r.Get("name", &s->name);
  r.Get("description", &s->description);
  r.Get("seed", &s->seed);
  if (const YAML::Node n = r.Child("terrain")) ReadTerrain(n, &s->terrain);
  if (const YAML::Node n = r.Child("rocks")) ReadRocks(n, &s->rocks);
  if (const YAML::Node n = r.Child("obstacles")) ReadObstacles(n, s);
  if (const YAML::Node n = r.Child("lighting")) {
    Reader l(n, "lighting");
    l.Get("sun_elevation_deg", &s->lighting.sun_elevation_deg);
    l.Get("sun_azimuth_deg", &s->lighting.sun_azimuth_deg);
    l.Get("sun_intensity", &s->lighting.sun_intensity);
    l.Get("ambient", &s->lighting.ambient);
    l.Get("haze", &s->lighting.haze);
    l.Get("mars", &s->lighting.mars);
    l.Get("shadows", &s->lighting.shadows);
    l.Finish();
  }
  if (const YAML::Node n = r.Child("backdrop")) {
    Reader b(n, "backdrop");
    b.Get("distance", &s->backdrop.distance);
    b.Get("height", &s->backdrop.height);
    b.Get("enabled", &s->backdrop.enabled);
    b.Finish();
  }
  if (const YAML::Node n = r.Child("camera")) {
    Reader c(n, "camera");
    c.Get("width", &s->camera.width);
    c.Get("height", &s->camera.height);
    c.Get("hfov_deg", &s->camera.hfov_deg);
    c.Get("mount_height", &s->camera.mount_height);
    c.Get("mount_forward", &s->camera.mount_forward);
    c.Get("tilt_deg", &s->camera.tilt_deg);
    c.Get("baseline", &s->camera.baseline);
    c.Get("k1", &s->camera.k1);
    c.Get("k2", &s->camera.k2);
    c.Get("p1", &s->camera.p1);
    c.Get("p2", &s->camera.p2);
    c.Get("k3", &s->camera.k3);
    if (const YAML::Node rigs = c.Child("rigs")) {
      if (!rigs.IsSequence())
        throw ScenarioError(rigs.Mark(), "'camera.rigs' must be a list of {name, yaw_deg}");
      for (const auto& rn : rigs) {
        Reader rr(rn, "camera.rigs[]");
        CameraSpec::Rig rig;
        rr.Get("name", &rig.name);
        rr.Get("yaw_deg", &rig.yaw_deg);
        rr.Finish();
        s->camera.rigs.push_back(rig);
      }
    }
    c.Finish();
  }
  if (const YAML::Node n = r.Child("robot")) {
    Reader b(n, "robot");
    RobotSpec& rb = s->robot;
    const YAML::Node start = b.Child("start");
    if (start) {
      if (!start.IsSequence() || start.size() != 3) {
        throw ScenarioError(start.Mark(), "'robot.start' must be [x, y, yaw_deg]");
      }
      rb.start_x = start[0].as<double>();
      rb.start_y = start[1].as<double>();
      rb.start_yaw_deg = start[2].as<double>();
    }
    b.Get("wheel_base", &rb.wheel_base);
    b.Get("length", &rb.length);
    b.Get("width", &rb.width);
    b.Get("max_speed", &rb.max_speed);
    b.Get("max_turn_rate_deg", &rb.max_turn_rate_deg);
    b.Get("ground_clearance", &rb.ground_clearance);
    b.Get("max_slope_deg", &rb.max_slope_deg);
    b.Get("odometry_noise", &rb.odometry_noise);
    b.Get("imu_attitude_noise_deg", &rb.imu_attitude_noise_deg);
    b.Get("imu_rate_noise_deg", &rb.imu_rate_noise_deg);
    b.Get("imu_rate_bias_deg", &rb.imu_rate_bias_deg);
    b.Finish();
  }
  if (const YAML::Node n = r.Child("goal")) {
    Reader g(n, "goal");
    s->goal.enabled = true;
    g.Get("x", &s->goal.x);
    g.Get("y", &s->goal.y);
    g.Get("radius", &s->goal.radius);
    g.Finish();
  }
  if (const YAML::Node n = r.Child("drive")) {
    Reader d(n, "drive");
    d.Get("frames", &s->drive.frames);
    d.Get("dt", &s->drive.dt);
    d.Get("speed", &s->drive.speed);
    d.Get("turn_rate_deg", &s->drive.turn_rate_deg);
    if (const YAML::Node route = d.Child("route")) {
      for (const auto& p : route) {
        if (!p.IsSequence() || p.size() != 2) {
          throw ScenarioError(p.Mark(), "route points must be [x, y]");
        }
        s->drive.route.emplace_back(p[0].as<double>(), p[1].as<double>());
      }
    }
    d.Finish();
  }
  r.Finish();
}

std::string SourceLine(const std::string& text, int line) {
  std::istringstream in(text);
  std::string l;
  for (int i = 0; i <= line && std::getline(in, l); ++i) {
  }
  return l;
}

std::string Located(const std::string& source, const std::string& text, const YAML::Mark& mark,
                    const std::string& message) {
  if (mark.line < 0) return source + ": error: " + message;
  std::string out = source + ":" + std::to_string(mark.line + 1) + ":" +
                    std::to_string(mark.column + 1) + ": error: " + message;
  out += '\n';
  out += SourceLine(text, mark.line);
  out += '\n';
  out.append(static_cast<std::size_t>(mark.column), ' ');
  out += '^';
  return out;
}

bool Positive(double v) { return std::isfinite(v) && v > 0; }

}  // namespace

bool Scenario::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!Positive(terrain.size_x) || !Positive(terrain.size_y))
    return fail("terrain.size must be > 0");
  if (!Positive(terrain.resolution) || terrain.resolution > terrain.size_x / 2)
    return fail("terrain.resolution must be > 0 and at most half the terrain size");
  if ((terrain.size_x / terrain.resolution) * (terrain.size_y / terrain.resolution) > 4e6)
    return fail("terrain grid too fine (more than 4 million samples)");
  if (std::abs(terrain.slope_deg) >= 60) return fail("terrain.slope_deg must be within ±60");
  if (!Positive(terrain.hill_wavelength) || !Positive(terrain.bump_wavelength))
    return fail("terrain wavelengths must be > 0");
  if (terrain.patch_fraction < 0 || terrain.patch_fraction > 1)
    return fail("terrain.patch_fraction must be in [0, 1]");
  if (!Positive(terrain.texture_scale)) return fail("terrain.texture_scale must be > 0");
  for (const auto& r : terrain.ramps) {
    if (!Positive(r.length) || !Positive(r.width) || std::abs(r.angle_deg) >= 60)
      return fail("ramp length and width must be > 0 and |angle_deg| < 60");
  }
  if (rocks.density < 0 || rocks.density > 20)
    return fail("rocks.density must be in [0, 20] per m²");
  if (!Positive(rocks.min_diameter) || rocks.max_diameter < rocks.min_diameter)
    return fail("rocks need 0 < min_diameter <= max_diameter");
  if (!Positive(rocks.height_ratio) || rocks.height_ratio > 2)
    return fail("rocks.height_ratio must be in (0, 2]");
  for (const auto& o : random_obstacles) {
    if (o.count < 0 || o.count > 10000) return fail("random obstacle count must be in [0, 10000]");
    if (!Positive(o.radius_min) || o.radius_max < o.radius_min || !Positive(o.height_min) ||
        o.height_max < o.height_min)
      return fail(
          "random obstacles need 0 < radius_min <= radius_max, 0 < height_min <= height_max");
  }
  for (const auto& o : obstacles) {
    if (!Positive(o.height)) return fail("obstacle height must be > 0");
    if (o.type == ObstacleType::kBox && (!Positive(o.size_x) || !Positive(o.size_y)))
      return fail("box obstacles need size_x and size_y > 0");
    if ((o.type == ObstacleType::kCylinder || o.type == ObstacleType::kTree) && !Positive(o.radius))
      return fail("cylinder and tree obstacles need radius > 0");
    if (o.type == ObstacleType::kWall &&
        (!Positive(o.thickness) || std::hypot(o.x2 - o.x, o.y2 - o.y) <= 0))
      return fail("walls need distinct end points and thickness > 0");
  }
  if (lighting.sun_elevation_deg <= 0 || lighting.sun_elevation_deg > 90)
    return fail("lighting.sun_elevation_deg must be in (0, 90]");
  if (lighting.haze < 0 || lighting.ambient < 0)
    return fail("lighting haze and ambient must be >= 0");
  if (camera.width < 16 || camera.height < 16 || camera.width > 4096 || camera.height > 4096)
    return fail("camera size must be within 16..4096 pixels");
  if (!(camera.hfov_deg > 1 && camera.hfov_deg < 170))
    return fail("camera.hfov_deg must be in (1, 170)");
  if (!Positive(camera.mount_height) || camera.baseline < 0)
    return fail("camera.mount_height must be > 0 and baseline >= 0");
  if (camera.rigs.size() > 8) return fail("camera.rigs: at most 8 rigs");
  for (std::size_t i = 0; i < camera.rigs.size(); ++i) {
    const CameraSpec::Rig& rig = camera.rigs[i];
    if (!(std::abs(rig.yaw_deg) <= 180))
      return fail("camera.rigs[" + std::to_string(i) + "].yaw_deg must be in [-180, 180]");
    for (std::size_t j = 0; j < i; ++j)
      if (!rig.name.empty() && rig.name == camera.rigs[j].name)
        return fail("camera.rigs: duplicate name '" + rig.name + "'");
  }
  if (!Positive(robot.wheel_base) || !Positive(robot.length) || !Positive(robot.width) ||
      !Positive(robot.max_speed) || !Positive(robot.max_turn_rate_deg))
    return fail("robot dimensions and limits must be > 0");
  if (robot.odometry_noise < 0 || robot.imu_attitude_noise_deg < 0 || robot.imu_rate_noise_deg < 0)
    return fail("robot noise levels must be >= 0");
  if (drive.frames < 0 || drive.frames > 100000 || !Positive(drive.dt))
    return fail("drive.frames must be in [0, 100000] and drive.dt > 0");
  return true;
}

bool ParseScenario(const std::string& yaml_text, const std::string& source, Scenario* scenario,
                   std::string* error) {
  Scenario s;
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    ReadAll(root, &s);
  } catch (const ScenarioError& e) {
    if (error) *error = Located(source, yaml_text, e.mark, e.what());
    return false;
  } catch (const YAML::Exception& e) {
    if (error) *error = Located(source, yaml_text, e.mark, e.msg);
    return false;
  }
  std::string why;
  if (!s.IsValid(&why)) {
    if (error) *error = source + ": error: " + why;
    return false;
  }
  if (s.name.empty()) s.name = std::filesystem::path(source).stem().string();
  *scenario = std::move(s);
  return true;
}

bool LoadScenario(const std::string& path, Scenario* scenario, std::string* error) {
  std::error_code ec;
  std::ifstream in(path, std::ios::binary);
  if (!in || std::filesystem::is_directory(path, ec)) {
    if (error) *error = path + ": error: cannot open scenario file";
    return false;
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  return ParseScenario(buffer.str(), path, scenario, error);
}

std::string ShippedScenarioDir() {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (const char* env = std::getenv("TERRAFIS_SCENARIO_DIR"); env && *env) return env;
  // An installed binary finds the scenarios installed beside it (relocatable prefix).
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = exe.parent_path().parent_path() / "share" / "terrafis" / "scenarios";
    if (fs::is_directory(beside, ec)) return beside.string();
  }
  if (fs::is_directory(TERRAFIS_TERRAIN_INSTALLED_SCENARIO_DIR, ec))
    return TERRAFIS_TERRAIN_INSTALLED_SCENARIO_DIR;
  return TERRAFIS_TERRAIN_SCENARIO_DIR;
}

std::string ResolveScenarioPath(const std::string& name_or_path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_regular_file(name_or_path, ec)) return name_or_path;
  const fs::path shipped = fs::path(ShippedScenarioDir()) / (name_or_path + ".yaml");
  if (fs::is_regular_file(shipped, ec)) return shipped.string();
  return name_or_path;
}

CameraRig CameraRigFromSpec(const CameraSpec& s) {
  CameraRig r;
  r.camera = PinholeCamera::FromHorizontalFov(s.width, s.height, s.hfov_deg);
  r.camera.k1 = s.k1;
  r.camera.k2 = s.k2;
  r.camera.p1 = s.p1;
  r.camera.p2 = s.p2;
  r.camera.k3 = s.k3;
  r.baseline = s.baseline;
  r.mount_height = s.mount_height;
  r.mount_forward = s.mount_forward;
  r.tilt_deg = s.tilt_deg;
  if (!s.rigs.empty()) {
    r.yaw_deg = s.rigs.front().yaw_deg;
    r.name = s.rigs.front().name;
  }
  return r;
}

std::vector<CameraRig> CameraRigsFromSpec(const CameraSpec& s) {
  std::vector<CameraRig> rigs;
  CameraRig base = CameraRigFromSpec(s);
  if (s.rigs.empty()) return {base};
  for (const CameraSpec::Rig& spec : s.rigs) {
    CameraRig r = base;
    r.yaw_deg = spec.yaw_deg;
    r.name = spec.name;
    rigs.push_back(r);
  }
  return rigs;
}

}  // namespace terrafis::terrain
