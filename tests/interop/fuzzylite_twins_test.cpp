// Conformance of the .fis and .fcl twins of fuzzylite's 18 examples: each twin is read with
// terrafis' reader, evaluated on every row of the example's .fld table and compared with
// |Δ| ≤ 1e-6 × max(output range, 1) (NaN matches NaN only).
//
// The tables were computed by fuzzylite from the .fll files. fuzzylite's own exporters did not
// keep every .fll's semantics in the twins, so a twin is held to the table only where they did;
// where they did not, the twin is held to what fuzzylite itself computes from that same twin
// (the `fuzzylite` program, run here on the table's inputs), which checks that terrafis reads
// the file as fuzzylite does. The twins whose semantics differ from the .fll, and why:
//   - integral defuzzifiers with a resolution other than 100 in the .fll (both formats have no
//     sample count, so readers use fuzzylite's default of 100): .fis and .fcl of
//     mamdani/AllTerms (Centroid 200), mamdani/Laundry (MeanOfMaximum 500), mamdani/SimpleDimmer
//     (Centroid 200), mamdani/SimpleDimmerChained and mamdani/SimpleDimmerInverse (200 and 500),
//     mamdani/octave/investment_portfolio and mamdani/octave/mamdani_tip_calculator (200);
//   - SimpleDimmerChained.fis also loses the chaining: its rules reading the output Power have
//     all input codes 0, and fuzzylite drops such rules;
//   - hybrid/ObstacleAvoidance.fis and hybrid/tipper.fis: one DefuzzMethod (centroid) and one
//     AggMethod for the whole system, so the Takagi-Sugeno output is defuzzified as a centroid;
//   - takagi-sugeno/approximation.fis: FisExporter writes no LockPrevious key, so the outputs
//     that keep their previous value in the .fll do not (the rows differ where no rule fires).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "terrafis/fis/fcl.h"
#include "terrafis/fis/matlab_fis.h"
#include "terrafis/fis/program.h"

namespace terrafis::fis {
namespace {

const char* kExamples = "/usr/share/doc/fuzzylite/examples";

// Twins that fuzzylite's exporters did not keep equal to the .fll (see the file comment).
const std::set<std::string> kChangedTwins = {
    "mamdani/AllTerms.fis",
    "mamdani/AllTerms.fcl",
    "mamdani/Laundry.fis",
    "mamdani/Laundry.fcl",
    "mamdani/SimpleDimmer.fis",
    "mamdani/SimpleDimmer.fcl",
    "mamdani/SimpleDimmerChained.fis",
    "mamdani/SimpleDimmerChained.fcl",
    "mamdani/SimpleDimmerInverse.fis",
    "mamdani/SimpleDimmerInverse.fcl",
    "mamdani/octave/investment_portfolio.fis",
    "mamdani/octave/investment_portfolio.fcl",
    "mamdani/octave/mamdani_tip_calculator.fis",
    "mamdani/octave/mamdani_tip_calculator.fcl",
    "hybrid/ObstacleAvoidance.fis",
    "hybrid/tipper.fis",
    "takagi-sugeno/approximation.fis",
};

struct Table {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
};

Table ReadTable(const std::string& path, bool header) {
  Table table;
  std::ifstream in(path);
  std::string line;
  bool first = header;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    if (first) {
      std::string name;
      while (words >> name) table.names.push_back(name);
      first = false;
      continue;
    }
    std::vector<double> row;
    std::string word;
    while (words >> word) row.push_back(std::strtod(word.c_str(), nullptr));
    if (!row.empty()) table.rows.push_back(std::move(row));
  }
  return table;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// fuzzylite's own evaluation of `file` on the inputs of `table`, rows in order.
bool RunFuzzylite(const std::string& file, const std::string& format, const Table& table,
                  std::size_t inputs, Table* out, std::string* why) {
  const std::string data = (std::filesystem::temp_directory_path() /
                            ("terrafis_twins_" + std::to_string(::getpid()) + ".fld"))
                               .string();
  {
    std::ofstream f(data);
    f.precision(17);
    for (const auto& row : table.rows) {
      for (std::size_t i = 0; i < inputs; ++i) f << (i ? " " : "") << row[i];
      f << '\n';
    }
  }
  const std::string command = "fuzzylite -i '" + file + "' -if " + format + " -of fld -d '" + data +
                              "' -dheader false -dinputs true -decimals 9 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) {
    *why = "cannot run fuzzylite";
    return false;
  }
  std::string text;
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) text.append(buffer, n);
  const int status = ::pclose(pipe);
  std::filesystem::remove(data);
  if (status != 0) {
    *why = "fuzzylite failed (is the fuzzylite package installed?): " + text;
    return false;
  }
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::vector<double> row;
    std::string word;
    while (words >> word) row.push_back(std::strtod(word.c_str(), nullptr));
    if (!row.empty()) out->rows.push_back(std::move(row));
  }
  return true;
}

bool Matches(double expected, double actual, double range) {
  if (std::isnan(expected) || std::isnan(actual)) return std::isnan(expected) && std::isnan(actual);
  return std::fabs(expected - actual) <= 1e-6 * std::max(range, 1.0);
}

struct Score {
  int systems = 0, systems_passed = 0;
  long rows = 0, rows_passed = 0;
};

// Evaluates `model` on the table's inputs and counts the rows whose outputs match `expected`.
void Check(const std::string& label, const Model& model, const Table& table, const Table& expected,
           Score* score) {
  CompileResult compiled = Compile(model);
  ++score->systems;
  score->rows += static_cast<long>(table.rows.size());
  ASSERT_TRUE(compiled.ok) << label << ": " << FormatAll(compiled.diagnostics);
  const Program& program = compiled.program;
  // Columns by name: the table lists inputs then outputs.
  std::vector<int> input_column(program.num_inputs()), output_column(program.num_outputs());
  std::map<std::string, int> column;
  for (std::size_t i = 0; i < table.names.size(); ++i) column[table.names[i]] = static_cast<int>(i);
  for (std::size_t i = 0; i < program.num_inputs(); ++i) {
    ASSERT_TRUE(column.count(program.inputs()[i].name)) << label << " " << program.inputs()[i].name;
    input_column[i] = column[program.inputs()[i].name];
  }
  for (std::size_t i = 0; i < program.num_outputs(); ++i) {
    ASSERT_TRUE(column.count(program.outputs()[i].name)) << label;
    output_column[i] = column[program.outputs()[i].name];
  }
  ASSERT_EQ(expected.rows.size(), table.rows.size()) << label;
  Scratch scratch(program);
  State state(program);
  std::vector<double> in(program.num_inputs()), out(program.num_outputs());
  long passed = 0;
  std::string first_failure;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    for (std::size_t i = 0; i < in.size(); ++i) in[i] = table.rows[r][input_column[i]];
    Evaluate(program, in.data(), out.data(), scratch, &state);
    bool ok = expected.rows[r].size() == table.names.size();
    for (std::size_t o = 0; ok && o < out.size(); ++o) {
      const double range = program.outputs()[o].max - program.outputs()[o].min;
      if (!Matches(expected.rows[r][output_column[o]], out[o], range)) {
        ok = false;
        if (first_failure.empty()) {
          std::ostringstream s;
          s.precision(10);
          s << "row " << r + 1 << " output " << program.outputs()[o].name << ": expected "
            << expected.rows[r][output_column[o]] << ", terrafis " << out[o];
          first_failure = s.str();
        }
      }
    }
    passed += ok;
  }
  score->rows_passed += passed;
  if (passed == static_cast<long>(table.rows.size())) ++score->systems_passed;
  EXPECT_EQ(passed, static_cast<long>(table.rows.size())) << label << ": " << first_failure;
}

std::vector<std::string> ExampleStems() {
  std::vector<std::string> stems;
  if (!std::filesystem::exists(kExamples)) return stems;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(kExamples)) {
    const std::string path = entry.path().string();
    if (entry.path().extension() == ".fld" && path.find("/original/") == std::string::npos) {
      stems.push_back(path.substr(std::string(kExamples).size() + 1,
                                  path.size() - std::string(kExamples).size() - 5));
    }
  }
  std::sort(stems.begin(), stems.end());
  return stems;
}

void RunTwins(const std::string& extension) {
  const std::vector<std::string> stems = ExampleStems();
  ASSERT_EQ(stems.size(), 18u) << "fuzzylite's examples are missing (package fuzzylite)";
  Score against_table, against_fuzzylite;
  for (const std::string& stem : stems) {
    const std::string base = std::string(kExamples) + "/" + stem;
    const std::string twin = stem + "." + extension;
    SCOPED_TRACE(twin);
    const Table table = ReadTable(base + ".fld", true);
    ASSERT_FALSE(table.rows.empty());
    const std::string text = ReadText(base + "." + extension);
    const ImportResult read = extension == "fis" ? ReadFis(text, twin) : ReadFcl(text, twin);
    ASSERT_TRUE(read.ok) << FormatAll(read.diagnostics);
    const std::size_t inputs = read.model.systems.at(0).inputs.size();
    if (kChangedTwins.count(twin) == 0) {
      Check(twin + " vs the .fld table", read.model, table, table, &against_table);
    } else {
      Table reference;
      reference.names = table.names;
      std::string why;
      ASSERT_TRUE(RunFuzzylite(base + "." + extension, extension, table, inputs, &reference, &why))
          << why;
      Check(twin + " vs fuzzylite on the twin", read.model, table, reference, &against_fuzzylite);
    }
  }
  std::printf(
      ".%s twins held to the .fld tables: systems passed %d/%d, rows passed %ld/%ld\n"
      ".%s twins held to fuzzylite's reading of the same twin: systems passed %d/%d, rows "
      "passed %ld/%ld\n",
      extension.c_str(), against_table.systems_passed, against_table.systems,
      against_table.rows_passed, against_table.rows, extension.c_str(),
      against_fuzzylite.systems_passed, against_fuzzylite.systems, against_fuzzylite.rows_passed,
      against_fuzzylite.rows);
}

TEST(FuzzyliteTwins, FisTwinsMatchTheTablesOrFuzzylitesReading) { RunTwins("fis"); }
TEST(FuzzyliteTwins, FclTwinsMatchTheTablesOrFuzzylitesReading) { RunTwins("fcl"); }

}  // namespace
}  // namespace terrafis::fis
