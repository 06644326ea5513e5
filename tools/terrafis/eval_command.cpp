// `terrafis eval FILE (--input rows.csv | --at NAME=VALUE…) [--explain]`: evaluates a fuzzy system
// file on rows of inputs and prints a CSV of the inputs and outputs (each the shortest text that
// reads back as exactly that double), or, with --explain, what happened in one evaluation: each
// input's membership degrees, each rule's firing degree, each output's aggregated set and crisp
// value.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "command.h"
#include "csv.h"
#include "explain_text.h"
#include "files.h"
#include "model_file.h"

namespace terrafis::cli {
namespace {

std::vector<std::string> Names(const std::vector<fis::VariableInfo>& variables) {
  std::vector<std::string> names;
  for (const fis::VariableInfo& variable : variables) names.push_back(variable.name);
  return names;
}

// "unknown input 'slop'; did you mean 'slope'?" and its variants.
std::string UnknownInputMessage(const fis::Program& program, const std::string& name) {
  if (program.FindOutput(name) >= 0) {
    return "'" + name + "' is an output of the file, not an input";
  }
  std::string message = "unknown input '" + name + "'";
  const std::string suggestion = fis::ClosestMatch(name, Names(program.inputs()));
  if (!suggestion.empty()) message += "; did you mean '" + suggestion + "'?";
  return message;
}

class EvalCommand : public Command {
 public:
  void Setup(CLI::App& app) override {
    app.footer(
        "Evaluate a fuzzy system file. With --input, read a CSV whose header names the inputs "
        "(any order) and print a CSV of the inputs, then the outputs (each the shortest number "
        "that reads back exactly). With --at, "
        "evaluate one row. With --explain, show each input's membership degrees, each rule's "
        "firing degree, each output's aggregated set and its defuzzified value.");
    app.add_option("FILE", file_, "the fuzzy system (" + SupportedExtensions() + ")")->required();
    CLI::Option* input =
        app.add_option("-i,--input", input_, "CSV of input rows ('-' reads standard input)");
    app.add_option("--at", at_, "an input value, NAME=VALUE (repeat, or separate with commas)")
        ->delimiter(',')
        ->excludes(input);
    app.add_flag("--explain", explain_, "explain one evaluation instead of printing CSV");
  }

  int Run() override {
    if (input_.empty() && at_.empty()) throw UsageError("give --input FILE or --at NAME=VALUE");
    if (file_ == "-" && input_ == "-") {
      throw UsageError("the rule file and --input cannot both be standard input");
    }
    // Parse the --at arguments before reading the file, so usage errors come first.
    std::vector<std::pair<std::string, double>> at_values;
    for (const std::string& arg : at_) at_values.push_back(ParseAt(arg));

    std::optional<LoadedProgram> loaded = LoadAndCompile(file_);
    if (!loaded) return kExitBadInput;
    const fis::Program& program = loaded->program;
    const std::size_t num_inputs = program.num_inputs();
    const std::size_t num_outputs = program.num_outputs();

    std::vector<double> inputs;  // row-major, in program input order
    std::size_t rows = 0;
    if (!input_.empty()) {
      if (!ReadCsvRows(program, &inputs, &rows)) return kExitBadInput;
    } else {
      if (!AtRow(program, at_values, &inputs)) return kExitBadInput;
      rows = 1;
    }

    if (explain_) {
      if (rows != 1) {
        throw UsageError(fmt::format("--explain needs exactly one row of inputs, got {}", rows));
      }
      const fis::Explanation explanation = fis::Explain(program, inputs.data());
      const std::string text = FormatExplanation(program, explanation);
      std::fwrite(text.data(), 1, text.size(), stdout);
      return kExitOk;
    }

    std::vector<double> outputs(rows * num_outputs);
    fis::Scratch scratch(program);
    fis::State state(program);
    if (rows > 0) {
      fis::EvaluateBatch(program, inputs.data(), rows, outputs.data(), scratch, &state);
    }

    fmt::memory_buffer out;
    std::vector<std::string> header = Names(program.inputs());
    for (const std::string& name : Names(program.outputs())) header.push_back(name);
    fmt::format_to(std::back_inserter(out), "{}\n", fmt::join(header, ","));
    for (std::size_t r = 0; r < rows; ++r) {
      for (std::size_t i = 0; i < num_inputs; ++i) {
        fmt::format_to(std::back_inserter(out), "{}{}", i == 0 ? "" : ",",
                       inputs[r * num_inputs + i]);
      }
      for (std::size_t o = 0; o < num_outputs; ++o) {
        fmt::format_to(std::back_inserter(out), "{}{}", num_inputs + o == 0 ? "" : ",",
                       outputs[r * num_outputs + o]);
      }
      out.push_back('\n');
      if (out.size() > (1 << 16)) {
        std::fwrite(out.data(), 1, out.size(), stdout);
        out.clear();
      }
    }
    std::fwrite(out.data(), 1, out.size(), stdout);
    return kExitOk;
  }

 private:
  static std::pair<std::string, double> ParseAt(const std::string& arg) {
    const std::size_t equals = arg.find('=');
    if (equals == std::string::npos || equals == 0) {
      throw UsageError("--at expects NAME=VALUE, got '" + arg + "'");
    }
    std::string name = arg.substr(0, equals);
    std::string text = arg.substr(equals + 1);
    const char* begin = text.data();
    const char* end = text.data() + text.size();
    if (begin != end && *begin == '+') ++begin;
    double value = 0.0;
    auto [ptr, ec] = std::from_chars(begin, end, value);
    if (begin == end || ec != std::errc() || ptr != end) {
      throw UsageError("--at " + name + ": '" + text + "' is not a number");
    }
    return {std::move(name), value};
  }

  bool AtRow(const fis::Program& program, const std::vector<std::pair<std::string, double>>& values,
             std::vector<double>* row) const {
    const std::size_t n = program.num_inputs();
    row->assign(n, 0.0);
    std::vector<bool> given(n, false);
    bool ok = true;
    for (const auto& [name, value] : values) {
      const int index = program.FindInput(name);
      if (index < 0) {
        std::fprintf(stderr, "terrafis eval: error: --at: %s\n",
                     UnknownInputMessage(program, name).c_str());
        ok = false;
        continue;
      }
      if (given[index]) {
        std::fprintf(stderr, "terrafis eval: error: --at: input '%s' given twice\n", name.c_str());
        ok = false;
      }
      given[index] = true;
      (*row)[index] = value;
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!given[i]) {
        std::fprintf(stderr, "terrafis eval: error: missing value for input '%s' (add --at %s=…)\n",
                     program.inputs()[i].name.c_str(), program.inputs()[i].name.c_str());
        ok = false;
      }
    }
    return ok;
  }

  bool ReadCsvRows(const fis::Program& program, std::vector<double>* inputs,
                   std::size_t* rows) const {
    std::string text, error;
    if (!ReadWholeFile(input_, &text, &error)) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return false;
    }
    fis::DiagnosticSink sink(DisplayName(input_), text);
    CsvTable table;
    if (!ReadNumericCsv(text, sink, &table)) {
      PrintDiagnostics(sink.diagnostics(), /*errors_only=*/false, stderr);
      return false;
    }
    // Map CSV columns to program inputs; every input needs exactly one column.
    const std::size_t n = program.num_inputs();
    std::vector<int> column_of_input(n, -1);
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      const int index = program.FindInput(table.columns[c]);
      if (index < 0) {
        sink.Error(table.column_pos[c], UnknownInputMessage(program, table.columns[c]));
        continue;
      }
      column_of_input[index] = static_cast<int>(c);
    }
    const fis::SourcePos header_pos{table.column_pos.empty() ? 1 : table.column_pos[0].line, 1};
    for (std::size_t i = 0; i < n; ++i) {
      if (column_of_input[i] < 0) {
        sink.Error(header_pos, "no column for input '" + program.inputs()[i].name + "'");
      }
    }
    if (sink.has_errors()) {
      PrintDiagnostics(sink.diagnostics(), /*errors_only=*/false, stderr);
      return false;
    }
    *rows = table.rows.size();
    inputs->resize(*rows * n);
    for (std::size_t r = 0; r < *rows; ++r) {
      for (std::size_t i = 0; i < n; ++i) {
        (*inputs)[r * n + i] = table.rows[r][column_of_input[i]];
      }
    }
    return true;
  }

  std::string file_;
  std::string input_;
  std::vector<std::string> at_;
  bool explain_ = false;
};

}  // namespace

TERRAFIS_REGISTER_COMMAND(EvalCommand, "eval", "evaluate a file on CSV rows or --at values")

}  // namespace terrafis::cli
