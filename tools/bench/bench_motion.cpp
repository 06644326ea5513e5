// Monocular motion navigation (Ravari et al. 2009) at 640x480 with 250 features: tracking +
// scoring + decision per frame (target >= 60 frames/s on one core, as a mean over a drive that
// includes the re-detection frames), and the fuzzy systems' share of the frame time. The frames
// are rendered once before timing: a drive through the shipped sparse grassland.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "terrafis/sim/simulator.h"
#include "terrafis/terrain/motion_navigator.h"

namespace {

using namespace terrafis::terrain;

const std::vector<Image8>& Frames() {
  static const std::vector<Image8> frames = [] {
    std::vector<Image8> out;
    Scenario scenario;
    std::string error;
    if (!LoadScenario(ResolveScenarioPath("grassland_sparse"), &scenario, &error)) {
      std::fprintf(stderr, "%s\n", error.c_str());
      std::exit(1);
    }
    SimulatorOptions so;
    so.depth = false;
    so.labels = false;
    so.right_view = false;
    auto sim = Simulator::Create(scenario, 0, so, &error);
    if (!sim) {
      std::fprintf(stderr, "%s\n", error.c_str());
      std::exit(1);
    }
    // 30 s at 10 frames/s and 0.3 m/s with a slow weave, so features leave the view sideways and
    // at the bottom and the tracker re-detects now and then, as in a real drive.
    for (int i = 0; i < 300; ++i) {
      Frame frame;
      if (!sim->Render(&frame, &error)) {
        std::fprintf(stderr, "%s\n", error.c_str());
        std::exit(1);
      }
      out.push_back(std::move(frame.views[0].color));
      sim->Step({0.3, 0.15 * std::sin(i * 0.05)}, 0.1);
    }
    return out;
  }();
  return frames;
}

// One navigator over the whole drive, again and again (reset between passes, untimed).
void BM_MotionNavigatorFrame(benchmark::State& state) {
  const std::vector<Image8>& frames = Frames();
  MotionNavigatorOptions options;
  options.memory = state.range(0) != 0;
  std::string error;
  auto nav = MotionNavigator::Create(options, &error);
  if (!nav) {
    state.SkipWithError(error.c_str());
    return;
  }
  std::size_t i = 0;
  double tracking = 0, scoring = 0, steering = 0, features = 0;
  int redetections = 0, count = 0;
  for (auto _ : state) {
    if (i == frames.size()) {
      state.PauseTiming();
      nav->Reset();
      i = 0;
      state.ResumeTiming();
    }
    const MotionStep& step = nav->Update(frames[i++]);
    benchmark::DoNotOptimize(step.rotation_deg);
    tracking += step.tracking_seconds;
    scoring += step.scoring_seconds;
    steering += step.steering_seconds;
    features += step.tracks;
    redetections += step.redetected;
    ++count;
  }
  const double total = tracking + scoring + steering;
  state.counters["frames_per_s"] = benchmark::Counter(count, benchmark::Counter::kIsRate);
  state.counters["tracking_ms"] = 1e3 * tracking / count;
  state.counters["fis1_ms"] = 1e3 * scoring / count;
  state.counters["fis2_ms"] = 1e3 * steering / count;
  state.counters["fuzzy_share_pct"] = total > 0 ? 100 * (scoring + steering) / total : 0;
  state.counters["mean_tracks"] = features / count;
  state.counters["redetect_pct"] = 100.0 * redetections / count;
}
BENCHMARK(BM_MotionNavigatorFrame)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("memory")
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
