// The simulator: a world, a robot with a camera rig and a renderer, stepped in time, producing
// frames with ground truth (pose, depth, rock masks and sizes, terrain slope under the robot and
// per view sector). Also the batch jobs behind `terrafis sim render`.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "terrafis/sim/renderer.h"
#include "terrafis/sim/robot.h"
#include "terrafis/sim/world.h"
#include "terrafis/terrain/camera.h"

namespace terrafis::terrain {

struct RockTruth {
  int index = 0;               // into World::rocks()
  double diameter = 0;         // m
  double height = 0;           // above ground (m)
  double distance = 0;         // from the camera (m)
  int pixels = 0;              // visible pixels in the view
  int bbox[4] = {0, 0, 0, 0};  // x_min, y_min, x_max, y_max (inclusive)
};

// Ground truth that goes with one rendered frame (all from the left / mono camera's view).
struct FrameTruth {
  int frame = 0;
  double time = 0;
  Pose pose;      // true
  Pose odometry;  // dead-reckoned
  ImuReading imu;
  Eigen::Isometry3d world_from_camera[2];  // left (mono), right
  double slope_under_robot_deg = 0;        // tilt of the plane through the wheel contacts
  // Slope of the visible ground within `truth_range` metres: whole view, then left/front/right
  // thirds of the image. NaN where a sector shows too little ground (< 200 sampled points).
  double view_slope_deg = 0;
  std::array<double, 3> sector_slope_deg{0, 0, 0};
  std::array<int, 3> sector_ground_points{0, 0, 0};
  std::vector<RockTruth> rocks;  // visible rocks
  bool collided = false;
  double obstacle_clearance = 0;  // distance from the footprint to the nearest obstacle (m)
  int rig = 0;                    // which rig the views and the view truth belong to
};

struct Frame {
  RenderOutput views[2];  // [1] only for stereo rigs
  FrameTruth truth;
};

struct SimulatorOptions {
  bool depth = true;        // render depth (needed for the slope truth)
  bool labels = true;       // render labels (needed for the rock truth)
  bool right_view = true;   // render the right camera of a stereo rig
  double truth_range = 10;  // metres of ground considered for the view slope
  bool IsValid(std::string* why) const;
};

class Simulator {
 public:
  static std::unique_ptr<Simulator> Create(const Scenario& scenario, std::uint64_t seed,
                                           const SimulatorOptions& options, std::string* error);
  // As Create, with a caller-supplied renderer (e.g. another back end).
  static std::unique_ptr<Simulator> CreateWithRenderer(const Scenario& scenario, std::uint64_t seed,
                                                       const SimulatorOptions& options,
                                                       std::unique_ptr<Renderer> renderer,
                                                       std::string* error);
  ~Simulator();

  StepResult Step(const DriveCommand& command, double dt);
  bool Render(Frame* frame, std::string* error);
  // View of camera `index` (0 left/mono, 1 right) at the robot's current pose.
  RenderView ViewFor(int index) const;

  // Rigs looking into several sectors (scenario `camera.rigs`; rig 0 is the one above). Each
  // frame of RenderRigs has the views and the view truth (slopes, rocks) of one rig; all share the
  // frame number, pose and robot state.
  int rig_count() const;
  const CameraRig& rig(int index) const;
  RenderView ViewForRig(int rig, int camera) const;
  bool RenderRigs(std::vector<Frame>* frames, std::string* error);

  const World& world() const;
  Robot& robot();
  const CameraRig& rig() const;
  Renderer& renderer();
  std::size_t triangle_count() const;  // stored in the scene (every level of detail)
  // Triangles drawn for the left/mono view of rig 0 at the current pose (after level-of-detail
  // selection): the per-frame cost.
  std::size_t drawn_triangle_count() const;
  // The same for any view of this world (e.g. ViewForRig(r, c)).
  std::size_t TrianglesDrawnFor(const RenderView& view) const;
  // Gives the renderer back (the simulator is unusable afterwards), so that one context can serve
  // several worlds in turn: CreateWithRenderer(..., sim->ReleaseRenderer(), ...).
  std::unique_ptr<Renderer> ReleaseRenderer();
  int frame_index() const;

 private:
  Simulator();
  bool RenderRig(int rig, Frame* frame, std::string* error);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Pure-pursuit steering along a polyline of waypoints; advances `next` past reached waypoints.
// Returns a zero command once the last waypoint is within `tolerance`.
DriveCommand FollowRoute(const Pose& pose, const std::vector<std::pair<double, double>>& route,
                         double speed, double max_turn_rate, std::size_t* next,
                         double lookahead = 1.0, double tolerance = 0.3);

// Ground truth as JSON (one object; used for truth.jsonl lines).
std::string FrameTruthJson(const FrameTruth& truth);

struct RenderJobOptions {
  std::string scenario;  // path or shipped name
  std::string out_dir;
  std::uint64_t seed = 0;  // 0 = the scenario's own seed
  int frames = -1;         // -1 = the scenario's drive.frames
  bool write_depth = true, write_labels = true;
  bool IsValid(std::string* why) const;
};

// `terrafis sim render`: drives the scenario's route (or its fixed command) and writes
// left_NNNNNN.png [right_NNNNNN.png] depth_NNNNNN.png (16-bit mm) rocks_NNNNNN.png (16-bit, rock
// index + 1) truth.jsonl calibration.yaml world.json into out_dir.
bool RunRenderJob(const RenderJobOptions& options, std::string* summary, std::string* error);

// Writes the world's static content (rocks, obstacles, goal, route) as JSON, for plots and tests.
std::string WorldJson(const World& world);

}  // namespace terrafis::terrain
