// IEC 61131-7 FCL reader and writer with fuzzylite 6's mapping of methods, norms and term
// classes (FclImporter/FclExporter), also reading the standard's own spellings.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "formats_internal.h"
#include "terrafis/fis/defuzzifier_types.h"
#include "terrafis/fis/fcl.h"
#include "terrafis/fis/term_types.h"

namespace terrafis::fis {
namespace {

using detail::EqualsIgnoreCase;
using detail::FormatDouble;
using detail::ParseDouble;

const std::vector<std::pair<const char*, TNorm>>& FclTNorms() {
  static const std::vector<std::pair<const char*, TNorm>> names = {
      {"NONE", TNorm::kNone},
      {"MIN", TNorm::kMinimum},
      {"PROD", TNorm::kAlgebraicProduct},
      {"BDIF", TNorm::kBoundedDifference},
      {"DPROD", TNorm::kDrasticProduct},
      {"EPROD", TNorm::kEinsteinProduct},
      {"HPROD", TNorm::kHamacherProduct},
      {"NMIN", TNorm::kNilpotentMinimum},
  };
  return names;
}
const std::vector<std::pair<const char*, SNorm>>& FclSNorms() {
  static const std::vector<std::pair<const char*, SNorm>> names = {
      {"NONE", SNorm::kNone},
      {"MAX", SNorm::kMaximum},
      {"ASUM", SNorm::kAlgebraicSum},
      {"BSUM", SNorm::kBoundedSum},
      {"NSUM", SNorm::kNormalizedSum},
      {"DSUM", SNorm::kDrasticSum},
      {"ESUM", SNorm::kEinsteinSum},
      {"HSUM", SNorm::kHamacherSum},
      {"NMAX", SNorm::kNilpotentMaximum},
  };
  return names;
}
const std::vector<std::pair<const char*, DefuzzifierType>>& FclDefuzzifiers() {
  static const std::vector<std::pair<const char*, DefuzzifierType>> names = [] {
    std::vector<std::pair<const char*, DefuzzifierType>> out;
    for (const DefuzzifierTypeInfo& info : DefuzzifierTypes())
      out.push_back({info.fcl_name, info.type});
    return out;
  }();
  return names;
}

template <typename T>
const char* CodeOf(const std::vector<std::pair<const char*, T>>& table, T value) {
  for (const auto& entry : table) {
    if (entry.second == value) return entry.first;
  }
  return nullptr;
}

bool IsWordStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool IsWordChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

class FclReader {
 public:
  FclReader(std::string_view text, std::string name) : text_(text), sink_(std::move(name), text) {
    line_starts_.push_back(0);
    for (std::size_t i = 0; i < text_.size(); ++i) {
      if (text_[i] == '\n') line_starts_.push_back(i + 1);
    }
  }

  ImportResult Read() {
    system_.name = "fcl";
    bool in_block = false, ended = false;
    while (true) {
      Skip(true);
      if (AtEnd()) break;
      const std::size_t start = pos_;
      const std::string word = Word();
      if (word.empty()) {
        Error(start, std::string("unexpected '") + text_[pos_] + "'");
        SkipStatement();
        continue;
      }
      const std::string upper = Upper(word);
      if (ended) {
        Error(start, upper == "FUNCTION_BLOCK" ? "only one FUNCTION_BLOCK per file can be read"
                                               : "text after END_FUNCTION_BLOCK");
        break;
      }
      if (upper == "FUNCTION_BLOCK") {
        in_block = true;
        system_.pos = Pos(start);
        Skip(false);
        const std::size_t name_start = pos_;
        const std::string name = Word();
        if (!name.empty()) {
          system_.name = name;
        } else if (!AtStatementEnd()) {
          Error(name_start, "expected the function block's name");
        }
        SkipStatement();
        continue;
      }
      if (!in_block) {
        Error(start, "expected FUNCTION_BLOCK, found '" + word + "'");
        SkipStatement();
        continue;
      }
      if (upper == "END_FUNCTION_BLOCK") {
        ended = true;
        SkipStatement();
      } else if (upper == "VAR_INPUT" || upper == "VAR_OUTPUT") {
        ReadVarBlock(upper == "VAR_OUTPUT");
      } else if (upper == "FUZZIFY" || upper == "DEFUZZIFY") {
        ReadVariableBlock(upper == "DEFUZZIFY", start);
      } else if (upper == "RULEBLOCK") {
        ReadRuleBlock(start);
      } else if (upper == "OPTION") {
        sink_.Warning(Pos(start), "ignoring OPTION block");
        SkipTo("END_OPTION");
      } else {
        Error(start, "unknown block '" + word +
                         "'; expected VAR_INPUT, VAR_OUTPUT, FUZZIFY, DEFUZZIFY or RULEBLOCK");
        SkipStatement();
      }
    }
    if (!sink_.has_errors() && !in_block) Error(0, "no FUNCTION_BLOCK in the file");
    if (in_block && !ended && !sink_.has_errors()) {
      Error(text_.size(), "missing END_FUNCTION_BLOCK");
    }
    Finish();
    ImportResult result;
    result.ok = !sink_.has_errors();
    result.model.source_name = sink_.file();
    result.model.systems.push_back(std::move(system_));
    result.diagnostics = sink_.Take();
    return result;
  }

 private:
  struct PendingRule {
    std::size_t block;
    std::size_t offset;
    std::string text;
  };
  struct PendingAccu {
    std::size_t block;
    SNorm norm;
  };

  // ---- scanning ----
  bool AtEnd() const { return pos_ >= text_.size(); }
  char Peek(std::size_t ahead = 0) const {
    return pos_ + ahead < text_.size() ? text_[pos_ + ahead] : '\0';
  }

  // Skips spaces and comments (`//`, `#`, `%` to the end of the line; `(* … *)`); newlines too
  // when `newlines`.
  void Skip(bool newlines) {
    while (!AtEnd()) {
      const char c = Peek();
      if (c == '\n') {
        if (!newlines) return;
        ++pos_;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        ++pos_;
      } else if ((c == '/' && Peek(1) == '/') || c == '#' || c == '%') {
        while (!AtEnd() && Peek() != '\n') ++pos_;
      } else if (c == '(' && Peek(1) == '*') {
        const std::size_t close = text_.find("*)", pos_ + 2);
        if (close == std::string_view::npos) {
          Error(pos_, "unterminated comment");
          pos_ = text_.size();
        } else {
          pos_ = close + 2;
        }
      } else {
        return;
      }
    }
  }

  std::string Word() {
    if (AtEnd() || !IsWordStart(Peek())) return {};
    const std::size_t start = pos_;
    while (!AtEnd() && (IsWordChar(Peek()) || (Peek() == '.' && IsWordChar(Peek(1))))) ++pos_;
    return std::string(text_.substr(start, pos_ - start));
  }

  static std::string Upper(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return out;
  }

  bool AtStatementEnd() {
    Skip(false);
    return AtEnd() || Peek() == '\n' || Peek() == ';';
  }

  // Ends a statement: an optional ';' then the end of the line (fuzzylite writes neither always).
  bool EndStatement() {
    Skip(false);
    if (!AtEnd() && Peek() == ';') {
      ++pos_;
      return true;
    }
    if (AtEnd() || Peek() == '\n') return true;
    Error(pos_, std::string("expected ';', found '") + Peek() + "'");
    SkipStatement();
    return false;
  }

  void SkipStatement() {
    while (!AtEnd() && Peek() != ';' && Peek() != '\n') ++pos_;
    if (!AtEnd() && Peek() == ';') ++pos_;
  }

  void SkipTo(std::string_view keyword) {
    while (true) {
      Skip(true);
      if (AtEnd()) return;
      const std::string word = Word();
      if (word.empty()) {
        ++pos_;
      } else if (EqualsIgnoreCase(word, keyword)) {
        SkipStatement();
        return;
      }
    }
  }

  bool Expect(std::string_view punct) {
    Skip(false);
    if (text_.substr(pos_, punct.size()) == punct) {
      pos_ += punct.size();
      return true;
    }
    Error(pos_, "expected '" + std::string(punct) + "'" + Found());
    SkipStatement();
    return false;
  }

  std::string Found() {
    if (AtEnd()) return " at the end of the file";
    if (Peek() == '\n') return " at the end of the line";
    std::size_t end = pos_;
    while (end < text_.size() && !std::isspace(static_cast<unsigned char>(text_[end])) &&
           end - pos_ < 20)
      ++end;
    return ", found '" + std::string(text_.substr(pos_, std::max<std::size_t>(end - pos_, 1))) +
           "'";
  }

  bool Number(double* value) {
    Skip(false);
    const std::size_t start = pos_;
    std::size_t end = pos_;
    if (end < text_.size() && (text_[end] == '+' || text_[end] == '-')) ++end;
    while (end < text_.size() &&
           (std::isalnum(static_cast<unsigned char>(text_[end])) ||
            (text_[end] == '.' && end + 1 < text_.size() && text_[end + 1] != '.') ||
            ((text_[end] == '+' || text_[end] == '-') &&
             (text_[end - 1] == 'e' || text_[end - 1] == 'E'))))
      ++end;
    if (end > start && ParseDouble(text_.substr(start, end - start), value)) {
      pos_ = end;
      return true;
    }
    Error(start, "expected a number" + Found());
    SkipStatement();
    return false;
  }

  SourcePos Pos(std::size_t offset) const {
    std::size_t line = 0, lo = 0, hi = line_starts_.size();
    while (hi - lo > 1) {  // the last line start at or before `offset`
      const std::size_t mid = (lo + hi) / 2;
      if (line_starts_[mid] <= offset) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    line = lo;
    return SourcePos{static_cast<int>(line + 1), static_cast<int>(offset - line_starts_[line] + 1)};
  }

  void Error(std::size_t offset, std::string message) {
    sink_.Error(Pos(std::min(offset, text_.size())), std::move(message));
  }

  // ---- blocks ----
  void ReadVarBlock(bool output) {
    Skip(false);
    if (Peek() == ';') ++pos_;
    while (true) {
      Skip(true);
      if (AtEnd()) {
        Error(pos_, "missing END_VAR");
        return;
      }
      const std::size_t start = pos_;
      const std::string name = Word();
      if (name.empty()) {
        Error(start, "expected a variable name" + Found());
        SkipStatement();
        continue;
      }
      if (EqualsIgnoreCase(name, "END_VAR")) {
        SkipStatement();
        return;
      }
      if (system_.FindInput(name) >= 0 || system_.FindOutput(name) >= 0) {
        Error(start, "duplicate variable '" + name + "'");
      }
      Variable variable;
      variable.name = name;
      variable.pos = Pos(start);
      variable.min = std::numeric_limits<double>::quiet_NaN();
      variable.max = std::numeric_limits<double>::quiet_NaN();
      if (!Expect(":")) continue;
      Skip(false);
      const std::size_t type_start = pos_;
      const std::string type = Word();
      if (type.empty()) {
        Error(type_start, "expected the variable's type (REAL)" + Found());
        SkipStatement();
        continue;
      }
      SkipStatement();  // IEC allows more after the type (an initial value); it has no meaning here
      (output ? system_.outputs : system_.inputs).push_back(std::move(variable));
    }
  }

  Variable* FindDeclared(bool output, const std::string& name, std::size_t at) {
    auto& list = output ? system_.outputs : system_.inputs;
    for (Variable& v : list) {
      if (v.name == name) return &v;
    }
    std::vector<std::string> names;
    for (const Variable& v : list) names.push_back(v.name);
    const std::string guess = ClosestMatch(name, names);
    Error(at, std::string(output ? "output" : "input") + " '" + name + "' is not declared in " +
                  (output ? "VAR_OUTPUT" : "VAR_INPUT") +
                  (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
    return nullptr;
  }

  void ReadVariableBlock(bool output, std::size_t block_start) {
    const char* closing = output ? "END_DEFUZZIFY" : "END_FUZZIFY";
    Skip(false);
    const std::size_t name_start = pos_;
    const std::string name = Word();
    Variable* variable = nullptr;
    if (name.empty()) {
      Error(name_start, std::string("expected the variable's name after ") +
                            (output ? "DEFUZZIFY" : "FUZZIFY"));
    } else {
      variable = FindDeclared(output, name, name_start);
    }
    SkipStatement();
    Variable scratch;  // statements of an unknown variable are still checked
    if (variable == nullptr) variable = &scratch;
    bool has_method = false;
    while (true) {
      Skip(true);
      if (AtEnd()) {
        Error(block_start, std::string("missing ") + closing);
        return;
      }
      const std::size_t start = pos_;
      const std::string word = Word();
      const std::string key = Upper(word);
      if (key == closing) {
        SkipStatement();
        break;
      }
      if (key == "TERM") {
        ReadTerm(variable);
      } else if (key == "RANGE") {
        ReadRange(variable);
      } else if (key == "ENABLED") {
        bool flag = true;
        if (ReadBool(&flag)) variable->enabled = flag;
      } else if (output && key == "METHOD") {
        if (Expect(":")) {
          const std::optional<DefuzzifierType> type =
              ReadCode(FclDefuzzifiers(), "METHOD", &detail::DefuzzifierFromFuzzylite);
          if (type) {
            has_method = true;
            variable->defuzzifier.type = *type;
            // fuzzylite's default sample count: FCL has none of its own.
            variable->defuzzifier.resolution = detail::IsIntegral(*type) ? 100 : 0;
            variable->defuzzifier.weighted = WeightedType::kAutomatic;
            EndStatement();
          }
        }
      } else if (output && key == "ACCU") {
        if (Expect(":")) {
          const std::optional<SNorm> norm =
              ReadCode(FclSNorms(), "ACCU", &detail::SNormFromFuzzylite);
          if (norm) {
            variable->aggregation = *norm;
            accu_set_.push_back(variable->name);
            EndStatement();
          }
        }
      } else if (output && key == "DEFAULT") {
        ReadDefault(variable);
      } else if (output && key == "LOCK") {
        ReadLock(variable);
      } else {
        Error(start, (word.empty() ? std::string("unexpected text") : "unexpected '" + word + "'") +
                         " in " + (output ? "DEFUZZIFY" : "FUZZIFY"));
        SkipStatement();
      }
    }
    if (output && variable != &scratch && !has_method) {
      Error(block_start, "DEFUZZIFY " + variable->name + " has no METHOD");
    }
  }

  template <typename T, typename Fallback>
  std::optional<T> ReadCode(const std::vector<std::pair<const char*, T>>& table, const char* what,
                            Fallback fallback) {
    Skip(false);
    const std::size_t start = pos_;
    const std::string word = Word();
    for (const auto& entry : table) {
      if (EqualsIgnoreCase(word, entry.first)) return entry.second;
    }
    // fuzzylite also reads its own class names here ("UnboundedSum").
    if (!word.empty()) {
      if (const std::optional<T> value = fallback(word)) return value;
    }
    std::vector<std::string> names;
    for (const auto& entry : table) names.emplace_back(entry.first);
    const std::string guess = word.empty() ? "" : ClosestMatch(Upper(word), names);
    Error(start, std::string("unknown ") + what + " '" + word + "'" +
                     (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
    SkipStatement();
    return std::nullopt;
  }

  bool ReadBool(bool* flag) {
    if (!Expect(":")) return false;
    Skip(false);
    const std::size_t start = pos_;
    const std::string word = Upper(Word());
    if (word != "TRUE" && word != "FALSE") {
      Error(start, "expected TRUE or FALSE");
      SkipStatement();
      return false;
    }
    *flag = word == "TRUE";
    return EndStatement();
  }

  void ReadRange(Variable* variable) {
    const std::size_t start = pos_;
    if (!Expect(":=") || !Expect("(")) return;
    double lo = 0, hi = 0;
    if (!Number(&lo) || !Expect("..") || !Number(&hi) || !Expect(")")) return;
    if (!(lo <= hi)) {
      Error(start, "the range's minimum " + FormatDouble(lo) + " is above its maximum " +
                       FormatDouble(hi));
      SkipStatement();
      return;
    }
    variable->min = lo;
    variable->max = hi;
    EndStatement();
  }

  void ReadDefault(Variable* variable) {
    if (!Expect(":=")) return;
    double value = 0;
    if (!Number(&value)) return;
    variable->default_value = value;
    Skip(false);
    if (Peek() == '|') {
      ++pos_;
      Skip(false);
      const std::size_t start = pos_;
      if (Upper(Word()) != "NC") {
        Error(start, "expected NC (keep the previous value) after '|'");
        SkipStatement();
        return;
      }
      variable->lock_previous = true;
    }
    EndStatement();
  }

  void ReadLock(Variable* variable) {
    if (!Expect(":")) return;
    bool previous = false, range = false;
    while (true) {
      Skip(false);
      const std::size_t start = pos_;
      const std::string flag = Upper(Word());
      if (flag == "PREVIOUS") {
        previous = true;
      } else if (flag == "RANGE") {
        range = true;
      } else {
        Error(start, "expected PREVIOUS or RANGE");
        SkipStatement();
        return;
      }
      Skip(false);
      if (Peek() != '|') break;
      ++pos_;
    }
    // As fuzzylite: LOCK sets both flags.
    variable->lock_previous = previous;
    variable->clamp = range;
    EndStatement();
  }

  void ReadTerm(Variable* variable) {
    Skip(false);
    const std::size_t start = pos_;
    Term term;
    term.name = Word();
    term.pos = Pos(start);
    if (term.name.empty()) {
      Error(start, "expected the term's name" + Found());
      SkipStatement();
      return;
    }
    if (!Expect(":=")) return;
    Skip(false);
    const std::size_t def_start = pos_;
    if (Peek() == '(') {
      // IEC points: (x1, y1) (x2, y2) …
      term.type = TermType::kDiscrete;
      while (true) {
        Skip(true);
        if (Peek() != '(') break;
        ++pos_;
        double x = 0, y = 0;
        if (!Number(&x) || !Expect(",") || !Number(&y) || !Expect(")")) return;
        term.params.push_back(x);
        term.params.push_back(y);
        Skip(false);
        if (Peek() == ',') ++pos_;
      }
    } else if (!IsWordStart(Peek())) {
      double value = 0;
      if (!Number(&value)) return;  // IEC singleton
      term.type = TermType::kConstant;
      term.params.push_back(value);
    } else {
      const std::string class_name = Word();
      const std::optional<TermType> type = detail::TermTypeFromFuzzyliteClass(class_name);
      if (!type) {
        std::vector<std::string> names;
        for (const TermTypeInfo& info : TermTypes()) {
          if (info.fuzzylite_class != nullptr) names.emplace_back(info.fuzzylite_class);
        }
        const std::string guess = ClosestMatch(class_name, names);
        Error(def_start, "unknown term type '" + class_name + "'" +
                             (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
        SkipStatement();
        return;
      }
      term.type = *type;
      if (term.type == TermType::kFunction) {
        Skip(false);
        const std::size_t formula_start = pos_;
        while (!AtEnd() && Peek() != ';' && Peek() != '\n') ++pos_;
        std::string_view formula = text_.substr(formula_start, pos_ - formula_start);
        while (!formula.empty() && std::isspace(static_cast<unsigned char>(formula.back()))) {
          formula.remove_suffix(1);
        }
        term.formula = std::string(formula);
        if (term.formula.empty()) {
          Error(formula_start, "function term '" + term.name + "' has no formula");
          return;
        }
      } else {
        std::vector<double> values;
        while (!AtStatementEnd()) {
          double value = 0;
          if (!Number(&value)) return;
          values.push_back(value);
        }
        const int count = ParameterCount(term.type);
        std::size_t base = values.size();
        if (count >= 0) {
          if (values.size() == static_cast<std::size_t>(count) + 1) {
            base = count;
            term.height = values.back();
          } else if (values.size() != static_cast<std::size_t>(count)) {
            Error(def_start, "'" + class_name + "' takes " + std::to_string(count) +
                                 " parameters, found " + std::to_string(values.size()));
            SkipStatement();
            return;
          }
        } else if (term.type == TermType::kDiscrete && values.size() % 2) {
          base = values.size() - 1;
          term.height = values.back();
        }
        values.resize(base);
        term.params = std::move(values);
      }
    }
    if (term.type == TermType::kDiscrete && term.params.size() < 2) {
      Error(def_start, "discrete term '" + term.name + "' needs at least one point");
    }
    if (!EndStatement()) return;
    // fuzzylite's FCL importer keeps later terms of a name, but rules reach the first: ignored
    // here, with a warning each.
    if (variable->FindTerm(term.name) >= 0) {
      sink_.Warning(term.pos, "duplicate term '" + term.name + "' in '" + variable->name +
                                  "'; this one is ignored (rules naming it use the first, as in "
                                  "fuzzylite)");
      return;
    }
    variable->terms.push_back(std::move(term));
  }

  void ReadRuleBlock(std::size_t block_start) {
    RuleBlock block;
    block.pos = Pos(block_start);
    // fuzzylite leaves the operators a block does not name unset.
    block.conjunction = TNorm::kNone;
    block.disjunction = SNorm::kNone;
    block.implication = TNorm::kNone;
    Skip(false);
    block.name = Word();
    SkipStatement();
    const std::size_t index = system_.blocks.size();
    while (true) {
      Skip(true);
      if (AtEnd()) {
        Error(block_start, "missing END_RULEBLOCK");
        break;
      }
      const std::size_t start = pos_;
      const std::string word = Word();
      const std::string key = Upper(word);
      if (key == "END_RULEBLOCK") {
        SkipStatement();
        break;
      }
      if (key == "AND" || key == "ACT") {
        if (!Expect(":")) continue;
        const std::optional<TNorm> norm =
            ReadCode(FclTNorms(), key.c_str(), &detail::TNormFromFuzzylite);
        if (!norm) continue;
        (key == "AND" ? block.conjunction : block.implication) = *norm;
        EndStatement();
      } else if (key == "OR" || key == "ACCU") {
        if (!Expect(":")) continue;
        const std::optional<SNorm> norm =
            ReadCode(FclSNorms(), key.c_str(), &detail::SNormFromFuzzylite);
        if (!norm) continue;
        if (key == "OR") {
          block.disjunction = *norm;
        } else {
          accus_.push_back({index, *norm});  // IEC: ACCU belongs to the rule block
        }
        EndStatement();
      } else if (key == "ENABLED") {
        bool flag = true;
        if (ReadBool(&flag)) block.enabled = flag;
      } else if (key == "RULE") {
        ReadRule(index);
      } else {
        Error(start, (word.empty() ? std::string("unexpected text") : "unexpected '" + word + "'") +
                         " in RULEBLOCK");
        SkipStatement();
      }
    }
    system_.blocks.push_back(std::move(block));
  }

  void ReadRule(std::size_t block) {
    // RULE [n] : text — the text runs to ';' or to the end of a line that does not end in an
    // operator or an open parenthesis.
    Skip(false);
    while (!AtEnd() && Peek() != ':' && Peek() != '\n' && Peek() != ';') ++pos_;
    if (!Expect(":")) return;
    Skip(false);
    const std::size_t start = pos_;
    int depth = 0;
    while (!AtEnd() && Peek() != ';') {
      const char c = Peek();
      if (c == '(' && Peek(1) != '*') ++depth;
      if (c == ')') --depth;
      if (c == '\n') {
        std::string_view so_far = text_.substr(start, pos_ - start);
        while (!so_far.empty() && std::isspace(static_cast<unsigned char>(so_far.back()))) {
          so_far.remove_suffix(1);
        }
        std::size_t w = so_far.size();
        while (w > 0 && IsWordChar(so_far[w - 1])) --w;
        const std::string last = Upper(so_far.substr(w));
        const bool continues = depth > 0 || (!so_far.empty() && so_far.back() == ',') ||
                               last == "AND" || last == "OR" || last == "THEN" || last == "IF" ||
                               last == "IS" || last == "NOT" || last == "WITH";
        if (!continues) break;
      }
      ++pos_;
    }
    std::string text(text_.substr(start, pos_ - start));
    // Comments inside the rule text (to the end of a line) are not part of the rule.
    for (std::size_t i = 0; i < text.size(); ++i) {
      if ((text[i] == '/' && i + 1 < text.size() && text[i + 1] == '/') || text[i] == '#') {
        std::size_t end = text.find('\n', i);
        if (end == std::string::npos) end = text.size();
        for (std::size_t j = i; j < end; ++j) text[j] = ' ';
      }
    }
    if (!AtEnd() && Peek() == ';') ++pos_;
    rules_.push_back({block, start, std::move(text)});
  }

  void Finish() {
    // Ranges the file left out: the extent of the terms' points, as the standard implies.
    for (auto* list : {&system_.inputs, &system_.outputs}) {
      for (Variable& v : *list) {
        if (!std::isnan(v.min)) continue;
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (const Term& t : v.terms) {
          if (TermTypeOf(t.type).points) {
            for (double p : t.params) {
              lo = std::min(lo, p);
              hi = std::max(hi, p);
            }
          } else if (t.type == TermType::kDiscrete) {
            for (std::size_t i = 0; i < t.params.size(); i += 2) {
              lo = std::min(lo, t.params[i]);
              hi = std::max(hi, t.params[i]);
            }
          } else if (t.type == TermType::kConstant) {
            lo = std::min(lo, t.params[0]);
            hi = std::max(hi, t.params[0]);
          }
        }
        if (lo <= hi && std::isfinite(lo) && std::isfinite(hi)) {
          v.min = lo;
          v.max = hi;
          sink_.Warning(v.pos, "'" + v.name + "' has no RANGE; using (" + FormatDouble(lo) +
                                   " .. " + FormatDouble(hi) + "), the extent of its terms");
        } else {
          sink_.Error(v.pos, "'" + v.name + "' needs a RANGE := (min .. max)");
          v.min = 0;
          v.max = 1;
        }
      }
    }
    for (const Variable& v : system_.outputs) {
      for (const Term& t : v.terms) {
        if (t.type == TermType::kLinear && t.params.size() != system_.inputs.size() + 1) {
          sink_.Error(t.pos, "linear term '" + t.name + "' needs " +
                                 std::to_string(system_.inputs.size() + 1) +
                                 " coefficients (one per input and a constant), found " +
                                 std::to_string(t.params.size()));
        }
      }
    }
    if (sink_.has_errors()) return;
    for (const PendingRule& pending : rules_) {
      Rule rule;
      std::string why;
      std::size_t offset = 0;
      rule.pos = Pos(pending.offset);
      if (!detail::ParseFuzzyliteRule(pending.text, system_, &rule, &why, &offset)) {
        Error(pending.offset + offset, why);
        continue;
      }
      rule.antecedent.pos = rule.pos;
      detail::AccumulateConsequentHedges(&rule.consequents);
      rule.text = detail::RuleText(system_, rule);
      system_.blocks[pending.block].rules.push_back(std::move(rule));
    }
    for (const PendingAccu& accu : accus_) {
      for (const Rule& rule : system_.blocks[accu.block].rules) {
        for (const Consequent& c : rule.consequents)
          system_.outputs[c.output].aggregation = accu.norm;
      }
    }
    // An output that no ACCU names has no aggregation in fuzzylite.
    for (Variable& v : system_.outputs) {
      bool named = std::find(accu_set_.begin(), accu_set_.end(), v.name) != accu_set_.end();
      for (const PendingAccu& accu : accus_) {
        for (const Rule& rule : system_.blocks[accu.block].rules) {
          for (const Consequent& c : rule.consequents) {
            named = named || system_.outputs[c.output].name == v.name;
          }
        }
      }
      if (!named) v.aggregation = SNorm::kNone;
    }
  }

  std::string_view text_;
  DiagnosticSink sink_;
  std::vector<std::size_t> line_starts_;
  std::size_t pos_ = 0;
  System system_;
  std::vector<PendingRule> rules_;
  std::vector<PendingAccu> accus_;
  std::vector<std::string> accu_set_;
};

}  // namespace

ImportResult ReadFcl(std::string_view text, std::string name) {
  return FclReader(text, std::move(name)).Read();
}

WriteResult WriteFcl(const Model& model, const WriteOptions& options) {
  WriteResult result;
  std::string& why = result.error;
  if (!options.IsValid(&why)) return result;
  if (model.systems.size() != 1) {
    why = "an FCL file holds one function block, but the model has " +
          std::to_string(model.systems.size()) + " systems (write each system to its own file)";
    return result;
  }
  const System& system = model.systems.front();
  if (!detail::CheckNames(system, &why)) return result;

  std::string out = "FUNCTION_BLOCK " + system.name + "\n\nVAR_INPUT\n";
  for (const Variable& v : system.inputs) out += "  " + v.name + " : REAL;\n";
  out += "END_VAR\n\nVAR_OUTPUT\n";
  for (const Variable& v : system.outputs) out += "  " + v.name + " : REAL;\n";
  out += "END_VAR\n";

  auto write_terms = [&](const Variable& v, bool output) {
    for (const Term& term : v.terms) {
      detail::FuzzyliteTerm fl;
      std::string term_why;
      if (!detail::ToFuzzyliteTerm(term, &fl, &term_why)) {
        why = detail::Where(system, v, output) + ": " + term_why;
        return false;
      }
      out += "  TERM " + term.name + " := ";
      if (fl.type == TermType::kDiscrete && fl.height == 1.0) {
        for (std::size_t i = 0; i + 1 < fl.params.size(); i += 2) {
          if (i) out += ' ';
          out += '(' + FormatDouble(fl.params[i]) + ", " + FormatDouble(fl.params[i + 1]) + ')';
        }
      } else if (fl.type == TermType::kConstant) {
        out += FormatDouble(fl.params[0]);
      } else {
        if (fl.type == TermType::kFunction &&
            (fl.formula.find_first_of(";#:=") != std::string::npos ||
             fl.formula.find("//") != std::string::npos ||
             fl.formula.find("(*") != std::string::npos)) {
          why = detail::Where(system, v, output) + ": the formula of term '" + term.name +
                "' holds characters an FCL term cannot carry";
          return false;
        }
        out += std::string(detail::FuzzyliteClass(fl.type)) + ' ' + detail::FuzzyliteParameters(fl);
      }
      out += ";\n";
    }
    return true;
  };

  for (const Variable& v : system.inputs) {
    if (v.clamp) {
      why = detail::Where(system, v, false) + ": FCL cannot lock an input's range";
      return result;
    }
    out += "\nFUZZIFY " + v.name + '\n';
    if (!v.enabled) out += "  ENABLED : FALSE;\n";
    out += "  RANGE := (" + FormatDouble(v.min) + " .. " + FormatDouble(v.max) + ");\n";
    if (!write_terms(v, false)) return result;
    out += "END_FUZZIFY\n";
  }
  for (const Variable& v : system.outputs) {
    out += "\nDEFUZZIFY " + v.name + '\n';
    if (!v.enabled) out += "  ENABLED : FALSE;\n";
    out += "  RANGE := (" + FormatDouble(v.min) + " .. " + FormatDouble(v.max) + ");\n";
    if (!write_terms(v, true)) return result;
    if (detail::IsIntegral(v.defuzzifier.type)) {
      const int resolution = detail::WrittenResolution(system, v, options, &why);
      if (resolution == 0) return result;
      if (resolution != 100) {
        why = detail::Where(system, v, true) + ": resolution " + std::to_string(resolution) +
              " cannot be written; FCL has no sample count and readers use 100";
        return result;
      }
    } else if (!detail::WeightedTypeIsInferred(v)) {
      why = detail::Where(system, v, true) + ": the " +
            detail::FuzzyliteName(v.defuzzifier.weighted) +
            " type of the weighted defuzzifier is not what its terms imply, and FCL cannot name it";
      return result;
    }
    out += std::string("  METHOD : ") + CodeOf(FclDefuzzifiers(), v.defuzzifier.type) + ";\n";
    if (v.aggregation == SNorm::kUnboundedSum) {
      out += "  ACCU : UnboundedSum;\n";  // fuzzylite's class name: FCL has no code for it
    } else if (v.aggregation != SNorm::kNone) {
      out += std::string("  ACCU : ") + CodeOf(FclSNorms(), v.aggregation) + ";\n";
    }
    // LOCK sets both flags in fuzzylite, so it comes before DEFAULT's `| NC`.
    if (v.clamp) out += "  LOCK : RANGE;\n";
    out +=
        "  DEFAULT := " + FormatDouble(v.default_value) + (v.lock_previous ? " | NC" : "") + ";\n";
    out += "END_DEFUZZIFY\n";
  }
  for (const RuleBlock& block : system.blocks) {
    out += "\nRULEBLOCK " + block.name + '\n';
    if (!block.enabled) out += "  ENABLED : FALSE;\n";
    if (block.conjunction != TNorm::kNone) {
      out += std::string("  AND : ") + CodeOf(FclTNorms(), block.conjunction) + ";\n";
    }
    if (block.disjunction != SNorm::kNone) {
      if (block.disjunction == SNorm::kUnboundedSum) {
        out += "  OR : UnboundedSum;\n";
      } else {
        out += std::string("  OR : ") + CodeOf(FclSNorms(), block.disjunction) + ";\n";
      }
    }
    if (block.implication != TNorm::kNone) {
      out += std::string("  ACT : ") + CodeOf(FclTNorms(), block.implication) + ";\n";
    }
    for (std::size_t i = 0; i < block.rules.size(); ++i) {
      std::string text, rule_why;
      if (!detail::FormatFuzzyliteRule(system, block, block.rules[i], &text, &rule_why)) {
        why = detail::Where(system) + ", rule block '" + block.name + "': " + rule_why;
        return result;
      }
      out += "  RULE " + std::to_string(i + 1) + " : " + text + ";\n";
    }
    out += "END_RULEBLOCK\n";
  }
  out += "\nEND_FUNCTION_BLOCK\n";
  result.ok = true;
  result.text = std::move(out);
  return result;
}

}  // namespace terrafis::fis
