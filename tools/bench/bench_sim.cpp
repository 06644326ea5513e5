// Simulator speed: 640×480 frames rendered by OSMesa (llvmpipe) with readback, for shipped scenes.
// Target (issue 6): ≥ 30 frames/s mono for a typical scene of ≤ 50 k triangles. Counters report the
// scene's triangle count; real time is measured because llvmpipe renders on its own threads.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "terrafis/terrain/simulator.h"

namespace {

using terrafis::terrain::Frame;
using terrafis::terrain::Scenario;
using terrafis::terrain::Simulator;
using terrafis::terrain::SimulatorOptions;

std::unique_ptr<Simulator> Make(const std::string& name, bool truth, bool stereo,
                                benchmark::State& state) {
  Scenario s;
  std::string error;
  if (!terrafis::terrain::LoadScenario(terrafis::terrain::ResolveScenarioPath(name), &s, &error)) {
    state.SkipWithError(error.c_str());
    return nullptr;
  }
  if (!stereo) s.camera.baseline = 0;
  SimulatorOptions o;
  o.depth = o.labels = truth;
  auto sim = Simulator::Create(s, s.seed, o, &error);
  if (!sim) state.SkipWithError(error.c_str());
  return sim;
}

void RenderLoop(benchmark::State& state, const std::string& scene, bool truth, bool stereo) {
  auto sim = Make(scene, truth, stereo, state);
  if (!sim) return;
  Frame frame;
  std::string error;
  for (auto _ : state) {
    sim->Step({0.3, 0.05}, 0.05);
    if (!sim->Render(&frame, &error)) {
      state.SkipWithError(error.c_str());
      break;
    }
    benchmark::DoNotOptimize(frame.views[0].color.pixels.data());
  }
  state.counters["triangles"] = static_cast<double>(sim->triangle_count());
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// Colour only, with readback: what a monocular navigator consumes.
void BM_MonoFrame(benchmark::State& state, const char* scene) {
  RenderLoop(state, scene, false, false);
}
// Colour + depth + labels + ground-truth statistics (slopes, rock masks).
void BM_MonoFrameWithTruth(benchmark::State& state, const char* scene) {
  RenderLoop(state, scene, true, false);
}
// Both views of the stereo rig (colour), plus truth from the left.
void BM_StereoFrameWithTruth(benchmark::State& state, const char* scene) {
  RenderLoop(state, scene, true, true);
}

// Building a world: generation, textures, geometry and upload.
void BM_BuildSimulator(benchmark::State& state, const char* scene) {
  for (auto _ : state) {
    auto sim = Make(scene, false, false, state);
    if (!sim) break;
    state.counters["triangles"] = static_cast<double>(sim->triangle_count());
  }
}

BENCHMARK_CAPTURE(BM_MonoFrame, grassland_sparse, "grassland_sparse")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MonoFrame, grassland_dense, "grassland_dense")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MonoFrame, mars_yard, "mars_yard")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MonoFrameWithTruth, grassland_sparse, "grassland_sparse")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_StereoFrameWithTruth, mars_yard, "mars_yard")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BuildSimulator, grassland_sparse, "grassland_sparse")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
