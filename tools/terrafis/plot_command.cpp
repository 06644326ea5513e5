// `terrafis plot FILE --out DIR`: draws every variable's membership functions, and each system's
// response: a heat map of the control surface for a two-input system, a curve for a one-input
// system (each system on its own inputs, so a chained file's later systems are shown too).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "command.h"
#include "model_file.h"
#include "plot/plot.h"

namespace terrafis::cli {
namespace {

class PlotCommand : public Command {
 public:
  void Setup(CLI::App& app) override {
    app.footer(
        "Plot a fuzzy system file into DIR: SYSTEM-VARIABLE.png for every variable's membership "
        "functions, SYSTEM-surface-OUTPUT.png (two inputs, heat map) or SYSTEM-curve-OUTPUT.png "
        "(one input). Systems with more inputs get membership plots only. Prints the files "
        "written.");
    app.add_option("FILE", file_, "the fuzzy system (" + SupportedExtensions() + ")")->required();
    app.add_option("-o,--out", out_, "output directory (created if missing)")->required();
    app.add_option("--format", format_, "png, svg or both")
        ->check(CLI::IsMember({"png", "svg", "both"}));
    app.add_option("--grid", grid_, "surface samples per input")->check(CLI::Range(2, 1001));
  }

  int Run() override {
    std::optional<LoadedProgram> loaded = LoadAndCompile(file_);
    if (!loaded) return kExitBadInput;
    std::error_code ec;
    std::filesystem::create_directories(out_, ec);
    if (ec || !std::filesystem::is_directory(out_)) {
      std::fprintf(stderr, "%s: error: cannot create directory: %s\n", out_.c_str(),
                   ec ? ec.message().c_str() : "not a directory");
      return kExitBadInput;
    }
    const fis::Model& model = loaded->loaded.model;
    bool ok = true;
    for (std::size_t s = 0; s < model.systems.size(); ++s) {
      const fis::System& system = model.systems[s];
      for (const std::vector<fis::Variable>* group : {&system.inputs, &system.outputs}) {
        for (const fis::Variable& variable : *group) {
          plot::ChartOptions options;
          options.title = fmt::format("{}: {}", system.name, variable.name);
          ok &= Write(system.name + "-" + variable.name,
                      [&](const std::string& path, std::string* error) {
                        return plot::PlotMembership(variable, options, path, error);
                      });
        }
      }
      ok &= PlotResponse(model, s);
    }
    return ok ? kExitOk : kExitBadInput;
  }

 private:
  // Writes one chart in each requested format; prints each path written or the error.
  template <typename Draw>
  bool Write(const std::string& stem, Draw draw) {
    bool ok = true;
    for (const char* extension : {"png", "svg"}) {
      if (format_ != "both" && format_ != extension) continue;
      const std::string path = (std::filesystem::path(out_) / (stem + "." + extension)).string();
      std::string error;
      if (draw(path, &error)) {
        std::printf("%s\n", path.c_str());
      } else {
        std::fprintf(stderr, "%s\n", error.c_str());
        ok = false;
      }
    }
    return ok;
  }

  bool PlotResponse(const fis::Model& model, std::size_t index) {
    const fis::System& system = model.systems[index];
    std::vector<fis::Diagnostic> diagnostics;
    std::optional<fis::Program> program =
        CompileModel(SingleSystemModel(model, index), &diagnostics);
    if (!program) {
      PrintDiagnostics(diagnostics, /*errors_only=*/true, stderr);
      return false;
    }
    const std::size_t n_in = program->num_inputs(), n_out = program->num_outputs();
    if (n_in < 1 || n_in > 2) {
      std::fprintf(stderr, "terrafis plot: note: system '%s' has %zu inputs: no surface drawn\n",
                   system.name.c_str(), n_in);
      return true;
    }
    const fis::VariableInfo& x_var = program->inputs()[0];
    const std::vector<double> xs = Linspace(x_var.min, x_var.max, grid_);
    const std::vector<double> ys =
        n_in == 2 ? Linspace(program->inputs()[1].min, program->inputs()[1].max, grid_)
                  : std::vector<double>{0.0};
    // Row-major over (y, x), as HeatmapGrid wants it.
    std::vector<double> inputs;
    inputs.reserve(xs.size() * ys.size() * n_in);
    for (double y : ys) {
      for (double x : xs) {
        inputs.push_back(x);
        if (n_in == 2) inputs.push_back(y);
      }
    }
    const std::size_t rows = xs.size() * ys.size();
    std::vector<double> outputs(rows * n_out);
    fis::Scratch scratch(*program);
    fis::EvaluateBatch(*program, inputs.data(), rows, outputs.data(), scratch);

    bool ok = true;
    for (std::size_t o = 0; o < n_out; ++o) {
      const fis::VariableInfo& out_var = program->outputs()[o];
      std::vector<double> values(rows);
      for (std::size_t r = 0; r < rows; ++r) values[r] = outputs[r * n_out + o];
      plot::ChartOptions options;
      options.x_label = x_var.name;
      if (n_in == 2) {
        plot::HeatmapGrid grid;
        grid.x = xs;
        grid.y = ys;
        grid.z = std::move(values);
        grid.z_label = out_var.name;
        grid.z_min = out_var.min;
        grid.z_max = out_var.max;
        options.title = fmt::format("{}: {}", system.name, out_var.name);
        options.y_label = program->inputs()[1].name;
        options.width = 760;  // room for a square surface and its colour bar
        options.height = 640;
        ok &= Write(system.name + "-surface-" + out_var.name,
                    [&](const std::string& path, std::string* error) {
                      return plot::PlotHeatmap(grid, options, path, error);
                    });
      } else {
        plot::Series curve;
        curve.label = out_var.name;
        curve.x = xs;
        curve.y = std::move(values);
        options.title = fmt::format("{}: {} over {}", system.name, out_var.name, x_var.name);
        options.y_label = out_var.name;
        options.x_min = x_var.min;
        options.x_max = x_var.max;
        options.y_min = out_var.min;
        options.y_max = out_var.max;
        options.legend = false;
        ok &= Write(system.name + "-curve-" + out_var.name,
                    [&](const std::string& path, std::string* error) {
                      return plot::PlotLines({curve}, options, path, error);
                    });
      }
    }
    return ok;
  }

  std::string file_;
  std::string out_;
  std::string format_ = "png";
  int grid_ = 101;
};

}  // namespace

TERRAFIS_REGISTER_COMMAND(PlotCommand, "plot", "draw membership functions and control surfaces")

}  // namespace terrafis::cli
