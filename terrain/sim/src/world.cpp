// World generation from a scenario and seed: heightfield (slope, hills, bumps, ramps), ground-cover
// map, rock field with a power-law size distribution, obstacles; and the queries the robot and the
// ground truth need (support height, collisions, clearance).
#include "terrafis/sim/world.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "noise.h"

namespace terrafis::terrain {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Portable uniform draws (std distributions differ between standard libraries).
class Rand {
 public:
  explicit Rand(std::uint64_t seed) : rng_(seed) {}
  double Uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }
  double Uniform(double a, double b) { return a + (b - a) * Uniform(); }
  std::uint32_t Bits() { return static_cast<std::uint32_t>(rng_() >> 32); }

 private:
  std::mt19937_64 rng_;
};

// Ground height before triangulation.
double AnalyticHeight(const TerrainSpec& t, std::uint32_t seed, double x, double y) {
  const double a = t.slope_azimuth_deg * kDeg;
  double h = std::tan(t.slope_deg * kDeg) * (x * std::cos(a) + y * std::sin(a));
  if (t.hill_amplitude != 0) {
    h += t.hill_amplitude * detail::Fbm(static_cast<float>(x / t.hill_wavelength),
                                        static_cast<float>(y / t.hill_wavelength), 4, seed);
  }
  if (t.bump_amplitude != 0) {
    h += t.bump_amplitude * detail::Fbm(static_cast<float>(x / t.bump_wavelength),
                                        static_cast<float>(y / t.bump_wavelength), 3, seed + 77u, 0,
                                        0.45f);
  }
  for (const RampSpec& r : t.ramps) {
    const double c = std::cos(r.heading_deg * kDeg), s = std::sin(r.heading_deg * kDeg);
    const double u = (x - r.x) * c + (y - r.y) * s;   // along the ramp
    const double w = -(x - r.x) * s + (y - r.y) * c;  // across
    // Up over [0, L], a 2 m plateau, down again; soft 1 m shoulders on the sides.
    const double top = r.length * std::tan(r.angle_deg * kDeg);
    double along = 0;
    if (u > 0 && u <= r.length)
      along = u / r.length;
    else if (u > r.length && u <= r.length + 2)
      along = 1;
    else if (u > r.length + 2 && u < 2 * r.length + 2)
      along = 1 - (u - r.length - 2) / r.length;
    const double side =
        detail::Smoothstep(static_cast<float>(r.width / 2 + 1), static_cast<float>(r.width / 2),
                           static_cast<float>(std::abs(w)));
    h += top * along * side;
  }
  return h;
}

}  // namespace

class WorldBuilder {
 public:
  static bool Build(const Scenario& sc, std::uint64_t seed, World* w, std::string* error) {
    std::string why;
    if (!sc.IsValid(&why)) {
      if (error) *error = why;
      return false;
    }
    *w = World();
    w->scenario_ = sc;
    w->seed_ = seed;
    const auto s32 = static_cast<std::uint32_t>(seed ^ (seed >> 32));
    const TerrainSpec& t = sc.terrain;
    w->res_ = t.resolution;
    w->nx_ = std::max(2, static_cast<int>(std::ceil(t.size_x / t.resolution)));
    w->ny_ = std::max(2, static_cast<int>(std::ceil(t.size_y / t.resolution)));
    w->x0_ = -0.5 * w->nx_ * w->res_;
    w->y0_ = -0.5 * w->ny_ * w->res_;
    const std::size_t n = static_cast<std::size_t>(w->nx_ + 1) * (w->ny_ + 1);
    w->heights_.resize(n);
    std::vector<float> cover(n);
    for (int j = 0; j <= w->ny_; ++j) {
      for (int i = 0; i <= w->nx_; ++i) {
        const double x = w->x0_ + i * w->res_, y = w->y0_ + j * w->res_;
        const std::size_t k = static_cast<std::size_t>(j) * (w->nx_ + 1) + i;
        w->heights_[k] = AnalyticHeight(t, s32, x, y);
        cover[k] =
            detail::Fbm(static_cast<float>(x / 7.0), static_cast<float>(y / 7.0), 4, s32 + 991u);
      }
    }
    // Patch threshold from the noise's own quantile, so the covered share is exactly as asked.
    std::vector<float> sorted = cover;
    const std::size_t q =
        std::min(n - 1, static_cast<std::size_t>((1.0 - t.patch_fraction) * (n - 1)));
    std::nth_element(sorted.begin(), sorted.begin() + q, sorted.end());
    const float threshold =
        t.patch_fraction <= 0 ? 2.0f : (t.patch_fraction >= 1 ? -2.0f : sorted[q]);
    w->materials_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const float p = detail::Smoothstep(threshold - 0.04f, threshold + 0.04f, cover[k]);
      Eigen::Vector3f m = Eigen::Vector3f::Zero();
      m[static_cast<int>(t.material)] += 1 - p;
      m[static_cast<int>(t.patch_material)] += p;
      w->materials_[k] = m;
    }

    Rand rand(seed * 0x9E3779B97F4A7C15ULL + 12345);
    const RobotSpec& rb = sc.robot;
    auto near_start = [&](double x, double y, double r) {
      return std::hypot(x - rb.start_x, y - rb.start_y) < r;
    };
    auto near_goal = [&](double x, double y, double r) {
      return sc.goal.enabled && std::hypot(x - sc.goal.x, y - sc.goal.y) < r + sc.goal.radius;
    };

    // Obstacles: fixed ones first, then the random ones with spacing.
    for (const ObstacleSpec& o : sc.obstacles) w->obstacles_.push_back(MakeObstacle(*w, o));
    for (const RandomObstacleSpec& ro : sc.random_obstacles) {
      double reg[4];
      Region(*w, ro.region, 1.0, reg);
      int placed = 0;
      for (int attempt = 0; attempt < ro.count * 200 && placed < ro.count; ++attempt) {
        ObstacleSpec o;
        o.type = ro.type;
        o.x = rand.Uniform(reg[0], reg[1]);
        o.y = rand.Uniform(reg[2], reg[3]);
        o.radius = rand.Uniform(ro.radius_min, ro.radius_max);
        o.size_x = 2 * o.radius * rand.Uniform(0.8, 1.6);
        o.size_y = 2 * o.radius * rand.Uniform(0.8, 1.6);
        o.height = rand.Uniform(ro.height_min, ro.height_max);
        o.yaw_deg = rand.Uniform(0, 180);
        const double extent =
            o.type == ObstacleType::kBox ? 0.5 * std::hypot(o.size_x, o.size_y) : o.radius;
        if (near_start(o.x, o.y, ro.keep_clear + extent) || near_goal(o.x, o.y, extent)) continue;
        if (w->ClearanceTo(o.x, o.y) < ro.min_spacing + extent) continue;
        w->obstacles_.push_back(MakeObstacle(*w, o));
        ++placed;
      }
    }

    // Rocks: expected count = density × area; diameters by inverse CDF of the power law.
    const RockSpec& rs = sc.rocks;
    double reg[4];
    Region(*w, rs.region, 0.5, reg);
    const double area = (reg[1] - reg[0]) * (reg[3] - reg[2]);
    const int count = static_cast<int>(std::lround(rs.density * area));
    auto diameter = [&](double u) {
      const double a = rs.min_diameter, b = rs.max_diameter, e = 1 - rs.exponent;
      if (std::abs(e) < 1e-9) return a * std::pow(b / a, u);
      return std::pow(std::pow(a, e) + u * (std::pow(b, e) - std::pow(a, e)), 1 / e);
    };
    auto add_rock = [&](double x, double y, double d, double h) {
      Rock r;
      r.position = {x, y, w->GroundHeight(x, y)};
      r.diameter = d;
      r.height = h;
      r.yaw = rand.Uniform(0, std::numbers::pi);
      r.elongation = rand.Uniform(0.75, 1.3);
      r.shape_seed = rand.Bits();
      w->rocks_.push_back(r);
    };
    for (const auto& f : rs.fixed) add_rock(f.x, f.y, f.diameter, f.height);
    for (int k = 0, attempts = 0; k < count && attempts < count * 20; ++attempts) {
      const double x = rand.Uniform(reg[0], reg[1]), y = rand.Uniform(reg[2], reg[3]);
      const double d = diameter(rand.Uniform());
      const double h = d * rs.height_ratio * rand.Uniform(0.75, 1.25);
      if (near_start(x, y, rs.keep_clear) || w->ClearanceTo(x, y) < d) continue;
      add_rock(x, y, d, h);
      ++k;
    }
    // Lookup grid over the terrain, 1 m cells; a rock is listed in every cell its disc touches.
    w->rock_cells_x_ = static_cast<int>(std::ceil(w->nx_ * w->res_)) + 1;
    w->rock_cells_y_ = static_cast<int>(std::ceil(w->ny_ * w->res_)) + 1;
    w->rock_cells_.assign(static_cast<std::size_t>(w->rock_cells_x_) * w->rock_cells_y_, {});
    for (int idx = 0; idx < static_cast<int>(w->rocks_.size()); ++idx) {
      const Rock& r = w->rocks_[idx];
      const double rad = 0.5 * r.diameter * 1.3;
      const int i0 = std::max(0, static_cast<int>(std::floor(r.position.x() - rad - w->x0_)));
      const int i1 = std::min(w->rock_cells_x_ - 1,
                              static_cast<int>(std::floor(r.position.x() + rad - w->x0_)));
      const int j0 = std::max(0, static_cast<int>(std::floor(r.position.y() - rad - w->y0_)));
      const int j1 = std::min(w->rock_cells_y_ - 1,
                              static_cast<int>(std::floor(r.position.y() + rad - w->y0_)));
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i)
          w->rock_cells_[static_cast<std::size_t>(j) * w->rock_cells_x_ + i].push_back(idx);
    }
    return true;
  }

 private:
  static void Region(const World& w, const double in[4], double margin, double out[4]) {
    const bool whole = in[0] == 0 && in[1] == 0 && in[2] == 0 && in[3] == 0;
    const double xmin = w.x0_ + margin, xmax = w.x0_ + w.nx_ * w.res_ - margin;
    const double ymin = w.y0_ + margin, ymax = w.y0_ + w.ny_ * w.res_ - margin;
    out[0] = whole ? xmin : std::max(xmin, in[0]);
    out[1] = whole ? xmax : std::min(xmax, in[1]);
    out[2] = whole ? ymin : std::max(ymin, in[2]);
    out[3] = whole ? ymax : std::min(ymax, in[3]);
    if (out[1] < out[0]) out[1] = out[0];
    if (out[3] < out[2]) out[3] = out[2];
  }

  static Obstacle MakeObstacle(const World& w, const ObstacleSpec& o) {
    Obstacle ob;
    ob.type = o.type;
    ob.center = {o.x, o.y};
    ob.yaw = o.yaw_deg * kDeg;
    ob.height = o.height;
    switch (o.type) {
      case ObstacleType::kBox:
        ob.half_x = o.size_x / 2;
        ob.half_y = o.size_y / 2;
        break;
      case ObstacleType::kCylinder:
        ob.radius = o.radius;
        break;
      case ObstacleType::kTree:
        ob.radius = o.radius;
        ob.canopy_radius = std::max(0.8, 0.3 * o.height);
        break;
      case ObstacleType::kWall:
        ob.center = {(o.x + o.x2) / 2, (o.y + o.y2) / 2};
        ob.yaw = std::atan2(o.y2 - o.y, o.x2 - o.x);
        ob.half_x = std::hypot(o.x2 - o.x, o.y2 - o.y) / 2;
        ob.half_y = o.thickness / 2;
        break;
    }
    // Sit on the lowest ground under the footprint, so no edge floats.
    const double ext = std::max({ob.radius, ob.half_x, ob.half_y});
    double base = w.GroundHeight(ob.center.x(), ob.center.y());
    for (int k = 0; k < 8; ++k) {
      const double a = k * std::numbers::pi / 4;
      base = std::min(base, w.GroundHeight(ob.center.x() + ext * std::cos(a),
                                           ob.center.y() + ext * std::sin(a)));
    }
    ob.base_z = base;
    return ob;
  }
};

bool World::Build(const Scenario& scenario, std::uint64_t seed, World* world, std::string* error) {
  return WorldBuilder::Build(scenario, seed, world, error);
}

bool World::Inside(double x, double y, double margin) const {
  return x >= x0_ + margin && x <= x0_ + nx_ * res_ - margin && y >= y0_ + margin &&
         y <= y0_ + ny_ * res_ - margin;
}

double World::GroundHeight(double x, double y) const {
  double gx = (x - x0_) / res_, gy = (y - y0_) / res_;
  gx = std::clamp(gx, 0.0, static_cast<double>(nx_));
  gy = std::clamp(gy, 0.0, static_cast<double>(ny_));
  const int i = std::min(static_cast<int>(gx), nx_ - 1),
            j = std::min(static_cast<int>(gy), ny_ - 1);
  const double fx = gx - i, fy = gy - j;
  const double h00 = GridHeight(i, j), h10 = GridHeight(i + 1, j), h01 = GridHeight(i, j + 1),
               h11 = GridHeight(i + 1, j + 1);
  // The mesh splits each cell along the (i, j)–(i+1, j+1) diagonal.
  if (fx >= fy) return h00 + fx * (h10 - h00) + fy * (h11 - h10);
  return h00 + fy * (h01 - h00) + fx * (h11 - h01);
}

Eigen::Vector3d World::GroundNormal(double x, double y) const {
  double gx = std::clamp((x - x0_) / res_, 0.0, static_cast<double>(nx_));
  double gy = std::clamp((y - y0_) / res_, 0.0, static_cast<double>(ny_));
  const int i = std::min(static_cast<int>(gx), nx_ - 1),
            j = std::min(static_cast<int>(gy), ny_ - 1);
  const double fx = gx - i, fy = gy - j;
  const double h00 = GridHeight(i, j), h10 = GridHeight(i + 1, j), h01 = GridHeight(i, j + 1),
               h11 = GridHeight(i + 1, j + 1);
  double dzdx, dzdy;
  if (fx >= fy) {
    dzdx = (h10 - h00) / res_;
    dzdy = (h11 - h10) / res_;
  } else {
    dzdx = (h11 - h01) / res_;
    dzdy = (h01 - h00) / res_;
  }
  return Eigen::Vector3d(-dzdx, -dzdy, 1).normalized();
}

std::vector<int> World::RocksNear(double x, double y, double radius) const {
  std::vector<int> out;
  if (rocks_.empty()) return out;
  const int i0 = std::max(0, static_cast<int>(std::floor(x - radius - x0_)));
  const int i1 = std::min(rock_cells_x_ - 1, static_cast<int>(std::floor(x + radius - x0_)));
  const int j0 = std::max(0, static_cast<int>(std::floor(y - radius - y0_)));
  const int j1 = std::min(rock_cells_y_ - 1, static_cast<int>(std::floor(y + radius - y0_)));
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      for (int idx : rock_cells_[static_cast<std::size_t>(j) * rock_cells_x_ + i]) {
        const Rock& r = rocks_[idx];
        if (std::hypot(r.position.x() - x, r.position.y() - y) <= radius + 0.5 * r.diameter &&
            std::find(out.begin(), out.end(), idx) == out.end())
          out.push_back(idx);
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

double World::SupportHeight(double x, double y) const {
  double h = GroundHeight(x, y);
  for (int idx : RocksNear(x, y, 0.0)) {
    const Rock& r = rocks_[idx];
    // Rock top as a half-ellipsoid over its (elongated, rotated) footprint.
    const double c = std::cos(r.yaw), s = std::sin(r.yaw);
    const double dx = x - r.position.x(), dy = y - r.position.y();
    const double u = dx * c + dy * s, v = -dx * s + dy * c;
    const double ax = 0.5 * r.diameter * std::sqrt(r.elongation),
                 ay = 0.5 * r.diameter / std::sqrt(r.elongation);
    const double q = 1 - (u * u) / (ax * ax) - (v * v) / (ay * ay);
    if (q > 0) h = std::max(h, r.position.z() + r.height * std::sqrt(q));
  }
  return h;
}

namespace {

// Signed distance from a point to an obstacle's footprint (negative inside).
double FootprintDistance(const Obstacle& o, double x, double y) {
  if (o.type == ObstacleType::kCylinder || o.type == ObstacleType::kTree) {
    return std::hypot(x - o.center.x(), y - o.center.y()) - o.radius;
  }
  const double c = std::cos(o.yaw), s = std::sin(o.yaw);
  const double dx = x - o.center.x(), dy = y - o.center.y();
  const double u = std::abs(dx * c + dy * s) - o.half_x, v = std::abs(-dx * s + dy * c) - o.half_y;
  if (u <= 0 && v <= 0) return std::max(u, v);
  return std::hypot(std::max(u, 0.0), std::max(v, 0.0));
}

}  // namespace

double World::ClearanceTo(double x, double y) const {
  double best = std::numeric_limits<double>::infinity();
  for (const Obstacle& o : obstacles_) best = std::min(best, FootprintDistance(o, x, y));
  return best;
}

bool World::Collides(double x, double y, double radius, double clearance, std::string* what) const {
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    if (FootprintDistance(obstacles_[k], x, y) < radius) {
      if (what) *what = "obstacle " + std::to_string(k);
      return true;
    }
  }
  if (clearance > 0) {
    for (int idx : RocksNear(x, y, radius)) {
      const Rock& r = rocks_[idx];
      if (r.height >= clearance &&
          std::hypot(r.position.x() - x, r.position.y() - y) < radius + 0.5 * r.diameter) {
        if (what) *what = "rock " + std::to_string(idx);
        return true;
      }
    }
  }
  return false;
}

}  // namespace terrafis::terrain
