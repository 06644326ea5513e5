// `terrafis learn SET --inputs A,B --output Y --out FILE [--method grid|subtractive|fcm]`: a first
// system from data (tuner/learn.h), written as a .rules file that `terrafis check` and `terrafis
// tune` take as it is; prints what it learned and what the checker says (coverage gaps among it).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "command.h"
#include "files.h"
#include "model_file.h"
#include "terrafis/fis/rules.h"
#include "terrafis/tuner/labeled_set.h"
#include "terrafis/tuner/learn.h"

namespace terrafis::cli {
namespace {

class LearnCommand : public Command {
 public:
  void Setup(CLI::App& app) override {
    app.footer(
        "Learn a first fuzzy system from the columns of a CSV file (or a labelled set's "
        "manifest.csv). grid: every input is split into N evenly spaced terms, and each grid cell "
        "that holds data gets one rule, the output term of highest degree among its samples (Wang "
        "& Mendel 1992). subtractive: one Takagi-Sugeno rule per cluster centre (Chiu 1994), "
        "gaussian input terms, linear consequents by least squares. fcm: one Mamdani rule per "
        "fuzzy c-means cluster (Bezdek 1981). The terms are marked 'tune', so the file goes "
        "straight into 'terrafis tune'.");
    app.add_option("SET", set_, "a CSV file with a header line, or a set's folder (manifest.csv)")
        ->required();
    app.add_option("--inputs", inputs_, "the input columns (comma-separated)")
        ->required()
        ->delimiter(',');
    app.add_option("--output", output_, "the output column")->required();
    app.add_option("--out", out_, "the .rules file to write")->required();
    app.add_option("--terms", terms_, "terms per input (default 3)")->check(CLI::Range(2, 26));
    app.add_option("--output-terms", output_terms_, "terms on the output (default 5)")
        ->check(CLI::Range(2, 26));
    app.add_option("--name", name_, "the system's name (default 'learned')");
    app.add_option("--method", method_, "grid (default), subtractive or fcm")
        ->check(CLI::IsMember({"grid", "subtractive", "fcm"}));
    app.add_option("--radius", radius_,
                   "subtractive: the cluster radius, a fraction of each range (default 0.5)");
    app.add_option("--clusters", clusters_, "fcm: the number of clusters (default 4)");
    app.add_option("--seed", seed_, "fcm: the seed of the initial memberships");
  }

  int Run() override {
    std::string path = set_;
    if (std::filesystem::is_directory(path))
      path = (std::filesystem::path(path) / "manifest.csv").string();
    std::string text, error;
    if (!ReadWholeFile(path, &text, &error)) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return kExitBadInput;
    }
    tuner::LearnData data;
    if (!ReadColumns(path, text, &data)) return kExitBadInput;
    std::string rules, report;
    bool learned = false;
    if (method_ == "grid") {
      tuner::GridLearnOptions options;
      options.input_terms = terms_;
      options.output_terms = output_terms_;
      options.system_name = name_;
      tuner::LearnSummary summary;
      learned = tuner::LearnGridPartition(data, options, &rules, &summary, &error);
      report = summary.BriefReport();
    } else {
      tuner::ClusterLearnOptions options;
      options.radius = radius_;
      options.clusters = clusters_;
      options.seed = seed_;
      options.system_name = name_;
      tuner::ClusterLearnSummary summary;
      learned = method_ == "subtractive"
                    ? tuner::LearnSubtractiveClustering(data, options, &rules, &summary, &error)
                    : tuner::LearnFuzzyCMeans(data, options, &rules, &summary, &error);
      report = summary.BriefReport();
    }
    if (!learned) {
      std::fprintf(stderr, "%s: error: %s\n", path.c_str(), error.c_str());
      return kExitBadInput;
    }
    if (!WriteFileAtomically(out_, rules, &error)) {
      std::fprintf(stderr, "terrafis learn: %s\n", error.c_str());
      return kExitBadInput;
    }
    std::printf("%s: %s\n", out_.c_str(), report.c_str());
    // What `terrafis check` says of the file: its coverage gaps (cells without data) among them.
    const fis::RulesFile file = fis::ParseRules(rules, out_);
    PrintDiagnostics(file.diagnostics(), /*errors_only=*/false, stdout);
    return kExitOk;
  }

 private:
  // The named columns as numbers; every problem is reported as FILE:LINE: error: … .
  bool ReadColumns(const std::string& path, const std::string& text, tuner::LearnData* data) {
    const tuner::CsvTable table = tuner::ParseCsv(text);
    if (!table.header.error.empty()) {
      std::fprintf(stderr, "%s: error: %s\n", path.c_str(), table.header.error.c_str());
      return false;
    }
    auto column = [&](const std::string& name) {
      for (std::size_t c = 0; c < table.header.fields.size(); ++c) {
        if (table.header.fields[c] == name) return static_cast<int>(c);
      }
      return -1;
    };
    std::vector<int> in_columns;
    std::string missing;
    for (const std::string& name : inputs_) {
      in_columns.push_back(column(name));
      if (in_columns.back() < 0) missing += (missing.empty() ? "'" : ", '") + name + "'";
    }
    const int out_column = column(output_);
    if (out_column < 0) missing += (missing.empty() ? "'" : ", '") + output_ + "'";
    if (!missing.empty()) {
      std::fprintf(stderr, "%s:%d: error: no column %s in the header\n", path.c_str(),
                   table.header.line, missing.c_str());
      return false;
    }
    data->input_names = inputs_;
    data->output_name = output_;
    bool ok = true;
    for (const tuner::CsvRow& row : table.rows) {
      if (!row.error.empty()) {
        std::fprintf(stderr, "%s:%d: error: %s\n", path.c_str(), row.line, row.error.c_str());
        ok = false;
        continue;
      }
      std::vector<double> values;
      bool row_ok = true;
      for (int c : in_columns) row_ok = Number(path, row, c, table, &values) && row_ok;
      row_ok = Number(path, row, out_column, table, &values) && row_ok;
      if (!row_ok) {
        ok = false;
        continue;
      }
      data->targets.push_back(values.back());
      values.pop_back();
      data->inputs.push_back(std::move(values));
    }
    return ok;
  }

  static bool Number(const std::string& path, const tuner::CsvRow& row, int column,
                     const tuner::CsvTable& table, std::vector<double>* values) {
    const std::string& field = row.fields[column];
    char* end = nullptr;
    const double v = std::strtod(field.c_str(), &end);
    if (field.empty() || *end != '\0' || !std::isfinite(v)) {
      std::fprintf(stderr, "%s:%d: error: %s is '%s', not a number\n", path.c_str(), row.line,
                   table.header.fields[column].c_str(), field.c_str());
      return false;
    }
    values->push_back(v);
    return true;
  }

  std::string set_, output_, out_, name_ = "learned";
  std::vector<std::string> inputs_;
  int terms_ = 3, output_terms_ = 5;
  std::string method_ = "grid";
  double radius_ = 0.5;
  int clusters_ = 4;
  unsigned long long seed_ = 1;
};

}  // namespace

TERRAFIS_REGISTER_COMMAND(LearnCommand, "learn", "learn a first system from data (grid, clusters)")

}  // namespace terrafis::cli
