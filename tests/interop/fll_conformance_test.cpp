// Conformance with fuzzylite 6.0 on its own example suite: every example .fll that has an .fld
// table (Debian's fuzzylite package, /usr/share/doc/fuzzylite/examples) is imported, every row
// evaluated, and each output compared with the value fuzzylite computed:
// |Δ| ≤ 1e-6 × max(output range, 1), NaN matches NaN only. Systems that lock their previous value
// are evaluated in row order with one State, as fuzzylite's engine carries it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "terrafis/fis/fll.h"
#include "terrafis/fis/program.h"

namespace terrafis::fis {
namespace {

namespace fs = std::filesystem;

constexpr const char* kExamples = "/usr/share/doc/fuzzylite/examples";

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
};

Table ReadFld(const fs::path& path) {
  Table t;
  std::ifstream in(path);
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string field;
    std::vector<std::string> fields;
    while (s >> field) fields.push_back(field);
    if (fields.empty()) continue;
    if (header) {
      t.header = fields;
      header = false;
      continue;
    }
    std::vector<double> row;
    for (const std::string& f : fields) {
      row.push_back(f == "nan" || f == "-nan" ? std::nan("") : std::stod(f));
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

struct SystemReport {
  std::string name;
  int rows = 0, rows_passed = 0;
  std::string first_failure;
};

SystemReport Check(const fs::path& fld_path) {
  SystemReport report;
  const fs::path fll_path = fs::path(fld_path).replace_extension(".fll");
  report.name = fs::relative(fll_path, kExamples).string();
  const FllReadResult read = ReadFll(ReadText(fll_path), fll_path.string());
  if (!read.ok) {
    report.first_failure = "import failed:\n" + FormatAll(read.diagnostics);
    return report;
  }
  const CompileResult compiled = Compile(read.model);
  if (!compiled.ok) {
    report.first_failure = "compile failed:\n" + FormatAll(compiled.diagnostics);
    return report;
  }
  const Program& program = compiled.program;
  const Table table = ReadFld(fld_path);
  const std::size_t ni = program.num_inputs(), no = program.num_outputs();
  if (table.header.size() != ni + no) {
    report.first_failure = "the table has " + std::to_string(table.header.size()) +
                           " columns, the system " + std::to_string(ni + no);
    return report;
  }
  // Columns by name: inputs first, then outputs.
  std::vector<int> input_column(ni), output_column(no);
  for (std::size_t c = 0; c < table.header.size(); ++c) {
    const int i = program.FindInput(table.header[c]);
    const int o = program.FindOutput(table.header[c]);
    if (c < ni && i >= 0)
      input_column[i] = static_cast<int>(c);
    else if (c >= ni && o >= 0)
      output_column[o] = static_cast<int>(c);
    else {
      report.first_failure = "unexpected column " + table.header[c];
      return report;
    }
  }
  Scratch scratch(program);
  State state(program);
  std::vector<double> in(ni), out(no);
  for (const std::vector<double>& row : table.rows) {
    ++report.rows;
    for (std::size_t i = 0; i < ni; ++i) in[i] = row[input_column[i]];
    Evaluate(program, in.data(), out.data(), scratch, &state);
    bool ok = true;
    std::ostringstream why;
    for (std::size_t o = 0; o < no; ++o) {
      const double expected = row[output_column[o]];
      const VariableInfo& info = program.outputs()[o];
      const double tolerance = 1e-6 * std::max(info.max - info.min, 1.0);
      const bool match = std::isnan(expected)
                             ? std::isnan(out[o])
                             : !std::isnan(out[o]) && std::abs(out[o] - expected) <= tolerance;
      if (!match) {
        ok = false;
        why.precision(12);
        why << " " << info.name << "=" << out[o] << " (fuzzylite " << expected << ")";
      }
    }
    if (ok) {
      ++report.rows_passed;
    } else if (report.first_failure.empty()) {
      std::ostringstream row_text;
      row_text.precision(12);
      for (std::size_t i = 0; i < ni; ++i)
        row_text << " " << program.inputs()[i].name << "=" << in[i];
      report.first_failure =
          "row " + std::to_string(report.rows) + ":" + row_text.str() + " ->" + why.str();
    }
  }
  return report;
}

TEST(FllConformance, EveryExampleWithATableMatchesFuzzylite) {
  ASSERT_TRUE(fs::is_directory(kExamples)) << kExamples << " is missing (Debian package fuzzylite)";
  std::vector<fs::path> tables;
  for (const auto& entry : fs::recursive_directory_iterator(kExamples)) {
    if (entry.is_regular_file() && entry.path().extension() == ".fld")
      tables.push_back(entry.path());
  }
  std::sort(tables.begin(), tables.end());
  int systems_passed = 0, rows = 0, rows_passed = 0;
  for (const fs::path& fld : tables) {
    const SystemReport r = Check(fld);
    const bool pass = r.rows > 0 && r.rows == r.rows_passed;
    systems_passed += pass;
    rows += r.rows;
    rows_passed += r.rows_passed;
    std::printf("%-48s %s %5d/%-5d rows\n", r.name.c_str(), pass ? "pass" : "FAIL", r.rows_passed,
                r.rows);
    EXPECT_TRUE(pass) << r.name << ": " << r.first_failure;
  }
  std::printf("fuzzylite examples: %d/%zu systems passed, %d/%d rows passed\n", systems_passed,
              tables.size(), rows_passed, rows);
  EXPECT_EQ(tables.size(), 18u);
  EXPECT_EQ(systems_passed, static_cast<int>(tables.size()));
}

}  // namespace
}  // namespace terrafis::fis
