// Round trips that are judged by evaluation: every system of every rules/*.rules file exported to
// FLL and evaluated by the `fuzzylite` program gives terrafis' outputs (exact defuzzifiers
// switched to resolution 100 on both sides, as FLL has no exact centroid); the same systems
// written to .fis and .fcl and read back evaluate identically where those formats hold them; and
// fuzzylite's example .fll files read, written and read again evaluate identically.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "terrafis/fis/fcl.h"
#include "terrafis/fis/fll.h"
#include "terrafis/fis/fll_writer.h"
#include "terrafis/fis/formats.h"
#include "terrafis/fis/matlab_fis.h"
#include "terrafis/fis/program.h"
#include "terrafis/fis/rules.h"

namespace terrafis::fis {
namespace {

constexpr int kResolution = 100;

using Rows = std::vector<std::vector<double>>;

std::vector<std::filesystem::path> RulesFiles() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(TERRAFIS_SOURCE_DIR) + "/rules")) {
    if (entry.path().extension() == ".rules") files.push_back(entry.path());
  }
  // rules/example.rules first, then the others by name.
  std::sort(files.begin(), files.end(), [](const auto& a, const auto& b) {
    const bool ea = a.filename() == "example.rules", eb = b.filename() == "example.rules";
    return ea != eb ? ea : a < b;
  });
  return files;
}

// One system of a file on its own, its exact integral defuzzifiers sampled at kResolution.
Model AtResolution(const Model& model, std::size_t system) {
  Model out;
  out.source_name = model.source_name;
  out.systems.push_back(model.systems[system]);
  for (Variable& output : out.systems[0].outputs) {
    const auto type = output.defuzzifier.type;
    const bool integral =
        type != DefuzzifierType::kWeightedAverage && type != DefuzzifierType::kWeightedSum;
    if (integral && output.defuzzifier.resolution == 0) output.defuzzifier.resolution = kResolution;
  }
  return out;
}

// Deterministic inputs over each input's range: both bounds, the middle, then uniform draws.
Rows Inputs(const System& system, int count) {
  Rows rows;
  std::uint64_t state = 0x9e3779b97f4a7c15ull;
  for (int r = 0; r < count; ++r) {
    std::vector<double> row;
    for (const Variable& v : system.inputs) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      const double u = static_cast<double>(state >> 11) / 9007199254740992.0;
      const double t = r == 0 ? 0.0 : r == 1 ? 1.0 : r == 2 ? 0.5 : u;
      row.push_back(v.min + t * (v.max - v.min));
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

Rows Evaluate(const Model& model, const Rows& inputs, std::string* why) {
  CompileResult compiled = Compile(model);
  if (!compiled.ok) {
    *why = FormatAll(compiled.diagnostics);
    return {};
  }
  const Program& program = compiled.program;
  Scratch scratch(program);
  State state(program);
  Rows out;
  for (const auto& row : inputs) {
    std::vector<double> o(program.num_outputs());
    Evaluate(program, row.data(), o.data(), scratch, &state);
    out.push_back(std::move(o));
  }
  return out;
}

// fuzzylite's evaluation of an engine's text (FLL unless `format` names another) on `inputs`,
// rows in order.
bool RunFuzzylite(const std::string& fll, const Rows& inputs, std::size_t outputs, Rows* out,
                  std::string* why, const std::string& format = "fll") {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid());
  const std::string engine = (dir / ("terrafis_rt_" + tag + "." + format)).string();
  const std::string data = (dir / ("terrafis_rt_" + tag + ".fld")).string();
  std::ofstream(engine) << fll;
  {
    std::ofstream f(data);
    f.precision(17);
    for (const auto& row : inputs) {
      for (std::size_t i = 0; i < row.size(); ++i) f << (i ? " " : "") << row[i];
      f << '\n';
    }
  }
  const std::string command = "fuzzylite -i '" + engine + "' -if " + format + " -of fld -d '" +
                              data + "' -dheader false -dinputs true -decimals 9 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string text;
  if (pipe != nullptr) {
    char buffer[4096];
    std::size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) text.append(buffer, n);
  }
  const int status = pipe ? ::pclose(pipe) : -1;
  std::filesystem::remove(engine);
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
    if (row.empty()) continue;
    if (row.size() != inputs.front().size() + outputs) {
      *why = "unexpected fuzzylite output line: " + line;
      return false;
    }
    out->emplace_back(row.end() - static_cast<long>(outputs), row.end());
  }
  if (out->size() != inputs.size()) {
    *why = "fuzzylite gave " + std::to_string(out->size()) + " rows for " +
           std::to_string(inputs.size()) + ": " + text.substr(0, 500);
    return false;
  }
  return true;
}

// Rows whose every output agrees within `relative` × max(range, 1); NaN matches NaN only.
long CountMatching(const System& system, const Rows& expected, const Rows& actual, double relative,
                   std::string* first_failure) {
  long passed = 0;
  for (std::size_t r = 0; r < expected.size() && r < actual.size(); ++r) {
    bool ok = expected[r].size() == actual[r].size();
    for (std::size_t o = 0; ok && o < expected[r].size(); ++o) {
      const double e = expected[r][o], a = actual[r][o];
      const double range = system.outputs[o].max - system.outputs[o].min;
      const bool match = (std::isnan(e) || std::isnan(a))
                             ? (std::isnan(e) && std::isnan(a))
                             : std::fabs(e - a) <= relative * std::max(range, 1.0);
      if (!match) {
        ok = false;
        if (first_failure->empty()) {
          std::ostringstream s;
          s.precision(12);
          s << "row " << r + 1 << " output " << system.outputs[o].name << ": expected " << e
            << ", got " << a;
          *first_failure = s.str();
        }
      }
    }
    passed += ok;
  }
  return passed;
}

TEST(RulesToFll, EveryRulesSystemMatchesFuzzyliteAtEqualResolution) {
  int systems = 0, systems_passed = 0;
  long rows = 0, rows_passed = 0;
  const auto files = RulesFiles();
  ASSERT_FALSE(files.empty());
  ASSERT_EQ(files.front().filename(), "example.rules");
  for (const auto& path : files) {
    const RulesFile file = ReadRulesFile(path.string());
    ASSERT_TRUE(file.ok()) << FormatAll(file.diagnostics());
    for (std::size_t s = 0; s < file.model().systems.size(); ++s) {
      const Model model = AtResolution(file.model(), s);
      const System& system = model.systems[0];
      SCOPED_TRACE(path.filename().string() + " system " + system.name);
      const WriteResult fll = WriteFll(model);
      ASSERT_TRUE(fll.ok) << fll.error;
      const Rows inputs = Inputs(system, 400);
      std::string why;
      const Rows ours = Evaluate(model, inputs, &why);
      ASSERT_EQ(ours.size(), inputs.size()) << why;
      Rows theirs;
      ASSERT_TRUE(RunFuzzylite(fll.text, inputs, system.outputs.size(), &theirs, &why)) << why;
      std::string failure;
      const long passed = CountMatching(system, theirs, ours, 1e-6, &failure);
      ++systems;
      rows += static_cast<long>(inputs.size());
      rows_passed += passed;
      systems_passed += passed == static_cast<long>(inputs.size());
      EXPECT_EQ(passed, static_cast<long>(inputs.size())) << failure << "\n" << fll.text;
    }
  }
  std::printf(
      "rules/ systems exported to FLL and evaluated by fuzzylite: systems passed %d/%d, "
      "rows passed %ld/%ld\n",
      systems_passed, systems, rows_passed, rows);
}

// Writes `model` in `format`, reads it back and compares evaluations; returns false (with the
// writer's reason) when the format cannot hold the model.
bool EvaluatesIdenticallyAfter(Format format, const Model& model, std::string* refused) {
  const WriteResult written = WriteModel(model, format);
  if (!written.ok) {
    *refused = written.error;
    return false;
  }
  const ImportResult back = ParseModel(written.text, "written", format);
  EXPECT_TRUE(back.ok) << FormatAll(back.diagnostics) << written.text;
  if (!back.ok) return true;
  const System& system = model.systems[0];
  const Rows inputs = Inputs(system, 300);
  std::string why;
  const Rows before = Evaluate(model, inputs, &why);
  EXPECT_EQ(before.size(), inputs.size()) << why;
  const Rows after = Evaluate(back.model, inputs, &why);
  EXPECT_EQ(after.size(), inputs.size()) << why;
  std::string failure;
  EXPECT_EQ(CountMatching(system, before, after, 1e-9, &failure), static_cast<long>(inputs.size()))
      << failure << "\n"
      << written.text;
  if (format != Format::kRules) {
    // fuzzylite reads the written file as terrafis does.
    Rows theirs;
    std::string run_why;
    EXPECT_TRUE(RunFuzzylite(written.text, inputs, system.outputs.size(), &theirs, &run_why,
                             ToString(format)))
        << run_why;
    failure.clear();
    EXPECT_EQ(CountMatching(system, theirs, before, 1e-6, &failure),
              static_cast<long>(inputs.size()))
        << "fuzzylite on the written ." << ToString(format) << ": " << failure << "\n"
        << written.text;
  }
  return true;
}

TEST(ExampleTwins, WrittenBackTheyReadInFuzzyliteAsTheOriginalsDo) {
  // Each .fis and .fcl twin read by terrafis and written again: terrafis reads the written file
  // back to the same evaluation, and fuzzylite evaluates it as terrafis evaluates the twin.
  int written = 0;
  for (const auto& entry :
       std::filesystem::recursive_directory_iterator("/usr/share/doc/fuzzylite/examples")) {
    const std::string path = entry.path().string();
    const std::string ext = entry.path().extension().string();
    if ((ext != ".fis" && ext != ".fcl") || path.find("/original/") != std::string::npos) continue;
    SCOPED_TRACE(path);
    const ImportResult read = LoadModel(path);
    ASSERT_TRUE(read.ok) << FormatAll(read.diagnostics);
    std::string refused;
    EXPECT_TRUE(EvaluatesIdenticallyAfter(*ParseFormat(ext), read.model, &refused)) << refused;
    ++written;
  }
  EXPECT_EQ(written, 36);
}

TEST(RulesToFisAndFcl, EvaluateIdenticallyWhereTheFormatHoldsTheSystem) {
  int written_fis = 0, written_fcl = 0, total = 0;
  for (const auto& path : RulesFiles()) {
    const RulesFile file = ReadRulesFile(path.string());
    ASSERT_TRUE(file.ok()) << FormatAll(file.diagnostics());
    for (std::size_t s = 0; s < file.model().systems.size(); ++s) {
      const Model model = AtResolution(file.model(), s);
      const std::string label = path.filename().string() + " system " + model.systems[0].name;
      SCOPED_TRACE(label);
      ++total;
      std::string refused;
      if (EvaluatesIdenticallyAfter(Format::kFis, model, &refused)) {
        ++written_fis;
      } else {
        std::printf("%s: not written to .fis: %s\n", label.c_str(), refused.c_str());
      }
      refused.clear();
      if (EvaluatesIdenticallyAfter(Format::kFcl, model, &refused)) {
        ++written_fcl;
      } else {
        std::printf("%s: not written to .fcl: %s\n", label.c_str(), refused.c_str());
      }
      if (path.filename() == "example.rules") {
        EXPECT_TRUE(refused.empty()) << "the example must convert: " << refused;
      }
    }
  }
  std::printf("rules/ systems round-tripped through .fis: %d/%d, through .fcl: %d/%d\n",
              written_fis, total, written_fcl, total);
}

TEST(FllRoundTrip, ExamplesReadWrittenAndReadAgainEvaluateIdentically) {
  const std::string root = "/usr/share/doc/fuzzylite/examples";
  int systems = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    const std::string path = entry.path().string();
    if (entry.path().extension() != ".fll" || path.find("/original/") != std::string::npos) {
      continue;
    }
    SCOPED_TRACE(path);
    std::ifstream in(path);
    std::ostringstream text;
    text << in.rdbuf();
    const FllReadResult first = ReadFll(text.str(), path);
    ASSERT_TRUE(first.ok) << FormatAll(first.diagnostics);
    const WriteResult written = WriteFll(first.model);
    ASSERT_TRUE(written.ok) << written.error;
    const FllReadResult second = ReadFll(written.text, "written.fll");
    ASSERT_TRUE(second.ok) << FormatAll(second.diagnostics) << written.text;
    const System& system = first.model.systems[0];
    const Rows inputs = Inputs(system, 300);
    std::string why;
    const Rows before = Evaluate(first.model, inputs, &why);
    ASSERT_EQ(before.size(), inputs.size()) << why;
    const Rows after = Evaluate(second.model, inputs, &why);
    ASSERT_EQ(after.size(), inputs.size()) << why;
    std::string failure;
    EXPECT_EQ(CountMatching(system, before, after, 1e-9, &failure),
              static_cast<long>(inputs.size()))
        << failure;
    ++systems;
  }
  EXPECT_EQ(systems, 18);
}

TEST(FllRoundTrip, RulesSystemsThroughFllEvaluateIdentically) {
  for (const auto& path : RulesFiles()) {
    const RulesFile file = ReadRulesFile(path.string());
    ASSERT_TRUE(file.ok()) << FormatAll(file.diagnostics());
    for (std::size_t s = 0; s < file.model().systems.size(); ++s) {
      const Model model = AtResolution(file.model(), s);
      SCOPED_TRACE(path.filename().string() + " system " + model.systems[0].name);
      std::string refused;
      EXPECT_TRUE(EvaluatesIdenticallyAfter(Format::kFll, model, &refused)) << refused;
    }
  }
}

}  // namespace
}  // namespace terrafis::fis
