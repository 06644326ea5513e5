// The header-only runtime (fis/runtime/terrafis_runtime.h): program images load into caller
// memory and evaluate like the engine; damaged, truncated, foreign or newer images are refused
// with the right status; and the checked-in header is the one the library generates.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <sstream>
#include <vector>

#include "../../fis/src/export_internal.h"
#include "export_cases.h"
#include "terrafis/fis/export.h"
#include "terrafis_runtime.h"

namespace terrafis::fis {
namespace {

using testing::AllExportCases;
using testing::ExportCase;

struct Loaded {
  int status = -1;
  std::vector<std::uint64_t> arena;  // 8-byte aligned storage
  tfrt_model model{};
};

Loaded LoadImage(const std::vector<std::uint8_t>& bytes) {
  Loaded l;
  std::size_t need = 0;
  l.status = tfrt_arena_size(bytes.data(), bytes.size(), &need);
  if (l.status != TFRT_OK) return l;
  l.arena.resize(need / 8 + 1);
  l.status = tfrt_load(bytes.data(), bytes.size(), l.arena.data(), l.arena.size() * 8, &l.model);
  return l;
}

ExportResult Image(const Model& model) {
  ExportOptions options;
  options.source_text = "source";
  return ExportProgramImage(model, options);
}

class RuntimeLoader : public ::testing::TestWithParam<ExportCase> {};

TEST_P(RuntimeLoader, EqualsTheEngine) {
  testing::LoadedCase loaded = testing::LoadExportCase(GetParam());
  ASSERT_TRUE(loaded.ok) << loaded.error;
  CompileResult compiled = Compile(loaded.model);
  ASSERT_TRUE(compiled.ok) << FormatAll(compiled.diagnostics);
  const Program& program = compiled.program;
  ExportResult image = Image(loaded.model);
  ASSERT_TRUE(image.ok) << FormatAll(image.diagnostics);
  Loaded l = LoadImage(image.bytes);
  ASSERT_EQ(l.status, TFRT_OK) << tfrt_status_string(l.status);

  // The interface matches the engine's, names and ranges included.
  ASSERT_EQ(l.model.n_inputs, static_cast<int>(program.num_inputs()));
  ASSERT_EQ(l.model.n_outputs, static_cast<int>(program.num_outputs()));
  for (int i = 0; i < l.model.n_inputs; ++i) {
    EXPECT_EQ(l.model.input_names[i], program.inputs()[i].name);
    EXPECT_EQ(TFRT_INPUT_MIN(&l.model, i), program.inputs()[i].min);
    EXPECT_EQ(TFRT_INPUT_MAX(&l.model, i), program.inputs()[i].max);
  }
  for (int i = 0; i < l.model.n_outputs; ++i) {
    EXPECT_EQ(l.model.output_names[i], program.outputs()[i].name);
    EXPECT_EQ(TFRT_OUTPUT_MIN(&l.model, i), program.outputs()[i].min);
    EXPECT_EQ(TFRT_OUTPUT_MAX(&l.model, i), program.outputs()[i].max);
  }
  EXPECT_EQ(l.model.source_hash, Fnv1a64("source"));

  const int rows = 10000;
  const std::vector<double> in = testing::RandomInputs(program, rows, 7);
  const std::size_t no = program.num_outputs(), ni = program.num_inputs();
  std::vector<double> expected(rows * no), actual(rows * no);
  Scratch scratch(program);
  State state(program);
  EvaluateBatch(program, in.data(), rows, expected.data(), scratch, &state);
  std::vector<std::uint64_t> work(l.model.scratch_bytes / 8 + 1);
  std::vector<double> previous(no + 1);
  tfrt_state_init(&l.model, previous.data());
  for (int r = 0; r < rows; ++r) {
    ASSERT_EQ(tfrt_eval(&l.model, in.data() + r * ni, actual.data() + r * no, previous.data(),
                        work.data(), work.size() * 8),
              TFRT_OK);
  }
  int mismatches = 0;
  std::ostringstream first;
  for (std::size_t k = 0; k < rows * no; ++k) {
    const double e = expected[k], a = actual[k];
    if ((std::isnan(e) && std::isnan(a)) || std::fabs(e - a) <= 1e-12) continue;
    if (mismatches++ == 0)
      first << "row " << k / no << " output " << k % no << ": " << e << " vs " << a;
  }
  EXPECT_EQ(mismatches, 0) << first.str();
}

INSTANTIATE_TEST_SUITE_P(Systems, RuntimeLoader, ::testing::ValuesIn(AllExportCases()),
                         [](const ::testing::TestParamInfo<ExportCase>& info) {
                           return info.param.name;
                         });

// A valid image of the traversability system, for the refusal tests.
std::vector<std::uint8_t> ValidImage() {
  Model m;
  m.systems.push_back(testing::Traversability(100));
  ExportResult image = Image(m);
  EXPECT_TRUE(image.ok);
  return image.bytes;
}

// Rewrites the trailing checksum so that only the intended damage remains.
void Reseal(std::vector<std::uint8_t>* bytes) {
  const std::size_t n = bytes->size() - 8;
  const std::uint64_t sum =
      Fnv1a64(std::string_view(reinterpret_cast<const char*>(bytes->data()), n));
  for (int i = 0; i < 8; ++i) (*bytes)[n + i] = static_cast<std::uint8_t>(sum >> (8 * i));
}

void PutU32(std::vector<std::uint8_t>* bytes, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) (*bytes)[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

TEST(RuntimeImage, ValidImageLoads) { EXPECT_EQ(LoadImage(ValidImage()).status, TFRT_OK); }

TEST(RuntimeImage, NewerVersionIsRefused) {
  std::vector<std::uint8_t> bytes = ValidImage();
  PutU32(&bytes, 8, kProgramImageVersion + 1);
  EXPECT_EQ(LoadImage(bytes).status, TFRT_ERR_VERSION);
  Reseal(&bytes);  // refused for its version even when its checksum is right
  EXPECT_EQ(LoadImage(bytes).status, TFRT_ERR_VERSION);
}

TEST(RuntimeImage, UnknownFlagsAreRefusedAsNewer) {
  std::vector<std::uint8_t> bytes = ValidImage();
  PutU32(&bytes, 24, 1);
  Reseal(&bytes);
  EXPECT_EQ(LoadImage(bytes).status, TFRT_ERR_VERSION);
}

TEST(RuntimeImage, EveryFlippedByteIsRefused) {
  const std::vector<std::uint8_t> valid = ValidImage();
  for (std::size_t i = 0; i < valid.size(); ++i) {
    std::vector<std::uint8_t> bytes = valid;
    bytes[i] ^= 0x5a;
    int status = LoadImage(bytes).status;
    EXPECT_NE(status, TFRT_OK) << "byte " << i;
    if (i >= 16) {
      EXPECT_EQ(status, TFRT_ERR_CHECKSUM) << "byte " << i;
    }
  }
}

TEST(RuntimeImage, TruncatedImagesAreRefused) {
  const std::vector<std::uint8_t> valid = ValidImage();
  std::size_t need = 0;
  EXPECT_EQ(tfrt_arena_size(valid.data(), 0, &need), TFRT_ERR_TRUNCATED);
  for (std::size_t n :
       {std::size_t{5}, std::size_t{11}, std::size_t{40}, valid.size() / 2, valid.size() - 1}) {
    std::vector<std::uint8_t> bytes(valid.begin(), valid.begin() + n);
    EXPECT_EQ(LoadImage(bytes).status, TFRT_ERR_TRUNCATED) << n << " bytes";
  }
}

TEST(RuntimeImage, ForeignFileIsRefused) {
  std::vector<std::uint8_t> bytes = ValidImage();
  bytes[0] = 'X';
  EXPECT_EQ(LoadImage(bytes).status, TFRT_ERR_MAGIC);
  const std::string text = "system x { }\n";
  EXPECT_EQ(LoadImage(std::vector<std::uint8_t>(text.begin(), text.end())).status, TFRT_ERR_MAGIC);
}

TEST(RuntimeImage, InconsistentTablesAreRefusedEvenWithAValidChecksum) {
  const std::vector<std::uint8_t> valid = ValidImage();
  // The first code word is the opcode of the first rule's first proposition: make it unknown.
  const std::size_t n_params = valid[56] | (valid[57] << 8);
  const std::size_t n_terms = valid[60] | (valid[61] << 8);
  const std::size_t n_vars = valid[64] | (valid[65] << 8);
  const std::size_t code = 88 + 8 * n_params + 24 * n_terms + 72 * n_vars;
  std::vector<std::uint8_t> bytes = valid;
  PutU32(&bytes, code, 99);
  Reseal(&bytes);
  EXPECT_EQ(LoadImage(bytes).status, TFRT_ERR_CORRUPT);
  // A variable index far out of range.
  bytes = valid;
  PutU32(&bytes, code + 4, 1000000);
  Reseal(&bytes);
  EXPECT_EQ(LoadImage(bytes).status, TFRT_ERR_CORRUPT);
  // A term whose parameters run past the parameter table.
  bytes = valid;
  PutU32(&bytes, 88 + 8 * n_params + 4, static_cast<std::uint32_t>(n_params));
  Reseal(&bytes);
  EXPECT_EQ(LoadImage(bytes).status, TFRT_ERR_CORRUPT);
  // A count that disagrees with the file size.
  bytes = valid;
  PutU32(&bytes, 56, static_cast<std::uint32_t>(n_params + 1));
  Reseal(&bytes);
  EXPECT_EQ(LoadImage(bytes).status, TFRT_ERR_CORRUPT);
}

TEST(RuntimeImage, SmallArenaAndBadArgumentsAreRefused) {
  const std::vector<std::uint8_t> bytes = ValidImage();
  std::size_t need = 0;
  ASSERT_EQ(tfrt_arena_size(bytes.data(), bytes.size(), &need), TFRT_OK);
  std::vector<std::uint64_t> arena(need / 8 + 2);
  tfrt_model model;
  EXPECT_EQ(tfrt_load(bytes.data(), bytes.size(), arena.data(), need - 1, &model), TFRT_ERR_ARENA);
  EXPECT_EQ(tfrt_load(bytes.data(), bytes.size(), reinterpret_cast<char*>(arena.data()) + 1, need,
                      &model),
            TFRT_ERR_ARGUMENT);
  EXPECT_EQ(tfrt_load(nullptr, bytes.size(), arena.data(), need, &model), TFRT_ERR_ARGUMENT);
  ASSERT_EQ(tfrt_load(bytes.data(), bytes.size(), arena.data(), need, &model), TFRT_OK);
  std::vector<std::uint64_t> work(model.scratch_bytes / 8 + 1);
  double in[2] = {0.5, 0.5}, out[1];
  EXPECT_EQ(tfrt_eval(&model, in, out, nullptr, work.data(), model.scratch_bytes - 1),
            TFRT_ERR_SCRATCH);
  EXPECT_EQ(tfrt_eval(&model, in, out, nullptr, work.data(), work.size() * 8), TFRT_OK);
}

TEST(RuntimeImage, StatusStringsNameTheProblem) {
  EXPECT_STREQ(tfrt_status_string(TFRT_ERR_VERSION),
               "program image of an unsupported (newer) format version");
  EXPECT_STREQ(tfrt_status_string(TFRT_ERR_CHECKSUM),
               "program image checksum mismatch (damaged file)");
  EXPECT_STREQ(tfrt_status_string(TFRT_ERR_TRUNCATED), "truncated program image");
  EXPECT_STREQ(tfrt_status_string(TFRT_ERR_CORRUPT), "corrupt program image (inconsistent tables)");
}

TEST(RuntimeHeader, CheckedInHeaderIsTheGeneratedOne) {
  const std::string path = TERRAFIS_SOURCE_DIR "/fis/runtime/terrafis_runtime.h";
  EXPECT_TRUE(testing::ReadText(path) == RuntimeHeaderText())
      << path << " differs from RuntimeHeaderText(): regenerate it with "
      << "TERRAFIS_WRITE_RUNTIME=1 build/tests/export_tests --gtest_filter=RuntimeHeader.*";
  if (std::getenv("TERRAFIS_WRITE_RUNTIME")) testing::WriteText(path, RuntimeHeaderText());
}

TEST(RuntimeHeader, CompilesCleanAsC99AndCpp17) {
  auto dir = testing::ScratchDir("runtime_header");
  testing::WriteText(dir / "use.c",
                     "#include \"terrafis_runtime.h\"\nint main(void) { return "
                     "tfrt_status_string(0)[0] == 'o' ? 0 : 1; }\n");
  testing::WriteText(dir / "use.cpp",
                     "#include \"terrafis_runtime.h\"\nint main() { return "
                     "tfrt_status_string(0)[0] == 'o' ? 0 : 1; }\n");
  const std::string include = " -I" TERRAFIS_SOURCE_DIR "/fis/runtime ";
  for (const char* cc : {"gcc", "clang-14"}) {
    std::string out;
    std::string cmd = std::string(cc) + " " + testing::StrictFlags(false) + include + "-c -o " +
                      (dir / "use_c.o").string() + " " + (dir / "use.c").string();
    EXPECT_EQ(testing::Run(cmd, &out), 0) << cmd << "\n" << out;
  }
  for (const char* cc : {"g++", "clang++-14"}) {
    std::string out;
    std::string cmd = std::string(cc) + " " + testing::StrictFlags(true) + include + "-c -o " +
                      (dir / "use_cpp.o").string() + " " + (dir / "use.cpp").string();
    EXPECT_EQ(testing::Run(cmd, &out), 0) << cmd << "\n" << out;
  }
}

// The exported core (fis/src/export_core.tfx) instantiated with every feature and compiled on its
// own, without the tables of a system or the runtime's loader, as C99 and C++17 (included from a
// source file, as exported headers are).
TEST(ExportCore, AloneCompilesCleanAsC99AndCpp17) {
  auto dir = testing::ScratchDir("export_core_alone");
  testing::WriteText(dir / "core.h", detail::CoreAloneText());
  testing::WriteText(dir / "use.c", "#include \"core.h\"\nint tfrt_core_only;\n");
  testing::WriteText(dir / "use.cpp", "#include \"core.h\"\nint tfrt_core_only;\n");
  for (const auto& [cc, cpp] :
       {std::pair{"gcc", false}, {"clang-14", false}, {"g++", true}, {"clang++-14", true}}) {
    std::string out;
    const std::string source = (dir / (cpp ? "use.cpp" : "use.c")).string();
    const std::string cmd = std::string(cc) + " " + testing::StrictFlags(cpp) + " -I" +
                            dir.string() + " -c -o " + (dir / (std::string(cc) + ".o")).string() +
                            " " + source;
    EXPECT_EQ(testing::Run(cmd, &out), 0) << cmd << "\n" << out;
  }
}

}  // namespace
}  // namespace terrafis::fis
