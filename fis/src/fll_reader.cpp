// The FLL importer (fuzzylite 6.0's text format; see fll.h for the mapping onto the model).
//
// FLL is line based: `key: value`, `#` starts a comment, and the keys `InputVariable`,
// `OutputVariable` and `RuleBlock` open a section that lasts until the next one. Rules are
// resolved after the whole file is read, so a rule may name a variable defined further down.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "terrafis/fis/defuzzifier_types.h"
#include "terrafis/fis/diagnostic.h"
#include "terrafis/fis/fll.h"
#include "terrafis/fis/model.h"
#include "terrafis/fis/term_types.h"

namespace terrafis::fis {
namespace {

constexpr int kMaxNesting = 200;

struct Token {
  std::string_view text;
  int column = 0;  // 1-based
};

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Splits on blanks; with `parens`, '(' and ')' are tokens of their own.
std::vector<Token> Tokenize(std::string_view s, int first_column, bool parens) {
  std::vector<Token> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && IsSpace(s[i])) ++i;
    if (i >= s.size()) break;
    if (parens && (s[i] == '(' || s[i] == ')')) {
      out.push_back({s.substr(i, 1), first_column + static_cast<int>(i)});
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < s.size() && !IsSpace(s[j]) && !(parens && (s[j] == '(' || s[j] == ')'))) ++j;
    out.push_back({s.substr(i, j - i), first_column + static_cast<int>(i)});
    i = j;
  }
  return out;
}

std::optional<double> ParseNumber(std::string_view text) {
  std::string s(text);
  std::string lower = s;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "nan" || lower == "+nan" || lower == "-nan") {
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (lower == "inf" || lower == "+inf" || lower == "infinity") {
    return std::numeric_limits<double>::infinity();
  }
  if (lower == "-inf" || lower == "-infinity") return -std::numeric_limits<double>::infinity();
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return std::nullopt;
  if (std::isnan(v) || std::isinf(v)) return std::nullopt;  // hex floats, "nan(...)" forms
  return v;
}

// fuzzylite's term class names (term_types.h), sorted as candidates for "did you mean".
std::vector<std::string> TermClassNames() {
  std::vector<std::string> names;
  for (const TermTypeInfo& info : TermTypes()) {
    if (info.fuzzylite_class != nullptr) names.emplace_back(info.fuzzylite_class);
  }
  std::sort(names.begin(), names.end());
  return names;
}

struct TNormName {
  const char* name;
  TNorm norm;
};
constexpr TNormName kTNorms[] = {
    {"none", TNorm::kNone},
    {"Minimum", TNorm::kMinimum},
    {"AlgebraicProduct", TNorm::kAlgebraicProduct},
    {"BoundedDifference", TNorm::kBoundedDifference},
    {"DrasticProduct", TNorm::kDrasticProduct},
    {"EinsteinProduct", TNorm::kEinsteinProduct},
    {"HamacherProduct", TNorm::kHamacherProduct},
    {"NilpotentMinimum", TNorm::kNilpotentMinimum},
};
struct SNormName {
  const char* name;
  SNorm norm;
};
constexpr SNormName kSNorms[] = {
    {"none", SNorm::kNone},
    {"Maximum", SNorm::kMaximum},
    {"AlgebraicSum", SNorm::kAlgebraicSum},
    {"BoundedSum", SNorm::kBoundedSum},
    {"DrasticSum", SNorm::kDrasticSum},
    {"EinsteinSum", SNorm::kEinsteinSum},
    {"HamacherSum", SNorm::kHamacherSum},
    {"NilpotentMaximum", SNorm::kNilpotentMaximum},
    {"NormalizedSum", SNorm::kNormalizedSum},
    {"UnboundedSum", SNorm::kUnboundedSum},
};
// fuzzylite's defuzzifier class names (defuzzifier_types.h), as candidates for "did you mean".
std::vector<std::string> DefuzzifierClassNames() {
  std::vector<std::string> names;
  for (const DefuzzifierTypeInfo& info : DefuzzifierTypes())
    names.emplace_back(info.fuzzylite_class);
  return names;
}
struct HedgeName {
  const char* name;
  Hedge hedge;
};
constexpr HedgeName kHedges[] = {
    {"not", Hedge::kNot},           {"very", Hedge::kVery},
    {"somewhat", Hedge::kSomewhat}, {"extremely", Hedge::kExtremely},
    {"seldom", Hedge::kSeldom},     {"any", Hedge::kAny},
};

template <typename Table>
std::vector<std::string> Names(const Table& table) {
  std::vector<std::string> out;
  for (const auto& entry : table) out.push_back(entry.name);
  return out;
}

std::string DidYouMean(std::string_view name, const std::vector<std::string>& candidates) {
  const std::string best = ClosestMatch(name, candidates);
  return best.empty() ? std::string() : "; did you mean '" + best + "'?";
}

std::string Quote(std::string_view s) { return "'" + std::string(s) + "'"; }

class FllReader {
 public:
  FllReader(std::string_view text, const std::string& file) : text_(text), sink_(file, text) {
    std::string stem = file;
    const std::size_t slash = stem.find_last_of('/');
    if (slash != std::string::npos) stem = stem.substr(slash + 1);
    const std::size_t dot = stem.find_last_of('.');
    if (dot != std::string::npos && dot > 0) stem = stem.substr(0, dot);
    system_.name = stem;
  }

  FllReadResult Read() {
    int line_number = 0;
    std::size_t begin = 0;
    while (begin <= text_.size()) {
      std::size_t end = text_.find('\n', begin);
      if (end == std::string_view::npos) end = text_.size();
      ++line_number;
      ReadLine(text_.substr(begin, end - begin), line_number);
      if (end == text_.size()) break;
      begin = end + 1;
    }
    ResolveRules();
    InferType();
    FllReadResult result;
    result.ok = !sink_.has_errors();
    result.model.source_name = sink_.file();
    result.model.systems.push_back(std::move(system_));
    result.diagnostics = sink_.Take();
    return result;
  }

 private:
  enum class Section { kNone, kInput, kOutput, kBlock };

  struct PendingRule {
    int block;
    int rule;
    std::string_view text;
    SourcePos pos;
  };

  void Error(int line, int column, std::string message) {
    sink_.Error(SourcePos{line, column}, std::move(message));
  }

  void ReadLine(std::string_view raw, int line) {
    std::string_view s = raw;
    const std::size_t hash = s.find('#');
    if (hash != std::string_view::npos) s = s.substr(0, hash);
    std::size_t first = 0;
    while (first < s.size() && IsSpace(s[first])) ++first;
    std::size_t last = s.size();
    while (last > first && IsSpace(s[last - 1])) --last;
    if (first == last) return;
    const std::size_t colon = s.find(':', first);
    if (colon == std::string_view::npos || colon >= last) {
      Error(line, static_cast<int>(first) + 1, "expected 'key: value'");
      return;
    }
    std::size_t key_end = colon;
    while (key_end > first && IsSpace(s[key_end - 1])) --key_end;
    const std::string_view key = s.substr(first, key_end - first);
    std::size_t value_begin = colon + 1;
    while (value_begin < last && IsSpace(s[value_begin])) ++value_begin;
    const std::string_view value = s.substr(value_begin, last - value_begin);
    const int key_column = static_cast<int>(first) + 1;
    const int value_column = static_cast<int>(value_begin) + 1;
    HandleKey(key, value, line, key_column, value_column);
  }

  void HandleKey(std::string_view key, std::string_view value, int line, int key_col, int col) {
    if (key == "Engine") {
      system_.name = std::string(value);
      system_.pos = SourcePos{line, col};
      return;
    }
    if (key == "InputVariable" || key == "OutputVariable") {
      const bool input = key == "InputVariable";
      Variable v;
      v.name = std::string(value);
      v.pos = SourcePos{line, col};
      if (value.empty()) Error(line, col, "expected a variable name");
      if (system_.FindInput(v.name) >= 0 || system_.FindOutput(v.name) >= 0) {
        Error(line, col, "variable " + Quote(value) + " is defined twice");
      }
      if (!input) {
        v.defuzzifier.resolution = 100;  // fuzzylite's default resolution
      }
      (input ? system_.inputs : system_.outputs).push_back(std::move(v));
      section_ = input ? Section::kInput : Section::kOutput;
      return;
    }
    if (key == "RuleBlock") {
      RuleBlock b;
      b.name = std::string(value);
      b.pos = SourcePos{line, col};
      system_.blocks.push_back(std::move(b));
      section_ = Section::kBlock;
      return;
    }
    if (key == "description") {
      switch (section_) {
        case Section::kNone:
          system_.description = std::string(value);
          break;
        case Section::kInput:
          system_.inputs.back().description = std::string(value);
          break;
        case Section::kOutput:
          system_.outputs.back().description = std::string(value);
          break;
        case Section::kBlock:
          system_.blocks.back().description = std::string(value);
          break;
      }
      return;
    }
    switch (section_) {
      case Section::kNone:
        Error(line, key_col,
              Quote(key) + " outside of an InputVariable, OutputVariable or RuleBlock" +
                  DidYouMean(key, {"Engine", "InputVariable", "OutputVariable", "RuleBlock",
                                   "description"}));
        return;
      case Section::kInput:
      case Section::kOutput:
        VariableKey(key, value, line, key_col, col);
        return;
      case Section::kBlock:
        BlockKey(key, value, line, key_col, col);
        return;
    }
  }

  std::optional<bool> Boolean(std::string_view value, int line, int col) {
    if (value == "true") return true;
    if (value == "false") return false;
    Error(line, col, "expected 'true' or 'false', found " + Quote(value));
    return std::nullopt;
  }

  void VariableKey(std::string_view key, std::string_view value, int line, int key_col, int col) {
    const bool input = section_ == Section::kInput;
    Variable& v = input ? system_.inputs.back() : system_.outputs.back();
    if (key == "enabled") {
      if (auto b = Boolean(value, line, col)) v.enabled = *b;
    } else if (key == "range") {
      const std::vector<Token> t = Tokenize(value, col, false);
      if (t.size() != 2) {
        Error(line, col, "expected 'range: minimum maximum'");
        return;
      }
      const auto lo = ParseNumber(t[0].text), hi = ParseNumber(t[1].text);
      if (!lo) return Error(line, t[0].column, "expected a number, found " + Quote(t[0].text));
      if (!hi) return Error(line, t[1].column, "expected a number, found " + Quote(t[1].text));
      v.min = *lo;
      v.max = *hi;
    } else if (key == "lock-range") {
      if (auto b = Boolean(value, line, col)) v.clamp = *b;
    } else if (key == "term") {
      ReadTerm(v, value, line, col);
    } else if (!input && (key == "lock-previous" || key == "lock-valid")) {
      if (auto b = Boolean(value, line, col)) v.lock_previous = *b;
    } else if (!input && key == "default") {
      const auto d = ParseNumber(value);
      if (!d) return Error(line, col, "expected a number, found " + Quote(value));
      v.default_value = *d;
    } else if (!input && (key == "aggregation" || key == "accumulation")) {
      for (const SNormName& n : kSNorms) {
        if (value == n.name) {
          v.aggregation = n.norm;
          return;
        }
      }
      Error(line, col, "unknown aggregation " + Quote(value) + DidYouMean(value, Names(kSNorms)));
    } else if (!input && key == "defuzzifier") {
      ReadDefuzzifier(v, value, line, col);
    } else {
      std::vector<std::string> keys{"enabled", "range", "lock-range", "term", "description"};
      if (!input) {
        for (const char* k : {"lock-previous", "default", "aggregation", "defuzzifier"}) {
          keys.push_back(k);
        }
      }
      Error(line, key_col,
            "unknown key " + Quote(key) + " in " + (input ? "InputVariable " : "OutputVariable ") +
                Quote(v.name) + DidYouMean(key, keys));
    }
  }

  void ReadDefuzzifier(Variable& v, std::string_view value, int line, int col) {
    const std::vector<Token> t = Tokenize(value, col, false);
    if (t.empty()) return Error(line, col, "expected a defuzzifier");
    if (t[0].text == "none") {
      return Error(line, col, "output " + Quote(v.name) + " needs a defuzzifier");
    }
    const DefuzzifierTypeInfo* found = nullptr;
    for (const DefuzzifierTypeInfo& d : DefuzzifierTypes()) {
      if (t[0].text == d.fuzzylite_class) found = &d;
    }
    if (!found) {
      return Error(line, t[0].column,
                   "unknown defuzzifier " + Quote(t[0].text) +
                       DidYouMean(t[0].text, DefuzzifierClassNames()));
    }
    v.defuzzifier.type = found->type;
    const bool weighted = found->type == DefuzzifierType::kWeightedAverage ||
                          found->type == DefuzzifierType::kWeightedSum;
    if (t.size() > 2) return Error(line, t[2].column, "unexpected " + Quote(t[2].text));
    if (t.size() < 2) return;
    if (weighted) {
      if (t[1].text == "Automatic")
        v.defuzzifier.weighted = WeightedType::kAutomatic;
      else if (t[1].text == "TakagiSugeno")
        v.defuzzifier.weighted = WeightedType::kTakagiSugeno;
      else if (t[1].text == "Tsukamoto")
        v.defuzzifier.weighted = WeightedType::kTsukamoto;
      else {
        Error(line, t[1].column,
              "unknown type " + Quote(t[1].text) + " of " + found->name +
                  DidYouMean(t[1].text, {"Automatic", "TakagiSugeno", "Tsukamoto"}));
      }
      return;
    }
    const auto r = ParseNumber(t[1].text);
    if (!r || *r < 1 || *r > 1e7 || std::floor(*r) != *r) {
      return Error(line, t[1].column,
                   "expected a positive whole resolution, found " + Quote(t[1].text));
    }
    v.defuzzifier.resolution = static_cast<int>(*r);
  }

  void ReadTerm(Variable& v, std::string_view value, int line, int col) {
    const std::vector<Token> t = Tokenize(value, col, false);
    if (t.size() < 2) return Error(line, col, "expected 'term: name Class parameters…'");
    Term term;
    term.name = std::string(t[0].text);
    term.pos = SourcePos{line, t[0].column};
    // fuzzylite's FLL importer names classes exactly (case-sensitive).
    const TermTypeInfo* cls = nullptr;
    for (const TermTypeInfo& info : TermTypes()) {
      if (info.fuzzylite_class != nullptr && t[1].text == info.fuzzylite_class) cls = &info;
    }
    if (!cls) {
      return Error(
          line, t[1].column,
          "unknown term class " + Quote(t[1].text) + DidYouMean(t[1].text, TermClassNames()));
    }
    term.type = cls->type;
    if (term.type == TermType::kFunction) {
      std::string formula;
      for (std::size_t i = 2; i < t.size(); ++i) {
        if (i > 2) formula += ' ';
        formula += t[i].text;
      }
      if (formula.empty()) return Error(line, t[1].column, "Function needs a formula");
      term.formula = std::move(formula);
      AddTerm(v, std::move(term));
      return;
    }
    for (std::size_t i = 2; i < t.size(); ++i) {
      const auto n = ParseNumber(t[i].text);
      if (!n) return Error(line, t[i].column, "expected a number, found " + Quote(t[i].text));
      term.params.push_back(*n);
    }
    const std::size_t n = term.params.size();
    const int required = ParameterCount(term.type);
    if (term.type == TermType::kDiscrete) {
      if (n < 2) return Error(line, t[1].column, "Discrete needs at least one x y pair");
      if (n % 2 == 1) {  // fuzzylite: an odd count ends with the height
        term.height = term.params.back();
        term.params.pop_back();
      }
    } else if (term.type == TermType::kLinear) {
      // every parameter is a coefficient
    } else if (term.type == TermType::kConstant) {
      if (n != 1)
        return Error(line, t[1].column, "Constant takes 1 parameter, found " + std::to_string(n));
    } else if (required >= 0) {
      if (n == static_cast<std::size_t>(required) + 1) {
        term.height = term.params.back();
        term.params.pop_back();
      } else if (n != static_cast<std::size_t>(required)) {
        return Error(line, t[1].column,
                     std::string(cls->fuzzylite_class) + " takes " + std::to_string(required) +
                         " parameters (and an optional height), found " + std::to_string(n));
      }
    }
    AddTerm(v, std::move(term));
  }

  // fuzzylite keeps a variable's later terms of a name it already has, but every rule that names
  // it reaches the first: the later ones are ignored here, with a warning each.
  void AddTerm(Variable& v, Term term) {
    if (v.FindTerm(term.name) >= 0) {
      sink_.Warning(term.pos, "variable " + Quote(v.name) + " already has a term " +
                                  Quote(term.name) + "; this one is ignored (rules naming " +
                                  Quote(term.name) + " use the first, as in fuzzylite)");
      return;
    }
    v.terms.push_back(std::move(term));
  }

  void BlockKey(std::string_view key, std::string_view value, int line, int key_col, int col) {
    RuleBlock& b = system_.blocks.back();
    if (key == "enabled") {
      if (auto v = Boolean(value, line, col)) b.enabled = *v;
    } else if (key == "conjunction" || key == "implication") {
      for (const TNormName& n : kTNorms) {
        if (value == n.name) {
          (key == "conjunction" ? b.conjunction : b.implication) = n.norm;
          return;
        }
      }
      Error(line, col,
            "unknown " + std::string(key) + " " + Quote(value) + DidYouMean(value, Names(kTNorms)));
    } else if (key == "disjunction") {
      for (const SNormName& n : kSNorms) {
        if (value == n.name) {
          b.disjunction = n.norm;
          return;
        }
      }
      Error(line, col, "unknown disjunction " + Quote(value) + DidYouMean(value, Names(kSNorms)));
    } else if (key == "activation") {
      if (value == "General") {
        b.activation = Activation::kGeneral;
        return;
      }
      // fuzzylite 5 wrote the implication T-norm here; fuzzylite 6 still reads it so.
      for (const TNormName& n : kTNorms) {
        if (value == n.name && n.norm != TNorm::kNone) {
          b.implication = n.norm;
          return;
        }
      }
      Error(line, col, "activation " + Quote(value) + " is not supported (only General)");
    } else if (key == "rule") {
      Rule r;
      r.text = std::string(value);
      r.pos = SourcePos{line, col};
      b.rules.push_back(std::move(r));
      pending_.push_back(PendingRule{static_cast<int>(system_.blocks.size()) - 1,
                                     static_cast<int>(b.rules.size()) - 1, value,
                                     SourcePos{line, col}});
    } else {
      Error(line, key_col,
            "unknown key " + Quote(key) + " in RuleBlock" +
                DidYouMean(key, {"enabled", "conjunction", "disjunction", "implication",
                                 "activation", "rule", "description"}));
    }
  }

  // ----- rules -----

  struct RuleParser {
    FllReader* reader;
    const std::vector<Token>& tokens;
    std::size_t end;  // one past the last token of the part being parsed
    int line;
    std::size_t pos = 0;
    bool failed = false;

    const Token* Peek() const { return pos < end ? &tokens[pos] : nullptr; }
    int ColumnHere() const {
      if (pos < tokens.size()) return tokens[pos].column;
      if (end > 0 && end <= tokens.size()) {
        const Token& last = tokens[end - 1];
        return last.column + static_cast<int>(last.text.size());
      }
      return 1;
    }
    void Fail(int column, std::string message) {
      if (!failed) reader->Error(line, column, std::move(message));
      failed = true;
    }

    bool Or(Expression* out, int level) {
      if (level > kMaxNesting) {
        Fail(ColumnHere(), "rule is nested too deeply");
        return false;
      }
      if (!And(out, level + 1)) return false;
      while (Peek() && Peek()->text == "or") {
        ++pos;
        Expression right;
        if (!And(&right, level + 1)) return false;
        Expression e;
        e.kind = Expression::Kind::kOr;
        e.pos = out->pos;
        e.children.push_back(std::move(*out));
        e.children.push_back(std::move(right));
        *out = std::move(e);
      }
      return true;
    }
    bool And(Expression* out, int level) {
      if (!Primary(out, level + 1)) return false;
      while (Peek() && Peek()->text == "and") {
        ++pos;
        Expression right;
        if (!Primary(&right, level + 1)) return false;
        Expression e;
        e.kind = Expression::Kind::kAnd;
        e.pos = out->pos;
        e.children.push_back(std::move(*out));
        e.children.push_back(std::move(right));
        *out = std::move(e);
      }
      return true;
    }
    bool Primary(Expression* out, int level) {
      if (level > kMaxNesting) {
        Fail(ColumnHere(), "rule is nested too deeply");
        return false;
      }
      const Token* t = Peek();
      if (!t) {
        Fail(ColumnHere(), "expected a proposition");
        return false;
      }
      if (t->text == "(") {
        ++pos;
        if (!Or(out, level + 1)) return false;
        if (!Peek() || Peek()->text != ")") {
          Fail(ColumnHere(), "expected ')'");
          return false;
        }
        ++pos;
        return true;
      }
      return Proposition(out, /*consequent=*/false, nullptr);
    }

    // `variable is [hedge…] term`; in a consequent only outputs are allowed and `any` is not.
    bool Proposition(Expression* out, bool consequent, Consequent* cons) {
      const System& system = reader->system_;
      const Token* t = Peek();
      if (!t) {
        Fail(ColumnHere(), consequent ? "expected an output variable" : "expected a proposition");
        return false;
      }
      const std::string name(t->text);
      const int var_column = t->column;
      int input = consequent ? -1 : system.FindInput(name);
      int output = system.FindOutput(name);
      if (input < 0 && output < 0) {
        std::vector<std::string> candidates;
        if (!consequent) {
          for (const Variable& v : system.inputs) candidates.push_back(v.name);
        }
        for (const Variable& v : system.outputs) candidates.push_back(v.name);
        const bool is_input = consequent && system.FindInput(name) >= 0;
        Fail(var_column, is_input
                             ? Quote(name) + " is an input; a consequent needs an output"
                             : "unknown variable " + Quote(name) + DidYouMean(name, candidates));
        return false;
      }
      ++pos;
      if (!Peek() || Peek()->text != "is") {
        Fail(ColumnHere(), "expected 'is' after " + Quote(name));
        return false;
      }
      ++pos;
      const Variable& var = input >= 0 ? system.inputs[input] : system.outputs[output];
      std::vector<Hedge> hedges;
      bool any = false;
      while (const Token* h = Peek()) {
        const HedgeName* found = nullptr;
        for (const HedgeName& hn : kHedges) {
          if (h->text == hn.name) found = &hn;
        }
        if (!found) break;
        ++pos;
        if (found->hedge == Hedge::kAny) {
          if (consequent) {
            Fail(h->column, "'any' cannot be used in a consequent");
            return false;
          }
          any = true;
          break;
        }
        hedges.push_back(found->hedge);
      }
      int term = -1;
      if (!any) {
        const Token* tt = Peek();
        if (!tt || tt->text == "and" || tt->text == "or" || tt->text == ")") {
          Fail(ColumnHere(), "expected a term of " + Quote(var.name));
          return false;
        }
        term = var.FindTerm(std::string(tt->text));
        if (term < 0) {
          std::vector<std::string> names;
          for (const Term& tm : var.terms) names.push_back(tm.name);
          Fail(tt->column, "variable " + Quote(var.name) + " has no term " + Quote(tt->text) +
                               DidYouMean(tt->text, names));
          return false;
        }
        ++pos;
      }
      const SourcePos at{line, var_column};
      if (consequent) {
        cons->output = output;
        cons->term = term;
        cons->hedges = std::move(hedges);
        cons->pos = at;
      } else {
        out->kind = Expression::Kind::kProposition;
        out->variable.output = input < 0;
        out->variable.index = input >= 0 ? input : output;
        out->term = term;
        if (any) hedges.push_back(Hedge::kAny);
        out->hedges = std::move(hedges);
        out->pos = at;
      }
      return true;
    }
  };

  void ResolveRules() {
    for (const PendingRule& p : pending_) {
      Rule& rule = system_.blocks[p.block].rules[p.rule];
      const std::vector<Token> tokens = Tokenize(p.text, p.pos.column, true);
      const int line = p.pos.line;
      if (tokens.empty() || tokens[0].text != "if") {
        Error(line, tokens.empty() ? p.pos.column : tokens[0].column, "expected 'if'");
        continue;
      }
      std::size_t then = 0, with = 0;
      for (std::size_t i = 1; i < tokens.size(); ++i) {
        if (tokens[i].text == "then" && then == 0) then = i;
        if (tokens[i].text == "with" && then != 0 && with == 0) with = i;
      }
      if (then == 0) {
        const Token& last = tokens.back();
        Error(line, last.column + static_cast<int>(last.text.size()), "expected 'then'");
        continue;
      }
      RuleParser ante{this, tokens, then, line};
      ante.pos = 1;
      if (then == 1) {
        Error(line, tokens[1].column, "expected a proposition before 'then'");
        continue;
      }
      if (!ante.Or(&rule.antecedent, 0)) continue;
      if (ante.pos < then) {
        Error(line, tokens[ante.pos].column,
              "expected 'and', 'or' or 'then', found " + Quote(tokens[ante.pos].text));
        continue;
      }
      const std::size_t cons_end = with ? with : tokens.size();
      RuleParser cons{this, tokens, cons_end, line};
      cons.pos = then + 1;
      bool ok = true;
      do {
        Consequent c;
        if (!cons.Proposition(nullptr, true, &c)) {
          ok = false;
          break;
        }
        rule.consequents.push_back(std::move(c));
        if (cons.Peek() && cons.Peek()->text == "and") {
          ++cons.pos;
          continue;
        }
        break;
      } while (true);
      if (!ok) continue;
      AccumulateConsequentHedges(rule);
      if (cons.pos < cons_end) {
        Error(line, tokens[cons.pos].column,
              "expected 'and' or 'with', found " + Quote(tokens[cons.pos].text));
        continue;
      }
      if (with) {
        if (with + 1 >= tokens.size()) {
          const Token& w = tokens[with];
          Error(line, w.column + 4, "expected a weight after 'with'");
          continue;
        }
        const auto weight = ParseNumber(tokens[with + 1].text);
        if (!weight) {
          Error(line, tokens[with + 1].column,
                "expected a number, found " + Quote(tokens[with + 1].text));
          continue;
        }
        if (with + 2 < tokens.size()) {
          Error(line, tokens[with + 2].column,
                "unexpected " + Quote(tokens[with + 2].text) + " after the weight");
          continue;
        }
        rule.weight = *weight;
      }
    }
  }

  void InferType() {
    bool integral = false, tsukamoto = false;
    for (const Variable& v : system_.outputs) {
      const DefuzzifierType d = v.defuzzifier.type;
      if (d != DefuzzifierType::kWeightedAverage && d != DefuzzifierType::kWeightedSum) {
        integral = true;
        continue;
      }
      if (v.defuzzifier.weighted == WeightedType::kTsukamoto) tsukamoto = true;
      if (v.defuzzifier.weighted == WeightedType::kAutomatic) {
        for (const Term& t : v.terms) {
          if (t.type != TermType::kConstant && t.type != TermType::kLinear &&
              t.type != TermType::kFunction)
            tsukamoto = true;
        }
      }
    }
    system_.type = integral    ? SystemType::kMamdani
                   : tsukamoto ? SystemType::kTsukamoto
                               : SystemType::kTakagiSugeno;
  }

  std::string_view text_;
  DiagnosticSink sink_;
  System system_;
  Section section_ = Section::kNone;
  std::vector<PendingRule> pending_;
};

}  // namespace

FllReadResult ReadFll(std::string_view text, const std::string& file_name) {
  return FllReader(text, file_name).Read();
}

void AccumulateConsequentHedges(Rule& rule) {
  // Conclusion k also receives the hedges of conclusion k-1 as the model holds them (which
  // already include those before it); hedges apply last to first.
  for (std::size_t k = 1; k < rule.consequents.size(); ++k) {
    const std::vector<Hedge>& earlier = rule.consequents[k - 1].hedges;
    std::vector<Hedge>& own = rule.consequents[k].hedges;
    own.insert(own.end(), earlier.begin(), earlier.end());
  }
}

bool SeparateConsequentHedges(Rule& rule) {
  for (std::size_t k = rule.consequents.size(); k-- > 1;) {
    const std::vector<Hedge>& earlier = rule.consequents[k - 1].hedges;
    std::vector<Hedge>& own = rule.consequents[k].hedges;
    if (own.size() < earlier.size() ||
        !std::equal(earlier.begin(), earlier.end(), own.end() - earlier.size())) {
      return false;
    }
    own.resize(own.size() - earlier.size());
  }
  return true;
}

}  // namespace terrafis::fis
