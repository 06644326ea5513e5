// `terrafis demo`: evaluates the shipped traversability system (Howard et al. 2001, Table 2:
// slope × roughness → traversability) on a grid of its two inputs and prints the table. The rule
// file is compiled into the binary, so the demo needs no files; --rules evaluates another file.
// Then it runs the paper's Design Optimization Procedure, both phases, on the shipped set of
// simulator-rendered stereo pairs (labeled_sets/sim_stereo): the features are extracted from the
// images by the stereo terrain assessment (cached by content hash in the set's folder), and it
// prints the PI before and after each phase with its improvement (the paper's 15 % and 16 %) and
// the rank correlation of the system's ratings with the labels.
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "command.h"
#include "embedded_rules.h"
#include "model_file.h"
#include "terrafis/tuner/labeled_set.h"
#include "terrafis/tuner/statistics.h"
#include "terrafis/tuner/tuner.h"
#include "terrain_binary.h"
#include "tune_set.h"

namespace terrafis::cli {
namespace {

class DemoCommand : public Command {
 public:
  void Setup(CLI::App& app) override {
    app.footer(
        "Evaluate the traversability system of Howard et al. (2001), Table 2, on a grid of slope "
        "and roughness and print the table. The last system of the file is shown; a chained "
        "file's last system is evaluated on its own inputs.");
    app.add_option(
        "--rules", rules_,
        "evaluate this file (" + SupportedExtensions() + ") instead of the built-in system");
    app.add_option("--steps", steps_, "grid points per input, ends included")
        ->check(CLI::Range(2, 101));
    app.add_option("--set", set_,
                   "labelled set tuned against: stereo pairs or a features CSV (default: "
                   "labeled_sets/sim_stereo of the source tree; with --rules, tuning runs only "
                   "when --set is given)");
    app.add_flag("--no-tune", no_tune_, "only print the table");
    app.add_flag("--no-cache{false}", set_options_.use_cache,
                 "extract the features of every pair; neither read nor write the set's cache");
    app.add_flag("-q,--quiet", quiet_, "no progress line while extracting");
  }

  int Run() override {
    LoadedModel loaded =
        rules_.empty() ? LoadRulesText(kDemoRulesText, kDemoRulesName) : LoadModelFile(rules_);
    if (!loaded.ok) {
      PrintDiagnostics(loaded.diagnostics, /*errors_only=*/true, stderr);
      return kExitBadInput;
    }
    if (loaded.model.systems.empty()) {
      std::fprintf(stderr, "%s: error: the file has no system\n", loaded.name.c_str());
      return kExitBadInput;
    }
    const std::size_t last = loaded.model.systems.size() - 1;
    const fis::System& system = loaded.model.systems[last];
    std::vector<fis::Diagnostic> diagnostics;
    std::optional<fis::Program> program =
        CompileModel(SingleSystemModel(loaded.model, last), &diagnostics);
    if (!program) {
      PrintDiagnostics(diagnostics, /*errors_only=*/true, stderr);
      return kExitBadInput;
    }
    if (program->num_inputs() < 1 || program->num_inputs() > 2 || program->num_outputs() < 1) {
      std::fprintf(stderr,
                   "%s: error: demo shows a system with one or two inputs and an output; '%s' "
                   "has %zu inputs and %zu outputs\n",
                   loaded.name.c_str(), system.name.c_str(), program->num_inputs(),
                   program->num_outputs());
      return kExitBadInput;
    }

    const fis::VariableInfo& row_var = program->inputs()[0];
    const fis::VariableInfo& out_var = program->outputs()[0];
    const bool two = program->num_inputs() == 2;
    const std::vector<double> row_values = Linspace(row_var.min, row_var.max, steps_);
    const std::vector<double> col_values =
        two ? Linspace(program->inputs()[1].min, program->inputs()[1].max, steps_)
            : std::vector<double>{0.0};

    std::string out = fmt::format(
        "{} ({}) from {}\n", system.name,
        system.description.empty() ? "no description" : system.description, loaded.name);
    out += two ? fmt::format("{} [{}, {}] for {} (rows) x {} (columns)\n\n", out_var.name,
                             out_var.min, out_var.max, row_var.name, program->inputs()[1].name)
               : fmt::format("{} [{}, {}] for {}\n\n", out_var.name, out_var.min, out_var.max,
                             row_var.name);
    constexpr int kCell = 7;
    const std::string corner =
        two ? row_var.name + " \\ " + program->inputs()[1].name : row_var.name;
    const int first = std::max<int>(static_cast<int>(corner.size()), 9);
    out += fmt::format("{:>{}}", corner, first);
    if (two) {
      for (double c : col_values) out += fmt::format("{:>{}.3g}", c, kCell);
    } else {
      out += fmt::format("{:>{}}", out_var.name, kCell + 8);
    }
    out += '\n';

    fis::Scratch scratch(*program);
    std::vector<double> inputs(program->num_inputs()), outputs(program->num_outputs());
    for (double r : row_values) {
      out += fmt::format("{:>{}.3g}", r, first);
      for (double c : col_values) {
        inputs[0] = r;
        if (two) inputs[1] = c;
        fis::Evaluate(*program, inputs.data(), outputs.data(), scratch);
        out += fmt::format("{:>{}.2f}", outputs[0], two ? kCell : kCell + 8);
      }
      out += '\n';
    }
    std::fwrite(out.data(), 1, out.size(), stdout);
    if (no_tune_ || (!rules_.empty() && set_.empty())) return kExitOk;
    return Tune(loaded);
  }

 private:
  // The DOP of Howard et al. (2001) on the whole file (a chained file's roughness terms move the
  // traversability result): both phases, each from the nominal system, as the paper compares them.
  int Tune(const LoadedModel& loaded) {
    const std::string set_path =
        set_.empty() ? std::string(TERRAFIS_SOURCE_DIR) + "/labeled_sets/sim_stereo" : set_;
    if (set_.empty() && !std::filesystem::exists(set_path)) {
      // An installed binary away from its source tree: the table is the demo then.
      std::printf("\nnote: no labelled set at %s: tuning skipped (give one with --set)\n",
                  set_path.c_str());
      return kExitOk;
    }
    tuner::LabeledSet set;
    TuneSetInfo set_info;
    set_options_.terminal = isatty(STDERR_FILENO);
    set_options_.progress = !quiet_ && set_options_.terminal;
    if (!LoadTuneSet(set_path, loaded.model, set_options_, &set, &set_info)) return kExitBadInput;
    tuner::TunerOptions options;
    options.phase = tuner::Phase::kBoth;
    options.restarts = 2;
    const tuner::Summary summary = tuner::Tune(loaded.model, set, options);
    if (!summary.ok) {
      std::fprintf(stderr, "%s: error: %s\n", loaded.name.c_str(), summary.error.c_str());
      return kExitBadInput;
    }
    std::string out = fmt::format(
        "\nDesign Optimization Procedure (Howard et al. 2001) on {} ({} samples): NLopt {}, {} "
        "parameters of the terms marked `tune`\n",
        set_path, set.samples.size(), summary.algorithm, summary.tuned_parameter_names.size());
    if (set_info.extracted) out += "  " + DescribeTuneSet(set_info);
    for (const tuner::PhaseSummary& p : summary.phases) {
      std::vector<double> hc, before, after;
      for (const tuner::SampleResult& r : p.per_sample) {
        hc.push_back(r.hc);
        before.push_back(r.fc_before);
        after.push_back(r.fc_after);
      }
      out += fmt::format(
          "  phase {:<9} ({}): PI before {:8.4f}  after {:8.4f}  improvement {:5.1f} %  ({} "
          "iterations, {:.2f} s, {})\n"
          "  {:<15}  rank correlation with the labels (Spearman) before {:.3f}  after {:.3f}\n",
          tuner::ToString(p.phase), p.label_column, p.initial_pi, p.final_pi,
          p.relative_improvement_percent, p.iterations, p.seconds, p.stop_message, "",
          tuner::SpearmanCorrelation(before, hc), tuner::SpearmanCorrelation(after, hc));
    }
    const tuner::Observability& ob = summary.observability;
    out += fmt::format(
        "  expert's raw vs processed ratings: PI {:.4g}, mean |difference| {:.3g} (the paper's "
        "observability check)\n",
        ob.raw_vs_processed_pi, ob.raw_vs_processed_mean_abs);
    out += "  terrafis tune FILE SET --phase both --out tuned.rules writes the tuned file.\n";
    std::fwrite(out.data(), 1, out.size(), stdout);
    return kExitOk;
  }

  std::string rules_;
  std::string set_;
  bool no_tune_ = false;
  bool quiet_ = false;
  int steps_ = 11;
  TuneSetOptions set_options_;
};

}  // namespace

TERRAFIS_REGISTER_COMMAND(DemoCommand, "demo", kDemoSummary)

}  // namespace terrafis::cli
