// Shared helpers of the stereo assessment tests: rendering simulator scenes with ground truth and
// running the assessor on them.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "terrafis/sim/simulator.h"
#include "terrafis/terrain/terrain_assessment.h"

namespace terrafis::terrain::testing {

inline Scenario LoadShipped(const std::string& name) {
  Scenario s;
  std::string error;
  EXPECT_TRUE(LoadScenario(ResolveScenarioPath(name), &s, &error)) << error;
  return s;
}

// Renders the first frame of `scenario` (after `steps` steps of its drive command) with depth and
// labels; the view-slope truth covers the same range as the assessment.
inline bool RenderFrame(const Scenario& scenario, std::uint64_t seed, double truth_range,
                        Frame* frame, CameraRig* rig, int steps = 0) {
  SimulatorOptions o;
  o.truth_range = truth_range;
  std::string error;
  std::unique_ptr<Simulator> sim = Simulator::Create(scenario, seed, o, &error);
  EXPECT_TRUE(sim) << error;
  if (!sim) return false;
  for (int i = 0; i < steps; ++i)
    sim->Step({scenario.drive.speed, scenario.drive.turn_rate_deg * 3.14159265358979 / 180},
              scenario.drive.dt);
  *rig = sim->rig();
  const bool ok = sim->Render(frame, &error);
  EXPECT_TRUE(ok) << error;
  return ok;
}

}  // namespace terrafis::terrain::testing
