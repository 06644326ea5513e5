// Runs the terrafis binary from a test: arguments quoted for the shell, standard input from a
// string, both output streams captured (standard error is then not a terminal).
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace terrafis::test_support {

struct CliResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::string ShellQuote(const std::string& arg) {
  std::string quoted = "'";
  for (char c : arg) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// Runs `program args…` with `dir` as working directory and `input` on standard input. The stream
// files it uses in `dir` are removed again, so a test may check what else is there.
inline CliResult RunCli(const std::string& program, const std::vector<std::string>& args,
                        const std::filesystem::path& dir, const std::string& input = "") {
  const std::filesystem::path in = dir / "stdin.txt", out = dir / "stdout.txt",
                              err = dir / "stderr.txt";
  std::ofstream(in, std::ios::binary) << input;
  std::string command = "cd " + ShellQuote(dir.string()) + " && " + ShellQuote(program);
  for (const std::string& arg : args) {
    command += ' ';  // appended separately: `" " + ShellQuote(arg)` trips a GCC 12 -Wrestrict bug
    command += ShellQuote(arg);
  }
  command += " <stdin.txt >stdout.txt 2>stderr.txt";
  const int status = std::system(command.c_str());
  auto read = [](const std::filesystem::path& path) {
    std::ifstream file(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(file), {});
  };
  CliResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = read(out);
  result.err = read(err);
  std::error_code ignored;
  std::filesystem::remove(in, ignored);
  std::filesystem::remove(out, ignored);
  std::filesystem::remove(err, ignored);
  return result;
}

}  // namespace terrafis::test_support
