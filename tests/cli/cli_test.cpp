// Tests of the terrafis command-line tool: each runs the real binary on small files and asserts
// its exit code and the full text it prints. Expected numbers are computed by hand (see the
// comments in tests/cli/data/*.rules).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "run_cli.h"
#include "test_directory.h"

namespace {

namespace fs = std::filesystem;

const std::string kData = TERRAFIS_CLI_DATA;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

using Result = terrafis::test_support::CliResult;

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = terrafis::test_support::FreshTestDirectory("cli_test_tmp"); }

  // Runs terrafis with `args` in the test's directory, `input` on standard input.
  Result Run(const std::vector<std::string>& args, const std::string& input = "") {
    return terrafis::test_support::RunCli(TERRAFIS_CLI, args, dir_, input);
  }

  std::string Data(const std::string& name) const { return kData + "/" + name; }
  fs::path Path(const std::string& name) const { return dir_ / name; }

  fs::path dir_;
};

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The closed form of data/step_mamdani.rules: the set is a = 1 - x on [0, 5.25] and b = x on
// [5.25, 10] (for 0 < x < 1), so centroid = (a·5.25·2.625 + b·4.75·7.625) / (a·5.25 + b·4.75).
double StepCentroid(double x) {
  const double a = 1.0 - x, b = x;
  return (a * 5.25 * 2.625 + b * 4.75 * 7.625) / (a * 5.25 + b * 4.75);
}

// --- usage, help and exit codes -----------------------------------------------------------------

TEST_F(CliTest, NoSubcommandIsAUsageError) {
  const Result r = Run({});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "A subcommand is required\nRun with --help for more information.\n");
}

// A misspelt command is named, with the nearest command, and is a usage error, with or without
// --help (which must not print the top-level help and succeed).
TEST_F(CliTest, UnknownCommandIsNamedWithTheNearestOne) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"tnue"}, std::vector<std::string>{"tnue", "--help"},
        std::vector<std::string>{"--version", "tnue"}}) {
    const Result r = Run(args);
    EXPECT_EQ(r.exit_code, 2) << args[0];
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(r.err,
              "terrafis: error: unknown command 'tnue'; did you mean 'tune'?\n"
              "Run 'terrafis --help' for the list.\n")
        << args[0];
  }
  const Result far = Run({"nosuchthing", "--help"});
  EXPECT_EQ(far.exit_code, 2);
  EXPECT_EQ(far.out, "");
  EXPECT_EQ(
      far.err,
      "terrafis: error: unknown command 'nosuchthing'\nRun 'terrafis --help' for the list.\n");
  // The terrain commands are commands too (handed to terrafis-terrain).
  EXPECT_EQ(Run({"terrian"}).err,
            "terrafis: error: unknown command 'terrian'; did you mean 'terrain'?\n"
            "Run 'terrafis --help' for the list.\n");
}

// `sim teach --route` takes the waypoints as its help says, x1,y1,x2,y2,..., or space-separated;
// an odd count is refused the same way in both forms (before any world is built).
TEST_F(CliTest, SimTeachRouteTakesCommasOrSpaces) {
  for (const std::vector<std::string>& route :
       {std::vector<std::string>{"1,2,3"}, std::vector<std::string>{"1", "2", "3"}}) {
    std::vector<std::string> args = {"sim",   "teach",    "follow_indoor",
                                     "--out", "x.tfpath", "--route"};
    args.insert(args.end(), route.begin(), route.end());
    const Result r = Run(args);
    EXPECT_EQ(r.exit_code, 1) << route[0];
    EXPECT_EQ(r.err, "terrafis: error: --route needs at least two x,y waypoints\n") << route[0];
  }
}

TEST_F(CliTest, UnknownOptionIsAUsageError) {
  const Result r = Run({"check", "--frobnicate", Data("tiny_tsk.rules")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "The following argument was not expected: --frobnicate\nRun with --help for more "
            "information.\n");
}

TEST_F(CliTest, EveryCommandHasHelp) {
  for (const char* command : {"check", "fmt", "eval", "plot", "demo"}) {
    const Result r = Run({command, "--help"});
    EXPECT_EQ(r.exit_code, 0) << command;
    EXPECT_EQ(r.err, "") << command;
    EXPECT_NE(r.out.find(std::string("terrafis ") + command), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("--help"), std::string::npos) << r.out;
  }
  const Result top = Run({"--help"});
  EXPECT_EQ(top.exit_code, 0);
  for (const char* command : {"check", "fmt", "eval", "plot", "demo"}) {
    EXPECT_NE(top.out.find(command), std::string::npos) << command;
  }
}

TEST_F(CliTest, EvalWithoutInputsIsAUsageError) {
  const Result r = Run({"eval", Data("tiny_tsk.rules")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err,
            "terrafis eval: error: give --input FILE or --at NAME=VALUE\nRun with --help for more "
            "information.\n");
}

TEST_F(CliTest, MalformedAtIsAUsageError) {
  Result r = Run({"eval", Data("tiny_tsk.rules"), "--at", "x"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "terrafis eval: error: --at expects NAME=VALUE, got 'x'\nRun with --help for more "
            "information.\n");
  r = Run({"eval", Data("tiny_tsk.rules"), "--at", "x=0.2.5"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "terrafis eval: error: --at x: '0.2.5' is not a number\nRun with --help for more "
            "information.\n");
}

TEST_F(CliTest, InputAndAtExcludeEachOther) {
  WriteFile(Path("rows.csv"), "x\n0.5\n");
  const Result r = Run({"eval", Data("tiny_tsk.rules"), "--input", "rows.csv", "--at", "x=1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
}

TEST_F(CliTest, RuleFileAndCsvCannotBothBeStdin) {
  const Result r = Run({"eval", "-", "--input", "-"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "terrafis eval: error: the rule file and --input cannot both be standard input\nRun "
            "with --help for more information.\n");
}

// --- eval ---------------------------------------------------------------------------------------

TEST_F(CliTest, EvalAtPrintsCsvOfInputsAndOutputs) {
  const Result r = Run({"eval", Data("tiny_tsk.rules"), "--at", "x=0.25"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, "x,y\n0.25,2.5\n");  // y = 10·x
}

TEST_F(CliTest, EvalCsvFromFileAndStdin) {
  // Exactly representable inputs whose y = 10·x is exact too: printed as written.
  const std::string rows = "x\n0\n0.5\n0.75\n1\n";
  const std::string expected = "x,y\n0,0\n0.5,5\n0.75,7.5\n1,10\n";
  WriteFile(Path("rows.csv"), rows);
  Result r = Run({"eval", Data("tiny_tsk.rules"), "--input", "rows.csv"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, expected);
  r = Run({"eval", Data("tiny_tsk.rules"), "--input", "-"}, rows);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, expected);
}

TEST_F(CliTest, EvalPrintsTheShortestTextThatReadsBackExactly) {
  // 0.1 is not representable: it prints as 0.1, the shortest text that reads back as the double
  // that was read; 10·0.1's weighted average (0.9·0 + 0.1·10) / (0.9 + 0.1) prints as the
  // shortest text of that double, which reads back to its every bit.
  const Result r = Run({"eval", Data("tiny_tsk.rules"), "--at", "x=0.1"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const double x = 0.1, low = 1.0 - x, high = x;
  const double y = (low * 0.0 + high * 10.0) / (low + high);
  char shortest[64];
  const auto end = std::to_chars(shortest, shortest + sizeof shortest, y).ptr;
  EXPECT_EQ(r.out, "x,y\n0.1," + std::string(shortest, end) + "\n");
  ASSERT_EQ(r.out.substr(0, 8), "x,y\n0.1,");
  EXPECT_EQ(std::strtod(r.out.c_str() + 8, nullptr), y);
}

TEST_F(CliTest, EvalCsvWithByteOrderMarkAndCrlf) {
  WriteFile(Path("rows.csv"), "\xEF\xBB\xBFx\r\n0.5\r\n\r\n1\r\n");
  const Result r = Run({"eval", Data("tiny_tsk.rules"), "--input", "rows.csv"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "x,y\n0.5,5\n1,10\n");
}

TEST_F(CliTest, EvalMamdaniCentroidMatchesClosedForm) {
  WriteFile(Path("rows.csv"), "x\n0.25\n0.5\n0.8\n");
  const Result r = Run({"eval", Data("step_mamdani.rules"), "--input", "rows.csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 4u) << r.out;
  EXPECT_EQ(lines[0], "x,y");
  const double xs[] = {0.25, 0.5, 0.8};
  for (int i = 0; i < 3; ++i) {
    const std::string& line = lines[i + 1];
    const std::size_t comma = line.find(',');
    ASSERT_NE(comma, std::string::npos) << line;
    EXPECT_EQ(std::stod(line.substr(0, comma)), xs[i]);
    // Rounding in an analytic integration, not an approximation: a few ulps.
    EXPECT_NEAR(std::stod(line.substr(comma + 1)), StepCentroid(xs[i]), 1e-12) << line;
  }
}

TEST_F(CliTest, EvalCsvColumnsInAnyOrderAndOutputInProgramOrder) {
  WriteFile(Path("rows.csv"), "roughness, slope\n0, 0\n");
  const Result r = Run({"eval", Data("two_inputs.rules"), "--input", "rows.csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // slope 0, roughness 0: only FLAT∧SMOOTH → HIGH fires, fully: the centroid of the trapezoid
  // 6 8 10 10 is (1·(6 + 2·2/3) + 2·9) / 3 = 76/9.
  const std::vector<std::string> lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 2u) << r.out;
  EXPECT_EQ(lines[0], "slope,roughness,traversability");
  EXPECT_EQ(lines[1].substr(0, 4), "0,0,");
  EXPECT_NEAR(std::stod(lines[1].substr(4)), 76.0 / 9.0, 1e-12);
}

TEST_F(CliTest, MalformedCsvNumber) {
  WriteFile(Path("rows.csv"), "x\n0.25\n0.5x\n");
  const Result r = Run({"eval", Data("tiny_tsk.rules"), "--input", "rows.csv"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err,
            "rows.csv:3:1: error: invalid number '0.5x' for column 'x'\n"
            " 3 | 0.5x\n"
            "   | ^\n");
}

TEST_F(CliTest, MalformedCsvFieldCount) {
  WriteFile(Path("rows.csv"), "slope,roughness\n0.1,0.2\n0.3,0.4,0.5\n");
  const Result r = Run({"eval", Data("two_inputs.rules"), "--input", "rows.csv"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err,
            "rows.csv:3:9: error: expected 2 fields as in the header, found 3\n"
            " 3 | 0.3,0.4,0.5\n"
            "   |         ^\n");
}

TEST_F(CliTest, CsvUnknownColumnSuggestsInput) {
  WriteFile(Path("rows.csv"), "slope,roughnes\n0.1,0.2\n");
  const Result r = Run({"eval", Data("two_inputs.rules"), "--input", "rows.csv"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err,
            "rows.csv:1:7: error: unknown input 'roughnes'; did you mean 'roughness'?\n"
            " 1 | slope,roughnes\n"
            "   |       ^\n"
            "rows.csv:1:1: error: no column for input 'roughness'\n"
            " 1 | slope,roughnes\n"
            "   | ^\n");
}

TEST_F(CliTest, CsvUnterminatedQuoteAndEmptyInput) {
  WriteFile(Path("rows.csv"), "\"x\n");
  Result r = Run({"eval", Data("tiny_tsk.rules"), "--input", "rows.csv"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err,
            "rows.csv:1:1: error: unterminated quoted field\n"
            " 1 | \"x\n"
            "   | ^\n");
  r = Run({"eval", Data("tiny_tsk.rules"), "--input", "-"}, "");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "<stdin>:1:1: error: empty CSV: expected a header line naming the inputs\n");
}

TEST_F(CliTest, MissingCsvFile) {
  const Result r = Run({"eval", Data("tiny_tsk.rules"), "--input", "nope.csv"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "nope.csv: error: cannot open file: No such file or directory\n");
}

TEST_F(CliTest, EvalAtUnknownAndMissingInputs) {
  const Result r = Run({"eval", Data("two_inputs.rules"), "--at", "slop=0.5"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err,
            "terrafis eval: error: --at: unknown input 'slop'; did you mean 'slope'?\n"
            "terrafis eval: error: missing value for input 'slope' (add --at slope=…)\n"
            "terrafis eval: error: missing value for input 'roughness' (add --at roughness=…)\n");
}

TEST_F(CliTest, ExplainTskRow) {
  const Result r = Run({"eval", Data("tiny_tsk.rules"), "--at", "x=0.25", "--explain"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // LOW(0.25) = 0.75, HIGH(0.25) = 0.25; y = 2.5. A TSK output has no aggregated set to draw.
  EXPECT_EQ(r.out,
            "system tiny\n"
            "  input x = 0.25\n"
            "    LOW   0.75\n"
            "    HIGH  0.25\n"
            "  rules\n"
            "    0.75      if x is LOW then y is ZERO\n"
            "    0.25      if x is HIGH then y is TEN\n"
            "  output y = 2.5\n"
            "    activation  ZERO 0.75  TEN 0.25\n");
}

TEST_F(CliTest, ExplainMamdaniShowsTheAggregatedSet) {
  const Result r = Run({"eval", Data("step_mamdani.rules"), "--at", "x=0.25", "--explain"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 17u) << r.out;
  EXPECT_EQ(lines[0], "system step");
  EXPECT_EQ(lines[1], "  input x = 0.25");
  EXPECT_EQ(lines[2], "    LOW   0.75");
  EXPECT_EQ(lines[3], "    HIGH  0.25");
  EXPECT_EQ(lines[4], "  rules");
  EXPECT_EQ(lines[5], "    0.75      if x is LOW then y is A");
  EXPECT_EQ(lines[6], "    0.25      if x is HIGH then y is B");
  ASSERT_EQ(lines[7].substr(0, 13), "  output y = ");
  EXPECT_NEAR(std::stod(lines[7].substr(13)), StepCentroid(0.25), 1e-12);
  EXPECT_EQ(lines[8], "    activation  A 0.75  B 0.25");
  EXPECT_EQ(lines[9], "    aggregated set on [0, 10]:");
  // 60 columns of 1/6 over [0, 10]: the set is 0.75 up to 5.25 (columns 0-31, the step falls
  // inside column 31) and 0.25 after; rows are the levels 0.9, 0.7, 0.5, 0.3, 0.1.
  const std::string high(32, '#'), low(28, '#');
  EXPECT_EQ(lines[10], "      1 |");
  EXPECT_EQ(lines[11], "        |" + high);
  EXPECT_EQ(lines[12], "    0.5 |" + high);
  EXPECT_EQ(lines[13], "        |" + high);
  EXPECT_EQ(lines[14], "        |" + high + low);
  EXPECT_EQ(lines[15], "      0 +" + std::string(60, '-'));
  // The centroid 3.78… falls in column 22.
  EXPECT_EQ(lines[16], "        0" + std::string(22, ' ') + "^" + std::string(36, ' ') + "10");
}

TEST_F(CliTest, ExplainNeedsOneRow) {
  WriteFile(Path("rows.csv"), "x\n0.1\n0.2\n");
  const Result r = Run({"eval", Data("tiny_tsk.rules"), "--input", "rows.csv", "--explain"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "terrafis eval: error: --explain needs exactly one row of inputs, got 2\nRun with "
            "--help for more information.\n");
}

TEST_F(CliTest, EvalReadsFuzzyliteFormatsAndMatchesItsReferenceTable) {
  // fuzzylite's own SimpleDimmer example in its three formats, against the table fuzzylite wrote
  // (SimpleDimmer.fld: "Ambient Power" rows with 9 decimals).
  const std::string dir = "/usr/share/doc/fuzzylite/examples/mamdani/";
  std::istringstream table(ReadFile(dir + "SimpleDimmer.fld"));
  std::string header;
  std::getline(table, header);
  ASSERT_EQ(header, "Ambient Power");
  std::string csv = "Ambient\n";
  std::vector<double> expected;
  int row = 0;
  for (std::string ambient, power; table >> ambient >> power; ++row) {
    if (row % 50 != 0) continue;  // 21 of the 1024 rows are plenty
    csv += ambient + "\n";
    expected.push_back(power == "nan" ? std::nan("") : std::stod(power));
  }
  ASSERT_GT(expected.size(), 10u);
  WriteFile(Path("rows.csv"), csv);
  // The table was computed from the .fll (its centroid resolution); .fis and .fcl hold no
  // resolution (their readers assume 100), so only the .fll is compared with it, and the other
  // two are checked for being read and evaluated on the same rows.
  for (const char* extension : {"fis", "fcl"}) {
    const Result r = Run({"eval", dir + "SimpleDimmer." + extension, "--input", "rows.csv"});
    ASSERT_EQ(r.exit_code, 0) << extension << ": " << r.err;
    EXPECT_EQ(Lines(r.out).size(), expected.size() + 1) << r.out;
    EXPECT_EQ(Lines(r.out)[0], "Ambient,Power");
  }
  for (const char* extension : {"fll"}) {
    const Result r = Run({"eval", dir + "SimpleDimmer." + extension, "--input", "rows.csv"});
    ASSERT_EQ(r.exit_code, 0) << extension << ": " << r.err;
    const std::vector<std::string> lines = Lines(r.out);
    ASSERT_EQ(lines.size(), expected.size() + 1) << r.out;
    EXPECT_EQ(lines[0], "Ambient,Power");
    for (std::size_t i = 0; i < expected.size(); ++i) {
      const double power = std::stod(lines[i + 1].substr(lines[i + 1].find(',') + 1));
      if (std::isnan(expected[i])) {
        EXPECT_TRUE(std::isnan(power)) << extension << " " << lines[i + 1];
      } else {
        // The table has 9 decimals, in its inputs too: a slope below 2 keeps the error < 1e-8.
        EXPECT_NEAR(power, expected[i], 1e-8) << extension << " " << lines[i + 1];
      }
    }
  }
}

// --- check --------------------------------------------------------------------------------------

TEST_F(CliTest, CheckCleanFilesPrintsNothing) {
  const Result r = Run({"check", Data("tiny_tsk.rules"), Data("step_mamdani.rules")});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "");
}

TEST_F(CliTest, CheckPrintsTheDiagnosticOfATypo) {
  const std::string file = Data("typo.rules");
  const Result r = Run({"check", file});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, file + ":15:13: error: 'HIGHH' is not a term of 'x'; did you mean 'HIGH'?\n" +
                       " 15 |     if x is HIGHH then y is TEN\n" + "    |             ^\n");
}

TEST_F(CliTest, CheckWarningsAloneExitZero) {
  const std::string file = Data("unused_term.rules");
  const Result r = Run({"check", Data("tiny_tsk.rules"), file});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out, file + ":8:10: warning: term 'MID' of input 'x' is not used by any rule\n" +
                       " 8 |     term MID triangle 0 0.5 1\n" + "   |          ^\n");
}

TEST_F(CliTest, CheckReportsEveryFile) {
  const Result r = Run({"check", Data("unused_term.rules"), Data("typo.rules")});
  EXPECT_EQ(r.exit_code, 1);
  const std::vector<std::string> lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 6u) << r.out;
  EXPECT_EQ(lines[0].rfind(Data("unused_term.rules") + ":8:10: warning: ", 0), 0u) << lines[0];
  EXPECT_EQ(lines[3].rfind(Data("typo.rules") + ":15:13: error: ", 0), 0u) << lines[3];
}

TEST_F(CliTest, CheckMissingFile) {
  const Result r = Run({"check", "missing.rules"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("missing.rules: error: "), std::string::npos) << r.out;
}

TEST_F(CliTest, CheckUnsupportedExtension) {
  WriteFile(Path("system.xyz"), "whatever\n");
  const Result r = Run({"check", "system.xyz"});
  EXPECT_EQ(r.exit_code, 1);
  // The list grows with the readers the library has (.fll, .fis, .fcl).
  EXPECT_EQ(r.out.rfind("system.xyz: error: unsupported file type '.xyz' (supported: '.rules'", 0),
            0u)
      << r.out;
}

// --- fmt ----------------------------------------------------------------------------------------

TEST_F(CliTest, FmtInPlaceRewritesAtomicallyAndIsIdempotent) {
  // The same system with untidy spacing.
  std::string messy = ReadFile(Data("tiny_tsk.rules"));
  for (std::size_t at = messy.find("term"); at != std::string::npos;
       at = messy.find("term", at + 8)) {
    messy.replace(at, 4, "term   ");
  }
  WriteFile(Path("messy.rules"), messy);

  const Result printed = Run({"fmt", "messy.rules"});
  ASSERT_EQ(printed.exit_code, 0) << printed.err;
  EXPECT_EQ(ReadFile(Path("messy.rules")), messy);  // printing leaves the file alone
  EXPECT_NE(printed.out, messy);

  const Result check_before = Run({"fmt", "--check", "messy.rules"});
  EXPECT_EQ(check_before.exit_code, 1);
  EXPECT_EQ(check_before.out, "messy.rules: not in canonical form\n");

  const Result in_place = Run({"fmt", "--in-place", "messy.rules"});
  EXPECT_EQ(in_place.exit_code, 0) << in_place.err;
  EXPECT_EQ(in_place.out, "");
  EXPECT_EQ(ReadFile(Path("messy.rules")), printed.out);

  const Result check_after = Run({"fmt", "--check", "messy.rules"});
  EXPECT_EQ(check_after.exit_code, 0);
  EXPECT_EQ(check_after.out, "");

  // Only the file itself is in the directory: no temporary file was left behind.
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    names.push_back(entry.path().filename().string());
  }
  EXPECT_EQ(names, std::vector<std::string>{"messy.rules"});

  // Formatting the formatted file changes nothing.
  const Result again = Run({"fmt", "messy.rules"});
  EXPECT_EQ(again.out, printed.out);
}

TEST_F(CliTest, FmtReadsStandardInput) {
  const std::string text = ReadFile(Data("tiny_tsk.rules"));
  const Result from_file = Run({"fmt", Data("tiny_tsk.rules")});
  const Result from_stdin = Run({"fmt", "-"}, text);
  EXPECT_EQ(from_stdin.exit_code, 0) << from_stdin.err;
  EXPECT_EQ(from_stdin.out, from_file.out);
  EXPECT_FALSE(from_stdin.out.empty());
  const Result in_place = Run({"fmt", "--in-place", "-"}, text);
  EXPECT_EQ(in_place.exit_code, 2);
}

TEST_F(CliTest, FmtRefusesFilesWithErrors) {
  const std::string broken = "system s {\n  input x [0, 1] {\n    term A triangle 0 1\n";
  WriteFile(Path("broken.rules"), broken);
  const Result r = Run({"fmt", "--in-place", "broken.rules"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("broken.rules:"), std::string::npos) << r.err;
  EXPECT_EQ(ReadFile(Path("broken.rules")), broken);
}

TEST_F(CliTest, FmtSeveralFilesNeedInPlace) {
  const Result r = Run({"fmt", Data("tiny_tsk.rules"), Data("step_mamdani.rules")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "terrafis fmt: error: several files need --in-place or --check\nRun with --help for "
            "more information.\n");
}

// --- plot and demo ------------------------------------------------------------------------------

TEST_F(CliTest, PlotWritesMembershipAndSurfaceImages) {
  const Result r =
      Run({"plot", Data("two_inputs.rules"), "--out", "plots", "--format", "both", "--grid", "21"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string expected;
  for (const char* stem :
       {"traversability-slope", "traversability-roughness", "traversability-traversability",
        "traversability-surface-traversability"}) {
    expected += std::string("plots/") + stem + ".png\nplots/" + stem + ".svg\n";
  }
  EXPECT_EQ(r.out, expected);
  for (const std::string& line : Lines(r.out)) {
    const std::string bytes = ReadFile(Path(line));
    if (line.ends_with(".png")) {
      EXPECT_EQ(bytes.substr(0, 8), "\x89PNG\r\n\x1a\n") << line;
    } else {
      EXPECT_EQ(bytes.substr(0, 5), "<?xml") << line;
      EXPECT_NE(bytes.find("<svg"), std::string::npos) << line;
    }
  }
  // Nothing else in the directory (no temporary files).
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(Path("plots"))) ++files;
  EXPECT_EQ(files, 8);
}

TEST_F(CliTest, PlotOneInputSystemDrawsACurve) {
  const Result r = Run({"plot", Data("tiny_tsk.rules"), "--out", "."});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // TSK constants are drawn as singletons; the response y(x) as a curve.
  EXPECT_EQ(r.out, "./tiny-x.png\n./tiny-y.png\n./tiny-curve-y.png\n");
}

TEST_F(CliTest, DemoPrintsTheTraversabilityTable) {
  const Result r = Run({"demo", "--rules", Data("two_inputs.rules"), "--steps", "3"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 7u) << r.out;
  EXPECT_EQ(lines[0], "traversability (no description) from " + Data("two_inputs.rules"));
  EXPECT_EQ(lines[1], "traversability [0, 10] for slope (rows) x roughness (columns)");
  EXPECT_EQ(lines[2], "");
  EXPECT_EQ(lines[3], "slope \\ roughness      0    0.5      1");
  // Grid corners and centre by hand: (0, 0) only HIGH fires → 76/9 = 8.44; (0, 1) FLAT∧ROCKY →
  // LOW, centroid of 0 0 2 4 = (2·1 + 1·(2 + 2/3)) / 3 = 14/9 = 1.56; (0.5, 0.5) SLOPED∧ROUGH →
  // MEDIUM = 5; every STEEP cell is LOW = 1.56; (0, 0.5) FLAT∧ROUGH → MEDIUM = 5.
  EXPECT_EQ(lines[4], "                0   8.44   5.00   1.56");
  EXPECT_EQ(lines[5], "              0.5   8.44   5.00   1.56");
  EXPECT_EQ(lines[6], "                1   1.56   1.56   1.56");
}

TEST_F(CliTest, DemoRunsWithNoFiles) {
  const Result r = Run({"demo"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  // 11 x 11 grid: three header lines, the column header and 11 rows; then the tuner's two
  // phases on the shipped stereo set labeled_sets/sim_stereo (a blank line, a header, the
  // feature extraction, two lines per phase, the observability check and a hint).
  const std::vector<std::string> lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 24u) << r.out;
  EXPECT_EQ(lines[15], "");
  EXPECT_EQ(lines[16].rfind("Design Optimization Procedure (Howard et al. 2001) on ", 0), 0u);
  EXPECT_NE(lines[16].find("labeled_sets/sim_stereo (24 samples)"), std::string::npos);
  EXPECT_EQ(lines[17].rfind("  features of 24 stereo pairs: ", 0), 0u) << lines[17];
  EXPECT_EQ(lines[18].rfind("  phase raw       (label_raw): PI before ", 0), 0u) << lines[18];
  EXPECT_EQ(lines[20].rfind("  phase processed (label_processed): PI before ", 0), 0u);
  EXPECT_EQ(lines[22].rfind("  expert's raw vs processed ratings: PI ", 0), 0u);
}

// --- sim drive -----------------------------------------------------------------------------------

TEST_F(CliTest, SimDriveReportsTheRunAndWritesItsFiles) {
  WriteFile(Path("wall.yaml"), R"(name: wall_ahead
seed: 3
terrain: {size: [30, 24], resolution: 0.5, hill_amplitude: 0, bump_amplitude: 0}
rocks: {density: 0}
obstacles:
  - {type: wall, x: -6, y: -5, x2: -6, y2: 5, thickness: 0.3, height: 1}
camera: {width: 160, height: 120, hfov_deg: 45}
robot: {start: [-8, 0, 0], max_speed: 0.5, max_turn_rate_deg: 45}
drive: {frames: 20, dt: 0.5, speed: 0.5}
)");
  Result r = Run({"sim", "drive", "wall.yaml", "--controller", "straight", "--frame-rate", "2",
                  "--out", "run"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 2u) << r.out;
  // 2 m to the wall minus the footprint at 0.5 m/s: blocked after about 3 s of the 10 s run.
  EXPECT_EQ(lines[0].rfind("straight on wall_ahead (seed 3): failure, ", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find(" collisions, 1."), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find(" m in 10.0 s, min clearance "), std::string::npos) << lines[0];
  EXPECT_EQ(lines[1], "wrote run/{report.json,path.csv,top_view.png}");
  EXPECT_TRUE(fs::exists(Path("run/top_view.png")));
  EXPECT_TRUE(fs::exists(Path("run/path.csv")));
  EXPECT_NE(ReadFile(Path("run/report.json")).find("\"controller\": \"straight\""),
            std::string::npos);

  r = Run({"sim", "drive", "wall.yaml", "--controller", "straight", "--set", "speed"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "terrafis: error: --set expects key=value, got 'speed'\n");
  r = Run({"sim", "drive", "wall.yaml", "--controller", "straight", "--set", "sped=1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "terrafis: error: controller 'straight' has no option 'sped'\n");
  r = Run({"sim", "drive", "missing.yaml", "--controller", "straight"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("missing.yaml"), std::string::npos) << r.err;
}

}  // namespace

// --- learn ------------------------------------------------------------------------------------

TEST_F(CliTest, LearnWritesAFileThatChecksAndEvaluates) {
  // y = x on [0, 1], sampled at 11 points: with 3 terms per input and 3 on the output, the rules
  // are LOW -> LOW, MEDIUM -> MEDIUM, HIGH -> HIGH (each sample's best terms agree with its cell).
  std::string csv = "x,y\n";
  for (int k = 0; k <= 10; ++k)
    csv += std::to_string(k / 10.0) + "," + std::to_string(k / 10.0) + "\n";
  WriteFile(Path("line.csv"), csv);
  const Result r = Run({"learn", "line.csv", "--inputs", "x", "--output", "y", "--out",
                        "line.rules", "--terms", "3", "--output-terms", "3"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out,
            "line.rules: 11 samples, 3 rules in 3 of 3 grid cells, 0 conflicting samples "
            "resolved by degree\n");
  const std::string text = ReadFile(Path("line.rules"));
  EXPECT_NE(text.find("    LOW     ->  LOW\n    MEDIUM  ->  MEDIUM\n    HIGH    ->  HIGH\n"),
            std::string::npos)
      << text;
  EXPECT_EQ(Run({"check", "line.rules"}).exit_code, 0);
  const Result e = Run({"eval", "line.rules", "--at", "x=0.5"});
  EXPECT_EQ(e.exit_code, 0) << e.err;
  EXPECT_EQ(e.out, "x,y\n0.5,0.5\n");
}

TEST_F(CliTest, LearnNamesMissingColumnsAndBadNumbers) {
  WriteFile(Path("bad.csv"), "x,y\n0.1,0.2\n0.5,abc\n0.9,0.8\n");
  Result r = Run({"learn", "bad.csv", "--inputs", "x,q", "--output", "z", "--out", "o.rules"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "bad.csv:1: error: no column 'q', 'z' in the header\n");
  r = Run({"learn", "bad.csv", "--inputs", "x", "--output", "y", "--out", "o.rules"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "bad.csv:3: error: y is 'abc', not a number\n");
  WriteFile(Path("few.csv"), "x,y\n0.1,0.2\n0.5,0.4\n");
  r = Run({"learn", "few.csv", "--inputs", "x", "--output", "y", "--out", "o.rules"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err,
            "few.csv: error: 3 terms are too many for x: it takes 2 distinct values in "
            "the data\n");
  EXPECT_FALSE(fs::exists(Path("o.rules")));
}

TEST_F(CliTest, LearnedFileGoesStraightIntoTune) {
  // A labelled set (label_raw = 10 (1 - 0.6 slope - 0.4 roughness)), learned, then tuned.
  std::string csv = "id,slope,roughness,label_raw,label_processed\n";
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      const double s = i / 5.0, r = j / 5.0;
      csv += "s" + std::to_string(i) + "_" + std::to_string(j) + "," + std::to_string(s) + "," +
             std::to_string(r) + "," + std::to_string(10 * (1 - 0.6 * s - 0.4 * r)) + ",\n";
    }
  }
  WriteFile(Path("set.csv"), csv);
  Result r = Run({"learn", "set.csv", "--inputs", "slope,roughness", "--output", "label_raw",
                  "--out", "learned.rules"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = Run({"tune", "learned.rules", "set.csv", "--phase", "raw", "--out", "tuned.rules"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote tuned.rules"), std::string::npos) << r.out;
  EXPECT_EQ(Run({"check", "tuned.rules"}).exit_code, 0);
  // The clustering methods' files too (gaussian input terms, marked tune), with a gradient
  // algorithm for the Mamdani one.
  for (const std::string method : {"subtractive", "fcm"}) {
    SCOPED_TRACE(method);
    r = Run({"learn", "set.csv", "--inputs", "slope,roughness", "--output", "label_raw", "--out",
             method + ".rules", "--method", method, "--clusters", "3"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("clusters (one rule each)"), std::string::npos) << r.out;
    EXPECT_EQ(Run({"check", method + ".rules"}).exit_code, 0);
    r = Run({"tune", method + ".rules", "set.csv", "--phase", "raw", "--out",
             method + "_tuned.rules", "--algorithm", method == "fcm" ? "lbfgs" : "neldermead"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  r = Run({"learn", "set.csv", "--inputs", "slope", "--output", "label_raw", "--out", "x.rules",
           "--method", "fcm", "--clusters", "40"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "set.csv: error: 40 clusters are too many for 36 samples\n");
}
