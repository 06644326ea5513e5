// Bad and extreme inputs: the front end answers with a clear error (or a clean parse) and never
// crashes, hangs or recurses without bound.
#include <gtest/gtest.h>

#include <random>

#include "rules_test_util.h"

namespace terrafis::fis {
namespace {

using testing::Headers;
using testing::Parse;

const char* kHead =
    "system s {\n"
    "  input a [0, 1] { term LO left_shoulder 0.4 0.6; term HI right_shoulder 0.4 0.6 }\n"
    "  output y [0, 1] { term A triangle 0 0.25 0.5; term B triangle 0.5 0.75 1 }\n";

TEST(RulesRobustness, EmptyFile) {
  const RulesFile f = Parse("");
  EXPECT_FALSE(f.ok());
  EXPECT_EQ(Headers(f), "t.rules:1:1: error: the file defines no system");
  EXPECT_EQ(f.diagnostics()[0].Format(), "t.rules:1:1: error: the file defines no system\n");
  EXPECT_EQ(Headers(Parse("\n\n   \n# nothing\n")),
            "t.rules:1:1: error: the file defines no system");
}

TEST(RulesRobustness, BinaryGarbage) {
  std::mt19937 random(42);
  std::string garbage(1 << 16, '\0');
  for (char& c : garbage) c = static_cast<char>(random() & 0xFF);
  const RulesFile f = Parse(garbage);
  EXPECT_FALSE(f.ok());
  // Stops after 20 errors with a note.
  ASSERT_EQ(f.diagnostics().size(), 21u);
  EXPECT_EQ(f.diagnostics().back().severity, Severity::kNote);
  EXPECT_EQ(f.diagnostics().back().message, "too many errors; stopping after 20");
  EXPECT_EQ(f.Format(), garbage);
}

TEST(RulesRobustness, NonUtf8IsReportedWithItsPosition) {
  const std::string text =
      std::string(kHead) + "  rules { if a is LO then y is A } # \xC0\xAF\n}\n";
  EXPECT_EQ(Headers(Parse(text)), "t.rules:4:38: error: invalid UTF-8 byte 0xC0 in a comment");
  // Latin-1 text in a description string.
  const std::string latin1 = "system s {\n  description \"caf\xE9\"\n}\n";
  EXPECT_EQ(Headers(Parse(latin1)), "t.rules:2:19: error: invalid UTF-8 byte 0xE9 in a string");
  // A run of bad bytes is one error.
  const std::string run = "system s {\n  \xFF\xFE\xFD\xFC\n}\n";
  EXPECT_EQ(Headers(Parse(run)), "t.rules:2:3: error: invalid UTF-8 byte 0xFF");
  // Valid UTF-8 in comments and strings is fine.
  const RulesFile ok = Parse(
      "# \xE2\x86\x92 Δv\nsystem s {\n  description \"Δv → score\"\n"
      "  input a [0, 1] {}\n  output y [0, 1] {}\n}\n");
  EXPECT_TRUE(ok.ok()) << FormatAll(ok.diagnostics());
  EXPECT_EQ(ok.model().systems[0].description, "Δv → score");
}

TEST(RulesRobustness, HundredThousandRules) {
  // Two inputs of 10 terms each give 100 distinct conditions; 1000 blocks of them make 100 000
  // rules (and 99 900 duplicates, which must be found by hashing, not by pairwise comparison).
  std::string text = "system s {\n  input a [0, 10] {\n";
  for (int i = 0; i < 10; ++i) {
    text += "    term A" + std::to_string(i) + " triangle " + std::to_string(i - 1) + " " +
            std::to_string(i) + " " + std::to_string(i + 1) + "\n";
  }
  text += "  }\n  input b [0, 10] {\n";
  for (int i = 0; i < 10; ++i) {
    text += "    term B" + std::to_string(i) + " triangle " + std::to_string(i - 1) + " " +
            std::to_string(i) + " " + std::to_string(i + 1) + "\n";
  }
  text += "  }\n  output y [0, 1] { term Y triangle 0 0.5 1 }\n  allow gap\n  rules {\n";
  for (int k = 0; k < 1000; ++k) {
    for (int i = 0; i < 10; ++i) {
      for (int j = 0; j < 10; ++j) {
        text += "    if a is A" + std::to_string(i) + " and b is B" + std::to_string(j) +
                " then y is Y\n";
      }
    }
  }
  text += "  }\n}\n";
  const RulesFile f = Parse(text);
  ASSERT_TRUE(f.ok()) << Headers(f).substr(0, 2000);
  ASSERT_EQ(f.model().systems[0].blocks[0].rules.size(), 100000u);
  // Ten duplicate warnings, the range warnings of the edge terms, and a summary note.
  const auto& d = f.diagnostics();
  EXPECT_EQ(
      std::count_if(d.begin(), d.end(),
                    [](const Diagnostic& x) { return x.message.rfind("duplicate rule", 0) == 0; }),
      10);
  EXPECT_EQ(d.back().message, "99890 more duplicate rules in system 's' not shown");
  const std::string formatted = f.Format();
  EXPECT_EQ(Parse(formatted).Format(), formatted);
}

TEST(RulesRobustness, TenThousandNestedParentheses) {
  std::string rule = "  rules { if ";
  for (int i = 0; i < 10000; ++i) rule += "(";
  rule += "a is LO";
  for (int i = 0; i < 10000; ++i) rule += ")";
  rule += " then y is A }\n}\n";
  const RulesFile f = Parse(kHead + rule);
  EXPECT_EQ(Headers(f),
            "t.rules:4:270: error: condition nested too deeply (more than 256 levels of "
            "parentheses and 'not')");
}

TEST(RulesRobustness, TenThousandNots) {
  std::string rule = "  rules { if ";
  for (int i = 0; i < 10000; ++i) rule += "not ";
  rule += "a is LO then y is A }\n}\n";
  EXPECT_EQ(Headers(Parse(kHead + rule)),
            "t.rules:4:1038: error: condition nested too deeply (more than 256 levels of "
            "parentheses and 'not')");
}

TEST(RulesRobustness, TenThousandNestedBraces) {
  std::string text = "system s ";
  for (int i = 0; i < 10000; ++i) text += "{";
  for (int i = 0; i < 10000; ++i) text += "}";
  const RulesFile f = Parse(text);
  EXPECT_FALSE(f.ok());
  ASSERT_FALSE(f.diagnostics().empty());
  EXPECT_EQ(f.diagnostics()[0].Header(),
            "t.rules:1:17: error: blocks nested too deeply (at most 8 levels)");
  // Unbalanced: never closed.
  std::string open = "system s ";
  for (int i = 0; i < 10000; ++i) open += "{";
  const RulesFile g = Parse(open);
  EXPECT_FALSE(g.ok());
  EXPECT_EQ(g.diagnostics()[0].Header(),
            "t.rules:1:17: error: blocks nested too deeply (at most 8 levels)");
}

TEST(RulesRobustness, LongFlatChainsAndManyHedges) {
  // A flat chain is not nesting: 1000 conditions parse (the limit is 1024).
  std::string rule = "  rules { if a is LO";
  for (int i = 0; i < 999; ++i) rule += i % 2 ? " and a is LO" : " or a is HI";
  rule += " then y is A; if a is HI then y is B }\n}\n";
  const RulesFile f = Parse(kHead + rule);
  EXPECT_TRUE(f.ok()) << Headers(f);
  std::string hedges = "  rules { if a is";
  for (int i = 0; i < 10000; ++i) hedges += " very";
  hedges += " LO then y is A; if a is HI then y is B }\n}\n";
  const RulesFile g = Parse(kHead + hedges);
  EXPECT_TRUE(g.ok()) << Headers(g);
  EXPECT_EQ(g.model().systems[0].blocks[0].rules[0].antecedent.hedges.size(), 10000u);
}

TEST(RulesRobustness, TruncatedFilesNeverCrash) {
  // Every prefix of a real file parses to errors or a model, never a crash.
  const RulesFile whole = ReadRulesFile(TERRAFIS_SOURCE_DIR "/rules/example.rules");
  ASSERT_TRUE(whole.ok());
  const std::string& text = whole.text();
  for (std::size_t n = 0; n < text.size(); n += 7) {
    const RulesFile f = Parse(text.substr(0, n));
    if (!f.ok()) {
      EXPECT_FALSE(f.diagnostics().empty());
    }
  }
}

TEST(RulesRobustness, MutatedFilesNeverCrashAndFormatStably) {
  // Random edits of a real file: whatever parses formats idempotently and reads back alike.
  const RulesFile whole = ReadRulesFile(TERRAFIS_SOURCE_DIR "/rules/example.rules");
  ASSERT_TRUE(whole.ok());
  const std::vector<std::string> pieces = {
      "{",  "}", "(",    ")",   "[",    "]",   ",",   ";",     "\n",   "#",    "\"",   "-",
      "->", "@", "and ", "or ", "not ", "is ", "if ", "then ", "0.5 ", "-inf", "\xff", "very "};
  std::mt19937 random(7);
  int parsed = 0;
  for (int iteration = 0; iteration < 400; ++iteration) {
    std::string text = whole.text();
    for (int edit = 0; edit < 3; ++edit) {
      const std::size_t at = random() % text.size();
      switch (random() % 3) {
        case 0:
          text.erase(at, 1 + random() % 8);
          break;
        case 1:
          text.insert(at, pieces[random() % pieces.size()]);
          break;
        default:
          text[at] = static_cast<char>(random() & 0xFF);
          break;
      }
    }
    const RulesFile f = Parse(text);
    if (!f.ok()) {
      EXPECT_FALSE(f.diagnostics().empty());
      EXPECT_EQ(f.Format(), text);
      continue;
    }
    ++parsed;
    const std::string once = f.Format();
    const RulesFile g = Parse(once);
    ASSERT_TRUE(g.ok()) << text << "\n----\n" << once << FormatAll(g.diagnostics());
    EXPECT_EQ(g.Format(), once) << text;
    EXPECT_EQ(testing::ModelDifference(f.model(), g.model()), "") << text;
  }
  EXPECT_GT(parsed, 0);
}

}  // namespace
}  // namespace terrafis::fis
