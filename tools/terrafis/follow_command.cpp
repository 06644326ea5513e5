// `terrafis follow teach|replay|evaluate`: teach-and-replay path following (Chen & Birchfield
// 2009) on recorded frames with odometry, and the simulator evaluation protocol (accuracy,
// repeatability, lateral offsets, roll compensation) behind the README's results.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "command.h"
#include "files.h"
#include "terrafis/sim/path_follow_sim.h"
#include "terrafis/terrain/path_follower.h"
#include "terrain_binary.h"

namespace terrafis::cli {
namespace {

class FollowCommand : public Command {
 public:
  void Setup(CLI::App& app) override {
    app.description(
        "Teach-and-replay path following with the funnel lane (Chen & Birchfield 2009), no "
        "camera calibration.");
    app.require_subcommand(1);
    teach_ = app.add_subcommand("teach", "build a taught path (.tfpath) from frames + odometry");
    teach_->add_option("FRAMES", frames_, "directory of frames (left_*.png, or all .png/.jpg)")
        ->required();
    teach_->add_option("--odometry", odometry_, "truth.jsonl of `sim render`, or CSV x,y,yaw_deg")
        ->required();
    teach_->add_option("--out", out_, "taught path to write (.tfpath)")->required();
    teach_->add_option("--features", features_, "features per segment (paper: 60)")
        ->check(CLI::Range(8, 1000));

    replay_ = app.add_subcommand(
        "replay", "run the replay controller on recorded frames + odometry (open loop)");
    replay_->add_option("FRAMES", frames_, "directory of frames")->required();
    replay_->add_option("--odometry", odometry_, "odometry file (as for teach)")->required();
    replay_->add_option("--taught", taught_, "taught path (.tfpath)")->required();
    replay_->add_option("--out", out_, "CSV of the per-frame decisions (default: stdout)");
    replay_->add_flag("--no-roll", no_roll_, "do not compensate image roll");
    replay_->add_option("--gamma", follower_.gamma, "pixel-to-radian gain γ");
    replay_->add_option("--parallax-weight", follower_.parallax_weight,
                        "weight a funnel vote by 1 + W × the feature's taught parallax (px/m)");

    evaluate_ = app.add_subcommand("evaluate",
                                   "the evaluation protocol in the simulator (several minutes)");
    evaluate_->add_option("--replays", eval_.replays, "replays per path (paper: 10)")
        ->check(CLI::Range(1, 100));
    evaluate_->add_option("--scenario", eval_.scenarios, "paths to evaluate (default: all three)");
    evaluate_->add_option("--out", eval_.out_dir, "directory for report.md and report.json");
    evaluate_->add_option("--offsets", eval_.offsets, "lateral start offsets (m)");
    evaluate_->add_flag("--no-offsets", no_offsets_, "skip the lateral-offset replays");
    evaluate_->add_option("--offset-scenario", eval_.offset_scenario, "path for the offsets");
    evaluate_->add_option("--offset-seed", eval_.offset_seed,
                          "noise seed of the first offset replay (+1 for each further offset)");
    evaluate_->add_option("--roll-scenario", eval_.rough_scenario,
                          "path for the roll study (with and without compensation)");
    evaluate_->add_flag("--no-roll-study", no_roll_study_, "skip the roll study");
    evaluate_->add_flag("--roll-from-rows", roll_from_rows_,
                        "estimate roll from the features' vertical shifts (a line against x) "
                        "instead of from the pairs' change of direction");
    evaluate_->add_option("--distance-sigma", eval_.follower.distance_sigma_fraction,
                          "σ_d of eq. 4 as a fraction of the taught segment length");
    evaluate_->add_option("--max-overrun", eval_.follower.max_overrun_fraction,
                          "forced transition this far past the taught length (fraction)");
    evaluate_->add_option("--lookahead-time", eval_.follower.heading_lookahead_time,
                          "θ_o samples the taught heading this many seconds ahead");
    evaluate_
        ->add_option("--search", search_,
                     "correspondence search half-window at a segment start (px: X Y)")
        ->expected(2);
    evaluate_->add_option("--match-margin", eval_.follower.min_match_margin,
                          "drop a correspondence whose second NCC peak is this close to the best");
    evaluate_->add_option("--parallax-weight", eval_.follower.parallax_weight,
                          "weight a funnel vote by 1 + W × the feature's taught parallax (px/m)");
    evaluate_->add_option("--gamma", eval_.follower.gamma, "pixel-to-radian gain γ");
    evaluate_->add_option("--eta", eval_.follower.eta, "weight η of the visual term (eq. 1)");
    evaluate_->add_option("--added-roll", added_roll_deg_,
                          "repeat the roll study with the replay camera rolled ± this much more "
                          "(deg, a 4 m sinusoid; 0 = not repeated)");
    evaluate_->add_option("--teach-turn-rate", eval_.teach_turn_rate_deg,
                          "turn-rate limit of the teaching drives (deg/s, 0 = the robot's)");
  }

  int Run() override {
    std::string error;
    bool ok = false;
    if (teach_->parsed()) {
      ok = Teach(&error);
    } else if (replay_->parsed()) {
      ok = Replay(&error);
    } else {
      std::string report;
      if (no_offsets_) eval_.offsets.clear();
      eval_.added_roll = added_roll_deg_ * std::numbers::pi / 180;
      if (search_.size() == 2) {
        eval_.follower.search_x = search_[0];
        eval_.follower.search_y = search_[1];
      }
      if (no_roll_study_) eval_.rough_scenario.clear();
      if (roll_from_rows_) eval_.follower.roll_from_rows = true;
      ok = terrain::RunFollowEvaluation(eval_, &report, &error);
      if (ok) std::printf("%s", report.c_str());
    }
    if (!ok) {
      std::fprintf(stderr, "%s\n",
                   error.find("error:") == std::string::npos ? ("terrafis: error: " + error).c_str()
                                                             : error.c_str());
      return kExitBadInput;
    }
    return kExitOk;
  }

 private:
  bool LoadRecording(std::vector<std::string>* files,
                     std::vector<terrain::OdometryRecord>* odometry, std::string* error) {
    if (!terrain::ListFrameFiles(frames_, files, error)) return false;
    if (!terrain::LoadOdometry(odometry_, odometry, error)) return false;
    if (files->size() != odometry->size()) {
      *error = fmt::format("{} frames in {} but {} odometry records in {}", files->size(), frames_,
                           odometry->size(), odometry_);
      return false;
    }
    return true;
  }

  bool Teach(std::string* error) {
    std::vector<std::string> files;
    std::vector<terrain::OdometryRecord> odometry;
    if (!LoadRecording(&files, &odometry, error)) return false;
    terrain::TeachOptions options;
    if (features_ > 0) options.tracker.max_features = features_;
    terrain::PathTeacher teacher(options);
    for (std::size_t i = 0; i < files.size(); ++i) {
      terrain::Image8 frame;
      if (!terrain::ReadImage(files[i], 1, &frame, error)) return false;
      if (!teacher.AddFrame(frame, odometry[i].odometry, odometry[i].time, error)) {
        *error = files[i] + ": " + *error;
        return false;
      }
    }
    const terrain::TaughtPath path = teacher.Finish();
    if (path.segments.empty()) {
      *error = "the recording is too short to teach a path (" + std::to_string(files.size()) +
               " frames)";
      return false;
    }
    if (!terrain::SaveTaughtPath(path, out_, error)) return false;
    std::size_t features = 0;
    for (const auto& s : path.segments) features += s.features.size();
    std::printf("taught %zu segments, %.2f m, %zu milestone features from %zu frames into %s\n",
                path.segments.size(), path.Length(), features, files.size(), out_.c_str());
    return true;
  }

  bool Replay(std::string* error) {
    std::vector<std::string> files;
    std::vector<terrain::OdometryRecord> odometry;
    if (!LoadRecording(&files, &odometry, error)) return false;
    terrain::TaughtPath path;
    if (!terrain::LoadTaughtPath(taught_, &path, error)) return false;
    follower_.roll_compensation = !no_roll_;
    std::string why;
    if (!follower_.IsValid(&why)) {
      *error = why;
      return false;
    }
    terrain::PathFollower follower(path, follower_);
    std::string csv =
        "frame,segment,features,speed,turn_rate_deg,theta_visual_deg,theta_odometry_deg,roll_deg,"
        "delta,delta_previous,distance,switched,finished\n";
    constexpr double kDeg = 180 / 3.14159265358979323846;
    for (std::size_t i = 0; i < files.size(); ++i) {
      terrain::Image8 frame;
      if (!terrain::ReadImage(files[i], 1, &frame, error)) return false;
      if (frame.width != path.image_width || frame.height != path.image_height) {
        *error = fmt::format("{}: {}x{} frame, the path was taught at {}x{}", files[i], frame.width,
                             frame.height, path.image_width, path.image_height);
        return false;
      }
      const auto s = follower.Update(frame, odometry[i].odometry);
      csv += fmt::format("{},{},{},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.4f},{:.4f},{:.3f},{},{}\n",
                         i, s.segment, s.features, s.command.speed, s.command.turn_rate * kDeg,
                         s.theta_visual * kDeg, s.theta_odometry * kDeg, s.roll * kDeg, s.delta,
                         s.delta_previous, s.distance, s.switched ? 1 : 0, s.finished ? 1 : 0);
    }
    if (out_.empty()) {
      std::printf("%s", csv.c_str());
    } else if (!WriteFileAtomically(out_, csv, error)) {
      return false;
    }
    const auto stats = follower.Statistics();
    std::fprintf(out_.empty() ? stderr : stdout,
                 "replayed %zu frames: reached segment %d of %zu%s, %g milestone transitions\n",
                 files.size(), follower.segment(), path.segments.size(),
                 follower.finished() ? " (finished)" : "", stats.at("milestone_transitions"));
    return true;
  }

  CLI::App* teach_ = nullptr;
  CLI::App* replay_ = nullptr;
  CLI::App* evaluate_ = nullptr;
  std::string frames_, odometry_, out_, taught_;
  int features_ = 0;
  bool no_roll_ = false, no_offsets_ = false, no_roll_study_ = false, roll_from_rows_ = false;
  std::vector<int> search_;
  double added_roll_deg_ = 3;
  terrain::FollowerOptions follower_;
  terrain::EvaluationOptions eval_;
};

}  // namespace

TERRAFIS_REGISTER_COMMAND(FollowCommand, "follow", kFollowSummary)

}  // namespace terrafis::cli
