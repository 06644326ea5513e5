// The simulated world built from a scenario and a seed: heightfield, rocks, obstacles. Everything
// here is deterministic: the same scenario and seed give bit-identical content on every run.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "terrafis/sim/scenario.h"

namespace terrafis::terrain {

// A rock: an irregular, partly buried ellipsoid. `height` is how far it rises above the ground.
struct Rock {
  Eigen::Vector3d position;  // centre of the footprint on the ground (z = ground height there)
  double diameter = 0;       // horizontal extent (m)
  double height = 0;         // above ground (m)
  double yaw = 0;
  double elongation = 1;  // footprint x/y aspect
  std::uint32_t shape_seed = 0;
};

struct Obstacle {
  ObstacleType type = ObstacleType::kBox;
  Eigen::Vector2d center{0, 0};
  double yaw = 0;                     // rad
  double half_x = 0.5, half_y = 0.5;  // box / wall half sizes in their own frame
  double radius = 0;                  // cylinder / trunk
  double height = 1;
  double base_z = 0;         // ground height at the centre
  double canopy_radius = 0;  // trees only
};

class World {
 public:
  // Builds the world; fails (false + reason) only for an invalid scenario.
  static bool Build(const Scenario& scenario, std::uint64_t seed, World* world, std::string* error);

  const Scenario& scenario() const { return scenario_; }
  std::uint64_t seed() const { return seed_; }

  // Heightfield: grid of (nx+1) x (ny+1) samples spaced `resolution`, origin at (x0, y0).
  int grid_nx() const { return nx_; }
  int grid_ny() const { return ny_; }
  double grid_x0() const { return x0_; }
  double grid_y0() const { return y0_; }
  double resolution() const { return res_; }
  double GridHeight(int i, int j) const {
    return heights_[static_cast<std::size_t>(j) * (nx_ + 1) + i];
  }
  // Ground-cover weights (grass/gravel/sand) at a grid sample, summing to 1.
  Eigen::Vector3f GridMaterial(int i, int j) const {
    return materials_[static_cast<std::size_t>(j) * (nx_ + 1) + i];
  }

  // Ground height exactly as the rendered mesh has it (same triangle split), outside = edge value.
  double GroundHeight(double x, double y) const;
  // Upward unit normal of the rendered ground triangle at (x, y).
  Eigen::Vector3d GroundNormal(double x, double y) const;
  // Height of the supporting surface: ground or a rock top, whichever is higher.
  double SupportHeight(double x, double y) const;
  bool Inside(double x, double y, double margin = 0) const;

  const std::vector<Rock>& rocks() const { return rocks_; }
  const std::vector<Obstacle>& obstacles() const { return obstacles_; }

  // True if a disc of `radius` at (x, y) overlaps an obstacle, or (when `clearance` > 0) a rock
  // taller than `clearance`. `what` receives e.g. "obstacle 3" or "rock 17".
  bool Collides(double x, double y, double radius, double clearance, std::string* what) const;
  // Distance from (x, y) to the nearest obstacle surface (negative inside), +inf if none.
  double ClearanceTo(double x, double y) const;

  // Indices of rocks whose centre lies within `radius` of (x, y).
  std::vector<int> RocksNear(double x, double y, double radius) const;

 private:
  Scenario scenario_;
  std::uint64_t seed_ = 0;
  int nx_ = 0, ny_ = 0;
  double x0_ = 0, y0_ = 0, res_ = 1;
  std::vector<double> heights_;
  std::vector<Eigen::Vector3f> materials_;
  std::vector<Rock> rocks_;
  std::vector<Obstacle> obstacles_;
  // Rock lookup grid (cell size 1 m).
  int rock_cells_x_ = 0, rock_cells_y_ = 0;
  std::vector<std::vector<int>> rock_cells_;

  friend class WorldBuilder;
};

}  // namespace terrafis::terrain
