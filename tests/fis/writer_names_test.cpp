// Hardening of the .rules writer and of the diagnostics: names that cannot be written as .rules
// are refused (instead of an unparsable file), "did you mean" treats a swapped pair of letters as
// one typo, and every shipped rules/*.rules file is in `terrafis fmt` canonical form.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "rules_test_util.h"
#include "terrafis/fis/diagnostic.h"
#include "terrafis/fis/formats.h"
#include "terrafis/fis/rules.h"

namespace terrafis::fis {
namespace {

using testing::Headers;
using testing::Parse;

const char* kSystem =
    "system s {\n"
    "  input x [0, 10] { term LOW left_shoulder 2 8; term HIGH right_shoulder 2 8 }\n"
    "  output y [0, 1] { term A triangle 0 0.25 0.5; term B triangle 0.5 0.75 1 }\n"
    "  rules { if x is LOW then y is A; if x is HIGH then y is B }\n"
    "}\n";

TEST(ClosestMatch, ASwappedPairIsOneEdit) {
  const std::vector<std::string> terms = {"SMOOTH", "ROUGH", "ROCKY"};
  EXPECT_EQ(ClosestMatch("ROUHG", terms), "ROUGH");
  EXPECT_EQ(ClosestMatch("RUOGH", terms), "ROUGH");
  EXPECT_EQ(ClosestMatch("SMOOHT", terms), "SMOOTH");
  // Two swaps in a five-letter name are two edits, more than a typo.
  EXPECT_EQ(ClosestMatch("ORUHG", terms), "");
  // Substitution, insertion and deletion still count one each.
  EXPECT_EQ(ClosestMatch("ROUGE", terms), "ROUGH");
  EXPECT_EQ(ClosestMatch("ROCKKY", terms), "ROCKY");
  EXPECT_EQ(ClosestMatch("ROKY", terms), "ROCKY");
}

TEST(ClosestMatch, DidYouMeanForASwappedPair) {
  std::string text = kSystem;
  text.replace(text.find("if x is LOW"), 11, "if x is LWO");
  EXPECT_EQ(Headers(Parse(text)),
            "t.rules:4:19: error: 'LWO' is not a term of 'x'; did you mean 'LOW'?");
  text = kSystem;
  text.replace(text.find("if x is HIGH"), 12, "if x is HGIH");
  EXPECT_EQ(Headers(Parse(text)),
            "t.rules:4:44: error: 'HGIH' is not a term of 'x'; did you mean 'HIGH'?");
}

Model Base() {
  const RulesFile file = Parse(kSystem);
  EXPECT_TRUE(file.ok()) << Headers(file);
  return file.model();
}

TEST(WriteRulesNames, NamesThatAreNotIdentifiersAreRefused) {
  struct Case {
    void (*rename)(Model&);
    std::string error;
  };
  const std::vector<Case> cases = {
      {[](Model& m) { m.systems[0].name = "my system"; },
       "system name 'my system' is not an identifier ([A-Za-z_][A-Za-z0-9_]*)"},
      {[](Model& m) { m.systems[0].name = ""; },
       "system name '' is not an identifier ([A-Za-z_][A-Za-z0-9_]*)"},
      {[](Model& m) { m.systems[0].inputs[0].name = "2x"; },
       "variable name '2x' in system s is not an identifier ([A-Za-z_][A-Za-z0-9_]*)"},
      {[](Model& m) { m.systems[0].outputs[0].name = "y-out"; },
       "variable name 'y-out' in system s is not an identifier ([A-Za-z_][A-Za-z0-9_]*)"},
      {[](Model& m) { m.systems[0].inputs[0].terms[1].name = "very high"; },
       "term name 'very high' of variable x is not an identifier ([A-Za-z_][A-Za-z0-9_]*)"},
      {[](Model& m) { m.systems[0].inputs[0].terms[0].name = "if"; },
       "term name 'if' of variable x is a reserved word of the rules language"},
      {[](Model& m) { m.systems[0].outputs[0].name = "any"; },
       "variable name 'any' in system s is a reserved word of the rules language"},
      {[](Model& m) { m.systems[0].blocks[0].name = "b.1"; },
       "rule block name 'b.1' in system s is not an identifier ([A-Za-z_][A-Za-z0-9_]*)"},
  };
  for (const Case& c : cases) {
    Model model = Base();
    c.rename(model);
    const WriteResult written = WriteModel(model, Format::kRules, {});
    EXPECT_FALSE(written.ok) << c.error;
    EXPECT_EQ(written.error, c.error);
  }
  // The unchanged model writes, and reads back.
  const WriteResult written = WriteModel(Base(), Format::kRules, {});
  ASSERT_TRUE(written.ok) << written.error;
  EXPECT_TRUE(Parse(written.text).ok()) << written.text;
}

TEST(WriteRulesNames, SaveModelWritesNothingForABadName) {
  Model model = Base();
  model.systems[0].inputs[0].name = "x y";
  const std::filesystem::path out = std::filesystem::temp_directory_path() /
                                    ("terrafis_names_" + std::to_string(::getpid()) + ".rules");
  std::filesystem::remove(out);
  const SaveResult saved = SaveModel(model, out.string());
  EXPECT_FALSE(saved.ok);
  EXPECT_EQ(saved.error, out.string() +
                             ": cannot write as .rules: variable name 'x y' in system s is not an "
                             "identifier ([A-Za-z_][A-Za-z0-9_]*)");
  EXPECT_FALSE(std::filesystem::exists(out));
}

// What `terrafis fmt --check` checks, for every shipped file: formatting changes nothing.
TEST(ShippedRules, AreInCanonicalForm) {
  int files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::filesystem::path(TERRAFIS_SOURCE_DIR) / "rules")) {
    if (entry.path().extension() != ".rules") continue;
    const RulesFile file = ReadRulesFile(entry.path().string());
    ASSERT_TRUE(file.ok()) << entry.path() << "\n" << FormatAll(file.diagnostics());
    EXPECT_EQ(file.Format(), file.text())
        << entry.path() << " is not in canonical form; run terrafis fmt --in-place on it";
    ++files;
  }
  EXPECT_GE(files, 3);
}

}  // namespace
}  // namespace terrafis::fis
