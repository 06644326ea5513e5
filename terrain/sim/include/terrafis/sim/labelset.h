// Labelled stereo sets from the simulator for the tuner: stereo pairs, ground-truth terrain facts
// and traversability labels 0..10 computed from the rover's mechanical limits by a fixed,
// documented formula (no fuzzy system). label_raw uses the whole scene's truth (what an expert sees
// in the raw image); label_processed uses only what a processed image shows (visible rocks above
// the detection size, slope of the visible ground) — the two phases of Howard et al. (2001).
#pragma once

#include <cstdint>
#include <string>

#include "terrafis/sim/scenario.h"
#include "terrafis/sim/simulator.h"

namespace terrafis::terrain {

// The terrain facts behind one label.
struct TerrainFacts {
  double slope_deg = 0;           // incline of the assessed ground
  double small_rocks_per_m2 = 0;  // rocks lower than the clearance (but above detection size)
  double large_rocks_per_m2 = 0;  // rocks at least as tall as the clearance
  double separation_m = 0;        // mean nearest-neighbour distance between counted rocks
  int small_rocks = 0, large_rocks = 0;
  double ground_area_m2 = 0;  // assessed ground area
};

struct LabelLimits {
  double max_slope_deg = 25;                // rover's steepest climbable slope
  double ground_clearance = 0.15;           // rocks at least this tall are hazards (large rocks)
  double robot_width = 0.5;                 // free space needed between hazards
  double small_rock_reference = 1.0;        // small rocks per m² that make the ground fully rough
  double large_rock_reference = 0.1;        // large rocks per m² that make it fully rocky
  double min_range = 1.0, max_range = 8.0;  // assessed ground ahead of the camera (m)
  int detection_pixels = 30;                // smallest rock a processed image shows (pixels)
  double detection_diameter = 0.06;         // smallest rock diameter counted in the raw truth (m)
};

// The label formula (documented in the set's README):
//   roughness r = 0.35·min(1, small/small_ref) + 0.65·min(1, large/large_ref)·g(sep)
//     g(sep) = 1 when sep ≤ width, falling linearly to 0.5 at sep ≥ 3·width
//     (hazards with room to pass between them matter less)
//   slope factor h = 1 for slope ≤ max/2, falling linearly to 0 at max
//   label = 10·(1 − r)·h, rounded to one decimal.
double TraversabilityLabel(const TerrainFacts& facts, const LabelLimits& limits);

struct LabelSetOptions {
  std::string scenario;  // path or shipped name
  std::string out_dir;   // e.g. labeled_sets/NAME
  int count = 20;
  std::uint64_t seed = 0;  // 0 = the scenario's seed; sample i uses seed + i
  LabelLimits limits;
  bool IsValid(std::string* why) const;
};

// Renders `count` independent scenes (seed, seed+1, …) with varied slope and rock density around
// the scenario's, each from the robot's start pose, and writes images/ID_left.png, ID_right.png,
// calibration.yaml, manifest.csv (id,left,right,label_raw,label_processed), facts.csv and
// README.md.
bool RunLabelSetJob(const LabelSetOptions& options, std::string* summary, std::string* error);

}  // namespace terrafis::terrain
