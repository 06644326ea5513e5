// Replay cost of the funnel-lane path follower (Chen & Birchfield 2009) per frame at 320×240 with
// up to 60 features per segment: tracking, RANSAC roll removal, the funnel-lane votes, eq. 4 and
// the correspondence search at segment starts. Target (issue 9): ≥ 100 frames/s on one core.
// The frames are a recorded teaching drive of follow_indoor, rendered once before timing; the
// replay runs over the same frames with their odometry (OpenCV is held to one thread).
#include <benchmark/benchmark.h>

#include <numbers>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "terrafis/sim/scenario.h"
#include "terrafis/sim/simulator.h"
#include "terrafis/terrain/path_follower.h"

namespace {

using namespace terrafis::terrain;

struct Recording {
  std::vector<Image8> frames;
  std::vector<Pose> odometry;
  TaughtPath path;
  std::string error;
};

// Teaching options of the recording. dense 0: the default options (60 corners at detection, of
// which 10-30 are tracked in replay); 1: 120 corners 10 px apart (about 48 tracked); 2: 300
// corners 8 px apart, every segment then trimmed to its first 75 survivors, so that about 60 are
// tracked in every replayed frame (the 60-feature case; the `features` counter says how
// many were).
TeachOptions Teaching(int dense) {
  TeachOptions t;
  if (dense == 1) {
    t.tracker.max_features = 120;
    t.tracker.min_distance = 10;
  } else if (dense == 2) {
    t.tracker.max_features = 300;
    t.tracker.min_distance = 8;
    t.tracker.quality_level = 0.001;
  }
  return t;
}

constexpr std::size_t kTrimmedFeatures = 75;

Recording* Record(int dense) {
  auto* rec = new Recording;
  Scenario s;
  if (!LoadScenario(ResolveScenarioPath("follow_indoor"), &s, &rec->error)) return rec;
  SimulatorOptions so;
  so.depth = so.labels = so.right_view = false;
  auto sim = Simulator::Create(s, s.seed, so, &rec->error);
  if (!sim) return rec;
  PathTeacher teacher{Teaching(dense)};
  std::size_t next = 0;
  for (int i = 0; i < 400 && next < s.drive.route.size(); ++i) {
    Frame f;
    if (!sim->Render(&f, &rec->error)) return rec;
    rec->frames.push_back(f.views[0].color);
    rec->odometry.push_back(sim->robot().odometry());
    if (!teacher.AddFrame(f.views[0].color, rec->odometry.back(), f.truth.time, &rec->error))
      return rec;
    sim->Step(FollowRoute(sim->robot().pose(), s.drive.route, s.drive.speed,
                          s.robot.max_turn_rate_deg * std::numbers::pi / 180, &next),
              s.drive.dt);
  }
  rec->path = teacher.Finish();
  if (dense == 2)
    for (auto& segment : rec->path.segments)
      if (segment.features.size() > kTrimmedFeatures) segment.features.resize(kTrimmedFeatures);
  return rec;
}

const Recording& Recorded(int dense) {
  static Recording* recordings[3] = {nullptr, nullptr, nullptr};
  if (!recordings[dense]) recordings[dense] = Record(dense);
  return *recordings[dense];
}

void BM_ReplayFrame(benchmark::State& state) {
  cv::setNumThreads(1);
  const Recording& rec = Recorded(static_cast<int>(state.range(0)));
  if (!rec.error.empty() || rec.frames.empty()) {
    state.SkipWithError(rec.error.c_str());
    return;
  }
  auto follower = std::make_unique<PathFollower>(rec.path, FollowerOptions());
  std::size_t i = 0;
  double features = 0;
  for (auto _ : state) {
    if (i == rec.frames.size() || follower->finished()) {
      state.PauseTiming();
      follower = std::make_unique<PathFollower>(rec.path, FollowerOptions());
      i = 0;
      state.ResumeTiming();
    }
    const FollowStep step = follower->Update(rec.frames[i], rec.odometry[i]);
    features += step.features;
    ++i;
    benchmark::DoNotOptimize(step.command.turn_rate);
  }
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["features"] = features / static_cast<double>(state.iterations());
  state.counters["width"] = rec.frames[0].width;
  state.counters["height"] = rec.frames[0].height;
}
BENCHMARK(BM_ReplayFrame)->ArgName("dense")->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_TeachFrame(benchmark::State& state) {
  cv::setNumThreads(1);
  const Recording& rec = Recorded(0);
  if (!rec.error.empty() || rec.frames.empty()) {
    state.SkipWithError(rec.error.c_str());
    return;
  }
  auto teacher = std::make_unique<PathTeacher>(TeachOptions());
  std::size_t i = 0;
  std::string error;
  for (auto _ : state) {
    if (i == rec.frames.size()) {
      state.PauseTiming();
      teacher = std::make_unique<PathTeacher>(TeachOptions());
      i = 0;
      state.ResumeTiming();
    }
    teacher->AddFrame(rec.frames[i], rec.odometry[i], 0.2 * i, &error);
    ++i;
  }
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TeachFrame)->Unit(benchmark::kMillisecond);

}  // namespace
BENCHMARK_MAIN();
