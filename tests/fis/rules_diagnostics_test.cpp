// Every error and warning of the .rules front end, asserted in full text. Positions are computed
// from the test input (where the offending word stands), not taken from the code under test.
#include <gtest/gtest.h>

#include "rules_test_util.h"

namespace terrafis::fis {
namespace {

using testing::Headers;
using testing::Parse;

// "t.rules:LINE:COL" of the `occurrence`-th appearance of `needle` in `text`.
std::string At(const std::string& text, const std::string& needle, int occurrence = 0) {
  std::size_t p = text.find(needle);
  for (int i = 0; i < occurrence && p != std::string::npos; ++i) p = text.find(needle, p + 1);
  if (p == std::string::npos) return "<" + needle + " not in the text>";
  int line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < p; ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  return "t.rules:" + std::to_string(line) + ":" + std::to_string(p - line_start + 1);
}

const char* kIn = "input x [0, 10] { term LOW left_shoulder 2 8; term HIGH right_shoulder 2 8 }";
const char* kOut = "output y [0, 1] { term A triangle 0 0.25 0.5; term B triangle 0.5 0.75 1 }";
const char* kRules = "rules { if x is LOW then y is A; if x is HIGH then y is B }";

// A valid system with `body` added at its end, or with one of its parts replaced.
std::string Sys(const std::string& body, const std::string& in = kIn, const std::string& out = kOut,
                const std::string& rules = kRules) {
  return "system s {\n  " + in + "\n  " + out + "\n  " + rules + "\n" + body + "}\n";
}

struct Case {
  std::string text;
  std::string needle;  // where the (first) diagnostic points
  std::string message;
  int occurrence = 0;
};

void ExpectError(const Case& c) {
  const RulesFile f = Parse(c.text);
  EXPECT_FALSE(f.ok()) << c.text;
  EXPECT_EQ(Headers(f), At(c.text, c.needle, c.occurrence) + ": error: " + c.message) << c.text;
}

TEST(RulesDiagnostics, TheBaseSystemIsClean) {
  const RulesFile f = Parse(Sys(""));
  EXPECT_TRUE(f.ok());
  EXPECT_EQ(Headers(f), "");
}

TEST(RulesDiagnostics, LexicalErrors) {
  const std::vector<Case> cases = {
      {Sys("  $ type mamdani\n"), "$", "unexpected character '$'"},
      {Sys("  \xc3\xa9 type mamdani\n"), "\xc3\xa9", "unexpected character '\xc3\xa9'"},
      {Sys("  type \xff\xfe mamdani\n"), "\xff", "invalid UTF-8 byte 0xFF"},
      {Sys(std::string("  type \x01 mamdani\n")), "\x01", "unexpected control character 0x01"},
      {Sys("  type mamdani # caf\xe9\n"), "\xe9", "invalid UTF-8 byte 0xE9 in a comment"},
      {Sys(std::string("  type mamdani # a\0b\n", 21)), std::string("\0", 1),
       "unexpected control character 0x00 in a comment"},
      {Sys("  description \"open\n"), "\"", "unterminated string"},
      {Sys("  description \"a\\qb\"\n"), "\\q",
       "unknown escape '\\q' in a string (only \\\" and \\\\ are allowed)"},
      {Sys("  description \"a\xfe\"\n"), "\xfe", "invalid UTF-8 byte 0xFE in a string"},
      {Sys("  description \"a\tb\"\n"), "\t", "unexpected control character 0x09 in a string"},
      {Sys("  input z [0, 3abc] {}\n"), "3abc", "malformed number '3abc'"},
      {Sys("  input z [0, 1.2.3] {}\n"), "1.2.3", "malformed number '1.2.3'"},
      {Sys("  input z [0, 1e999] {}\n"), "1e999", "number '1e999' is out of range"},
  };
  for (const Case& c : cases) {
    const RulesFile f = Parse(c.text);
    EXPECT_FALSE(f.ok()) << c.text;
    // A lexical error leaves a gap that the checker may report too; the first one is the lexer's.
    ASSERT_FALSE(f.diagnostics().empty()) << c.text;
    EXPECT_EQ(f.diagnostics()[0].Header(), At(c.text, c.needle) + ": error: " + c.message)
        << c.text;
  }
}

TEST(RulesDiagnostics, SyntaxErrors) {
  const std::string deep_braces =
      Sys("  rules { { { { { { { { if x is LOW then y is A } } } } } } } }\n");
  const std::vector<Case> cases = {
      {"}\n", "}", "unexpected '}' with no open block"},
      {Sys("", kIn, kOut, "rules { if x is LOW then y is A B; if x is HIGH then y is B }"), "B;",
       "expected the end of the line, found 'B'"},
      {Sys("  table { { }\n"), "{ }", "unexpected '{' in a table"},
      {Sys("", kIn, kOut, "rules { if x is LOW y is A }"), "y is A",
       "expected 'then' after the condition, found 'y'"},
      {Sys("", kIn, kOut, "rules { if x is LOW then y is A with much }"), "much",
       "expected a number after 'with', found 'much'"},
      {Sys("", kIn, kOut, "rules { if (x is LOW then y is A }"), "then",
       "expected ')' to close the '(' at line 4, column 14, found 'then'"},
      {Sys("", kIn, kOut, "rules { if activation(5) is A then y is A }"), "5)",
       "expected an output name after 'activation(', found '5'"},
      {Sys("", kIn, kOut, "rules { if activation(y is A then y is A }"), "is A then",
       "expected ')' after 'activation(y', found 'is'"},
      {Sys("", kIn, kOut, "rules { if then y is A }"), "then",
       "expected a condition ('variable is TERM'), found 'then'"},
      {Sys("", kIn, kOut, "rules { if x is LOW then 7 }"), "7 }",
       "expected a conclusion ('variable is TERM'), found '7'"},
      {Sys("", kIn, kOut, "rules { if x LOW then y is A }"), "LOW then",
       "expected 'is' after 'x', found 'LOW'"},
      {Sys("", kIn, kOut, "rules { if x is then y is A }"), "then",
       "expected a term name after 'is', found 'then'"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    if (cases[i].message.empty()) continue;
    ExpectError(cases[i]);
  }
  // A table header that never opens its braces.
  const std::string table = Sys("  table\n");
  const RulesFile f = Parse(table);
  EXPECT_EQ(Headers(f), "t.rules:5:8: error: expected '{' to start the table, found end of line");
  // "expected a term name after 'very'" at the closing brace (newlines after a hedge are skipped).
  // The eighth level of braces is refused; the headless blocks around it are errors of their own.
  EXPECT_EQ(Headers(Parse(deep_braces)),
            "t.rules:5:21: error: blocks nested too deeply (at most 8 levels)\n"
            "t.rules:5:11: error: unexpected block '{' in a rule block");
  // Every enclosing block that is still open at the end is reported.
  const RulesFile open = Parse("system s {\n  input x [0, 1] {\n");
  EXPECT_EQ(Headers(open),
            "t.rules:2:18: error: this '{' is never closed\n"
            "t.rules:1:10: error: this '{' is never closed");
  const std::string hedge = Sys("", kIn, kOut, "rules { if x is very\n}");
  EXPECT_EQ(Headers(Parse(hedge)),
            "t.rules:5:1: error: expected a term name after 'very', found '}'");
}

TEST(RulesDiagnostics, NestingLimits) {
  // 300 levels of parentheses: stopped at level 256 with one clear error.
  std::string rule = "rules { if ";
  for (int i = 0; i < 300; ++i) rule += "(";
  rule += "x is LOW";
  for (int i = 0; i < 300; ++i) rule += ")";
  rule += " then y is A }";
  const std::string text = Sys("", kIn, kOut, rule);
  const std::size_t column = text.find("(") - text.rfind("\n", text.find("(")) + 256;
  EXPECT_EQ(Headers(Parse(text)),
            "t.rules:4:" + std::to_string(column) +
                ": error: condition nested too deeply (more than 256 levels of parentheses and "
                "'not')");
  std::string nots = "rules { if ";
  for (int i = 0; i < 300; ++i) nots += "not ";
  nots += "x is LOW then y is A }";
  const std::string text2 = Sys("", kIn, kOut, nots);
  const std::size_t first = text2.find("not ");
  EXPECT_EQ(Headers(Parse(text2)),
            At(text2, "not ", 256) +
                ": error: condition nested too deeply (more than 256 levels of parentheses and "
                "'not')");
  (void)first;
  std::string chain = "rules { if x is LOW";
  for (int i = 0; i < 1100; ++i) chain += " and x is LOW";
  chain += " then y is A }";
  const std::string text3 = Sys("", kIn, kOut, chain);
  EXPECT_EQ(Headers(Parse(text3)),
            At(text3, "x is LOW", 1024) + ": error: a rule may have at most 1024 conditions");
}

TEST(RulesDiagnostics, TooManyErrorsStop) {
  std::string body;
  for (int i = 0; i < 30; ++i) body += "  typ mamdani\n";
  const RulesFile f = Parse(Sys(body));
  ASSERT_EQ(f.diagnostics().size(), 21u);
  EXPECT_EQ(f.diagnostics()[19].Header(),
            "t.rules:24:3: error: unknown keyword 'typ' in a system; did you mean 'type'?");
  EXPECT_EQ(f.diagnostics()[20].Header(), "t.rules:25:3: note: too many errors; stopping after 20");
}

TEST(RulesDiagnostics, TopLevelAndSystemErrors) {
  const std::vector<Case> cases = {
      {"system s\n", "system", "expected '{' after 'system NAME'"},
      {"sytem s {}\n", "sytem",
       "expected 'system NAME { … }' at the top level, found 'sytem'; did you mean 'system'?"},
      {"# only a comment\n", "#", "the file defines no system"},
      {"system {}\n", "system", "expected a system name after 'system'"},
      {"system s t {}\n", "t {", "unexpected 't' after 'system s'"},
      {Sys("") + Sys(""), "s {\n  input", "a system named 's' is already defined at line 1", 1},
      {Sys("  if x is LOW then y is A\n"), "if x is LOW then y is A\n",
       "a rule must be inside a 'rules { … }' block"},
      {Sys("  rules\n"), "rules\n", "expected '{' after 'rules'"},
      {Sys("  inputs z { }\n"), "inputs",
       "unknown block 'inputs' in a system; did you mean 'input'?"},
      {Sys("  allow gaps\n"), "gaps", "expected 'allow gap' or 'allow contradiction'"},
      {Sys("  allow\n"), "allow", "expected 'allow gap' or 'allow contradiction'"},
      {Sys("  typ mamdani\n"), "typ", "unknown keyword 'typ' in a system; did you mean 'type'?"},
      {Sys("  frobnicate\n"), "frobnicate", "unknown keyword 'frobnicate' in a system"},
      {Sys("  type\n"), "type\n", "'type' needs one of: mamdani, tsk, tsukamoto"},
      {Sys("  type mamdani fast\n"), "fast", "unexpected 'fast' after 'type mamdani'"},
      {Sys("  type mamdan\n"), "mamdan\n",
       "unknown system type 'mamdan'; did you mean 'mamdani'? (one of: mamdani, tsk, tsukamoto)"},
      {Sys("  and none\n"), "none",
       "unknown and-operator (T-norm) 'none' (one of: min, prod, bounded_difference, "
       "drastic_product, einstein_product, hamacher_product, nilpotent_min)"},
      {Sys("  or maxx\n"), "maxx",
       "unknown or-operator (S-norm) 'maxx'; did you mean 'max'? (one of: max, probor, "
       "bounded_sum, drastic_sum, einstein_sum, hamacher_sum, nilpotent_max, normalized_sum, "
       "unbounded_sum)"},
      {Sys("  implication mim\n"), "mim",
       "unknown implication (T-norm) 'mim'; did you mean 'min'? (one of: none, min, prod, "
       "bounded_difference, drastic_product, einstein_product, hamacher_product, "
       "nilpotent_min)"},
      {Sys("  aggregation 3\n"), "3",
       "unknown aggregation (S-norm) '3' (one of: none, max, probor, bounded_sum, drastic_sum, "
       "einstein_sum, hamacher_sum, nilpotent_max, normalized_sum, unbounded_sum)"},
      {Sys("  description\n"), "description",
       "'description' needs a string, e.g. description \"what this is\""},
      {Sys("  description \"a\" \"b\"\n"), "\"b\"", "unexpected \"b\" after the description"},
  };
  for (const Case& c : cases) ExpectError(c);
}

TEST(RulesDiagnostics, DefuzzifierErrors) {
  const std::vector<Case> cases = {
      {Sys("  defuzzifier\n"), "defuzzifier",
       "'defuzzifier' needs one of: centroid, bisector, mom, max_criterion, som, lom, "
       "weighted_average, weighted_sum"},
      {Sys("  defuzzifier centriod\n"), "centriod",
       "unknown defuzzifier 'centriod'; did you mean 'centroid'? (one of: centroid, bisector, "
       "mom, max_criterion, som, lom, weighted_average, weighted_sum)"},
      {Sys("  defuzzifier weighted_average exact\n"), "exact",
       "expected 'auto', 'tsk' or 'tsukamoto' after 'weighted_average', found 'exact'"},
      {Sys("  defuzzifier centroid resolution\n"), "resolution",
       "expected a number of samples after 'resolution'"},
      {Sys("  defuzzifier centroid resolution 0.5\n"), "0.5\n",
       "resolution must be a whole number from 1 to 10000000, found 0.5"},
      {Sys("  defuzzifier centroid resolution 0\n"), "0\n",
       "resolution must be a whole number from 1 to 10000000, found 0"},
      {Sys("  defuzzifier centroid fast\n"), "fast",
       "expected 'exact' or 'resolution N' after 'centroid', found 'fast'"},
      {Sys("  defuzzifier centroid exact 5\n"), "5\n", "unexpected '5' after the defuzzifier"},
      {Sys("  type tsk\n  defuzzifier centroid\n"), "defuzzifier",
       "a tsk system needs 'defuzzifier weighted_average' or "
       "'weighted_sum', not 'centroid'"},
      {Sys("  type tsukamoto\n  defuzzifier mom\n"), "defuzzifier",
       "a tsukamoto system needs 'defuzzifier weighted_average' or 'weighted_sum', not 'mom'"},
      {Sys("  defuzzifier centroid exact\n", kIn,
           "output y [0, 1] { term A gaussian 0.2 0.1; term B triangle 0.5 0.75 1 }"),
       "defuzzifier",
       "'centroid exact' needs a piecewise-linear output set, but term 'A' of 'y' is a "
       "gaussian; use 'resolution N'"},
      {Sys("  defuzzifier som exact\n  aggregation probor\n"), "defuzzifier",
       "'som exact' needs a piecewise-linear output set, but aggregation 'probor' is not "
       "piecewise linear; use 'resolution N'"},
      {Sys("  defuzzifier bisector exact\n  implication drastic_product\n"), "defuzzifier",
       "'bisector exact' needs a piecewise-linear output set, but implication 'drastic_product' "
       "is not piecewise linear; use 'resolution N'"},
      {Sys("  defuzzifier max_criterion exact\n", kIn, kOut,
           "rules { if x is LOW then y is very A; if x is HIGH then y is B }"),
       "defuzzifier",
       "'max_criterion exact' needs a piecewise-linear output set, but a rule at line 4 hedges "
       "'y'; use 'resolution N'"},
  };
  for (const Case& c : cases) ExpectError(c);
}

TEST(RulesDiagnostics, VariableErrors) {
  const std::string rest = "; term LOW left_shoulder 2 8; term HIGH right_shoulder 2 8 }";
  const std::vector<Case> cases = {
      {Sys("  input\n"), "input\n", "expected a variable name after 'input'"},
      {Sys("  output [0, 1] {}\n"), "[0, 1] {}", "expected a variable name after 'output'"},
      {Sys("  input x [0, 1] {}\n"), "x [0, 1]",
       "a variable named 'x' is already defined at line 2 in system 's'"},
      {Sys("  input y [0, 1] {}\n"), "y [0, 1] {}",
       "a variable named 'y' is already defined at line 3 in system 's'"},
      {Sys("  output x [0, 1] {}\n"), "x [0, 1] {}",
       "a variable named 'x' is already defined at line 2 in system 's'"},
      {Sys("  input z [0 1] {}\n"), "[0 1]", "expected a range '[min, max]' after 'input z'"},
      {Sys("  input z [0, 1 {}\n"), "[0, 1 {", "expected a range '[min, max]' after 'input z'"},
      {Sys("  input z [1, 0] {}\n"), "[1, 0]",
       "bad range [1, 0] of 'z': min must be less than max, both finite"},
      {Sys("  input z [0, inf] {}\n"), "[0, inf]",
       "bad range [0, inf] of 'z': min must be less than max, both finite"},
      {Sys("  input z [0, nan] {}\n"), "[0, nan]",
       "bad range [0, nan] of 'z': min must be less than max, both finite"},
      {Sys("  input z [0, 1] fast {}\n"), "fast", "unexpected 'fast' after 'input z'"},
      {Sys("  input z 0 1 {}\n"), "0 1 {}",
       "unexpected '0' after 'input z' (a range is written '[min, max]')"},
      {Sys("  input z {}\n"), "z {}",
       "input 'z' needs a range '[min, max]' (only an input that reads an earlier system's "
       "output may leave it out)"},
      {Sys("  output w {}\n"), "w {}",
       "output 'w' needs a range '[min, max]' (only an input that reads an earlier system's "
       "output may leave it out)"},
      {Sys("", "input x [0, 10] { if x is HIGH then y is A" + rest), "if x is HIGH then y is A;",
       "unexpected 'if' in input 'x' (rules go in a 'rules { … }' block of the system)"},
      {Sys("",
           "input x [0, 10] { term LOW left_shoulder 2 8; term LOW right_shoulder 2 8; term HIGH "
           "right_shoulder 2 8 }"),
       "LOW right", "a term named 'LOW' is already defined at line 2 in 'x'"},
      {Sys("", "input x [0, 10] { default 3" + rest), "default",
       "'default' applies to outputs only"},
      {Sys("", "input x [0, 10] { aggregation max" + rest), "aggregation max",
       "'aggregation' applies to outputs only"},
      {Sys("", "input x [0, 10] { trm MID left_shoulder 2 8" + rest), "trm",
       "unknown keyword 'trm' in input 'x'; did you mean 'term'?"},
      {Sys("", "input x [0, 10] { clamp yes" + rest), "yes", "unexpected 'yes' after 'clamp'"},
      {Sys("", "input x [0, 10] { disabled 1" + rest), "1;", "unexpected '1' after 'disabled'"},
      {Sys("", kIn,
           "output y [0, 1] { defaults 3; term A triangle 0 0.25 0.5; term B triangle 0.5 0.75 1 "
           "}"),
       "defaults", "unknown keyword 'defaults' in output 'y'; did you mean 'default'?"},
      {Sys("", kIn,
           "output y [0, 1] { default; term A triangle 0 0.25 0.5; term B triangle 0.5 0.75 1 }"),
       "default",
       "expected 'default NUMBER', 'default nan', 'default previous' or 'default previous or "
       "NUMBER'"},
      {Sys("", kIn,
           "output y [0, 1] { default previous and 3; term A triangle 0 0.25 0.5; term B triangle "
           "0.5 0.75 1 }"),
       "previous",
       "expected 'default NUMBER', 'default nan', 'default previous' or 'default previous or "
       "NUMBER'"},
  };
  for (const Case& c : cases) ExpectError(c);
}

TEST(RulesDiagnostics, TermErrors) {
  const auto in = [](const std::string& term) {
    return Sys("", "input x [0, 10] { " + term +
                       "; term LOW left_shoulder 2 8; term HIGH right_shoulder 2 8 }");
  };
  const std::vector<Case> cases = {
      {in("term"), "term", "expected a term name after 'term'"},
      {in("term 5 triangle 1 2 3"), "5", "expected a term name after 'term'"},
      {in("term T"), "T;",
       "expected a term type after 'term T' (trapezoid, triangle, left_shoulder, right_shoulder, "
       "rectangle, gaussian, gaussian_product, bell, sigmoid, sigmoid_difference, "
       "sigmoid_product, pi_shape, s_shape, z_shape, ramp, cosine, concave, spike, binary, "
       "discrete, constant, linear, function, semi_ellipse, singleton)"},
      {in("term T trapezoi 1 2 3 4"), "trapezoi",
       "unknown term type 'trapezoi'; did you mean 'trapezoid'?"},
      {in("term T triangle 1 2"), "triangle", "'triangle' takes 3 parameters, found 2"},
      {in("term T constant"), "constant", "'constant' takes 1 parameter, found 0"},
      {in("term T discrete 1 2 3"), "discrete",
       "'discrete' takes pairs of numbers 'x y', found 3 numbers"},
      {in("term T discrete"), "discrete",
       "'discrete' takes pairs of numbers 'x y', found 0 numbers"},
      {in("term T triangle 1 nan 3"), "nan", "parameter 'nan' of term 'T' is not a finite number"},
      {in("term T triangle 1 2 3 height"), "height", "expected a number after 'height'"},
      {in("term T triangle 1 2 3 wide"), "wide",
       "unexpected 'wide' in term 'T' (after the parameters come only 'height H' and 'tune')"},
      {in("term T linear 1 2"), "linear", "'linear' terms belong to outputs (TSK consequents)"},
      {in("term T function \"x\""), "function",
       "'function' terms belong to outputs (TSK consequents)"},
      {Sys("", kIn,
           "output y [0, 1] { term L linear 1 2; term A triangle 0 0.25 0.5; term B triangle 0.5 "
           "0.75 1 }"),
       "linear", "'linear' terms need a 'type tsk' system"},
      {Sys("  type tsk\n  defuzzifier weighted_average\n", kIn,
           "output y [0, 1] { term L linear 1; term A constant 1; term B constant 1 }"),
       "linear",
       "'linear' takes 2 parameters here (one per input of system 's' and a constant), found 1"},
      {Sys("  type tsk\n  defuzzifier weighted_average\n", kIn,
           "output y [0, 1] { term F function 3; term A constant 1; term B constant 1 }"),
       "3;", "a function term needs its formula as a string, e.g. term F function \"2*x + 1\""},
  };
  for (const Case& c : cases) ExpectError(c);
}

TEST(RulesDiagnostics, RuleErrors) {
  const auto rules = [](const std::string& first) {
    return Sys("", kIn, kOut,
               "rules { " + first + "; if x is LOW then y is A; if x is HIGH then y is B }");
  };
  const std::vector<Case> cases = {
      {rules("if xx is LOW then y is A"), "xx",
       "unknown variable 'xx' in system 's'; did you mean 'x'?"},
      {rules("if speed is LOW then y is A"), "speed", "unknown variable 'speed' in system 's'"},
      {rules("if y is A then y is B"), "y is A then",
       "'y' is an output of system 's'; to read the activation degree of its term write "
       "'activation(y) is A'"},
      {rules("if activation(x) is LOW then y is A"), "x) is", "'x' is not an output of system 's'"},
      {rules("if activation(yy) is A then y is A"), "yy",
       "'yy' is not an output of system 's'; did you mean 'y'?"},
      {rules("if x is very any then y is A"), "very", "'any' takes no hedges"},
      {rules("if x is LOWW then y is A"), "LOWW",
       "'LOWW' is not a term of 'x'; did you mean 'LOW'?"},
      {rules("if x is MEDIUM then y is A"), "MEDIUM", "'MEDIUM' is not a term of 'x'"},
      {rules("if x is LOW then x is LOW"), "x is LOW;", "'x' is not an output of system 's'"},
      {rules("if x is LOW then yy is A"), "yy",
       "'yy' is not an output of system 's'; did you mean 'y'?"},
      {rules("if x is LOW then y is any"), "any", "'any' cannot be a conclusion"},
      {rules("if x is LOW then y is C"), "C;", "'C' is not a term of 'y'"},
      {rules("if x is LOW then y is A and y is B"), "y is B;",
       "output 'y' is concluded twice in one rule"},
      {rules("if x is LOW then y is A with 1.5"), "1.5",
       "a rule weight must be a number from 0 to 1, found '1.5'"},
      {rules("if x is LOW then y is A with nan"), "nan",
       "a rule weight must be a number from 0 to 1, found 'nan'"},
      {Sys("", kIn, kOut, "rules 5 { if x is LOW then y is A; if x is HIGH then y is B }"), "5 {",
       "expected a block name or '{' after 'rules', found '5'"},
      {Sys("", kIn, kOut, "rules r q { if x is LOW then y is A; if x is HIGH then y is B }"), "q",
       "unexpected 'q' after 'rules r'"},
      {Sys("  rules r {}\n", kIn, kOut,
           "rules r { if x is LOW then y is A; if x is HIGH then y is B }"),
       "r {}", "a rule block named 'r' is already defined in system 's'"},
      {rules("if x is LOW then y is A; rules { }"), "rules {",
       "unexpected block 'rules' in a rule block", 1},
      {rules("iff x is LOW then y is A"), "iff",
       "unknown keyword 'iff' in a rule block; did you mean 'if'? (rules start with 'if')"},
      {rules("and"), "and",
       "'and' needs one of: min, prod, bounded_difference, drastic_product, einstein_product, "
       "hamacher_product, nilpotent_min"},
  };
  for (const Case& c : cases) ExpectError(c);
}

TEST(RulesDiagnostics, TableErrors) {
  const std::string two =
      "input x [0, 10] { term LOW left_shoulder 2 8; term HIGH right_shoulder 2 8 }\n"
      "  input z [0, 10] { term LOW left_shoulder 2 8; term HIGH right_shoulder 2 8 }";
  const auto table = [&](const std::string& t) { return Sys("  " + t + "\n", two); };
  const std::vector<Case> cases = {
      {table("table y = x x w {\n  LOW\n  LOW A\n  }"), "w {", "'w' is not an input of system 's'"},
      {table("table q = x x z {\n  LOW\n  LOW A\n  }"),
       "q =", "'q' is not an output of system 's'"},
      {table("table y = x by z {\n  LOW\n  LOW A\n  }"), "y = x by",
       "expected 'table OUTPUT = ROW_INPUT x COLUMN_INPUT {' (a matrix) or 'table {' (a list)"},
      {table("table y = x x z {\n  }"), "table y",
       "the table has no header row (the terms of 'z')"},
      {table("table y = x x z {\n  LOW -\n  LOW A A\n  }"), "-\n",
       "the header row names the terms of 'z'"},
      {table("table y = x x z {\n  LOW HIGH\n  - A A\n  }"), "- A A",
       "a row starts with a term of 'x'"},
      {table("table y = x x z {\n  LOW HIGH\n  LOW A\n  }"), "LOW A\n",
       "row 'LOW' has 1 cells, expected 2 (one per column)"},
      {table("table y = x x z {\n  LOW HIGH\n  LOW A -> \n  }"), "->",
       "'->' belongs in a list table ('table {')"},
      {table("table y = x x z {\n  LOW HIGH\n  LOW A 5\n  }"), "5\n",
       "expected a term name, '-' or '->' in the table, found '5'"},
      {table("table y = x x z {\n  LOW HIGH\n  LOW A B@\n  }"), "@", "expected a weight after '@'"},
      {table("table y = x x z {\n  LOW HIGH\n  LOW A B@2\n  }"), "2\n",
       "a rule weight must be a number from 0 to 1, found '2'"},
      {table("table y = x x z {\n  LOW MID\n  LOW A B\n  }"), "MID", "'MID' is not a term of 'z'"},
      {table("table {\n  }"), "table {", "the table has no header row ('input … -> output …')"},
      {table("table {\n  x z -> y -> y\n  }"), "-> y\n", "the header row has more than one '->'"},
      {table("table {\n  x 5 -> y\n  }"), "5 ->",
       "expected a variable name in the table header, found '5'"},
      {table("table {\n  x z y\n  }"), "x z y",
       "the header row of a list table is 'input … -> output …'"},
      {table("table {\n  x z -> y\n  LOW -> A\n  }"), "LOW -> A",
       "expected 2 input cells, '->' and 1 output cell in this row"},
      {table("table {\n  x -> y\n  LOW@0.5 -> A\n  }"), "LOW@",
       "an input cell is a term name or '-'"},
      {table("table {\n  x -> y y\n  LOW -> A ->\n  }"), "y y",
       "a variable named 'y' is already defined at line 4 in system 's'"},
  };
  for (std::size_t i = 0; i + 1 < cases.size(); ++i) ExpectError(cases[i]);
  const std::string arrows = table("table {\n  x -> y y\n  LOW -> A ->\n  }");
  EXPECT_EQ(Headers(Parse(arrows)),
            At(arrows, "y\n") + ": error: 'y' appears twice in the table header");
  const std::string two_outputs = Sys(
      "  output w [0, 1] { term C triangle 0 0.5 1 }\n  table {\n  x -> y w\n  LOW -> A ->\n  }\n",
      two);
  EXPECT_EQ(Headers(Parse(two_outputs)),
            At(two_outputs, "->\n") + ": error: the row has more than one '->'");
  const std::string twice = table("table {\n  x -> y\n  LOW -> A ->\n  }");
  EXPECT_EQ(Headers(Parse(twice)), At(twice, "LOW -> A") +
                                       ": error: expected 1 input cell, '->' and 1 output cell "
                                       "in this row");
}

TEST(RulesDiagnostics, ChainingErrors) {
  const std::string a =
      "system a {\n  input r [0, 1] { term T triangle 0 0.5 1 }\n"
      "  output y [0, 1] { term T triangle 0 0.5 1 }\n"
      "  rules { if r is T then y is T }\n}\n";
  const std::string b =
      "system b {\n  input x [0, 1] { term T triangle 0 0.5 1 }\n"
      "  output r [0, 1] { term T triangle 0 0.5 1 }\n"
      "  rules { if x is T then r is T }\n}\n";
  const std::string later = a + b;
  EXPECT_EQ(Headers(Parse(later)),
            At(later, "r [") +
                ": error: input 'r' of system 'a' is an output of the later system 'b'; a system "
                "can read only outputs of systems before it");
  const std::string c =
      "system c {\n  input x [0, 1] { term T triangle 0 0.5 1 }\n"
      "  output y [0, 1] { term T triangle 0 0.5 1 }\n"
      "  rules { if x is T then y is T }\n}\n";
  const std::string twice = a + c;
  EXPECT_EQ(Headers(Parse(twice)),
            At(twice, "y [", 1) + ": error: 'y' is already an output of system 'a'");
}

TEST(RulesDiagnostics, UnreadableFile) {
  const RulesFile f = ReadRulesFile("/nonexistent/dir/x.rules");
  EXPECT_FALSE(f.ok());
  EXPECT_EQ(Headers(f),
            "/nonexistent/dir/x.rules: error: cannot read the file: No such file or directory");
  const RulesFile d = ReadRulesFile(TERRAFIS_SOURCE_DIR "/rules");
  EXPECT_EQ(Headers(d),
            TERRAFIS_SOURCE_DIR "/rules: error: cannot read the file: it is a directory");
}

TEST(RulesDiagnostics, FormattedWithSourceLineAndCaret) {
  const std::string text =
      Sys("", kIn, kOut, "rules { if x is LOWW then y is A; if x is HIGH then y is B }");
  const RulesFile f = Parse(text);
  ASSERT_EQ(f.diagnostics().size(), 1u);
  EXPECT_EQ(f.diagnostics()[0].Format(),
            "t.rules:4:19: error: 'LOWW' is not a term of 'x'; did you mean 'LOW'?\n"
            " 4 |   rules { if x is LOWW then y is A; if x is HIGH then y is B }\n"
            "   |                   ^\n");
  const RulesFile g = Parse("system s {\n\tinput x [0, 1] {\n\t\tterm A triangel 0 1 2\n\t}\n}\n");
  ASSERT_FALSE(g.diagnostics().empty());
  EXPECT_EQ(g.diagnostics()[0].Format(),
            "t.rules:3:10: error: unknown term type 'triangel'; did you mean 'triangle'?\n"
            " 3 | \t\tterm A triangel 0 1 2\n"
            "   | \t\t       ^\n");
}

// --- Warnings --------------------------------------------------------------------------------

std::string Warnings(const std::string& text) {
  const RulesFile f = Parse(text);
  EXPECT_TRUE(f.ok()) << FormatAll(f.diagnostics());
  return Headers(f);
}

TEST(RulesDiagnostics, UnusedTerms) {
  const std::string text = Sys("",
                               "input x [0, 10] { term LOW left_shoulder 2 8; term HIGH "
                               "right_shoulder 2 8; term MID triangle 2 5 8 }",
                               "output y [0, 1] { term A triangle 0 0.25 0.5; term B triangle 0.5 "
                               "0.75 1; term C triangle 0 0.5 1 }");
  EXPECT_EQ(Warnings(text), At(text, "MID") +
                                ": warning: term 'MID' of input 'x' is not used by any rule\n" +
                                At(text, "C triangle") +
                                ": warning: term 'C' of output 'y' is not used by any rule");
}

TEST(RulesDiagnostics, TermShapes) {
  const std::string text = Sys(
      "  allow gap\n", "input x [0, 10] { term LOW trapezoid 0 3 2 8; term HIGH triangle 2 8 12 }",
      "output y [0, 1] { term A triangle 0.3 0.2 0.5; term B left_shoulder 0.9 0.5 }");
  EXPECT_EQ(Warnings(text),
            At(text, "LOW") +
                ": warning: the points of trapezoid 'LOW' are out of order (expected a <= b <= c "
                "<= d)\n" +
                At(text, "HIGH") +
                ": warning: point 12 of triangle 'HIGH' lies outside the range [0, 10] of 'x'\n" +
                At(text, "A triangle") +
                ": warning: the points of triangle 'A' are out of order (expected a <= b <= c)\n" +
                At(text, "B left") +
                ": warning: the points of left_shoulder 'B' are out of order (expected a <= b)");
}

TEST(RulesDiagnostics, DuplicateAndContradictoryRules) {
  const std::string text =
      Sys("", kIn, kOut,
          "rules { if x is LOW then y is A; if x is HIGH then y is B\n"
          "    if x is LOW then y is A with 0.5\n"
          "    if x is HIGH and x is LOW then y is A; if x is LOW and x is HIGH then y is A\n"
          "    if x is HIGH then y is A }");
  EXPECT_EQ(Warnings(text),
            "t.rules:5:5: warning: duplicate rule: the rule at line 4 says the same\n"
            "t.rules:6:44: warning: duplicate rule: the rule at line 6 says the same\n"
            "t.rules:7:5: warning: contradictory rule: the rule at line 4 has the same condition "
            "but concludes 'y is B' (mark the system 'allow contradiction' if this is "
            "deliberate)");
  const std::string allowed = Sys("  allow contradiction\n", kIn, kOut,
                                  "rules { if x is LOW then y is A; if x is HIGH then y is B\n"
                                  "    if x is HIGH then y is A }");
  EXPECT_EQ(Warnings(allowed), "");
}

TEST(RulesDiagnostics, ManyDuplicatesAreSummarised) {
  std::string rules = "rules { if x is LOW then y is A; if x is HIGH then y is B\n";
  for (int i = 0; i < 15; ++i) rules += "    if x is LOW then y is A\n";
  rules += "  }";
  const RulesFile f = Parse(Sys("", kIn, kOut, rules));
  ASSERT_TRUE(f.ok());
  ASSERT_EQ(f.diagnostics().size(), 11u);
  EXPECT_EQ(f.diagnostics()[9].Header(),
            "t.rules:14:5: warning: duplicate rule: the rule at line 4 says the same");
  EXPECT_EQ(f.diagnostics()[10].Header(),
            "t.rules:1:8: note: 5 more duplicate rules in system 's' not shown");
}

TEST(RulesDiagnostics, CoverageGaps) {
  // LOW covers [0, 4), HIGH covers (6, 10]: nothing fires for 4 <= x <= 6 (21 of 101 samples
  // of a 101-point grid with step 0.1).
  const std::string text =
      Sys("", "input x [0, 10] { term LOW left_shoulder 2 4; term HIGH right_shoulder 6 8 }");
  EXPECT_EQ(Warnings(text),
            "t.rules:1:8: warning: coverage gap in system 's': no rule fires at 21 of 101 sampled "
            "points, within x in [4, 6] (e.g. at x = 4); mark the system 'allow gap' if this is "
            "deliberate");
  const std::string allowed =
      Sys("  allow gap\n",
          "input x [0, 10] { term LOW left_shoulder 2 4; term HIGH right_shoulder 6 8 }");
  EXPECT_EQ(Warnings(allowed), "");
  // Two inputs: only the corner where both are high is uncovered.
  const std::string two =
      "system s {\n"
      "  input a [0, 1] { term LO left_shoulder 0.4 0.6; term HI right_shoulder 0.4 0.6 }\n"
      "  input b [0, 1] { term LO left_shoulder 0.4 0.6; term HI right_shoulder 0.4 0.6 }\n"
      "  output y [0, 1] { term A triangle 0 0.5 1 }\n"
      "  rules { if a is LO then y is A; if b is LO then y is A }\n"
      "}\n";
  // a >= 0.6 and b >= 0.6: 41 x 41 of the 101 x 101 grid points.
  EXPECT_EQ(Warnings(two),
            "t.rules:1:8: warning: coverage gap in system 's': no rule fires at 1681 of 10201 "
            "sampled points, within a in [0.6, 1], b in [0.6, 1] (e.g. at a = 0.6, b = 0.6); mark "
            "the system 'allow gap' if this is deliberate\n"
            "t.rules:2:56: warning: term 'HI' of input 'a' is not used by any rule\n"
            "t.rules:3:56: warning: term 'HI' of input 'b' is not used by any rule");
  const std::string none =
      "system s {\n  input a [0, 1] {}\n  output y [0, 1] { term A triangle 0 0.5 1 }\n}\n";
  EXPECT_EQ(Warnings(none),
            "t.rules:1:8: warning: system 's' has no rules, so no rule ever fires\n"
            "t.rules:3:26: warning: term 'A' of output 'y' is not used by any rule");
}

TEST(RulesDiagnostics, WarningsWaitForErrorsToBeFixed) {
  const std::string text = Sys("  typ tsk\n",
                               "input x [0, 10] { term LOW left_shoulder 2 4; term HIGH "
                               "right_shoulder 6 8; term MID triangle 9 8 7 }");
  EXPECT_EQ(Headers(Parse(text)),
            At(text, "typ") + ": error: unknown keyword 'typ' in a system; did you mean 'type'?");
}

}  // namespace
}  // namespace terrafis::fis
