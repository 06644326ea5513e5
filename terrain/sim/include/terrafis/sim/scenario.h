// Scenario description of a simulated outdoor world (terrain, rocks, obstacles, lighting, robot,
// camera, drive), read from YAML. A scenario plus a seed always yields the same world; the file
// format is documented in terrain/sim/scenarios/README.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "terrafis/terrain/camera.h"

namespace terrafis::terrain {

enum class GroundMaterial { kGrass = 0, kGravel = 1, kSand = 2 };

// A straight inclined strip: ground rises by tan(angle) per metre along `heading_deg` from (x, y).
struct RampSpec {
  double x = 0, y = 0;
  double heading_deg = 0;
  double length = 10, width = 4;
  double angle_deg = 10;
};

struct TerrainSpec {
  double size_x = 60, size_y = 60;  // metres, centred on the origin
  double resolution = 0.5;          // grid spacing of the heightfield mesh (m)
  double slope_deg = 0;             // whole-world incline...
  double slope_azimuth_deg = 0;     // ...rising towards this heading (0 = +x, counter-clockwise)
  double hill_amplitude = 0.3, hill_wavelength = 20;  // smooth undulation (m)
  double bump_amplitude = 0.0, bump_wavelength = 2;   // short bumps that rock the robot (m)
  std::vector<RampSpec> ramps;
  GroundMaterial material = GroundMaterial::kGrass;  // dominant ground texture
  GroundMaterial patch_material = GroundMaterial::kGravel;
  double patch_fraction = 0.2;  // share of the ground covered by the patch material
  double texture_scale = 2.0;   // metres per ground-texture repeat
};

// Rock field: diameters follow a truncated power law p(D) ∝ D^-exponent on [min, max].
struct RockSpec {
  double density = 0;  // rocks per square metre inside the region
  double min_diameter = 0.05, max_diameter = 0.5;
  double exponent = 2.5;
  double height_ratio = 0.6;        // visible height / diameter (mean; each rock varies ±25 %)
  double region[4] = {0, 0, 0, 0};  // x_min, x_max, y_min, y_max; all zero = whole terrain
  double keep_clear = 1.5;          // metres kept free around the robot's start
  struct Fixed {
    double x = 0, y = 0, diameter = 0.3, height = 0.2;
  };
  std::vector<Fixed> fixed;
};

enum class ObstacleType { kBox, kCylinder, kTree, kWall };

struct ObstacleSpec {
  ObstacleType type = ObstacleType::kBox;
  double x = 0, y = 0, yaw_deg = 0;
  double size_x = 1, size_y = 1;  // box footprint; wall length is derived from its end points
  double radius = 0.3;            // cylinder / tree trunk radius
  double height = 1;
  double x2 = 0, y2 = 0, thickness = 0.2;  // wall end point and thickness
};

// Obstacles scattered at random (seeded) over a region, with a minimum spacing between them.
struct RandomObstacleSpec {
  ObstacleType type = ObstacleType::kTree;
  int count = 0;
  double radius_min = 0.2, radius_max = 0.4;  // trunk/cylinder radius or half box size
  double height_min = 2, height_max = 4;
  double region[4] = {0, 0, 0, 0};  // all zero = whole terrain
  double min_spacing = 2.0;
  double keep_clear = 2.0;  // around the start
};

struct LightingSpec {
  double sun_elevation_deg = 50, sun_azimuth_deg = 135;
  double sun_intensity = 1.0, ambient = 0.45;
  double haze = 0.004;  // aerial perspective: fog density per metre
  bool mars = false;    // butterscotch sky instead of blue
  bool shadows = true;  // sun shadows (shadow map over the terrain patch)
};

struct BackdropSpec {
  double distance = 300;  // radius of the ring of distant hills (m)
  double height = 25;     // typical hill height (m)
  bool enabled = true;
};

struct CameraSpec {
  int width = 640, height = 480;
  double hfov_deg = 45;                           // horizontal field of view (Ravari et al. 2009)
  double mount_height = 0.6;                      // above the ground contact plane (m)
  double mount_forward = 0.2;                     // ahead of the robot's centre (m)
  double tilt_deg = 10;                           // downward pitch of the optical axis
  double baseline = 0;                            // stereo baseline (m); 0 = mono
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;  // OpenCV radial/tangential distortion
  // Several rigs looking into different sectors (e.g. left/front/right stereo pairs covering
  // 180°, as Howard et al. 2001); each has the intrinsics, baseline, height and tilt above, turned
  // by its yaw about the body's vertical axis. Empty = one rig looking straight ahead. The first
  // listed rig is the one the single-rig API (Simulator::rig(), Render()) uses.
  struct Rig {
    std::string name;
    double yaw_deg = 0;  // counter-clockwise from the robot's forward axis (left positive)
  };
  std::vector<Rig> rigs;
};

struct RobotSpec {
  double start_x = 0, start_y = 0, start_yaw_deg = 0;
  double wheel_base = 0.45;          // track width between the left and right wheels (m)
  double length = 0.6, width = 0.5;  // footprint (collision is a circle of radius = half-diagonal)
  double max_speed = 0.5;            // m/s
  double max_turn_rate_deg = 45;     // deg/s
  double ground_clearance = 0.15;    // m; taller rocks are hazards
  double max_slope_deg = 25;         // steepest climbable incline
  double odometry_noise = 0.02;      // wheel-travel noise, std dev per metre travelled (fraction)
  double imu_attitude_noise_deg = 0.2;
  double imu_rate_noise_deg = 0.1;  // yaw-rate noise std dev (deg/s)
  double imu_rate_bias_deg = 0.05;  // constant gyro bias (deg/s)
};

struct GoalSpec {
  bool enabled = false;
  double x = 0, y = 0, radius = 1;
};

// What `terrafis sim render` does: `frames` steps of `dt`, following `route` if given, else
// driving at (speed, turn_rate).
struct DriveSpec {
  int frames = 30;
  double dt = 0.2;
  double speed = 0.3;
  double turn_rate_deg = 0;
  std::vector<std::pair<double, double>> route;  // waypoints (x, y) for teach and replay
};

struct Scenario {
  std::string name;
  std::string description;
  std::uint64_t seed = 1;
  TerrainSpec terrain;
  RockSpec rocks;
  std::vector<ObstacleSpec> obstacles;
  std::vector<RandomObstacleSpec> random_obstacles;
  LightingSpec lighting;
  BackdropSpec backdrop;
  CameraSpec camera;
  RobotSpec robot;
  GoalSpec goal;
  DriveSpec drive;

  bool IsValid(std::string* why) const;
};

// The camera block's rig (the first of `spec.rigs` when it lists any) and every rig of the block
// (one when `spec.rigs` is empty), in the listed order.
CameraRig CameraRigFromSpec(const CameraSpec& spec);
std::vector<CameraRig> CameraRigsFromSpec(const CameraSpec& spec);

// Parses a scenario from YAML text; `source` names it in error messages (`source:line:col:
// error:`).
bool ParseScenario(const std::string& yaml_text, const std::string& source, Scenario* scenario,
                   std::string* error);
bool LoadScenario(const std::string& path, Scenario* scenario, std::string* error);
// Resolves a scenario argument: an existing path, or the name of a shipped scenario
// (terrain/sim/scenarios/NAME.yaml).
std::string ResolveScenarioPath(const std::string& name_or_path);
// The directory holding the shipped scenarios: $TERRAFIS_SCENARIO_DIR if set, else the first
// existing of <dir of the running binary>/../share/terrafis/scenarios, the configured install
// directory (<prefix>/share/terrafis/scenarios) and the source tree's terrain/sim/scenarios.
std::string ShippedScenarioDir();

}  // namespace terrafis::terrain
