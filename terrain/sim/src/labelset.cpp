// Labelled stereo sets rendered by the simulator, with traversability labels from the rover's
// mechanical limits (Howard et al. 2001 give the two phases: raw and processed images).
#include "terrafis/sim/labelset.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>

#include "terrafis/terrain/atomic_file.h"
#include "terrafis/terrain/rover_profile.h"

namespace terrafis::terrain {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double Clamp01(double v) { return std::clamp(v, 0.0, 1.0); }

double MeanNearestNeighbour(const std::vector<Eigen::Vector2d>& pts, double fallback) {
  if (pts.size() < 2) return fallback;
  double sum = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < pts.size(); ++j)
      if (i != j) best = std::min(best, (pts[i] - pts[j]).norm());
    sum += best;
  }
  return sum / static_cast<double>(pts.size());
}

double FitSlopeDeg(const std::vector<Eigen::Vector3d>& pts) {
  if (pts.size() < 3) return std::numeric_limits<double>::quiet_NaN();
  Eigen::MatrixXd A(pts.size(), 3);
  Eigen::VectorXd b(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    A.row(static_cast<Eigen::Index>(i)) << pts[i].x(), pts[i].y(), 1;
    b(static_cast<Eigen::Index>(i)) = pts[i].z();
  }
  const Eigen::Vector3d s = A.colPivHouseholderQr().solve(b);
  return std::atan(std::hypot(s.x(), s.y())) / kDeg;
}

// Whole-scene truth: every rock in the ground wedge the camera looks at, and the terrain's own
// slope there, whether or not a rock is hidden behind another or too small to show up in the image.
TerrainFacts RawFacts(const World& world, const Pose& pose, double hfov_deg,
                      const LabelLimits& lim) {
  TerrainFacts f;
  const double half = 0.5 * hfov_deg * kDeg;
  auto in_wedge = [&](double x, double y) {
    const double dx = x - pose.x, dy = y - pose.y, d = std::hypot(dx, dy);
    double a = std::atan2(dy, dx) - pose.yaw;
    while (a > std::numbers::pi) a -= 2 * std::numbers::pi;
    while (a < -std::numbers::pi) a += 2 * std::numbers::pi;
    return d >= lim.min_range && d <= lim.max_range && std::abs(a) <= half;
  };
  std::vector<Eigen::Vector2d> counted;
  for (int idx : world.RocksNear(pose.x, pose.y, lim.max_range)) {
    const Rock& r = world.rocks()[idx];
    if (!in_wedge(r.position.x(), r.position.y()) || r.diameter < lim.detection_diameter) continue;
    if (r.height >= lim.ground_clearance)
      ++f.large_rocks;
    else
      ++f.small_rocks;
    counted.push_back(r.position.head<2>());
  }
  f.ground_area_m2 = half * (lim.max_range * lim.max_range - lim.min_range * lim.min_range);
  f.small_rocks_per_m2 = f.small_rocks / f.ground_area_m2;
  f.large_rocks_per_m2 = f.large_rocks / f.ground_area_m2;
  f.separation_m = MeanNearestNeighbour(counted, lim.max_range);
  std::vector<Eigen::Vector3d> ground;
  for (double d = lim.min_range; d <= lim.max_range; d += 0.25)
    for (double a = -half; a <= half; a += half / 10) {
      const double x = pose.x + d * std::cos(pose.yaw + a), y = pose.y + d * std::sin(pose.yaw + a);
      ground.emplace_back(x, y, world.GroundHeight(x, y));
    }
  f.slope_deg = FitSlopeDeg(ground);
  return f;
}

// What a processed image shows: rocks visible with at least `detection_pixels` pixels, counted over
// the visible ground area in range, and the slope of the visible ground.
TerrainFacts ProcessedFacts(const World& world, const Frame& frame, const PinholeCamera& cam,
                            const LabelLimits& lim) {
  TerrainFacts f;
  const FrameTruth& t = frame.truth;
  const Eigen::Isometry3d& wc = t.world_from_camera[0];
  const Eigen::Vector3d eye = wc.translation();
  std::vector<Eigen::Vector2d> counted;
  for (const RockTruth& r : t.rocks) {
    const Rock& rock = world.rocks()[r.index];
    const double d = (rock.position - eye).head<2>().norm();
    if (r.pixels < lim.detection_pixels || d < lim.min_range || d > lim.max_range) continue;
    if (rock.height >= lim.ground_clearance)
      ++f.large_rocks;
    else
      ++f.small_rocks;
    counted.push_back(rock.position.head<2>());
  }
  // Visible ground area: each ground pixel's footprint, z² / (fx fy) / cos(incidence).
  const RenderOutput& v = frame.views[0];
  std::vector<Eigen::Vector3d> ground;
  double area = 0;
  for (int y = 0; y < v.depth.height; ++y)
    for (int x = 0; x < v.depth.width; ++x) {
      const std::uint32_t lab = v.labels.At(x, y);
      if (LabelImage::ClassOf(lab) != PixelClass::kGround) continue;
      const double z = v.depth.At(x, y);
      if (!std::isfinite(z)) continue;
      const Eigen::Vector3d pc = cam.PixelRay(x, y) * z;
      const Eigen::Vector3d pw = wc * pc;
      const double d = (pw - eye).head<2>().norm();
      if (d < lim.min_range || d > lim.max_range) continue;
      const Eigen::Vector3d ray = (pw - eye).normalized();
      const double cos_inc = std::max(0.05, std::abs(ray.dot(world.GroundNormal(pw.x(), pw.y()))));
      area += z * z / (cam.fx * cam.fy) / cos_inc;
      if ((x % 4) == 0 && (y % 4) == 0) ground.push_back(pw);
    }
  f.ground_area_m2 = area;
  if (area > 0.5) {
    f.small_rocks_per_m2 = f.small_rocks / area;
    f.large_rocks_per_m2 = f.large_rocks / area;
  }
  f.separation_m = MeanNearestNeighbour(counted, lim.max_range);
  f.slope_deg =
      ground.size() >= 50 ? FitSlopeDeg(ground) : std::numeric_limits<double>::quiet_NaN();
  return f;
}

std::string Fmt(double v, int digits = 4) {
  if (!std::isfinite(v)) return "";
  std::ostringstream o;
  o.precision(digits);
  o << std::fixed << v;
  return o.str();
}

// The rig's calibration with the rover the labels are for (the `rover` map of rover_profile.h),
// so that the stereo assessment of the set classes and normalises as the labels do.
bool WriteSetCalibration(const CameraRig& rig, const LabelLimits& lim, const std::string& path,
                         std::string* error) {
  if (!rig.WriteCalibration(path, error)) return false;
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  const RoverProfile defaults;
  char rover[256];
  std::snprintf(rover, sizeof rover,
                "rover:\n   clearance: %.17g\n   wheel_diameter: %.17g\n   width: %.17g\n"
                "   rated_slope_deg: %.17g\n",
                lim.ground_clearance, defaults.wheel_diameter, lim.robot_width, lim.max_slope_deg);
  return WriteFileAtomically(path, text.str() + rover, error);
}

}  // namespace

double TraversabilityLabel(const TerrainFacts& f, const LabelLimits& lim) {
  if (!std::isfinite(f.slope_deg)) return std::numeric_limits<double>::quiet_NaN();
  const double w = lim.robot_width;
  const double g =
      f.separation_m <= w ? 1.0 : std::max(0.5, 1.0 - 0.5 * (f.separation_m - w) / (2 * w));
  const double r =
      Clamp01(0.35 * std::min(1.0, f.small_rocks_per_m2 / lim.small_rock_reference) +
              0.65 * std::min(1.0, f.large_rocks_per_m2 / lim.large_rock_reference) * g);
  const double half = 0.5 * lim.max_slope_deg;
  const double h = f.slope_deg <= half ? 1.0 : Clamp01(1.0 - (f.slope_deg - half) / half);
  return std::round(100.0 * (1.0 - r) * h) / 10.0;
}

bool LabelSetOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (scenario.empty() || out_dir.empty())
    return fail("a scenario and an output directory are required");
  if (count < 1 || count > 10000) return fail("count must be in [1, 10000]");
  if (!(limits.max_slope_deg > 0) || !(limits.ground_clearance > 0) || !(limits.robot_width > 0))
    return fail("rover limits must be > 0");
  if (!(limits.min_range >= 0) || !(limits.max_range > limits.min_range))
    return fail("need 0 <= min_range < max_range");
  return true;
}

bool RunLabelSetJob(const LabelSetOptions& o, std::string* summary, std::string* error) {
  namespace fs = std::filesystem;
  std::string why;
  if (!o.IsValid(&why)) {
    if (error) *error = why;
    return false;
  }
  Scenario base;
  if (!LoadScenario(ResolveScenarioPath(o.scenario), &base, error)) return false;
  const std::uint64_t seed0 = o.seed ? o.seed : base.seed;
  const fs::path dir(o.out_dir), images = dir / "images";
  std::error_code ec;
  fs::create_directories(images, ec);
  if (ec) {
    if (error) *error = o.out_dir + ": cannot create directory: " + ec.message();
    return false;
  }
  LabelLimits lim = o.limits;
  lim.max_slope_deg = base.robot.max_slope_deg;
  lim.ground_clearance = base.robot.ground_clearance;
  lim.robot_width = base.robot.width;
  if (base.camera.baseline <= 0) base.camera.baseline = 0.12;

  std::string manifest =
      "id,left,right,imu_pitch_deg,imu_roll_deg,small_rocks,large_rocks,separation,slope,label_raw,"
      "label_processed\n";
  std::string facts =
      "id,seed,slope_param_deg,rock_density_param,slope_raw_deg,small_raw_per_m2,large_raw_per_m2,"
      "separation_raw_m,"
      "slope_processed_deg,small_processed_per_m2,large_processed_per_m2,separation_processed_m,"
      "visible_ground_m2,"
      "label_raw,label_processed\n";
  double sum_raw = 0, sum_proc = 0;
  // One GL context for every sample: each world is uploaded into the renderer the previous one
  // used (a fresh context per sample costs a shader compilation and a new llvmpipe setup).
  std::unique_ptr<Renderer> renderer;
  for (int i = 0; i < o.count; ++i) {
    const std::uint64_t seed = seed0 + static_cast<std::uint64_t>(i);
    // Vary the terrain around the scenario: incline (1.1 × max slope × u^1.4, so gentle slopes are
    // commoner and a few exceed the rover's limit; rising ahead within ±40°) and rock density
    // (log-uniform from a tenth to four times the scenario's).
    std::mt19937_64 rng(seed * 0x2545F4914F6CDD1DULL + 3);
    auto uni = [&](double a, double b) {
      return a + (b - a) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
    };
    Scenario sc = base;
    sc.terrain.slope_deg = 1.1 * base.robot.max_slope_deg * std::pow(uni(0, 1), 1.4);
    sc.terrain.slope_azimuth_deg = base.robot.start_yaw_deg + uni(-40, 40);
    const double density =
        std::max(0.02, base.rocks.density) * std::exp(uni(std::log(0.1), std::log(4.0)));
    sc.rocks.density = std::min(density, 20.0);
    sc.drive.route.clear();
    SimulatorOptions so;
    so.truth_range = lim.max_range;
    if (!renderer) renderer = CreateOsMesaRenderer(error);
    if (!renderer) return false;
    auto sim = Simulator::CreateWithRenderer(sc, seed, so, std::move(renderer), error);
    if (!sim) return false;
    Frame frame;
    if (!sim->Render(&frame, error)) return false;
    char id[32];
    std::snprintf(id, sizeof id, "%04d", i);
    const std::string left = std::string("images/") + id + "_left.png",
                      right = std::string("images/") + id + "_right.png";
    if (!WritePng(frame.views[0].color, (dir / left).string(), error)) return false;
    if (!WritePng(frame.views[1].color, (dir / right).string(), error)) return false;
    if (i == 0 && !WriteSetCalibration(sim->rig(), lim, (dir / "calibration.yaml").string(), error))
      return false;
    const TerrainFacts raw =
        RawFacts(sim->world(), frame.truth.pose, sim->rig().camera.HorizontalFovDeg(), lim);
    const TerrainFacts proc = ProcessedFacts(sim->world(), frame, sim->rig().camera, lim);
    const double lr = TraversabilityLabel(raw, lim), lp = TraversabilityLabel(proc, lim);
    sum_raw += std::isfinite(lr) ? lr : 0;
    sum_proc += std::isfinite(lp) ? lp : 0;
    // Normalised ground-truth features of the processed view, named after the inputs of
    // rules/traversability.rules (each 0..1; see the README).
    const double n_small = std::min(1.0, proc.small_rocks_per_m2 / lim.small_rock_reference);
    const double n_large = std::min(1.0, proc.large_rocks_per_m2 / lim.large_rock_reference);
    const double n_sep = std::min(1.0, proc.separation_m / lim.max_range);
    const double n_slope =
        std::isfinite(proc.slope_deg) ? std::min(1.0, proc.slope_deg / lim.max_slope_deg) : 1.0;
    // The IMU's attitude, so that a stereo extraction can give the slope relative to gravity.
    manifest += std::string(id) + "," + left + "," + right + "," +
                Fmt(frame.truth.imu.pitch * 180.0 / std::numbers::pi, 3) + "," +
                Fmt(frame.truth.imu.roll * 180.0 / std::numbers::pi, 3) + "," + Fmt(n_small) + "," +
                Fmt(n_large) + "," + Fmt(n_sep) + "," + Fmt(n_slope) + "," + Fmt(lr, 1) + "," +
                Fmt(lp, 1) + "\n";
    facts += std::string(id) + "," + std::to_string(seed) + "," + Fmt(sc.terrain.slope_deg, 2) +
             "," + Fmt(sc.rocks.density) + "," + Fmt(raw.slope_deg, 2) + "," +
             Fmt(raw.small_rocks_per_m2) + "," + Fmt(raw.large_rocks_per_m2) + "," +
             Fmt(raw.separation_m, 3) + "," + Fmt(proc.slope_deg, 2) + "," +
             Fmt(proc.small_rocks_per_m2) + "," + Fmt(proc.large_rocks_per_m2) + "," +
             Fmt(proc.separation_m, 3) + "," + Fmt(proc.ground_area_m2, 2) + "," + Fmt(lr, 1) +
             "," + Fmt(lp, 1) + "\n";
    renderer = sim->ReleaseRenderer();
  }
  std::ostringstream readme;
  readme
      << "# Labelled set: " << dir.filename().string() << "\n\n"
      << "Rendered by `terrafis sim labelset " << o.scenario << " --count " << o.count
      << "` from the simulator scenario `" << base.name << "` with seeds " << seed0 << ".."
      << seed0 + o.count - 1 << ". No human rated these images: the labels\n"
      << "come from the scene's ground truth by the fixed formula below (no fuzzy system is "
         "involved).\n\n"
      << "Each sample is an independent world: the scenario with its incline 1.1 × "
      << base.robot.max_slope_deg << "° × u^1.4 (u uniform in [0, 1]) rising ahead of\n"
      << "the rover (±40°), and rock density log-uniform in [0.1, 4] × the scenario's. One "
         "stereo pair per world from the start pose.\n\n"
      << "## Files\n"
      << "- `manifest.csv`: id, left, right, imu_pitch_deg and imu_roll_deg (the body's attitude "
         "from the IMU, degrees),\n"
      << "  the features small_rocks, large_rocks, separation, slope, and label_raw,\n"
      << "  label_processed (0..10). The features are ground truth of the processed view "
         "(below), normalised to 0..1:\n"
      << "  small_rocks = min(1, n_s/" << lim.small_rock_reference << "), large_rocks = min(1, n_l/"
      << lim.large_rock_reference << "), separation = min(1, d/" << lim.max_range
      << " m), slope = min(1, slope/" << lim.max_slope_deg << "°).\n"
      << "  Stereo feature extraction from the images can replace them.\n"
      << "- `facts.csv`: the ground-truth terrain facts behind both labels.\n"
      << "- `calibration.yaml`: the stereo rig (OpenCV FileStorage; x_right = R x_left + T).\n"
      << "- `images/`: PNG stereo pairs.\n\n"
      << "## Label formula\n"
      << "Rover limits: max slope S = " << lim.max_slope_deg
      << "°, ground clearance c = " << lim.ground_clearance << " m, width w = " << lim.robot_width
      << " m.\n"
      << "Assessed ground: " << lim.min_range << " to " << lim.max_range
      << " m ahead, inside the camera's field of view.\n\n"
      << "- small rocks: lower than c; large rocks: at least c tall (a hazard for the belly).\n"
      << "- n_s, n_l: small and large rocks per m² of assessed ground; d: mean "
         "nearest-neighbour distance between counted rocks (m; "
      << lim.max_range << " when fewer than two).\n"
      << "- g(d) = 1 if d ≤ w, else max(0.5, 1 − (d − w)/(4w)): hazards with room to pass "
         "between them matter less.\n"
      << "- roughness r = min(1, 0.35·min(1, n_s/" << lim.small_rock_reference
      << ") + 0.65·min(1, n_l/" << lim.large_rock_reference << ")·g(d)).\n"
      << "- slope factor h = 1 if slope ≤ S/2, else max(0, 1 − (slope − S/2)/(S/2)).\n"
      << "- label = round(10·(1 − r)·h, 1 decimal).\n\n"
      << "`label_raw` (Howard et al. 2001, phase 1: the expert sees the raw image) uses the "
         "whole scene: every rock of at least "
      << lim.detection_diameter << " m\n"
      << "in the assessed wedge (hidden or not), over the wedge's planar area, and the terrain "
         "slope fitted to the true heightfield there.\n"
      << "`label_processed` (phase 2: the expert sees what the processed image shows) counts "
         "only rocks visible with at least "
      << lim.detection_pixels << " pixels,\n"
      << "over the visible ground area in range (pixel footprints from the true depth), and the "
         "slope of a plane fitted to the visible\n"
      << "ground points. The slope is relative to gravity in both.\n";
  if (!WriteFileAtomically((dir / "facts.csv").string(), facts, error)) return false;
  if (!WriteFileAtomically((dir / "README.md").string(), readme.str(), error)) return false;
  if (!WriteFileAtomically((dir / "manifest.csv").string(), manifest, error)) return false;
  if (summary) {
    *summary = "wrote " + std::to_string(o.count) + " stereo pairs to " + o.out_dir +
               " (mean label_raw " + Fmt(sum_raw / o.count, 2) + ", mean label_processed " +
               Fmt(sum_proc / o.count, 2) + ")";
  }
  return true;
}

}  // namespace terrafis::terrain
