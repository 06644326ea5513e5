// `terrafis demo`: evaluates the shipped traversability system (Howard et al. 2001, Table 2:
// slope × roughness → traversability) on a grid of its two inputs and prints the table. The rule
// file is compiled into the binary, so the demo needs no files; --rules evaluates another file.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "command.h"
#include "embedded_rules.h"
#include "model_file.h"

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
    return kExitOk;
  }

 private:
  std::string rules_;
  int steps_ = 11;
};

}  // namespace

TERRAFIS_REGISTER_COMMAND(DemoCommand, "demo", "evaluate the traversability system on a grid")

}  // namespace terrafis::cli
