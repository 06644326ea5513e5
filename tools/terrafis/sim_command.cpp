// `terrafis sim render|labelset|drive`: the headless outdoor simulator. `render` drives a scenario
// and writes frames, ground truth and calibration; `labelset` writes a labelled stereo set for the
// tuner (labels from the rover's mechanical limits, see terrafis/sim/labelset.h); `drive` runs
// a navigator in closed loop and reports collisions, clearance and success with a top-view plot.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "command.h"
#include "terrafis/sim/drive.h"
#include "terrafis/sim/labelset.h"
#include "terrafis/sim/path_follow_sim.h"
#include "terrafis/sim/simulator.h"
#include "terrain_binary.h"

namespace terrafis::cli {
namespace {

class SimCommand : public Command {
 public:
  void Setup(CLI::App& app) override {
    app.description(
        "Headless simulated outdoor world (OSMesa software rendering): frames with ground truth.");
    app.require_subcommand(1);
    render_ = app.add_subcommand("render",
                                 "drive a scenario and write frames, ground truth and calibration");
    render_
        ->add_option("SCENARIO", render_options_.scenario,
                     "scenario file, or the name of a shipped one (terrain/sim/scenarios)")
        ->required();
    render_->add_option("--out", render_options_.out_dir, "output directory")->required();
    render_->add_option("--seed", render_options_.seed, "world seed (default: the scenario's)");
    render_
        ->add_option("--frames", render_options_.frames,
                     "number of frames (default: the scenario's drive.frames)")
        ->check(CLI::Range(0, 100000));
    render_->add_flag("--no-depth{false}", render_options_.write_depth,
                      "do not write depth images");
    render_->add_flag("--no-masks{false}", render_options_.write_labels, "do not write rock masks");

    labelset_ =
        app.add_subcommand("labelset", "write a labelled stereo set (images, facts, labels 0..10)");
    labelset_
        ->add_option("SCENARIO", label_options_.scenario,
                     "scenario file, or the name of a shipped one")
        ->required();
    labelset_->add_option("--count", label_options_.count, "number of samples")
        ->check(CLI::Range(1, 10000));
    labelset_
        ->add_option("--out", label_options_.out_dir, "output directory, e.g. labeled_sets/NAME")
        ->required();
    labelset_->add_option("--seed", label_options_.seed,
                          "first seed (sample i uses seed + i; default: the scenario's)");
    labelset_->add_option("--min-range", label_options_.limits.min_range,
                          "nearest assessed ground (m)");
    labelset_->add_option("--max-range", label_options_.limits.max_range,
                          "farthest assessed ground (m)");
    labelset_->add_option("--detection-pixels", label_options_.limits.detection_pixels,
                          "smallest rock a processed image shows (pixels)");

    drive_ = app.add_subcommand("drive", "drive a scenario in closed loop with a navigator");
    drive_
        ->add_option("SCENARIO", drive_options_.scenario,
                     "scenario file, or the name of a shipped one")
        ->required();
    drive_->add_option("--controller", controller_, "navigator")
        ->check(CLI::IsMember(terrain::ControllerNames()))
        ->required();
    drive_->add_option("--seed", drive_options_.seed, "world seed (default: the scenario's)");
    drive_->add_option("--out", drive_options_.out_dir,
                       "write report.json, path.csv and top_view.png here");
    drive_
        ->add_option("--time", drive_options_.time_limit,
                     "time limit in simulated seconds (default: the scenario's drive)")
        ->check(CLI::Range(0.0, 36000.0));
    drive_
        ->add_option("--frame-rate", drive_options_.frame_rate,
                     "frames per simulated second the navigator sees")
        ->check(CLI::Range(0.1, 100.0));
    drive_->add_flag("--stop-on-collision", drive_options_.stop_on_collision,
                     "end the run at the first collision");
    drive_->add_option("--set", controller_settings_, "navigator option as key=value (repeatable)");
    drive_->add_flag("--json", drive_json_, "print the report as JSON");

    teach_ = app.add_subcommand(
        "teach", "scripted teaching drive along a route; writes a taught path (.tfpath)");
    teach_->add_option("SCENARIO", teach_scenario_, "scenario file or shipped name")->required();
    teach_->add_option("--out", teach_out_, "taught path to write (.tfpath)")->required();
    teach_
        ->add_option("--route", teach_route_,
                     "waypoints x1,y1,x2,y2,... (commas or spaces; default: the scenario's "
                     "drive.route)")
        ->delimiter(',');
    teach_->add_option("--frames", teach_options_.frames_dir,
                       "also write the frames and odometry.csv here (for `follow teach|replay`)");
    teach_->add_option("--seed", teach_options_.world_seed, "world seed (default: the scenario's)");
  }

  // `sim teach`: the teaching phase of Chen & Birchfield (2009) driven by pure pursuit.
  bool Teach(std::string* summary, std::string* error) {
    if (teach_route_.size() % 2 != 0 || teach_route_.size() == 2) {
      *error = "--route needs at least two x,y waypoints";
      return false;
    }
    for (std::size_t i = 0; i + 1 < teach_route_.size(); i += 2)
      teach_options_.route.emplace_back(teach_route_[i], teach_route_[i + 1]);
    terrain::Scenario scenario;
    if (!terrain::LoadScenario(terrain::ResolveScenarioPath(teach_scenario_), &scenario, error))
      return false;
    terrain::TeachRun run;
    if (!terrain::TeachInSimulator(scenario, teach_options_, &run, error)) return false;
    if (!terrain::SaveTaughtPath(run.path, teach_out_, error)) return false;
    *summary = "taught " + std::to_string(run.path.segments.size()) + " segments (" +
               std::to_string(run.path.Length()) + " m odometry, " + std::to_string(run.frames) +
               " frames) of '" + scenario.name + "' into " + teach_out_;
    return true;
  }

  int RunDrive() {
    std::string error;
    terrain::ControllerOptions settings;
    for (const std::string& kv : controller_settings_) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) {
        std::fprintf(stderr, "terrafis: error: --set expects key=value, got '%s'\n", kv.c_str());
        return kExitUsage;
      }
      settings[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    auto controller = terrain::MakeController(controller_, settings, &error);
    if (!controller) {
      std::fprintf(stderr, "terrafis: error: %s\n", error.c_str());
      return kExitUsage;
    }
    if (isatty(STDERR_FILENO)) {
      drive_options_.progress = [](int step, int steps, const terrain::DriveSample& s) {
        if (step % 10 != 0 && step != steps) return;
        std::fprintf(stderr, "\rstep %d/%d  t=%.1f s  x=%.2f y=%.2f  clearance %.2f m   ", step,
                     steps, s.time, s.pose.x, s.pose.y, s.clearance);
        if (step == steps) std::fprintf(stderr, "\n");
      };
    }
    terrain::DriveReport report;
    if (!terrain::RunDrive(drive_options_, controller.get(), &report, &error)) {
      if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\n");
      std::fprintf(stderr, "%s\n",
                   error.find("error:") == std::string::npos ? ("terrafis: error: " + error).c_str()
                                                             : error.c_str());
      return kExitBadInput;
    }
    if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\n");
    std::printf("%s\n", drive_json_ ? report.Json().c_str() : report.BriefReport().c_str());
    if (!drive_options_.out_dir.empty() && !drive_json_)
      std::printf("wrote %s/{report.json,path.csv,top_view.png}\n", drive_options_.out_dir.c_str());
    return kExitOk;
  }

  int Run() override {
    std::string summary, error;
    bool ok = false;
    if (drive_->parsed()) return RunDrive();
    if (teach_->parsed()) {
      ok = Teach(&summary, &error);
    } else if (render_->parsed()) {
      ok = RunRenderJob(render_options_, &summary, &error);
    } else {
      ok = RunLabelSetJob(label_options_, &summary, &error);
    }
    if (!ok) {
      std::fprintf(stderr, "%s\n",
                   error.find("error:") == std::string::npos ? ("terrafis: error: " + error).c_str()
                                                             : error.c_str());
      return kExitBadInput;
    }
    std::printf("%s\n", summary.c_str());
    return kExitOk;
  }

 private:
  CLI::App* render_ = nullptr;
  CLI::App* labelset_ = nullptr;
  CLI::App* drive_ = nullptr;
  terrain::DriveOptions drive_options_;
  std::string controller_;
  std::vector<std::string> controller_settings_;
  bool drive_json_ = false;
  CLI::App* teach_ = nullptr;
  std::string teach_scenario_, teach_out_;
  std::vector<double> teach_route_;
  terrain::TeachRunOptions teach_options_;
  terrain::RenderJobOptions render_options_;
  terrain::LabelSetOptions label_options_;
};

}  // namespace

TERRAFIS_REGISTER_COMMAND(SimCommand, "sim", kSimSummary)

}  // namespace terrafis::cli
