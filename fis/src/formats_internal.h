// Pieces shared by the fuzzylite-family readers and writers (.fll, .fis, .fcl): fuzzylite 6's
// spellings, numbers that read back exactly, rule text in fuzzylite's syntax, and the checks
// every writer makes before it commits to a file.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "terrafis/fis/formats.h"
#include "terrafis/fis/model.h"

namespace terrafis::fis::detail {

// The shortest text that reads back to exactly `value`; "nan", "inf", "-inf".
std::string FormatDouble(double value);
// A whole number text ("1", "-2.5e-3", "nan", "inf", "-inf", "+3"); false when it is not one.
bool ParseDouble(std::string_view text, double* value);

bool EqualsIgnoreCase(std::string_view a, std::string_view b);
std::string ToLower(std::string_view text);

// fuzzylite 6 class names.
const char* FuzzyliteClass(TermType type);  // nullptr for the shoulders (written as Ramp)
std::optional<TermType> TermTypeFromFuzzyliteClass(std::string_view name);  // case-insensitive
const char* FuzzyliteName(TNorm norm);                                      // "none" for kNone
const char* FuzzyliteName(SNorm norm);
std::optional<TNorm> TNormFromFuzzylite(std::string_view name);
std::optional<SNorm> SNormFromFuzzylite(std::string_view name);
const char* FuzzyliteName(DefuzzifierType type);
std::optional<DefuzzifierType> DefuzzifierFromFuzzylite(std::string_view name);
const char* FuzzyliteName(WeightedType type);
bool IsIntegral(DefuzzifierType type);
// The S-norm that is the De Morgan dual of `norm` under 1 − x (kNone for kNone).
SNorm DualOf(TNorm norm);

// A term as fuzzylite holds it. The model's shoulders become fuzzylite Ramps (same membership).
struct FuzzyliteTerm {
  TermType type = TermType::kTriangle;
  std::vector<double> params;
  double height = 1.0;
  std::string formula;
};
bool ToFuzzyliteTerm(const Term& term, FuzzyliteTerm* out, std::string* why);
// "a b c" (and the height when it is not 1) as fuzzylite's Term::parameters() writes them.
std::string FuzzyliteParameters(const FuzzyliteTerm& term);

// Words fuzzylite's rule parser reads as keywords or hedges; a variable or term so named would be
// misread, so writers refuse it.
bool IsFuzzyliteKeyword(std::string_view name);
// Every variable and term name of `system` is usable in fuzzylite rule text; else why.
bool CheckNames(const System& system, std::string* why);

// "system 'x'", "system 'x', output 'y'", … for writer errors.
std::string Where(const System& system);
std::string Where(const System& system, const Variable& variable, bool output);

// The sample count an integral defuzzifier is written with: its resolution, or
// options.exact_resolution for an exact one; 0 with `why` when the model is exact and no
// resolution was given.
int WrittenResolution(const System& system, const Variable& output, const WriteOptions& options,
                      std::string* why);

// A weighted defuzzifier's explicit type is what fuzzylite's Automatic would infer for these
// terms (so formats that cannot spell the type lose nothing).
bool WeightedTypeIsInferred(const Variable& output);

// The antecedent with every `not (…)` pushed down to its propositions (a `not` hedge), using De
// Morgan's laws; fails when a compound is negated and the block's norms are not duals.
bool EliminateNot(const Expression& expression, const RuleBlock& block, Expression* out,
                  std::string* why);

// A rule in fuzzylite's syntax: `if A is very X and (B is Y or C is any) then Z is W with 0.5`.
// Binary operands are parenthesised wherever the tree shape would otherwise be lost.
bool FormatFuzzyliteRule(const System& system, const RuleBlock& block, const Rule& rule,
                         std::string* text, std::string* why);

// Parses a rule written in fuzzylite's syntax (keywords in any case, also IEC's `NOT (…)` and `,`
// between conclusions) against `system`. On failure `why` and `error_offset` (a byte offset into
// `text`) say what and where.
bool ParseFuzzyliteRule(std::string_view text, const System& system, Rule* rule, std::string* why,
                        std::size_t* error_offset);

// Only the characters valid in an identifier are kept (fuzzylite's Op::validName, with `.` turned
// into `_` and a leading digit prefixed by `_`), so that an imported name works in .rules text.
std::string ValidName(std::string_view name);

// fuzzylite 6's Consequent::modify hedges one degree in place, so each conclusion of a rule also
// receives the hedges of the conclusions before it; the model gives every consequent its own
// complete list. Readers spell the accumulation out (conclusion k gets its own hedges, then
// those of conclusion k − 1, applied last to first); writers undo it, refusing a rule whose
// hedges no fuzzylite text produces.
void AccumulateConsequentHedges(std::vector<Consequent>* consequents);
bool SeparateConsequentHedges(const std::vector<Consequent>& consequents,
                              std::vector<std::vector<Hedge>>* own, std::string* why);

// The one line "if … then …" kept in Rule::text for explanations.
std::string RuleText(const System& system, const Rule& rule);

}  // namespace terrafis::fis::detail
