// terrafis against fuzzylite 6 in the same run, on the same systems: fuzzylite's 18 example
// engines and every system of rules/*.rules, each evaluated row by row on the same inputs (the
// example's .fld table, or deterministic draws over the input ranges).
//
// Both sides evaluate the same model: terrafis reads the file, and fuzzylite imports the FLL that
// terrafis writes for that model, so names, terms and operators are the same on both sides.
// Variants per system:
//   res100  both at resolution 100 (every integral defuzzifier switched to 100 samples);
//   exact   terrafis' exact integral defuzzifiers against fuzzylite at the file's resolution
//           (the .fll's for the examples, 100 for rules/ files), where the output terms are
//           piecewise linear so that exact applies.
// After the runs a table prints evaluations per second and the ratio per system, with the
// targets: >= 5x on Mamdani, >= 3x on Takagi-Sugeno (and hybrid/Tsukamoto, reported), >= 30x exact.
// Ratios are of one row per Evaluate() call; the batch columns give the same rows through
// EvaluateBatch() (8 rows side by side where the program has the lanes' form) for comparison.
//
//   ./build/tools/bench/bench_vs_fuzzylite [--benchmark_min_time=0.2]
#include <benchmark/benchmark.h>
#include <fl/Headers.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "terrafis/fis/fll_writer.h"
#include "terrafis/fis/formats.h"
#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"

namespace {

using terrafis::fis::DefuzzifierType;
using terrafis::fis::Model;

const char* kExamples = "/usr/share/doc/fuzzylite/examples";

using Rows = std::vector<std::vector<double>>;

struct Case {
  std::string name;
  std::string kind;  // "mamdani", "tsk", "hybrid"
  Rows inputs;
  Model res100;                // terrafis model, integral outputs at 100 samples
  std::string fll100;          // the same for fuzzylite
  std::optional<Model> exact;  // terrafis exact, where it applies
  std::string fll_file;        // fuzzylite at the file's resolution
};

bool IsIntegral(DefuzzifierType t) {
  return t != DefuzzifierType::kWeightedAverage && t != DefuzzifierType::kWeightedSum;
}

Model WithResolution(Model model, int resolution) {
  for (auto& system : model.systems) {
    for (auto& output : system.outputs) {
      if (IsIntegral(output.defuzzifier.type)) output.defuzzifier.resolution = resolution;
    }
  }
  return model;
}

std::string Kind(const Model& model) {
  bool integral = false, weighted = false;
  for (const auto& system : model.systems) {
    for (const auto& output : system.outputs) {
      (IsIntegral(output.defuzzifier.type) ? integral : weighted) = true;
    }
  }
  return integral && weighted ? "hybrid" : weighted ? "tsk" : "mamdani";
}

Rows ReadInputs(const std::string& fld, std::size_t inputs) {
  Rows rows;
  std::ifstream in(fld);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::vector<double> row;
    double v;
    while (row.size() < inputs && words >> v) row.push_back(v);
    if (row.size() == inputs) rows.push_back(std::move(row));
  }
  return rows;
}

Rows DrawInputs(const terrafis::fis::System& system, int count) {
  Rows rows;
  std::uint64_t state = 0x2545f4914f6cdd1dull;
  for (int r = 0; r < count; ++r) {
    std::vector<double> row;
    for (const auto& v : system.inputs) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      row.push_back(v.min +
                    (v.max - v.min) * static_cast<double>(state >> 11) / 9007199254740992.0);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

bool Compiles(const Model& model) { return terrafis::fis::Compile(model).ok; }

void AddCase(std::vector<Case>* cases, std::string name, const Model& file_model, Rows inputs,
             bool file_has_resolution) {
  Case c;
  c.name = std::move(name);
  c.kind = Kind(file_model);
  c.inputs = std::move(inputs);
  c.res100 = WithResolution(file_model, 100);
  const auto fll100 = terrafis::fis::WriteFll(c.res100);
  if (!fll100.ok || !Compiles(c.res100)) {
    std::fprintf(stderr, "skipping %s: %s\n", c.name.c_str(), fll100.error.c_str());
    return;
  }
  c.fll100 = fll100.text;
  if (c.kind != "tsk") {
    Model exact = WithResolution(file_model, 0);
    if (Compiles(exact)) {
      c.exact = std::move(exact);
      const Model at_file = file_has_resolution ? file_model : c.res100;
      c.fll_file = terrafis::fis::WriteFll(at_file).text;
    }
  }
  cases->push_back(std::move(c));
}

std::vector<Case> LoadCases() {
  std::vector<Case> cases;
  std::vector<std::filesystem::path> examples;
  for (const auto& e : std::filesystem::recursive_directory_iterator(kExamples)) {
    if (e.path().extension() == ".fll" &&
        e.path().string().find("/original/") == std::string::npos) {
      examples.push_back(e.path());
    }
  }
  std::sort(examples.begin(), examples.end());
  for (const auto& path : examples) {
    const auto loaded = terrafis::fis::LoadModel(path.string());
    if (!loaded.ok) {
      std::fprintf(stderr, "skipping %s: %s\n", path.c_str(),
                   terrafis::fis::FormatAll(loaded.diagnostics).c_str());
      continue;
    }
    std::string name = path.string().substr(std::string(kExamples).size() + 1);
    name = name.substr(0, name.size() - 4);
    std::filesystem::path fld = path;
    fld.replace_extension(".fld");
    AddCase(&cases, name, loaded.model,
            ReadInputs(fld.string(), loaded.model.systems[0].inputs.size()), true);
  }
  std::vector<std::filesystem::path> rules;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(TERRAFIS_SOURCE_DIR) + "/rules")) {
    if (e.path().extension() == ".rules") rules.push_back(e.path());
  }
  std::sort(rules.begin(), rules.end());
  for (const auto& path : rules) {
    const auto file = terrafis::fis::ReadRulesFile(path.string());
    if (!file.ok()) continue;
    for (std::size_t s = 0; s < file.model().systems.size(); ++s) {
      Model one;
      one.systems.push_back(file.model().systems[s]);
      AddCase(&cases, "rules/" + path.stem().string() + ":" + one.systems[0].name, one,
              DrawInputs(one.systems[0], 1024), false);
    }
  }
  return cases;
}

void RunTerrafis(benchmark::State& state, const Model& model, const Rows& inputs) {
  const auto compiled = terrafis::fis::Compile(model);
  const terrafis::fis::Program& program = compiled.program;
  terrafis::fis::Scratch scratch(program);
  terrafis::fis::State previous(program);
  std::vector<double> out(program.num_outputs());
  std::size_t i = 0;
  for (auto _ : state) {
    terrafis::fis::Evaluate(program, inputs[i].data(), out.data(), scratch, &previous);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
    if (++i == inputs.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
}

// The same rows through EvaluateBatch() (programs whose every system has the lanes' form are
// evaluated 8 rows side by side there; others row by row), for the table's batch columns.
void RunTerrafisBatch(benchmark::State& state, const Model& model, const Rows& inputs) {
  const auto compiled = terrafis::fis::Compile(model);
  const terrafis::fis::Program& program = compiled.program;
  terrafis::fis::Scratch scratch(program);
  terrafis::fis::State previous(program);
  std::vector<double> flat;
  for (const auto& row : inputs) flat.insert(flat.end(), row.begin(), row.end());
  std::vector<double> out(inputs.size() * program.num_outputs());
  for (auto _ : state) {
    terrafis::fis::EvaluateBatch(program, flat.data(), inputs.size(), out.data(), scratch,
                                 &previous);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(inputs.size()));
}

void RunFuzzylite(benchmark::State& state, const std::string& fll, const Rows& inputs) {
  std::unique_ptr<fl::Engine> engine(fl::FllImporter().fromString(fll));
  const std::size_t n_in = engine->numberOfInputVariables();
  const std::size_t n_out = engine->numberOfOutputVariables();
  std::size_t i = 0;
  for (auto _ : state) {
    for (std::size_t k = 0; k < n_in; ++k) engine->getInputVariable(k)->setValue(inputs[i][k]);
    engine->process();
    for (std::size_t o = 0; o < n_out; ++o) {
      benchmark::DoNotOptimize(engine->getOutputVariable(o)->getValue());
    }
    if (++i == inputs.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
}

// Keeps every run's evaluations per second for the summary table.
class Recorder : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      const auto it = run.counters.find("items_per_second");
      if (it != run.counters.end()) rates[run.benchmark_name()] = it->second.value;
    }
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> rates;
};

}  // namespace

int main(int argc, char** argv) {
  static const std::vector<Case> cases = LoadCases();
  for (const Case& c : cases) {
    benchmark::RegisterBenchmark(("terrafis/res100/" + c.name).c_str(),
                                 [&c](benchmark::State& s) { RunTerrafis(s, c.res100, c.inputs); });
    benchmark::RegisterBenchmark(("fuzzylite/res100/" + c.name).c_str(), [&c](benchmark::State& s) {
      RunFuzzylite(s, c.fll100, c.inputs);
    });
    benchmark::RegisterBenchmark(
        ("terrafis-batch/res100/" + c.name).c_str(),
        [&c](benchmark::State& s) { RunTerrafisBatch(s, c.res100, c.inputs); });
    if (c.exact) {
      benchmark::RegisterBenchmark(("terrafis/exact/" + c.name).c_str(), [&c](benchmark::State& s) {
        RunTerrafis(s, *c.exact, c.inputs);
      });
      benchmark::RegisterBenchmark(("fuzzylite/file/" + c.name).c_str(), [&c](benchmark::State& s) {
        RunFuzzylite(s, c.fll_file, c.inputs);
      });
      benchmark::RegisterBenchmark(
          ("terrafis-batch/exact/" + c.name).c_str(),
          [&c](benchmark::State& s) { RunTerrafisBatch(s, *c.exact, c.inputs); });
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  Recorder recorder;
  benchmark::RunSpecifiedBenchmarks(&recorder);

  // The ratios and verdicts are those of one row per Evaluate() call; the batch columns (rows
  // through EvaluateBatch(), 8 side by side where the program allows) are for information.
  std::printf("\n%-52s %-7s %12s %12s %7s %5s %12s  %12s %12s %7s %5s %12s\n", "system", "kind",
              "res100 1row", "fuzzylite", "ratio", "5x/3x", "batch", "exact 1row", "fl@file",
              "ratio", "30x", "exact batch");
  int missed = 0;
  for (const Case& c : cases) {
    auto rate = [&](const std::string& key) {
      const auto it = recorder.rates.find(key + c.name);
      return it == recorder.rates.end() ? 0.0 : it->second;
    };
    const double ours = rate("terrafis/res100/"), theirs = rate("fuzzylite/res100/");
    const double exact = rate("terrafis/exact/"), file = rate("fuzzylite/file/");
    const bool has_res100 = ours > 0 && theirs > 0;
    const bool has_exact = c.exact && exact > 0 && file > 0;
    if (!has_res100 && !has_exact) continue;  // filtered out
    if (has_res100) {
      const double ratio = ours / theirs;
      const double target = c.kind == "mamdani" ? 5 : 3;
      const bool ok = ratio >= target;
      missed += !ok;
      std::printf("%-52s %-7s %12.0f %12.0f %6.1fx %5s %12.0f", c.name.c_str(), c.kind.c_str(),
                  ours, theirs, ratio, ok ? "ok" : "MISS", rate("terrafis-batch/res100/"));
    } else {  // --benchmark_filter left out the res100 runs
      std::printf("%-52s %-7s %12s %12s %7s %5s %12s", c.name.c_str(), c.kind.c_str(), "-", "-",
                  "-", "-", "-");
    }
    if (has_exact) {
      const bool exact_ok = exact / file >= 30;
      missed += !exact_ok;
      std::printf("  %12.0f %12.0f %6.1fx %5s %12.0f", exact, file, exact / file,
                  exact_ok ? "ok" : "MISS", rate("terrafis-batch/exact/"));
    }
    std::printf("\n");
  }
  std::printf(
      "evaluations/s; \"1row\": one row per Evaluate() call (the ratios and verdicts), \"batch\": "
      "the same rows through EvaluateBatch() (8 rows side by side where the program allows).\n"
      "targets: >= 5x fuzzylite on Mamdani, >= 3x on Takagi-Sugeno and hybrid, >= 30x "
      "exact vs fuzzylite at the file's resolution; %d missed\n",
      missed);
  return 0;
}
