// `terrafis label SET`: the expert's side of Howard et al. (2001)'s Design Optimization Procedure.
// Serves a local page (127.0.0.1 only) on which an expert rates each sample's traversability 0..10,
// from the raw left image (phase 1) or from the processed image the fuzzy system sees (phase 2);
// every rating goes into the set's manifest at once (tools/label/). `--report` prints the
// observability check: raw against processed ratings against the fuzzy system's output.
#include <fmt/format.h>
#include <pthread.h>
#include <signal.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "command.h"
#include "embedded_rules.h"
#include "label_server.h"
#include "manifest.h"
#include "model_file.h"
#include "processed.h"
#include "report.h"
#include "terrafis/tuner/output.h"
#include "terrain_binary.h"

namespace terrafis::cli {
namespace {

namespace fs = std::filesystem;

// The fuzzy system's output for each sample whose features are all known: from the manifest's
// columns, else from what the stereo pipeline measured (processed/ID.json).
std::map<std::string, double> FuzzyOutputs(const fis::Program& program, const std::string& set_dir,
                                           const label::Table& table) {
  std::map<std::string, double> outputs;
  int output = program.FindOutput("traversability");
  if (output < 0) output = static_cast<int>(program.num_outputs()) - 1;
  if (output < 0) return outputs;
  const int id_col = table.Find("id");
  fis::Scratch scratch(program);
  std::vector<double> in(program.num_inputs()), out(program.num_outputs());
  for (const auto& row : table.rows) {
    const std::string& id = row[id_col];
    nlohmann::json measured;
    if (std::ifstream file(fs::path(set_dir) / "processed" / (id + ".json")); file) {
      measured = nlohmann::json::parse(file, nullptr, false);
    }
    bool complete = true;
    for (std::size_t i = 0; i < program.num_inputs() && complete; ++i) {
      const std::string& name = program.inputs()[i].name;
      const int col = table.Find(name);
      if (col >= 0 && !row[col].empty()) {
        char* end = nullptr;
        in[i] = std::strtod(row[col].c_str(), &end);
        complete = end == row[col].c_str() + row[col].size() && std::isfinite(in[i]);
      } else if (measured.is_object() && measured.contains("features") &&
                 measured["features"].contains(name) && measured["features"][name].is_number()) {
        in[i] = measured["features"][name];
      } else {
        complete = false;
      }
    }
    if (!complete) continue;
    fis::Evaluate(program, in.data(), out.data(), scratch);
    if (std::isfinite(out[output])) outputs[id] = out[output];
  }
  return outputs;
}

class LabelCommand : public Command {
 public:
  void Setup(CLI::App& app) override {
    app.add_option("SET", set_, "labelled set: a folder holding manifest.csv, or the CSV")
        ->required();
    app.add_option("--phase", phase_, "raw: rate the left images; processed: the processed ones")
        ->check(CLI::IsMember({"raw", "processed"}));
    app.add_option("--port", port_, "port on 127.0.0.1 (0 = any free port)")
        ->check(CLI::Range(0, 65535));
    app.add_option("--name", name_, "who rates (letters, digits, '_', '-'); kept in the manifest");
    app.add_option("--seed", seed_, "seed of the presentation order (default: from the name)");
    app.add_option("--order", order_,
                   "shuffled (default), or suggested: the samples of the set's suggested.csv "
                   "(`terrafis tune --suggest N`) first, in its order")
        ->check(CLI::IsMember({"shuffled", "suggested"}));
    app.add_option("--rules", rules_,
                   "the fuzzy system whose output the report compares (default: the shipped "
                   "rules/traversability.rules)");
    app.add_flag("--show-processed", show_processed_,
                 "raw phase: let the expert see processed images before finishing");
    app.add_flag("--report", report_, "print the observability report and exit");
    app.add_option("--report-json", report_json_, "with --report: also write it as JSON here");
  }

  int Run() override {
    std::string set_dir, manifest_path;
    label::ResolveSet(set_, &set_dir, &manifest_path);
    std::error_code ec;
    if (!fs::is_regular_file(manifest_path, ec)) {
      throw InputError(manifest_path +
                       ": no such manifest (a set is a folder holding "
                       "manifest.csv, or the CSV itself)");
    }
    if (!report_ && name_.empty()) throw UsageError("--name WHO is required to rate (or --report)");
    if (!report_json_.empty() && !report_) throw UsageError("--report-json needs --report");
    const label::Phase phase = phase_ == "raw" ? label::Phase::kRaw : label::Phase::kProcessed;

    if (phase == label::Phase::kProcessed && !report_) {
      if (int status = MakeProcessed(); status != kExitOk) return status;
    }

    // The fuzzy outputs for the report.
    std::map<std::string, double> fuzzy;
    std::string fuzzy_source = "none";
    {
      LoadedModel loaded =
          rules_.empty() ? LoadRulesText(kDemoRulesText, kDemoRulesName) : LoadModelFile(rules_);
      if (!loaded.ok) {
        PrintDiagnostics(loaded.diagnostics, /*errors_only=*/true, stderr);
        return kExitBadInput;
      }
      std::vector<fis::Diagnostic> diagnostics;
      std::optional<fis::Program> program = CompileModel(loaded.model, &diagnostics);
      if (!program) {
        PrintDiagnostics(diagnostics, /*errors_only=*/true, stderr);
        return kExitBadInput;
      }
      label::Table table;
      std::string error;
      if (!label::ManifestFile(manifest_path).Read(&table, &error)) throw InputError(error);
      fuzzy = FuzzyOutputs(*program, set_dir, table);
      fuzzy_source = loaded.name;
      if (report_) {
        const label::LabelReport report = label::BuildReport(table, fuzzy, fuzzy_source);
        std::fputs(label::ReportText(report).c_str(), stdout);
        if (!report_json_.empty()) {
          if (!tuner::WriteFileAtomically(report_json_, label::ReportJson(report) + "\n", &error)) {
            throw InputError(error);
          }
        }
        return kExitOk;
      }
    }

    label::LabelOptions options;
    options.set_path = set_;
    options.phase = phase;
    options.rater = name_;
    options.seed = seed_;
    if (order_ == "suggested") {
      std::string error;
      if (!label::ReadSuggestedIds((fs::path(set_dir) / "suggested.csv").string(), &options.first,
                                   &error)) {
        throw InputError(error);
      }
    }
    options.hide_processed = !show_processed_;
    options.fuzzy = std::move(fuzzy);
    options.fuzzy_source = fuzzy_source;
    std::string error;
    if (!options.IsValid(&error)) throw UsageError(error);
    std::unique_ptr<label::LabelServer> server = label::LabelServer::Create(options, &error);
    if (!server) {
      std::fprintf(stderr, "terrafis label: error: %s\nterrafis label: not starting\n",
                   error.c_str());
      return kExitBadInput;
    }
    if (!server->Bind(port_, &error)) throw InputError(error);

    // SIGINT/SIGTERM end the server from a thread of their own (httplib's stop() is not
    // async-signal-safe); blocked before the server's threads start so they inherit the mask.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    std::atomic<bool> signalled{false};
    std::thread waiter([&server, &signalled, signals] {
      int signal = 0;
      sigwait(&signals, &signal);
      signalled.store(true);
      server->Stop();
    });
    std::printf("terrafis label: %s phase of %s, rater %s: http://127.0.0.1:%d/ (Ctrl-C to stop)\n",
                phase_.c_str(), manifest_path.c_str(), name_.c_str(), server->port());
    std::fflush(stdout);
    server->Run();
    // Run() can also end on its own (a failed accept); wake the waiter then.
    if (!signalled.load()) pthread_kill(waiter.native_handle(), SIGTERM);
    waiter.join();
    pthread_sigmask(SIG_UNBLOCK, &signals, nullptr);
    std::printf("terrafis label: stopped; every rating is in %s\n", manifest_path.c_str());
    return kExitOk;
  }

 private:
  int MakeProcessed() {
    label::ProcessedSummary summary;
    std::string error;
    const bool ok = label::MakeProcessedImages(set_, rules_, nullptr, &summary, &error);
    if (!ok) {
      // Without stereo pairs, processed images already in SET/processed/ are still usable; the
      // server says which are missing.
      std::fprintf(stderr, "terrafis label: note: %s\n", error.c_str());
      return kExitOk;
    }
    if (summary.made > 0) {
      std::printf("terrafis label: made %d processed images (%d cached)\n", summary.made,
                  summary.cached);
    }
    for (const auto& failure : summary.failed) {
      std::fprintf(stderr, "terrafis label: cannot make a processed image: %s\n", failure.c_str());
    }
    return kExitOk;
  }

  std::string set_, phase_ = "raw", name_, rules_, report_json_;
  int port_ = 8011;
  std::uint64_t seed_ = 0;
  std::string order_ = "shuffled";
  bool show_processed_ = false, report_ = false;
};

}  // namespace

TERRAFIS_REGISTER_COMMAND(LabelCommand, "label", kLabelSummary)

}  // namespace terrafis::cli
