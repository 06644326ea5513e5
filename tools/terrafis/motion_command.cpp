// `terrafis motion FRAMES_DIR|VIDEO`: runs the monocular motion navigator of Ravari, Taghirad and
// Tamjidi (2009) over recorded frames, prints each decision (text or JSON) and, with --out, writes
// the annotated frames of the paper's Fig. 6. Frames written by `terrafis sim render` come with a
// truth.jsonl whose IMU and odometry records are used as the robot's sensors.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "command.h"
#include "files.h"
#include "terrafis/terrain/motion_navigator.h"
#include "terrain_binary.h"

namespace terrafis::cli {
namespace {

namespace fs = std::filesystem;

std::string Direction(double rotation) {
  if (rotation <= -0.0005) return "left";  // what %+.3f shows as non-zero
  if (rotation >= 0.0005) return "right";
  return "straight";
}

class MotionCommand : public Command {
 public:
  void Setup(CLI::App& app) override {
    app.description(
        "Monocular motion scoring and fuzzy steering (Ravari et al. 2009) over recorded frames: "
        "prints each decision; --out writes annotated frames.");
    app.add_option("FRAMES", input_,
                   "directory of frames (left_*.png from `terrafis sim render`, else every "
                   "image, by name) or a video file")
        ->required();
    app.add_option("--out", out_dir_, "write annotated frames (motion_NNNNNN.png) here");
    app.add_flag("--json", json_, "print the decisions as one JSON document");
    app.add_flag("--features", features_, "with --json: every feature's dv, v_y and score");
    app.add_flag("--all-frames", all_frames_, "print every frame, not only decisions");
    app.add_option("--config", config_, "YAML file of navigator options (key: value)");
    app.add_option("--set", sets_, "navigator option KEY=VALUE (repeatable; after --config)");
    app.add_option("--sensors", sensors_path_,
                   "truth.jsonl with IMU and odometry per frame (default: FRAMES/truth.jsonl "
                   "when present)");
    app.add_flag("--no-sensors", no_sensors_, "ignore IMU and odometry records");
    app.add_flag("--print-options", print_options_, "print the effective options as YAML and exit");
  }

  int Run() override {
    terrain::MotionNavigatorOptions options;
    std::string error;
    if (!config_.empty() && !terrain::LoadMotionOptions(config_, &options, &error))
      return Fail(error);
    for (const std::string& kv : sets_) {
      const std::size_t eq = kv.find('=');
      if (eq == std::string::npos || eq == 0)
        throw UsageError("--set expects KEY=VALUE, got '" + kv + "'");
      if (!terrain::SetMotionOption(kv.substr(0, eq), kv.substr(eq + 1), &options, &error))
        return Fail(error);
    }
    if (print_options_) {
      std::fputs(terrain::MotionOptionsYaml(options).c_str(), stdout);
      return kExitOk;
    }
    auto navigator = terrain::MotionNavigator::Create(options, &error);
    if (!navigator) return Fail(error);
    auto source = terrain::FrameSource::Open(input_, &error);
    if (!source) return Fail(error);

    std::vector<terrain::MotionSensors> sensors;
    if (!no_sensors_) {
      std::string path = sensors_path_;
      std::error_code ec;
      if (path.empty() && fs::is_directory(input_, ec) &&
          fs::exists(fs::path(input_) / "truth.jsonl", ec))
        path = (fs::path(input_) / "truth.jsonl").string();
      if (!path.empty() && !terrain::ReadMotionSensors(path, &sensors, &error)) return Fail(error);
    }
    if (!out_dir_.empty()) {
      std::error_code ec;
      fs::create_directories(out_dir_, ec);
      if (ec || !fs::is_directory(out_dir_))
        return Fail(out_dir_ + ": error: cannot create the output directory");
    }

    std::vector<std::string> records;
    terrain::Image8 frame;
    int frames = 0, decisions = 0;
    while (source->Next(&frame)) {
      const terrain::MotionSensors s =
          frames < static_cast<int>(sensors.size()) ? sensors[frames] : terrain::MotionSensors{};
      const terrain::MotionStep& step = navigator->Update(frame, s);
      if (!out_dir_.empty()) {
        const terrain::Image8 annotated =
            terrain::AnnotateMotionFrame(frame, step, navigator->features());
        const std::string path =
            (fs::path(out_dir_) / fmt::format("motion_{:06d}.png", frames)).string();
        if (!terrain::WritePng(annotated, path, &error)) return Fail(error);
      }
      if (step.decided) ++decisions;
      if (step.decided || all_frames_) {
        if (json_) {
          records.push_back(
              terrain::MotionStepJson(step, features_ ? &navigator->features() : nullptr));
        } else if (step.decided) {
          std::printf(
              "frame %d (%s): S_L %.3f (%d)  S_M %.3f (%d)  S_R %.3f (%d)  rotation %+.3f deg "
              "(%s)\n",
              step.frame, source->CurrentName().c_str(), step.column_score[0], step.column_count[0],
              step.column_score[1], step.column_count[1], step.column_score[2],
              step.column_count[2], step.rotation_deg, Direction(step.rotation_deg).c_str());
        } else {
          std::printf("frame %d (%s): %s, %d tracks%s\n", step.frame, source->CurrentName().c_str(),
                      step.initialising ? "initialising"
                                        : (step.discounted ? "discounted (IMU)" : "no decision"),
                      step.tracks, step.redetected ? ", re-detected" : "");
        }
      }
      ++frames;
    }
    if (!source->error().empty()) return Fail(source->error());
    if (frames == 0) return Fail(input_ + ": error: no frames could be read");
    if (json_) {
      std::string doc = "{\"frames\":" + std::to_string(frames) +
                        ",\"decisions\":" + std::to_string(decisions) + ",\"steps\":[";
      for (std::size_t i = 0; i < records.size(); ++i) doc += (i ? "," : "") + records[i];
      doc += "]}\n";
      std::fputs(doc.c_str(), stdout);
    } else {
      std::printf("%d frames, %d decisions%s\n", frames, decisions,
                  out_dir_.empty() ? "" : (", annotated frames in " + out_dir_).c_str());
    }
    return kExitOk;
  }

 private:
  static int Fail(const std::string& error) {
    std::fprintf(stderr, "%s\n",
                 error.find("error:") == std::string::npos ? ("terrafis: error: " + error).c_str()
                                                           : error.c_str());
    return kExitBadInput;
  }

  std::string input_, out_dir_, config_, sensors_path_;
  std::vector<std::string> sets_;
  bool json_ = false, features_ = false, all_frames_ = false, no_sensors_ = false,
       print_options_ = false;
};

}  // namespace

TERRAFIS_REGISTER_COMMAND(MotionCommand, "motion", kMotionSummary)

}  // namespace terrafis::cli
