// Speed of the stereo terrain assessment (Howard et al. 2001): the full pipeline from a stereo pair
// to the traversability of the view and its three sectors, side by side with the bare disparity
// matcher it is built on (cv::StereoSGBM::compute with the assessor's DisparitySettings, grey
// images), at 640×480 and 1280×960. Inputs: the real pairs of ../shared/real_stereo next to the
// source tree (marsyard 640×480, devon_island_a 1280×960; skipped when absent) and rendered frames.
// Targets: ≥ 10 Hz at 640×480 on the 2-core reference machine (issue 7); the whole assessment
// ≤ 1.5× the bare matcher at both sizes (issue 19). After the run a table gives that ratio per
// input, from the separate cases and from Interleaved/<input>, which runs both in turn in every
// iteration (robust to a load that changes during the run), in wall time and in CPU time of all
// threads. Counters give the share of each stage:
// disparity (StereoSGBM), rocks (horizon, ground signature, region growing), plane (PCL voxel grid
// + RANSAC, view and sectors) and fuzzy (the rule base). Real time is measured: StereoSGBM's 3-way
// mode runs on OpenCV's thread pool.
#include <benchmark/benchmark.h>
#include <time.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "terrafis/sim/simulator.h"
#include "terrafis/terrain/terrain_assessment.h"

namespace {

using namespace terrafis::terrain;
using Clock = std::chrono::steady_clock;

// A stereo pair with its calibration, loaded once per input.
struct Pair {
  bool ok = false;
  std::string error;
  Image8 left, right;
  StereoCalibration calibration;
};

// What an input is: a real pair's folder under ../shared/real_stereo, or a rendered scenario at a
// size.
struct Input {
  std::string name;    // as the benchmark names it
  std::string folder;  // real pair; empty = rendered
  std::string scene;
  int width = 640, height = 480;
};

Pair LoadReal(const Input& in) {
  Pair p;
  const std::string dir = std::string(TERRAFIS_SOURCE_DIR) + "/../shared/real_stereo/" + in.folder;
  std::string error;
  if (!ReadStereoCalibration(dir + "/calib.yaml", &p.calibration, &error) ||
      !ReadImage(dir + "/left.png", 3, &p.left, &error) ||
      !ReadImage(dir + "/right.png", 3, &p.right, &error)) {
    p.error = "real pair " + in.folder + " not available: " + error;
    return p;
  }
  p.ok = true;
  return p;
}

Pair Render(const Input& in) {
  Pair p;
  Scenario s;
  if (!LoadScenario(ResolveScenarioPath(in.scene), &s, &p.error)) return p;
  if (s.camera.baseline <= 0) s.camera.baseline = 0.15;
  s.camera.width = in.width;
  s.camera.height = in.height;
  SimulatorOptions o;
  o.depth = o.labels = false;
  auto sim = Simulator::Create(s, s.seed, o, &p.error);
  Frame frame;
  if (!sim || !sim->Render(&frame, &p.error)) return p;
  p.left = frame.views[0].color;
  p.right = frame.views[1].color;
  p.calibration = StereoCalibration::FromRig(sim->rig());
  p.ok = true;
  return p;
}

const Pair& PairOf(const Input& in) {
  static std::map<std::string, Pair> pairs;
  auto it = pairs.find(in.name);
  if (it == pairs.end())
    it = pairs.emplace(in.name, in.folder.empty() ? Render(in) : LoadReal(in)).first;
  return it->second;
}

// Mean real time per iteration (ms) of each case, for the ratio table after the run.
std::map<std::string, double>& MeanMs(const std::string& kind) {
  static std::map<std::string, std::map<std::string, double>> ms;
  return ms[kind];
}

// CPU time of the whole process (every thread: StereoSGBM's and the assessor's stripes), ms.
double ProcessCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

cv::Mat Gray(const Image8& im) {
  cv::Mat view(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.pixels.data())), g;
  cv::cvtColor(view, g, cv::COLOR_RGB2GRAY);
  return g;
}

// The bare matcher: StereoSGBM as terrain/perception/src/stereo/disparity.cpp builds it from the
// settings the assessor uses for this pair's calibration (the default DisparitySettings with the
// search range resolved), for grey images.
cv::Ptr<cv::StereoSGBM> BareMatcher(const Pair& p) {
  std::string error;
  const auto assessor =
      TerrainAssessor::Create(p.calibration, TerrainAssessmentOptions(), "", &error);
  const DisparitySettings s = assessor ? assessor->disparity() : DisparitySettings();
  const int cn = 1, area = s.block_size * s.block_size;
  return cv::StereoSGBM::create(
      s.min_disparity, s.num_disparities, s.block_size, s.p1_per_pixel * cn * area,
      s.p2_per_pixel * cn * area, s.disp12_max_diff, s.pre_filter_cap, s.uniqueness_ratio,
      s.speckle_window, s.speckle_range,
      s.three_way ? cv::StereoSGBM::MODE_SGBM_3WAY : cv::StereoSGBM::MODE_SGBM);
}

// The bare matcher on the grey images as they are (no padding, no conversion to float).
void BareSgbm(benchmark::State& state, const Input& in) {
  const Pair& p = PairOf(in);
  if (!p.ok) {
    state.SkipWithError(p.error.c_str());
    return;
  }
  cv::Ptr<cv::StereoSGBM> sgbm = BareMatcher(p);
  const cv::Mat left = Gray(p.left), right = Gray(p.right);
  cv::Mat disparity;
  const Clock::time_point t0 = Clock::now();
  for (auto _ : state) {
    sgbm->compute(left, right, disparity);
    benchmark::DoNotOptimize(disparity.data);
  }
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  MeanMs("sgbm")[in.name] = ms / static_cast<double>(state.iterations());
  state.counters["Hz"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// The whole assessment (TerrainAssessor::Assess, no debug pictures).
void Assess(benchmark::State& state, const Input& in) {
  const Pair& p = PairOf(in);
  if (!p.ok) {
    state.SkipWithError(p.error.c_str());
    return;
  }
  std::string error;
  auto assessor = TerrainAssessor::Create(p.calibration, TerrainAssessmentOptions(), "", &error);
  if (!assessor) {
    state.SkipWithError(error.c_str());
    return;
  }
  TerrainAssessment result;
  double disparity = 0, rocks = 0, plane = 0, fuzzy = 0;
  const Clock::time_point t0 = Clock::now();
  for (auto _ : state) {
    if (!assessor->Assess(p.left, p.right, &result, nullptr, &error)) {
      state.SkipWithError(error.c_str());
      return;
    }
    disparity += result.ms_disparity;
    rocks += result.ms_rocks;
    plane += result.ms_plane;
    fuzzy += result.ms_fuzzy;
    benchmark::DoNotOptimize(result.view.traversability);
  }
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  const double n = static_cast<double>(state.iterations());
  MeanMs("assess")[in.name] = ms / n;
  const double total = disparity + rocks + plane + fuzzy;
  state.counters["ms_disparity"] = disparity / n;
  state.counters["ms_rocks"] = rocks / n;
  state.counters["ms_plane"] = plane / n;
  state.counters["ms_fuzzy"] = fuzzy / n;
  state.counters["share_disparity"] = disparity / total;
  state.counters["share_rocks"] = rocks / total;
  state.counters["share_plane"] = plane / total;
  state.counters["share_fuzzy"] = fuzzy / total;
  state.counters["Hz"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  const auto bare = MeanMs("sgbm").find(in.name);
  if (bare != MeanMs("sgbm").end()) state.counters["x_bare_sgbm"] = (ms / n) / bare->second;
}

// Both in turn in every iteration, so that a machine whose load changes during the run (other
// builds on the 2 cores) slows both alike: the ratio of the summed times is the robust figure.
void Interleaved(benchmark::State& state, const Input& in) {
  const Pair& p = PairOf(in);
  if (!p.ok) {
    state.SkipWithError(p.error.c_str());
    return;
  }
  std::string error;
  auto assessor = TerrainAssessor::Create(p.calibration, TerrainAssessmentOptions(), "", &error);
  if (!assessor) {
    state.SkipWithError(error.c_str());
    return;
  }
  cv::Ptr<cv::StereoSGBM> sgbm = BareMatcher(p);
  const cv::Mat left = Gray(p.left), right = Gray(p.right);
  cv::Mat disparity;
  TerrainAssessment result;
  double bare = 0, whole = 0, bare_cpu = 0, whole_cpu = 0;
  for (auto _ : state) {
    const double c0 = ProcessCpuMs();
    const Clock::time_point t0 = Clock::now();
    sgbm->compute(left, right, disparity);
    const Clock::time_point t1 = Clock::now();
    const double c1 = ProcessCpuMs();
    if (!assessor->Assess(p.left, p.right, &result, nullptr, &error)) {
      state.SkipWithError(error.c_str());
      return;
    }
    const Clock::time_point t2 = Clock::now();
    const double c2 = ProcessCpuMs();
    benchmark::DoNotOptimize(disparity.data);
    benchmark::DoNotOptimize(result.view.traversability);
    bare += std::chrono::duration<double, std::milli>(t1 - t0).count();
    whole += std::chrono::duration<double, std::milli>(t2 - t1).count();
    bare_cpu += c1 - c0;
    whole_cpu += c2 - c1;
  }
  const double n = static_cast<double>(state.iterations());
  MeanMs("interleaved_sgbm")[in.name] = bare / n;
  MeanMs("interleaved_assess")[in.name] = whole / n;
  state.counters["ms_bare_sgbm"] = bare / n;
  state.counters["ms_assess"] = whole / n;
  state.counters["x_bare_sgbm"] = whole / bare;
  // The same in CPU time of all threads: the work, less sensitive to other sessions' load.
  MeanMs("interleaved_cpu_sgbm")[in.name] = bare_cpu / n;
  MeanMs("interleaved_cpu_assess")[in.name] = whole_cpu / n;
  state.counters["cpu_ms_bare_sgbm"] = bare_cpu / n;
  state.counters["cpu_ms_assess"] = whole_cpu / n;
  state.counters["cpu_x_bare_sgbm"] = whole_cpu / bare_cpu;
}

const std::vector<Input>& Inputs() {
  static const std::vector<Input> inputs = {
      {"real_marsyard_640x480", "marsyard", "", 640, 480},
      {"rendered_mars_yard_640x480", "", "mars_yard", 640, 480},
      {"rendered_slanted_ramp_640x480", "", "slanted_ramp", 640, 480},
      {"real_devon_island_a_1280x960", "devon_island_a", "", 1280, 960},
      {"rendered_mars_yard_1280x960", "", "mars_yard", 1280, 960},
  };
  return inputs;
}

}  // namespace

int main(int argc, char** argv) {
  // Per input, the bare matcher first, then the assessment (which reports its ratio to it).
  for (const Input& in : Inputs()) {
    benchmark::RegisterBenchmark(("BareSgbm/" + in.name).c_str(), BareSgbm, in)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("Assess/" + in.name).c_str(), Assess, in)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("Interleaved/" + in.name).c_str(), Interleaved, in)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  // The issue-19 target: the whole assessment at most 1.5× the bare matcher; from the separate
  // cases and from the interleaved one.
  bool header = false;
  for (const Input& in : Inputs()) {
    for (const char* kind : {"", "interleaved_", "interleaved_cpu_"}) {
      const std::string k = kind;
      const auto bare = MeanMs(k + "sgbm").find(in.name);
      const auto whole = MeanMs(k + "assess").find(in.name);
      if (bare == MeanMs(k + "sgbm").end() || whole == MeanMs(k + "assess").end()) continue;
      if (!header) {
        std::printf("\n%-44s %12s %12s %8s\n", "input", "bare SGBM ms", "assess ms", "ratio");
        header = true;
      }
      const double ratio = whole->second / bare->second;
      const std::string label = in.name + (k == "interleaved_"       ? " (interleaved)"
                                           : k == "interleaved_cpu_" ? " (interleaved, CPU)"
                                                                     : "");
      std::printf("%-44s %12.2f %12.2f %8.2f%s\n", label.c_str(), bare->second, whole->second,
                  ratio, ratio <= 1.5 ? "" : "  > 1.5");
    }
  }
  return 0;
}
