// Replays every input kept under tests/fuzz/regressions/<target>/ (inputs that once crashed a
// fuzz target) through the fuzz targets' own code, in the normal and the sanitizer builds: none
// may crash, hang or trip a sanitizer again.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_common.h"

namespace terrafis::fuzz {
namespace {

using Target = std::function<void(const std::uint8_t*, std::size_t)>;

std::vector<std::filesystem::path> Inputs(const std::string& target) {
  std::vector<std::filesystem::path> files;
  const std::filesystem::path dir =
      std::filesystem::path(TERRAFIS_SOURCE_DIR) / "tests/fuzz/regressions" / target;
  if (std::filesystem::is_directory(dir))
    for (const auto& entry : std::filesystem::directory_iterator(dir))
      if (entry.is_regular_file()) files.push_back(entry.path());
  return files;
}

void Replay(const std::string& target, const Target& run) {
  for (const auto& path : Inputs(target)) {
    SCOPED_TRACE(path.string());
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      ADD_FAILURE() << "cannot read " << path;
      continue;
    }
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  }
}

TEST(FuzzRegression, Rules) { Replay("rules", FuzzRules); }
TEST(FuzzRegression, Fll) {
  Replay("fll", [](const std::uint8_t* d, std::size_t n) { FuzzFormat(d, n, fis::Format::kFll); });
}
TEST(FuzzRegression, Fis) {
  Replay("fis", [](const std::uint8_t* d, std::size_t n) { FuzzFormat(d, n, fis::Format::kFis); });
}
TEST(FuzzRegression, Fcl) {
  Replay("fcl", [](const std::uint8_t* d, std::size_t n) { FuzzFormat(d, n, fis::Format::kFcl); });
}
TEST(FuzzRegression, Manifest) { Replay("manifest", FuzzManifest); }

// The project's own files go through the same code: a cheap smoke test of the harness itself.
TEST(FuzzRegression, ProjectRuleFilesCompile) {
  std::size_t compiled = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::filesystem::path(TERRAFIS_SOURCE_DIR) / "rules")) {
    if (entry.path().extension() != ".rules") continue;
    fis::RulesFile file = fis::ReadRulesFile(entry.path().string());
    ASSERT_TRUE(file.ok()) << fis::FormatAll(file.diagnostics());
    ASSERT_TRUE(fis::Compile(file.model()).ok) << entry.path();
    ExerciseModel(file.model());
    ++compiled;
  }
  EXPECT_GE(compiled, 5u);
}

}  // namespace
}  // namespace terrafis::fuzz
