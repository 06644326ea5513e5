// Simulator speed: 640×480 frames rendered by OSMesa (llvmpipe) with readback, for shipped scenes.
// Target (issue 6): ≥ 30 frames/s mono for a typical scene of ≤ 50 k triangles. Real time is
// measured because llvmpipe renders on its own threads; on a shared machine that depends on the
// load, so the counters also give the process's CPU time per frame (every thread: caller and
// llvmpipe's), which does not: cpu_ms = CPU milliseconds per frame, fps_1core = 1000 / cpu_ms (the
// frame rate one idle core sustains). `drawn` = triangles drawn per view after level-of-detail
// selection, `triangles` = stored in the scene.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <memory>
#include <string>

#include "terrafis/sim/simulator.h"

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

double ProcessCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void RenderLoop(benchmark::State& state, const std::string& scene, bool truth, bool stereo) {
  auto sim = Make(scene, truth, stereo, state);
  if (!sim) return;
  Frame frame;
  std::string error;
  // One frame before timing: the first draw compiles llvmpipe's shader variants.
  sim->Render(&frame, &error);
  const double cpu0 = ProcessCpuSeconds();
  for (auto _ : state) {
    sim->Step({0.3, 0.05}, 0.05);
    if (!sim->Render(&frame, &error)) {
      state.SkipWithError(error.c_str());
      break;
    }
    benchmark::DoNotOptimize(frame.views[0].color.pixels.data());
  }
  const double cpu_ms = 1e3 * (ProcessCpuSeconds() - cpu0) /
                        static_cast<double>(std::max<long>(1, state.iterations()));
  state.counters["cpu_ms"] = cpu_ms;
  state.counters["fps_1core"] = cpu_ms > 0 ? 1e3 / cpu_ms : 0;
  state.counters["drawn"] = static_cast<double>(frame.views[0].triangles_drawn);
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
BENCHMARK_CAPTURE(BM_MonoFrame, slanted_ramp, "slanted_ramp")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MonoFrameWithTruth, grassland_sparse, "grassland_sparse")
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MonoFrameWithTruth, mars_yard, "mars_yard")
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
