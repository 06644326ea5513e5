// Spellings, numbers, rule text and writer checks shared by the .fll, .fis and .fcl formats.
#include "formats_internal.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "terrafis/fis/defuzzifier_types.h"
#include "terrafis/fis/term_types.h"

namespace terrafis::fis::detail {
namespace {

struct TNormName {
  TNorm norm;
  const char* fuzzylite;
};
constexpr std::array<TNormName, 8> kTNormNames{{
    {TNorm::kNone, "none"},
    {TNorm::kMinimum, "Minimum"},
    {TNorm::kAlgebraicProduct, "AlgebraicProduct"},
    {TNorm::kBoundedDifference, "BoundedDifference"},
    {TNorm::kDrasticProduct, "DrasticProduct"},
    {TNorm::kEinsteinProduct, "EinsteinProduct"},
    {TNorm::kHamacherProduct, "HamacherProduct"},
    {TNorm::kNilpotentMinimum, "NilpotentMinimum"},
}};

struct SNormName {
  SNorm norm;
  const char* fuzzylite;
};
constexpr std::array<SNormName, 10> kSNormNames{{
    {SNorm::kNone, "none"},
    {SNorm::kMaximum, "Maximum"},
    {SNorm::kAlgebraicSum, "AlgebraicSum"},
    {SNorm::kBoundedSum, "BoundedSum"},
    {SNorm::kDrasticSum, "DrasticSum"},
    {SNorm::kEinsteinSum, "EinsteinSum"},
    {SNorm::kHamacherSum, "HamacherSum"},
    {SNorm::kNilpotentMaximum, "NilpotentMaximum"},
    {SNorm::kNormalizedSum, "NormalizedSum"},
    {SNorm::kUnboundedSum, "UnboundedSum"},
}};

bool IsTskTerm(TermType type) { return TermTypeOf(type).consequent; }

const char* HedgeWord(Hedge hedge) { return ToString(hedge); }

const Variable* FindVariable(const System& system, const VariableRef& ref) {
  const auto& list = ref.output ? system.outputs : system.inputs;
  if (ref.index < 0 || ref.index >= static_cast<int>(list.size())) return nullptr;
  return &list[ref.index];
}

bool FormatProposition(const System& system, const Expression& e, std::string* out,
                       std::string* why) {
  const Variable* variable = FindVariable(system, e.variable);
  if (variable == nullptr) {
    *why = "a rule refers to a variable that does not exist";
    return false;
  }
  *out += variable->name;
  *out += " is";
  bool any = e.term < 0;
  for (Hedge hedge : e.hedges) {
    if (hedge == Hedge::kAny) {
      any = true;
      continue;
    }
    *out += ' ';
    *out += HedgeWord(hedge);
  }
  if (any) {
    *out += " any";
  } else {
    if (e.term >= static_cast<int>(variable->terms.size())) {
      *why = "a rule refers to a term that does not exist";
      return false;
    }
    *out += ' ';
    *out += variable->terms[e.term].name;
  }
  return true;
}

bool FormatExpression(const System& system, const Expression& e, std::string* out,
                      std::string* why) {
  switch (e.kind) {
    case Expression::Kind::kProposition:
      return FormatProposition(system, e, out, why);
    case Expression::Kind::kNot:
      *why = "internal: `not (…)` left in a rule";
      return false;
    case Expression::Kind::kAnd:
    case Expression::Kind::kOr: {
      if (e.children.size() != 2) {
        *why = "a rule has an operator without two operands";
        return false;
      }
      const Expression& left = e.children[0];
      const Expression& right = e.children[1];
      // fuzzylite reads `and` before `or` and groups from the left: a left operand needs
      // parentheses only under a tighter operator, a right one whenever it is itself binary.
      const bool left_parens = left.kind != Expression::Kind::kProposition &&
                               e.kind == Expression::Kind::kAnd &&
                               left.kind == Expression::Kind::kOr;
      const bool right_parens = right.kind != Expression::Kind::kProposition;
      if (left_parens) *out += '(';
      if (!FormatExpression(system, left, out, why)) return false;
      if (left_parens) *out += ')';
      *out += e.kind == Expression::Kind::kAnd ? " and " : " or ";
      if (right_parens) *out += '(';
      if (!FormatExpression(system, right, out, why)) return false;
      if (right_parens) *out += ')';
      return true;
    }
  }
  return false;
}

// ---- rule text parser ----------------------------------------------------------------------

struct RuleToken {
  enum Kind { kWord, kNumber, kOpen, kClose, kComma, kEnd } kind = kEnd;
  std::string text;
  std::size_t offset = 0;
};

std::vector<RuleToken> TokenizeRule(std::string_view text, std::string* why,
                                    std::size_t* error_offset) {
  std::vector<RuleToken> tokens;
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    RuleToken token;
    token.offset = i;
    if (c == '(') {
      token.kind = RuleToken::kOpen;
      ++i;
    } else if (c == ')') {
      token.kind = RuleToken::kClose;
      ++i;
    } else if (c == ',') {
      token.kind = RuleToken::kComma;
      ++i;
    } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      std::size_t j = i;
      while (j < text.size() && (std::isalnum(static_cast<unsigned char>(text[j])) ||
                                 text[j] == '_' || text[j] == '.'))
        ++j;
      token.kind = RuleToken::kWord;
      token.text = std::string(text.substr(i, j - i));
      i = j;
    } else if (std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+') {
      std::size_t j = i + 1;
      while (j < text.size() &&
             (std::isalnum(static_cast<unsigned char>(text[j])) || text[j] == '.' ||
              ((text[j] == '-' || text[j] == '+') && (text[j - 1] == 'e' || text[j - 1] == 'E'))))
        ++j;
      token.kind = RuleToken::kNumber;
      token.text = std::string(text.substr(i, j - i));
      i = j;
    } else {
      *why = std::string("unexpected character '") + c + "' in rule";
      *error_offset = i;
      return {};
    }
    tokens.push_back(std::move(token));
  }
  RuleToken end;
  end.offset = text.size();
  tokens.push_back(end);
  return tokens;
}

std::optional<Hedge> HedgeFromWord(std::string_view word) {
  for (Hedge hedge : {Hedge::kNot, Hedge::kVery, Hedge::kSomewhat, Hedge::kExtremely,
                      Hedge::kSeldom, Hedge::kAny}) {
    if (EqualsIgnoreCase(word, ToString(hedge))) return hedge;
  }
  return std::nullopt;
}

class RuleParser {
 public:
  RuleParser(std::vector<RuleToken> tokens, const System& system)
      : tokens_(std::move(tokens)), system_(system) {}

  bool Parse(Rule* rule, std::string* why, std::size_t* offset) {
    why_ = why;
    offset_ = offset;
    if (!ExpectKeyword("if")) return false;
    if (!ParseOr(&rule->antecedent)) return false;
    if (!ExpectKeyword("then")) return false;
    while (true) {
      Consequent consequent;
      if (!ParseConclusion(&consequent)) return false;
      rule->consequents.push_back(std::move(consequent));
      if (IsKeyword("and") || Peek().kind == RuleToken::kComma) {
        ++pos_;
        continue;
      }
      break;
    }
    if (IsKeyword("with")) {
      ++pos_;
      double weight = 0;
      if (Peek().kind != RuleToken::kNumber || !ParseDouble(Peek().text, &weight)) {
        return Fail("expected a rule weight after 'with'");
      }
      rule->weight = weight;
      ++pos_;
    }
    if (Peek().kind != RuleToken::kEnd) return Fail("unexpected '" + Peek().text + "' in rule");
    return true;
  }

 private:
  const RuleToken& Peek() const { return tokens_[pos_]; }
  bool IsKeyword(std::string_view word) const {
    return Peek().kind == RuleToken::kWord && EqualsIgnoreCase(Peek().text, word);
  }
  bool Fail(std::string message) {
    *why_ = std::move(message);
    *offset_ = Peek().offset;
    return false;
  }
  bool ExpectKeyword(std::string_view word) {
    if (!IsKeyword(word)) {
      return Fail("expected '" + std::string(word) + "'" +
                  (Peek().kind == RuleToken::kEnd ? std::string(" at the end of the rule")
                                                  : ", found '" + Peek().text + "'"));
    }
    ++pos_;
    return true;
  }

  bool ParseOr(Expression* out) {
    Expression left;
    if (!ParseAnd(&left)) return false;
    while (IsKeyword("or")) {
      ++pos_;
      Expression right;
      if (!ParseAnd(&right)) return false;
      Expression node;
      node.kind = Expression::Kind::kOr;
      node.pos = left.pos;
      node.children.push_back(std::move(left));
      node.children.push_back(std::move(right));
      left = std::move(node);
    }
    *out = std::move(left);
    return true;
  }

  bool ParseAnd(Expression* out) {
    Expression left;
    if (!ParseFactor(&left)) return false;
    while (IsKeyword("and")) {
      ++pos_;
      Expression right;
      if (!ParseFactor(&right)) return false;
      Expression node;
      node.kind = Expression::Kind::kAnd;
      node.pos = left.pos;
      node.children.push_back(std::move(left));
      node.children.push_back(std::move(right));
      left = std::move(node);
    }
    *out = std::move(left);
    return true;
  }

  // Parentheses and `not` recurse; a bound keeps a hostile file (10 000 `(`) from overflowing the
  // stack. Hand-written rules never come near it.
  static constexpr int kMaxNesting = 200;

  bool ParseFactor(Expression* out) {
    if (Peek().kind == RuleToken::kOpen || IsKeyword("not")) {
      if (depth_ >= kMaxNesting) return Fail("rule is nested too deeply");
      ++depth_;
      const bool ok = ParseNested(out);
      --depth_;
      return ok;
    }
    return ParseProposition(out);
  }

  bool ParseNested(Expression* out) {
    if (Peek().kind == RuleToken::kOpen) {
      ++pos_;
      if (!ParseOr(out)) return false;
      if (Peek().kind != RuleToken::kClose) return Fail("expected ')'");
      ++pos_;
      return true;
    }
    ++pos_;  // IEC 61131-7: NOT before a condition
    Expression child;
    if (!ParseFactor(&child)) return false;
    out->kind = Expression::Kind::kNot;
    out->children.push_back(std::move(child));
    return true;
  }

  bool ParseProposition(Expression* out) {
    if (Peek().kind != RuleToken::kWord) {
      return Fail(Peek().kind == RuleToken::kEnd
                      ? "expected a variable at the end of the rule"
                      : "expected a variable, found '" + Peek().text + "'");
    }
    const std::string name = Peek().text;
    int index = system_.FindInput(name);
    bool output = false;
    if (index < 0) {
      index = system_.FindOutput(name);
      output = index >= 0;
    }
    if (index < 0) {
      std::vector<std::string> names;
      for (const Variable& v : system_.inputs) names.push_back(v.name);
      for (const Variable& v : system_.outputs) names.push_back(v.name);
      const std::string guess = ClosestMatch(name, names);
      return Fail("unknown variable '" + name + "'" +
                  (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
    }
    ++pos_;
    out->kind = Expression::Kind::kProposition;
    out->variable.output = output;
    out->variable.index = index;
    const Variable& variable = output ? system_.outputs[index] : system_.inputs[index];
    return ParseIsHedgesTerm(variable, &out->hedges, &out->term, true);
  }

  bool ParseConclusion(Consequent* out) {
    if (Peek().kind != RuleToken::kWord) return Fail("expected an output variable");
    const std::string name = Peek().text;
    const int index = system_.FindOutput(name);
    if (index < 0) {
      std::vector<std::string> names;
      for (const Variable& v : system_.outputs) names.push_back(v.name);
      const std::string guess = ClosestMatch(name, names);
      return Fail("unknown output variable '" + name + "'" +
                  (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
    }
    ++pos_;
    out->output = index;
    return ParseIsHedgesTerm(system_.outputs[index], &out->hedges, &out->term, false);
  }

  bool ParseIsHedgesTerm(const Variable& variable, std::vector<Hedge>* hedges, int* term,
                         bool allow_any) {
    if (!ExpectKeyword("is")) return false;
    while (Peek().kind == RuleToken::kWord) {
      // Hedges come first, as in fuzzylite; a term spelled like a hedge is read as the term only
      // where no term could follow it.
      const int as_term = variable.FindTerm(Peek().text);
      const std::optional<Hedge> hedge = HedgeFromWord(Peek().text);
      if (!hedge || (as_term >= 0 && tokens_[pos_ + 1].kind != RuleToken::kWord)) {
        if (as_term < 0) break;
        *term = as_term;
        ++pos_;
        return true;
      }
      if (*hedge == Hedge::kAny) {
        if (!allow_any) return Fail("'any' cannot stand in a conclusion");
        *term = -1;
        ++pos_;
        return true;
      }
      hedges->push_back(*hedge);
      ++pos_;
    }
    if (Peek().kind != RuleToken::kWord) {
      return Fail("expected a term of '" + variable.name + "'");
    }
    std::vector<std::string> names;
    for (const Term& t : variable.terms) names.push_back(t.name);
    const std::string guess = ClosestMatch(Peek().text, names);
    return Fail("unknown term '" + Peek().text + "' of variable '" + variable.name + "'" +
                (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
  }

  std::vector<RuleToken> tokens_;
  const System& system_;
  std::size_t pos_ = 0;
  int depth_ = 0;  // parentheses and `not`s open around the current position
  std::string* why_ = nullptr;
  std::size_t* offset_ = nullptr;
};

}  // namespace

std::string FormatDouble(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  if (value == 0) return "0";  // also for -0
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

bool ParseDouble(std::string_view text, double* value) {
  if (text.empty()) return false;
  std::string_view body = text;
  bool negative = false;
  if (body.front() == '+' || body.front() == '-') {
    negative = body.front() == '-';
    body.remove_prefix(1);
  }
  if (EqualsIgnoreCase(body, "nan")) {
    *value = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (EqualsIgnoreCase(body, "inf") || EqualsIgnoreCase(body, "infinity")) {
    *value = negative ? -std::numeric_limits<double>::infinity()
                      : std::numeric_limits<double>::infinity();
    return true;
  }
  if (body.empty() || body.front() == '+' || body.front() == '-') return false;
  double parsed = 0;
  const auto result = std::from_chars(body.data(), body.data() + body.size(), parsed);
  if (result.ec != std::errc() || result.ptr != body.data() + body.size()) return false;
  *value = negative ? -parsed : parsed;
  return true;
}

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  }
  return true;
}

std::string ToLower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

const char* FuzzyliteClass(TermType type) { return TermTypeOf(type).fuzzylite_class; }

std::optional<TermType> TermTypeFromFuzzyliteClass(std::string_view name) {
  const TermTypeInfo* info = FindTermTypeByFuzzyliteClass(name);
  if (info == nullptr) return std::nullopt;
  return info->type;
}

const char* FuzzyliteName(TNorm norm) {
  for (const TNormName& n : kTNormNames) {
    if (n.norm == norm) return n.fuzzylite;
  }
  return "none";
}

const char* FuzzyliteName(SNorm norm) {
  for (const SNormName& n : kSNormNames) {
    if (n.norm == norm) return n.fuzzylite;
  }
  return "none";
}

std::optional<TNorm> TNormFromFuzzylite(std::string_view name) {
  for (const TNormName& n : kTNormNames) {
    if (EqualsIgnoreCase(name, n.fuzzylite)) return n.norm;
  }
  return std::nullopt;
}

std::optional<SNorm> SNormFromFuzzylite(std::string_view name) {
  for (const SNormName& n : kSNormNames) {
    if (EqualsIgnoreCase(name, n.fuzzylite)) return n.norm;
  }
  return std::nullopt;
}

const char* FuzzyliteName(DefuzzifierType type) { return DefuzzifierTypeOf(type).fuzzylite_class; }

std::optional<DefuzzifierType> DefuzzifierFromFuzzylite(std::string_view name) {
  for (const DefuzzifierTypeInfo& info : DefuzzifierTypes()) {
    if (EqualsIgnoreCase(name, info.fuzzylite_class)) return info.type;
  }
  return std::nullopt;
}

const char* FuzzyliteName(WeightedType type) {
  switch (type) {
    case WeightedType::kAutomatic:
      return "Automatic";
    case WeightedType::kTakagiSugeno:
      return "TakagiSugeno";
    case WeightedType::kTsukamoto:
      return "Tsukamoto";
  }
  return "Automatic";
}

bool IsIntegral(DefuzzifierType type) {
  return type != DefuzzifierType::kWeightedAverage && type != DefuzzifierType::kWeightedSum;
}

SNorm DualOf(TNorm norm) {
  switch (norm) {
    case TNorm::kNone:
      return SNorm::kNone;
    case TNorm::kMinimum:
      return SNorm::kMaximum;
    case TNorm::kAlgebraicProduct:
      return SNorm::kAlgebraicSum;
    case TNorm::kBoundedDifference:
      return SNorm::kBoundedSum;
    case TNorm::kDrasticProduct:
      return SNorm::kDrasticSum;
    case TNorm::kEinsteinProduct:
      return SNorm::kEinsteinSum;
    case TNorm::kHamacherProduct:
      return SNorm::kHamacherSum;
    case TNorm::kNilpotentMinimum:
      return SNorm::kNilpotentMaximum;
  }
  return SNorm::kNone;
}

bool ToFuzzyliteTerm(const Term& term, FuzzyliteTerm* out, std::string* why) {
  out->type = term.type;
  out->params = term.params;
  out->height = term.height;
  out->formula = term.formula;
  const int count = ParameterCount(term.type);
  if (count >= 0 && static_cast<int>(term.params.size()) != count) {
    *why = "term '" + term.name + "' has " + std::to_string(term.params.size()) +
           " parameters, its type takes " + std::to_string(count);
    return false;
  }
  if (term.type == TermType::kDiscrete && (term.params.size() < 2 || term.params.size() % 2)) {
    *why = "discrete term '" + term.name + "' needs x y pairs";
    return false;
  }
  if (term.type == TermType::kLeftShoulder || term.type == TermType::kRightShoulder) {
    // A shoulder is a fuzzylite Ramp with the same membership everywhere, except that a
    // degenerate shoulder (a step, a == b) is a Ramp that is 0 everywhere.
    const double a = term.params[0], b = term.params[1];
    if (!(a < b)) {
      *why = "shoulder term '" + term.name + "' with a >= b has no fuzzylite equivalent";
      return false;
    }
    out->type = TermType::kRamp;
    out->params = term.type == TermType::kLeftShoulder ? std::vector<double>{b, a}
                                                       : std::vector<double>{a, b};
  }
  if (FuzzyliteClass(out->type) == nullptr) {
    *why = "term '" + term.name + "' is a " + ToString(term.type) +
           ", which this format has no type for";
    return false;
  }
  if (IsTskTerm(term.type) && term.height != 1.0) {
    *why = "term '" + term.name + "' of type " + ToString(term.type) +
           " has a height, which fuzzylite does not give that type";
    return false;
  }
  if (term.type == TermType::kFunction && term.formula.find_first_of("\n\r") != std::string::npos) {
    *why = "the formula of term '" + term.name + "' spans several lines";
    return false;
  }
  return true;
}

std::string FuzzyliteParameters(const FuzzyliteTerm& term) {
  if (term.type == TermType::kFunction) return term.formula;
  std::string out;
  for (std::size_t i = 0; i < term.params.size(); ++i) {
    if (i) out += ' ';
    out += FormatDouble(term.params[i]);
  }
  if (term.height != 1.0) {
    if (!out.empty()) out += ' ';
    out += FormatDouble(term.height);
  }
  return out;
}

bool IsFuzzyliteKeyword(std::string_view name) {
  for (const char* word : {"if", "is", "then", "and", "or", "with", "not", "very", "somewhat",
                           "extremely", "seldom", "any"}) {
    if (name == word) return true;
  }
  return false;
}

bool CheckNames(const System& system, std::string* why) {
  auto check_variable = [&](const Variable& v, bool output) {
    if (IsFuzzyliteKeyword(v.name)) {
      *why = Where(system, v, output) + ": the name is a keyword of fuzzylite's rules";
      return false;
    }
    for (const Term& t : v.terms) {
      if (IsFuzzyliteKeyword(t.name)) {
        *why = Where(system, v, output) + ": term '" + t.name +
               "' is named like a keyword of fuzzylite's rules";
        return false;
      }
    }
    return true;
  };
  for (const Variable& v : system.inputs) {
    if (!check_variable(v, false)) return false;
  }
  for (const Variable& v : system.outputs) {
    if (!check_variable(v, true)) return false;
  }
  return true;
}

std::string Where(const System& system) { return "system '" + system.name + "'"; }

std::string Where(const System& system, const Variable& variable, bool output) {
  return Where(system) + (output ? ", output '" : ", input '") + variable.name + "'";
}

int WrittenResolution(const System& system, const Variable& output, const WriteOptions& options,
                      std::string* why) {
  if (output.defuzzifier.resolution > 0) return output.defuzzifier.resolution;
  if (options.exact_resolution > 0) return options.exact_resolution;
  *why = Where(system, output, true) + ": the exact " + ToString(output.defuzzifier.type) +
         " is terrafis' own; give a sample count (e.g. `terrafis convert --resolution 100`)";
  return 0;
}

bool WeightedTypeIsInferred(const Variable& output) {
  if (output.defuzzifier.weighted == WeightedType::kAutomatic) return true;
  bool all_tsk = true;
  for (const Term& t : output.terms) all_tsk = all_tsk && IsTskTerm(t.type);
  return output.defuzzifier.weighted ==
         (all_tsk ? WeightedType::kTakagiSugeno : WeightedType::kTsukamoto);
}

bool EliminateNot(const Expression& expression, const RuleBlock& block, Expression* out,
                  std::string* why) {
  // Walks the tree carrying whether an odd number of `not (…)` encloses the node.
  struct Walker {
    const RuleBlock& block;
    std::string* why;
    bool Walk(const Expression& e, bool negated, Expression* result) {
      switch (e.kind) {
        case Expression::Kind::kProposition:
          *result = e;
          if (negated) result->hedges.insert(result->hedges.begin(), Hedge::kNot);
          return true;
        case Expression::Kind::kNot:
          if (e.children.size() != 1) {
            *why = "a `not` without an operand";
            return false;
          }
          return Walk(e.children[0], !negated, result);
        case Expression::Kind::kAnd:
        case Expression::Kind::kOr: {
          if (e.children.size() != 2) {
            *why = "an operator without two operands";
            return false;
          }
          *result = Expression{};
          result->pos = e.pos;
          result->kind = e.kind;
          if (negated) {
            if (DualOf(block.conjunction) != block.disjunction) {
              *why = std::string(
                         "`not (…)` over a compound needs De Morgan duals, but the "
                         "block's norms are ") +
                     ToString(block.conjunction) + " and " + ToString(block.disjunction);
              return false;
            }
            result->kind =
                e.kind == Expression::Kind::kAnd ? Expression::Kind::kOr : Expression::Kind::kAnd;
          }
          result->children.resize(2);
          return Walk(e.children[0], negated, &result->children[0]) &&
                 Walk(e.children[1], negated, &result->children[1]);
        }
      }
      return false;
    }
  };
  Walker walker{block, why};
  return walker.Walk(expression, false, out);
}

bool FormatFuzzyliteRule(const System& system, const RuleBlock& block, const Rule& rule,
                         std::string* text, std::string* why) {
  Expression antecedent;
  if (!EliminateNot(rule.antecedent, block, &antecedent, why)) return false;
  std::string out = "if ";
  if (!FormatExpression(system, antecedent, &out, why)) return false;
  out += " then ";
  if (rule.consequents.empty()) {
    *why = "a rule without a conclusion";
    return false;
  }
  std::vector<std::vector<Hedge>> own_hedges;
  if (!SeparateConsequentHedges(rule.consequents, &own_hedges, why)) return false;
  for (std::size_t i = 0; i < rule.consequents.size(); ++i) {
    const Consequent& c = rule.consequents[i];
    if (c.output < 0 || c.output >= static_cast<int>(system.outputs.size())) {
      *why = "a rule concludes to an output that does not exist";
      return false;
    }
    const Variable& output = system.outputs[c.output];
    if (c.term < 0 || c.term >= static_cast<int>(output.terms.size())) {
      *why = "a rule concludes to a term that does not exist";
      return false;
    }
    if (i) out += " and ";
    out += output.name + " is";
    for (Hedge hedge : own_hedges[i]) {
      if (hedge == Hedge::kAny) {
        *why = "'any' in a conclusion";
        return false;
      }
      out += ' ';
      out += HedgeWord(hedge);
    }
    out += ' ' + output.terms[c.term].name;
  }
  if (rule.weight != 1.0) out += " with " + FormatDouble(rule.weight);
  *text = std::move(out);
  return true;
}

bool ParseFuzzyliteRule(std::string_view text, const System& system, Rule* rule, std::string* why,
                        std::size_t* error_offset) {
  std::vector<RuleToken> tokens = TokenizeRule(text, why, error_offset);
  if (tokens.empty()) return false;
  RuleParser parser(std::move(tokens), system);
  return parser.Parse(rule, why, error_offset);
}

std::string ValidName(std::string_view name) {
  std::string out;
  for (char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '_') {
      out += c;
    } else if (c == '.') {
      out += '_';
    }
  }
  if (!out.empty() && std::isdigit(static_cast<unsigned char>(out.front()))) out.insert(0, "_");
  return out;
}

void AccumulateConsequentHedges(std::vector<Consequent>* consequents) {
  for (std::size_t k = 1; k < consequents->size(); ++k) {
    const std::vector<Hedge> earlier = (*consequents)[k - 1].hedges;
    std::vector<Hedge>& own = (*consequents)[k].hedges;
    own.insert(own.end(), earlier.begin(), earlier.end());
  }
}

bool SeparateConsequentHedges(const std::vector<Consequent>& consequents,
                              std::vector<std::vector<Hedge>>* own, std::string* why) {
  own->assign(consequents.size(), {});
  for (std::size_t k = 0; k < consequents.size(); ++k) {
    const std::vector<Hedge>& all = consequents[k].hedges;
    if (k == 0) {
      (*own)[k] = all;
      continue;
    }
    const std::vector<Hedge>& earlier = consequents[k - 1].hedges;
    if (all.size() < earlier.size() ||
        !std::equal(earlier.begin(), earlier.end(), all.end() - earlier.size())) {
      *why =
          "the hedges of a later conclusion do not include those of the one before it, "
          "which fuzzylite applies to every later conclusion of the rule";
      return false;
    }
    (*own)[k].assign(all.begin(), all.end() - earlier.size());
  }
  return true;
}

std::string RuleText(const System& system, const Rule& rule) {
  // Explanations only: `not (…)` is kept as written, so format with a block that allows it.
  struct Printer {
    const System& system;
    void Print(const Expression& e, std::string* out) {
      switch (e.kind) {
        case Expression::Kind::kProposition: {
          std::string why;
          FormatProposition(system, e, out, &why);
          return;
        }
        case Expression::Kind::kNot:
          *out += "not (";
          if (!e.children.empty()) Print(e.children[0], out);
          *out += ')';
          return;
        case Expression::Kind::kAnd:
        case Expression::Kind::kOr:
          if (e.children.size() != 2) return;
          for (int i = 0; i < 2; ++i) {
            const Expression& child = e.children[i];
            const bool parens =
                child.kind == Expression::Kind::kAnd || child.kind == Expression::Kind::kOr;
            const bool need = parens && (i == 1 || child.kind != e.kind);
            if (i) *out += e.kind == Expression::Kind::kAnd ? " and " : " or ";
            if (need) *out += '(';
            Print(child, out);
            if (need) *out += ')';
          }
          return;
      }
    }
  };
  std::string out = "if ";
  Printer{system}.Print(rule.antecedent, &out);
  out += " then ";
  for (std::size_t i = 0; i < rule.consequents.size(); ++i) {
    const Consequent& c = rule.consequents[i];
    if (i) out += " and ";
    if (c.output < 0 || c.output >= static_cast<int>(system.outputs.size())) continue;
    const Variable& v = system.outputs[c.output];
    out += v.name + " is";
    for (Hedge h : c.hedges) out += std::string(" ") + ToString(h);
    if (c.term >= 0 && c.term < static_cast<int>(v.terms.size())) out += ' ' + v.terms[c.term].name;
  }
  if (rule.weight != 1.0) out += " with " + FormatDouble(rule.weight);
  return out;
}

}  // namespace terrafis::fis::detail

namespace terrafis::fis {

bool WriteOptions::IsValid(std::string* why) const {
  if (exact_resolution < 0) {
    if (why) *why = "exact_resolution must be 0 (refuse exact defuzzifiers) or a sample count";
    return false;
  }
  return true;
}

}  // namespace terrafis::fis
