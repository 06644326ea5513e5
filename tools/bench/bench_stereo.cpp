// Speed of the stereo terrain assessment (Howard et al. 2001) at 640×480: the full pipeline from a
// rendered pair to the traversability of the view and its three sectors. Target (issue 7): ≥ 10 Hz
// on the 2-core reference machine. Counters give the share of each stage: disparity (StereoSGBM),
// rocks (horizon, ground signature, region growing), plane (PCL voxel grid + RANSAC, view and
// sectors) and fuzzy (the rule base). Real time is measured: StereoSGBM's 3-way mode runs on
// OpenCV's thread pool.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "terrafis/terrain/simulator.h"
#include "terrafis/terrain/terrain_assessment.h"

namespace {

using namespace terrafis::terrain;

void Pipeline(benchmark::State& state, const std::string& scene) {
  Scenario s;
  std::string error;
  if (!LoadScenario(ResolveScenarioPath(scene), &s, &error)) {
    state.SkipWithError(error.c_str());
    return;
  }
  if (s.camera.baseline <= 0) s.camera.baseline = 0.15;
  SimulatorOptions o;
  o.depth = o.labels = false;
  auto sim = Simulator::Create(s, s.seed, o, &error);
  Frame frame;
  if (!sim || !sim->Render(&frame, &error)) {
    state.SkipWithError(error.c_str());
    return;
  }
  auto assessor = TerrainAssessor::Create(sim->rig(), TerrainAssessmentOptions(), "", &error);
  if (!assessor) {
    state.SkipWithError(error.c_str());
    return;
  }
  TerrainAssessment result;
  double disparity = 0, rocks = 0, plane = 0, fuzzy = 0;
  for (auto _ : state) {
    if (!assessor->Assess(frame.views[0].color, frame.views[1].color, &result, nullptr, &error)) {
      state.SkipWithError(error.c_str());
      return;
    }
    disparity += result.ms_disparity;
    rocks += result.ms_rocks;
    plane += result.ms_plane;
    fuzzy += result.ms_fuzzy;
    benchmark::DoNotOptimize(result.view.traversability);
  }
  const double total = disparity + rocks + plane + fuzzy;
  const double n = static_cast<double>(state.iterations());
  state.counters["ms_disparity"] = disparity / n;
  state.counters["ms_rocks"] = rocks / n;
  state.counters["ms_plane"] = plane / n;
  state.counters["ms_fuzzy"] = fuzzy / n;
  state.counters["share_disparity"] = disparity / total;
  state.counters["share_rocks"] = rocks / total;
  state.counters["share_plane"] = plane / total;
  state.counters["share_fuzzy"] = fuzzy / total;
  state.counters["Hz"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(Pipeline, mars_yard, std::string("mars_yard"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(Pipeline, slanted_ramp, std::string("slanted_ramp"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
