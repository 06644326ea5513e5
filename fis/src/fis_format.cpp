// MATLAB/Octave `.fis` reader and writer with fuzzylite 6's mapping of names, parameter orders
// and hedge codes (FisImporter/FisExporter), so that a file either program wrote reads the same.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include "formats_internal.h"
#include "terrafis/fis/defuzzifier_types.h"
#include "terrafis/fis/matlab_fis.h"
#include "terrafis/fis/term_types.h"

namespace terrafis::fis {
namespace {

using detail::FormatDouble;
using detail::ParseDouble;

// MATLAB's membership functions and fuzzylite's additions, with the permutation from the .fis
// parameter order to the model's (model[i] = fis[order[i]]).
struct FisType {
  const char* name;
  TermType type;
  std::vector<int> order;  // empty: same order
};
const std::vector<FisType>& FisTypes() {
  static const std::vector<FisType> types = [] {
    std::vector<FisType> out;
    for (const TermTypeInfo& info : TermTypes()) {
      if (info.matlab_name == nullptr) continue;
      FisType t{info.matlab_name, info.type, {}};
      for (const char* d = info.matlab_order; *d != '\0'; ++d) t.order.push_back(*d - '0');
      out.push_back(std::move(t));
    }
    return out;
  }();
  return types;
}

const std::vector<std::pair<const char*, TNorm>>& FisTNorms() {
  static const std::vector<std::pair<const char*, TNorm>> names = {
      {"min", TNorm::kMinimum},
      {"prod", TNorm::kAlgebraicProduct},
      {"bounded_difference", TNorm::kBoundedDifference},
      {"drastic_product", TNorm::kDrasticProduct},
      {"einstein_product", TNorm::kEinsteinProduct},
      {"hamacher_product", TNorm::kHamacherProduct},
      {"nilpotent_minimum", TNorm::kNilpotentMinimum},
  };
  return names;
}
const std::vector<std::pair<const char*, SNorm>>& FisSNorms() {
  static const std::vector<std::pair<const char*, SNorm>> names = {
      {"max", SNorm::kMaximum},
      {"probor", SNorm::kAlgebraicSum},
      {"bounded_sum", SNorm::kBoundedSum},
      {"normalized_sum", SNorm::kNormalizedSum},
      {"drastic_sum", SNorm::kDrasticSum},
      {"einstein_sum", SNorm::kEinsteinSum},
      {"hamacher_sum", SNorm::kHamacherSum},
      {"nilpotent_maximum", SNorm::kNilpotentMaximum},
      {"sum", SNorm::kUnboundedSum},
  };
  return names;
}
const std::vector<std::pair<const char*, DefuzzifierType>>& FisDefuzzifiers() {
  static const std::vector<std::pair<const char*, DefuzzifierType>> names = [] {
    std::vector<std::pair<const char*, DefuzzifierType>> out;
    for (const DefuzzifierTypeInfo& info : DefuzzifierTypes())
      out.push_back({info.matlab_name, info.type});
    return out;
  }();
  return names;
}

template <typename T>
std::vector<std::string> Names(const std::vector<std::pair<const char*, T>>& table) {
  std::vector<std::string> out;
  for (const auto& entry : table) out.emplace_back(entry.first);
  return out;
}

template <typename T>
const char* NameOf(const std::vector<std::pair<const char*, T>>& table, T value) {
  for (const auto& entry : table) {
    if (entry.second == value) return entry.first;
  }
  return nullptr;
}

// The hedge codes of fuzzylite's .fis rules: the fraction of a term index names a hedge, the
// sign a negation.
struct HedgeCode {
  double fraction;
  std::vector<Hedge> hedges;
};
const std::vector<HedgeCode>& HedgeCodes() {
  static const std::vector<HedgeCode> codes = {
      {0.01, {Hedge::kSeldom}},   {0.05, {Hedge::kSomewhat}},          {0.2, {Hedge::kVery}},
      {0.3, {Hedge::kExtremely}}, {0.4, {Hedge::kVery, Hedge::kVery}}, {0.99, {Hedge::kAny}},
  };
  return codes;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::string Unquote(std::string_view s) {
  std::string out;
  for (char c : Trim(s)) {
    if (c != '\'' && c != '"') out += c;
  }
  return std::string(Trim(out));
}

std::vector<std::string_view> SplitWords(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (std::isspace(static_cast<unsigned char>(s[i])) || s[i] == ',')) ++i;
    std::size_t j = i;
    while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j])) && s[j] != ',') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

class FisReader {
 public:
  FisReader(std::string_view text, std::string name) : text_(text), sink_(std::move(name), text) {}

  ImportResult Read() {
    SplitLines();
    System system;
    system.name = "fis";
    std::optional<std::string> and_method, or_method, imp_method, agg_method, defuzz_method;
    SourcePos defuzz_pos, agg_pos;
    enum class Section { kNone, kSystem, kInput, kOutput, kRules } section = Section::kNone;
    Variable* variable = nullptr;
    std::vector<PendingRule> rules;
    bool saw_system = false;

    for (const Line& line : lines_) {
      const std::string_view body = line.body;
      if (body.empty()) continue;
      if (body.front() == '[') {
        const std::size_t close = body.find(']');
        const std::string_view title =
            body.substr(1, close == std::string_view::npos ? std::string_view::npos : close - 1);
        variable = nullptr;
        if (title == "System") {
          section = Section::kSystem;
          saw_system = true;
        } else if (title.substr(0, 5) == "Input") {
          section = Section::kInput;
          system.inputs.emplace_back();
          variable = &system.inputs.back();
          variable->pos = Pos(line, 0);
        } else if (title.substr(0, 6) == "Output") {
          section = Section::kOutput;
          system.outputs.emplace_back();
          variable = &system.outputs.back();
          variable->pos = Pos(line, 0);
        } else if (title == "Rules") {
          section = Section::kRules;
        } else {
          sink_.Error(Pos(line, 0), "unknown section '" + std::string(body) +
                                        "'; expected [System], [InputN], [OutputN] or [Rules]");
          section = Section::kNone;
        }
        continue;
      }
      if (section == Section::kNone) {
        sink_.Error(Pos(line, 0), "this line belongs to no section");
        continue;
      }
      if (section == Section::kRules) {
        rules.push_back({line});
        continue;
      }
      const std::size_t eq = body.find('=');
      if (eq == std::string_view::npos) {
        sink_.Error(Pos(line, 0), "expected 'key=value'");
        continue;
      }
      const std::string key(Trim(body.substr(0, eq)));
      const std::string_view raw_value = body.substr(eq + 1);
      const std::size_t value_column = eq + 1 + (raw_value.size() - TrimLeft(raw_value).size());
      const std::string value = Unquote(raw_value);
      const SourcePos value_pos = Pos(line, value_column);

      if (section == Section::kSystem) {
        if (key == "Name") {
          system.name = CheckedName(value, value_pos, "system");
        } else if (key == "Type") {
          if (value == "sugeno") {
            system.type = SystemType::kTakagiSugeno;
          } else if (value == "tsukamoto") {
            system.type = SystemType::kTsukamoto;
          } else {
            system.type = SystemType::kMamdani;
          }
        } else if (key == "AndMethod") {
          and_method = value;
          and_pos_ = value_pos;
        } else if (key == "OrMethod") {
          or_method = value;
          or_pos_ = value_pos;
        } else if (key == "ImpMethod") {
          imp_method = value;
          imp_pos_ = value_pos;
        } else if (key == "AggMethod") {
          agg_method = value;
          agg_pos = value_pos;
        } else if (key == "DefuzzMethod") {
          defuzz_method = value;
          defuzz_pos = value_pos;
        } else if (key == "Version" || key == "NumInputs" || key == "NumOutputs" ||
                   key == "NumRules" || key == "NumMFs") {
          // Counts are implied by the sections themselves.
        } else {
          sink_.Warning(Pos(line, 0), "ignoring unknown key '" + key + "' in [System]");
        }
        continue;
      }

      // [InputN] / [OutputN]
      const bool output = section == Section::kOutput;
      if (key == "Name") {
        variable->name = CheckedName(value, value_pos, output ? "output" : "input");
      } else if (key == "Range") {
        ReadRange(value, value_pos, variable);
      } else if (key == "NumMFs") {
      } else if (key.size() > 2 && key.substr(0, 2) == "MF") {
        ReadTerm(raw_value, line, value_column, variable);
      } else if (key == "Enabled") {
        bool flag = true;
        if (ReadFlag(value, value_pos, &flag)) variable->enabled = flag;
      } else if (output && key == "Default") {
        double number = 0;
        if (!ParseDouble(value, &number)) {
          sink_.Error(value_pos, "expected a number, found '" + value + "'");
        } else {
          variable->default_value = number;
        }
      } else if (output && key == "LockPrevious") {
        bool flag = false;
        if (ReadFlag(value, value_pos, &flag)) variable->lock_previous = flag;
      } else if (output && key == "LockRange") {
        bool flag = false;
        if (ReadFlag(value, value_pos, &flag)) variable->clamp = flag;
      } else {
        sink_.Error(Pos(line, 0),
                    "unknown key '" + key + "' in [" + (output ? "Output" : "Input") + "]");
      }
    }
    if (!saw_system) sink_.Error(SourcePos{1, 1}, "missing [System] section");

    RuleBlock block;
    block.conjunction = Method(and_method, FisTNorms(), and_pos_, "AndMethod", TNorm::kNone);
    block.disjunction = Method(or_method, FisSNorms(), or_pos_, "OrMethod", SNorm::kNone);
    block.implication = Method(imp_method, FisTNorms(), imp_pos_, "ImpMethod", TNorm::kNone);
    const SNorm aggregation = Method(agg_method, FisSNorms(), agg_pos, "AggMethod", SNorm::kNone);
    std::optional<DefuzzifierType> defuzzifier;
    if (!defuzz_method || defuzz_method->empty()) {
      if (!system.outputs.empty()) sink_.Error(SourcePos{1, 1}, "missing DefuzzMethod in [System]");
    } else {
      defuzzifier = Lookup(*defuzz_method, FisDefuzzifiers(), defuzz_pos, "defuzzifier");
    }
    for (Variable& output : system.outputs) {
      output.aggregation = aggregation;
      if (defuzzifier) {
        output.defuzzifier.type = *defuzzifier;
        // fuzzylite's default sample count: the .fis format has none of its own.
        output.defuzzifier.resolution = detail::IsIntegral(*defuzzifier) ? 100 : 0;
        output.defuzzifier.weighted = WeightedType::kAutomatic;
      }
    }
    RenameRepeatedTerms(system.inputs, "input");
    RenameRepeatedTerms(system.outputs, "output");
    CheckVariables(system);
    if (!sink_.has_errors()) {
      for (const PendingRule& pending : rules) ReadRule(pending.line, system, &block);
    }
    system.blocks.push_back(std::move(block));

    ImportResult result;
    result.ok = !sink_.has_errors();
    result.model.source_name = sink_.file();
    result.model.systems.push_back(std::move(system));
    result.diagnostics = sink_.Take();
    return result;
  }

 private:
  struct Line {
    int number = 0;
    std::string_view body;   // comments removed, trailing space trimmed; leading space kept
    std::size_t indent = 0;  // columns of leading space removed from `body`
  };
  struct PendingRule {
    Line line;
  };

  static std::string_view TrimLeft(std::string_view s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
    return s;
  }

  void SplitLines() {
    std::size_t start = 0;
    int number = 0;
    while (start <= text_.size()) {
      std::size_t end = text_.find('\n', start);
      if (end == std::string_view::npos) end = text_.size();
      ++number;
      std::string_view raw = text_.substr(start, end - start);
      // Comments: `%` or `#` lines (MATLAB, fuzzylite) and `//` or `#` tails (fuzzylite).
      std::size_t cut = raw.find("//");
      const std::size_t hash = raw.find('#');
      if (hash != std::string_view::npos && (cut == std::string_view::npos || hash < cut)) {
        cut = hash;
      }
      if (cut != std::string_view::npos) raw = raw.substr(0, cut);
      std::size_t indent = 0;
      while (indent < raw.size() && std::isspace(static_cast<unsigned char>(raw[indent]))) ++indent;
      std::string_view body = raw.substr(indent);
      while (!body.empty() && std::isspace(static_cast<unsigned char>(body.back()))) {
        body.remove_suffix(1);
      }
      if (!body.empty() && body.front() == '%') body = {};
      lines_.push_back({number, body, indent});
      if (end == text_.size()) break;
      start = end + 1;
    }
  }

  SourcePos Pos(const Line& line, std::size_t column_in_body) const {
    return SourcePos{line.number, static_cast<int>(line.indent + column_in_body + 1)};
  }

  std::string CheckedName(const std::string& value, SourcePos pos, const char* what) {
    std::string name = detail::ValidName(value);
    if (name.empty()) {
      sink_.Error(pos,
                  std::string("the ") + what + " name '" + value + "' has no usable character");
    } else if (name != value) {
      sink_.Warning(pos,
                    std::string("the ") + what + " name '" + value + "' is read as '" + name + "'");
    }
    return name;
  }

  bool ReadFlag(const std::string& value, SourcePos pos, bool* flag) {
    double number = 0;
    if (!ParseDouble(value, &number) || (number != 0 && number != 1)) {
      sink_.Error(pos, "expected 0 or 1, found '" + value + "'");
      return false;
    }
    *flag = number == 1;
    return true;
  }

  void ReadRange(const std::string& value, SourcePos pos, Variable* variable) {
    std::string_view v = Trim(value);
    if (v.size() < 2 || v.front() != '[' || v.back() != ']') {
      sink_.Error(pos, "expected a range '[min max]', found '" + value + "'");
      return;
    }
    const std::vector<std::string_view> parts = SplitWords(v.substr(1, v.size() - 2));
    double lo = 0, hi = 0;
    if (parts.size() != 2 || !ParseDouble(parts[0], &lo) || !ParseDouble(parts[1], &hi)) {
      sink_.Error(pos, "expected a range '[min max]', found '" + value + "'");
      return;
    }
    if (!(lo <= hi)) {
      sink_.Error(pos, "the range's minimum " + FormatDouble(lo) + " is above its maximum " +
                           FormatDouble(hi));
      return;
    }
    variable->min = lo;
    variable->max = hi;
  }

  // MFn='name':'type',[params]
  void ReadTerm(std::string_view raw, const Line& line, std::size_t column, Variable* variable) {
    const SourcePos pos = Pos(line, column);
    const std::size_t colon = raw.find(':');
    const std::size_t comma = colon == std::string_view::npos ? colon : raw.find(',', colon);
    const std::size_t open = comma == std::string_view::npos ? comma : raw.find('[', comma);
    const std::size_t close = raw.rfind(']');
    if (colon == std::string_view::npos || comma == std::string_view::npos ||
        open == std::string_view::npos || close == std::string_view::npos || close < open) {
      sink_.Error(pos, "expected a membership function 'name':'type',[parameters]");
      return;
    }
    Term term;
    term.pos = pos;
    term.name = CheckedName(Unquote(raw.substr(0, colon)), pos, "term");
    const std::string type_name = Unquote(raw.substr(colon + 1, comma - colon - 1));
    const SourcePos type_pos = Pos(line, column + colon + 1);
    const FisType* type = nullptr;
    std::vector<std::string> known;
    for (const FisType& t : FisTypes()) {
      known.emplace_back(t.name);
      if (type_name == t.name) type = &t;
    }
    if (type == nullptr) {
      const std::string guess = ClosestMatch(type_name, known);
      sink_.Error(type_pos, "unknown membership function '" + type_name + "'" +
                                (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
      return;
    }
    term.type = type->type;
    const std::string_view inside = raw.substr(open + 1, close - open - 1);
    if (term.type == TermType::kFunction) {
      term.formula = std::string(Trim(inside));
      if (term.formula.empty())
        sink_.Error(type_pos, "function '" + term.name + "' has no formula");
      variable->terms.push_back(std::move(term));
      return;
    }
    std::vector<double> values;
    for (std::string_view word : SplitWords(inside)) {
      double number = 0;
      if (!ParseDouble(word, &number)) {
        sink_.Error(Pos(line, column + static_cast<std::size_t>(word.data() - raw.data())),
                    "expected a number, found '" + std::string(word) + "'");
        return;
      }
      values.push_back(number);
    }
    const int count = ParameterCount(term.type);
    std::size_t base = values.size();
    if (count >= 0) {
      // fuzzylite reads one more value as the term's height.
      if (values.size() == static_cast<std::size_t>(count) + 1) {
        base = count;
        term.height = values.back();
      } else if (values.size() != static_cast<std::size_t>(count)) {
        sink_.Error(type_pos, "'" + type_name + "' takes " + std::to_string(count) +
                                  " parameters, found " + std::to_string(values.size()));
        return;
      }
    } else if (term.type == TermType::kDiscrete) {
      if (values.size() % 2) {
        base = values.size() - 1;
        term.height = values.back();
      }
      if (base < 2) {
        sink_.Error(type_pos, "'discretemf' needs at least one x y pair");
        return;
      }
    }
    values.resize(base);
    if (type->order.empty()) {
      term.params = std::move(values);
    } else {
      for (int index : type->order) term.params.push_back(values[index]);
    }
    variable->terms.push_back(std::move(term));
  }

  template <typename T>
  std::optional<T> Lookup(const std::string& name,
                          const std::vector<std::pair<const char*, T>>& table, SourcePos pos,
                          const char* what) {
    for (const auto& entry : table) {
      if (name == entry.first) return entry.second;
    }
    const std::string guess = ClosestMatch(name, Names(table));
    sink_.Error(pos, std::string("unknown ") + what + " '" + name + "'" +
                         (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
    return std::nullopt;
  }

  template <typename T>
  T Method(const std::optional<std::string>& name,
           const std::vector<std::pair<const char*, T>>& table, SourcePos pos, const char* key,
           T none) {
    // fuzzylite leaves a method that the file does not name unset.
    if (!name || name->empty()) return none;
    const std::optional<T> value = Lookup(*name, table, pos, key);
    return value.value_or(none);
  }

  // MATLAB's rules refer to terms by index, so a .fis variable may give several terms one name
  // (a demo's nine linear terms all 'out1mf'). The repeats are renamed NAME_2, NAME_3, … (a name
  // already taken is skipped), which keeps every rule on the term it indexes, with one warning
  // per variable.
  void RenameRepeatedTerms(std::vector<Variable>& list, const char* what) {
    for (Variable& v : list) {
      std::set<std::string> taken;
      for (const Term& t : v.terms) taken.insert(t.name);
      std::set<std::string> seen;
      std::vector<std::string> renamed;
      std::map<std::string, int> next;
      for (Term& t : v.terms) {
        if (seen.insert(t.name).second) continue;
        int& n = next[t.name];
        if (n == 0) n = 2;
        std::string name;
        do {
          name = t.name + "_" + std::to_string(n++);
        } while (taken.count(name));
        taken.insert(name);
        renamed.push_back("'" + name + "'");
        t.name = name;
      }
      if (renamed.empty()) continue;
      std::string list_text;
      for (std::size_t k = 0; k < renamed.size(); ++k) {
        if (k) list_text += k + 1 == renamed.size() ? " and " : ", ";
        list_text += renamed[k];
      }
      sink_.Warning(v.pos, std::string(what) + " '" + v.name + "' gives several terms one name; " +
                               "the repeats are read as " + list_text +
                               " (the rules refer to terms by index)");
    }
  }

  void CheckVariables(const System& system) {
    auto check = [&](const std::vector<Variable>& list, const char* what) {
      for (std::size_t i = 0; i < list.size(); ++i) {
        if (list[i].name.empty()) {
          sink_.Error(list[i].pos, std::string("this ") + what + " has no Name");
          continue;
        }
        if (system.FindInput(list[i].name) >= 0 && system.FindOutput(list[i].name) >= 0) {
          sink_.Error(list[i].pos, "'" + list[i].name + "' is both an input and an output");
        }
        for (std::size_t j = 0; j < i; ++j) {
          if (list[j].name == list[i].name) {
            sink_.Error(list[i].pos, std::string("duplicate ") + what + " '" + list[i].name + "'");
          }
        }
        for (std::size_t t = 0; t < list[i].terms.size(); ++t) {
          const Term& term = list[i].terms[t];
          for (std::size_t u = 0; u < t; ++u) {
            if (list[i].terms[u].name == term.name) {
              sink_.Error(term.pos, "duplicate term '" + term.name + "' in '" + list[i].name + "'");
            }
          }
          if (term.type == TermType::kLinear && term.params.size() != system.inputs.size() + 1) {
            sink_.Error(term.pos, "linear term '" + term.name + "' needs " +
                                      std::to_string(system.inputs.size() + 1) +
                                      " coefficients (one per input and a constant), found " +
                                      std::to_string(term.params.size()));
          }
        }
      }
    };
    check(system.inputs, "input");
    check(system.outputs, "output");
  }

  // A term code: sign = not, integer part = 1-based term index, fraction = hedge.
  bool DecodeTerm(double code, const Variable& variable, SourcePos pos, int* term,
                  std::vector<Hedge>* hedges) {
    const double magnitude = std::fabs(code);
    // Beyond int (or NaN) names no term; the cast itself would be undefined there.
    const double whole = std::floor(magnitude);
    const int index = whole < 1e9 ? static_cast<int>(whole) - 1 : std::numeric_limits<int>::max();
    double fraction = std::fmod(magnitude, 1.0);
    if (code < 0) hedges->push_back(Hedge::kNot);
    bool any = false;
    if (std::fabs(fraction) > 1e-6 && std::fabs(fraction - 1) > 1e-6) {
      const HedgeCode* match = nullptr;
      for (const HedgeCode& hc : HedgeCodes()) {
        if (std::fabs(fraction - hc.fraction) <= 1e-6) match = &hc;
      }
      if (match == nullptr) {
        sink_.Error(pos, "no hedge has the code " + FormatDouble(fraction) +
                             " (.01 seldom, .05 somewhat, .2 very, .3 extremely, .4 very very, "
                             ".99 any)");
        return false;
      }
      if (match->hedges.front() == Hedge::kAny) {
        any = true;
      } else {
        hedges->insert(hedges->end(), match->hedges.begin(), match->hedges.end());
      }
    } else if (std::fabs(fraction - 1) <= 1e-6) {
      fraction = 0;
    }
    if (any) {
      if (index >= 0) {
        sink_.Error(pos, "the code " + FormatDouble(code) + " names both a term and 'any'");
        return false;
      }
      *term = -1;
      return true;
    }
    if (index < 0 || index >= static_cast<int>(variable.terms.size())) {
      sink_.Error(pos, "the code " + FormatDouble(code) + " refers to no term of '" +
                           variable.name + "', which has " + std::to_string(variable.terms.size()));
      return false;
    }
    *term = index;
    return true;
  }

  // `in1 in2 …, out1 out2 … (weight) : connector`
  void ReadRule(const Line& line, const System& system, RuleBlock* block) {
    const std::string_view body = line.body;
    const SourcePos pos = Pos(line, 0);
    const std::size_t comma = body.find(',');
    const std::size_t colon = body.rfind(':');
    const std::size_t open = body.find('(', comma == std::string_view::npos ? 0 : comma);
    const std::size_t close = body.find(')', open == std::string_view::npos ? 0 : open);
    if (comma == std::string_view::npos || colon == std::string_view::npos || colon < comma ||
        open == std::string_view::npos || close == std::string_view::npos || close > colon) {
      sink_.Error(pos, "expected a rule 'inputs, outputs (weight) : connector'");
      return;
    }
    auto codes = [&](std::string_view part, std::size_t offset, std::vector<double>* out) {
      for (std::string_view word : SplitWords(part)) {
        double number = 0;
        if (!ParseDouble(word, &number)) {
          sink_.Error(Pos(line, offset + static_cast<std::size_t>(word.data() - part.data())),
                      "expected a term code, found '" + std::string(word) + "'");
          return false;
        }
        out->push_back(number);
      }
      return true;
    };
    std::vector<double> in_codes, out_codes;
    if (!codes(body.substr(0, comma), 0, &in_codes)) return;
    if (!codes(body.substr(comma + 1, open - comma - 1), comma + 1, &out_codes)) return;
    if (in_codes.size() != system.inputs.size()) {
      sink_.Error(pos, "expected " + std::to_string(system.inputs.size()) + " input codes, found " +
                           std::to_string(in_codes.size()));
      return;
    }
    if (out_codes.size() != system.outputs.size()) {
      sink_.Error(Pos(line, comma + 1), "expected " + std::to_string(system.outputs.size()) +
                                            " output codes, found " +
                                            std::to_string(out_codes.size()));
      return;
    }
    Rule rule;
    rule.pos = pos;
    const std::string weight_text(Trim(body.substr(open + 1, close - open - 1)));
    if (!ParseDouble(weight_text, &rule.weight)) {
      sink_.Error(Pos(line, open + 1), "expected a rule weight, found '" + weight_text + "'");
      return;
    }
    const std::string connector(Trim(body.substr(colon + 1)));
    Expression::Kind kind;
    if (connector == "1") {
      kind = Expression::Kind::kAnd;
    } else if (connector == "2") {
      kind = Expression::Kind::kOr;
    } else {
      sink_.Error(Pos(line, colon + 1),
                  "expected the connector 1 (and) or 2 (or), found '" + connector + "'");
      return;
    }
    std::vector<Expression> propositions;
    for (std::size_t i = 0; i < in_codes.size(); ++i) {
      if (in_codes[i] == 0) continue;
      Expression p;
      p.kind = Expression::Kind::kProposition;
      p.variable.index = static_cast<int>(i);
      p.pos = pos;
      if (!DecodeTerm(in_codes[i], system.inputs[i], pos, &p.term, &p.hedges)) return;
      propositions.push_back(std::move(p));
    }
    for (std::size_t i = 0; i < out_codes.size(); ++i) {
      if (out_codes[i] == 0) continue;
      Consequent c;
      c.output = static_cast<int>(i);
      c.pos = pos;
      if (!DecodeTerm(out_codes[i], system.outputs[i], pos, &c.term, &c.hedges)) return;
      if (c.term < 0) {
        sink_.Error(pos, "'any' cannot stand in a conclusion");
        return;
      }
      rule.consequents.push_back(std::move(c));
    }
    // fuzzylite drops a rule that it cannot load; say so instead of dropping it silently.
    if (propositions.empty()) {
      sink_.Warning(pos, "this rule has no condition (every input code is 0); it is ignored");
      return;
    }
    if (rule.consequents.empty()) {
      sink_.Warning(pos, "this rule has no conclusion (every output code is 0); it is ignored");
      return;
    }
    // fuzzylite reads the conclusions in output order, hedging one degree in place.
    detail::AccumulateConsequentHedges(&rule.consequents);
    Expression tree = std::move(propositions.front());
    for (std::size_t i = 1; i < propositions.size(); ++i) {
      Expression node;
      node.kind = kind;
      node.pos = pos;
      node.children.push_back(std::move(tree));
      node.children.push_back(std::move(propositions[i]));
      tree = std::move(node);
    }
    rule.antecedent = std::move(tree);
    rule.text = detail::RuleText(system, rule);
    block->rules.push_back(std::move(rule));
  }

  std::string_view text_;
  DiagnosticSink sink_;
  std::vector<Line> lines_;
  SourcePos and_pos_, or_pos_, imp_pos_;
};

// ---- writer -------------------------------------------------------------------------------

bool EncodeHedges(const std::vector<Hedge>& hedges, int term, double* code, std::string* why) {
  std::vector<Hedge> rest = hedges;
  bool negated = false;
  if (!rest.empty() && rest.front() == Hedge::kNot) {
    negated = true;
    rest.erase(rest.begin());
  }
  if (term < 0) {
    rest.erase(std::remove(rest.begin(), rest.end(), Hedge::kAny), rest.end());
    if (!rest.empty()) {
      *why = "'any' with hedges has no .fis code";
      return false;
    }
    *code = negated ? -0.99 : 0.99;
    return true;
  }
  double fraction = -1;
  if (rest.empty()) fraction = 0;
  for (const HedgeCode& hc : HedgeCodes()) {
    if (hc.hedges == rest && hc.hedges.front() != Hedge::kAny) fraction = hc.fraction;
  }
  if (fraction < 0) {
    std::string spelled;
    for (Hedge h : hedges) spelled += std::string(ToString(h)) + ' ';
    *why = "the hedges '" + spelled +
           "' have no .fis code (one of seldom, somewhat, very, extremely, very very, each "
           "optionally after not)";
    return false;
  }
  *code = (term + 1) + fraction;
  if (negated) *code = -*code;
  return true;
}

void CollectPropositions(const Expression& e, std::vector<const Expression*>* propositions,
                         std::vector<Expression::Kind>* operators) {
  if (e.kind == Expression::Kind::kProposition) {
    propositions->push_back(&e);
    return;
  }
  operators->push_back(e.kind);
  for (const Expression& child : e.children) CollectPropositions(child, propositions, operators);
}

}  // namespace

ImportResult ReadFis(std::string_view text, std::string name) {
  return FisReader(text, std::move(name)).Read();
}

WriteResult WriteFis(const Model& model, const WriteOptions& options) {
  WriteResult result;
  std::string& why = result.error;
  if (!options.IsValid(&why)) return result;
  if (model.systems.size() != 1) {
    why = "a .fis file holds one system, but the model has " +
          std::to_string(model.systems.size()) + " (write each system to its own file)";
    return result;
  }
  const System& system = model.systems.front();
  const std::string where = detail::Where(system);
  if (!detail::CheckNames(system, &why)) return result;

  // One set of methods for the whole system.
  const RuleBlock* first = nullptr;
  std::size_t rule_count = 0;
  bool uses_and = false, uses_or = false;
  for (const RuleBlock& block : system.blocks) {
    if (!block.enabled) continue;  // a disabled block evaluates as if it were absent
    if (first == nullptr) first = &block;
    if (block.conjunction != first->conjunction || block.disjunction != first->disjunction ||
        block.implication != first->implication) {
      why = where + ": rule blocks '" + first->name + "' and '" + block.name +
            "' use different operators; a .fis file has one AndMethod, OrMethod and ImpMethod";
      return result;
    }
    rule_count += block.rules.size();
  }
  if (system.outputs.empty()) {
    why = where + ": a .fis system needs at least one output";
    return result;
  }
  const Variable& lead = system.outputs.front();
  bool all_weighted = true;
  for (const Variable& output : system.outputs) {
    if (output.defuzzifier.type != lead.defuzzifier.type) {
      why = where + ": outputs '" + lead.name + "' and '" + output.name +
            "' use different defuzzifiers; a .fis file has one DefuzzMethod";
      return result;
    }
    if (output.aggregation != lead.aggregation) {
      why = where + ": outputs '" + lead.name + "' and '" + output.name +
            "' use different aggregations; a .fis file has one AggMethod";
      return result;
    }
    if (detail::IsIntegral(output.defuzzifier.type)) {
      all_weighted = false;
      const int resolution = detail::WrittenResolution(system, output, options, &why);
      if (resolution == 0) return result;
      if (resolution != 100) {
        why = detail::Where(system, output, true) + ": resolution " + std::to_string(resolution) +
              " cannot be written; .fis has no sample count and readers use 100";
        return result;
      }
    } else if (!detail::WeightedTypeIsInferred(output)) {
      why = detail::Where(system, output, true) + ": the " +
            detail::FuzzyliteName(output.defuzzifier.weighted) +
            " type of the weighted defuzzifier is not what its terms imply, and .fis cannot "
            "name it";
      return result;
    }
  }

  std::string rules;
  bool all_tsk = true;
  for (const Variable& output : system.outputs) {
    for (const Term& t : output.terms) {
      all_tsk = all_tsk && (t.type == TermType::kConstant || t.type == TermType::kLinear ||
                            t.type == TermType::kFunction);
    }
  }
  for (const RuleBlock& block : system.blocks) {
    if (!block.enabled) continue;
    for (const Rule& rule : block.rules) {
      Expression antecedent;
      std::string rule_why;
      if (!detail::EliminateNot(rule.antecedent, block, &antecedent, &rule_why)) {
        why = where + ": " + rule_why;
        return result;
      }
      std::vector<const Expression*> propositions;
      std::vector<Expression::Kind> operators;
      CollectPropositions(antecedent, &propositions, &operators);
      const std::string rule_where = where + ", rule '" + detail::RuleText(system, rule) + "'";
      for (Expression::Kind kind : operators) {
        if (kind != operators.front()) {
          why = rule_where + ": a .fis rule joins all its conditions with one connector";
          return result;
        }
      }
      if (!operators.empty()) {
        (operators.front() == Expression::Kind::kAnd ? uses_and : uses_or) = true;
      }
      std::vector<double> in_codes(system.inputs.size(), 0.0);
      for (const Expression* p : propositions) {
        if (p->variable.output) {
          why = rule_where + ": a .fis rule cannot read an output (fuzzylite's chaining)";
          return result;
        }
        const int index = p->variable.index;
        if (index < 0 || index >= static_cast<int>(system.inputs.size())) {
          why = rule_where + ": a condition names an input that does not exist";
          return result;
        }
        if (in_codes[index] != 0) {
          why = rule_where + ": a .fis rule names each input at most once";
          return result;
        }
        if (!EncodeHedges(p->hedges, p->term, &in_codes[index], &rule_why)) {
          why = rule_where + ": " + rule_why;
          return result;
        }
      }
      std::vector<double> out_codes(system.outputs.size(), 0.0);
      // The file lists conclusions in output order, which is the order fuzzylite hedges them in.
      std::vector<Consequent> ordered = rule.consequents;
      std::stable_sort(
          ordered.begin(), ordered.end(),
          [](const Consequent& a, const Consequent& b) { return a.output < b.output; });
      std::vector<std::vector<Hedge>> own;
      if (!detail::SeparateConsequentHedges(ordered, &own, &rule_why)) {
        why = rule_where + ": " + rule_why;
        return result;
      }
      for (std::size_t k = 0; k < ordered.size(); ++k) {
        const Consequent& c = ordered[k];
        if (c.output < 0 || c.output >= static_cast<int>(system.outputs.size())) {
          why = rule_where + ": a conclusion names an output that does not exist";
          return result;
        }
        if (out_codes[c.output] != 0) {
          why = rule_where + ": a .fis rule concludes to each output at most once";
          return result;
        }
        if (!EncodeHedges(own[k], c.term, &out_codes[c.output], &rule_why)) {
          why = rule_where + ": " + rule_why;
          return result;
        }
      }
      for (double code : in_codes) rules += FormatDouble(code) + ' ';
      rules += ',';
      for (double code : out_codes) rules += ' ' + FormatDouble(code);
      rules += " (" + FormatDouble(rule.weight) + ") : ";
      rules += !operators.empty() && operators.front() == Expression::Kind::kOr ? "2\n" : "1\n";
    }
  }

  // Unused or absent methods are written as fuzzylite does (its defaults), which reads back the
  // same; an absent method that the rules need cannot be written.
  const TNorm conjunction = first ? first->conjunction : TNorm::kMinimum;
  const SNorm disjunction = first ? first->disjunction : SNorm::kMaximum;
  const TNorm implication = first ? first->implication : TNorm::kMinimum;
  if (uses_and && conjunction == TNorm::kNone) {
    why = where + ": rules use 'and' but the conjunction is none";
    return result;
  }
  if (uses_or && disjunction == SNorm::kNone) {
    why = where + ": rules use 'or' but the disjunction is none";
    return result;
  }
  if (!all_weighted && (implication == TNorm::kNone || lead.aggregation == SNorm::kNone)) {
    why = where + ": an integral defuzzifier needs an implication and an aggregation";
    return result;
  }
  auto tnorm = [](TNorm n, const char* fallback) {
    const char* name = NameOf(FisTNorms(), n);
    return std::string(name ? name : fallback);
  };
  auto snorm = [](SNorm n, const char* fallback) {
    const char* name = NameOf(FisSNorms(), n);
    return std::string(name ? name : fallback);
  };

  std::string out;
  out += "[System]\n";
  out += "Name='" + system.name + "'\n";
  // MATLAB knows mamdani and sugeno; fuzzylite also writes tsukamoto (neither reader gives the
  // type a meaning beyond what the terms say).
  const char* type = all_tsk                                 ? "sugeno"
                     : system.type == SystemType::kTsukamoto ? "tsukamoto"
                                                             : "mamdani";
  out += std::string("Type='") + type + "'\n";
  out += "Version=2.0\n";
  out += "NumInputs=" + std::to_string(system.inputs.size()) + '\n';
  out += "NumOutputs=" + std::to_string(system.outputs.size()) + '\n';
  out += "NumRules=" + std::to_string(rule_count) + '\n';
  out += "AndMethod='" + tnorm(conjunction, "min") + "'\n";
  out += "OrMethod='" + snorm(disjunction, "max") + "'\n";
  out += "ImpMethod='" + tnorm(implication, "min") + "'\n";
  out += "AggMethod='" + snorm(lead.aggregation, "max") + "'\n";
  out += std::string("DefuzzMethod='") + NameOf(FisDefuzzifiers(), lead.defuzzifier.type) + "'\n";

  auto write_variable = [&](const Variable& v, bool output, std::size_t index) {
    const std::string vwhere = detail::Where(system, v, output);
    out += std::string("\n[") + (output ? "Output" : "Input") + std::to_string(index + 1) + "]\n";
    out += "Name='" + v.name + "'\n";
    out += "Range=[" + FormatDouble(v.min) + ' ' + FormatDouble(v.max) + "]\n";
    out += "NumMFs=" + std::to_string(v.terms.size()) + '\n';
    for (std::size_t t = 0; t < v.terms.size(); ++t) {
      const Term& term = v.terms[t];
      detail::FuzzyliteTerm fl;
      std::string term_why;
      if (!detail::ToFuzzyliteTerm(term, &fl, &term_why)) {
        why = vwhere + ": " + term_why;
        return false;
      }
      if (fl.height != 1.0) {
        why = vwhere + ": term '" + term.name + "' has height " + FormatDouble(fl.height) +
              ", which .fis cannot hold";
        return false;
      }
      const FisType* type = nullptr;
      for (const FisType& ft : FisTypes()) {
        if (ft.type == fl.type) type = &ft;
      }
      if (type == nullptr) {
        why = vwhere + ": term '" + term.name + "' is a " + ToString(term.type) +
              ", which .fis has no membership function for";
        return false;
      }
      out += "MF" + std::to_string(t + 1) + "='" + term.name + "':'" + type->name + "',[";
      if (fl.type == TermType::kFunction) {
        if (fl.formula.find_first_of("[]'#%") != std::string::npos ||
            fl.formula.find("//") != std::string::npos) {
          why = vwhere + ": the formula of term '" + term.name +
                "' holds characters a .fis value cannot carry";
          return false;
        }
        out += fl.formula;
      } else {
        std::vector<double> values(fl.params.size());
        if (type->order.empty()) {
          values = fl.params;
        } else {
          for (std::size_t i = 0; i < type->order.size(); ++i)
            values[type->order[i]] = fl.params[i];
        }
        for (std::size_t i = 0; i < values.size(); ++i) {
          if (i) out += ' ';
          out += FormatDouble(values[i]);
        }
      }
      out += "]\n";
    }
    // fuzzylite's keys, written only when they say something, so that a plain system stays a
    // plain MATLAB file.
    if (!v.enabled) out += "Enabled=0\n";
    if (!output && v.clamp) {
      why = vwhere + ": .fis cannot lock an input's range";
      return false;
    }
    if (output) {
      if (!std::isnan(v.default_value)) out += "Default=" + FormatDouble(v.default_value) + '\n';
      if (v.lock_previous) out += "LockPrevious=1\n";
      if (v.clamp) out += "LockRange=1\n";
    }
    return true;
  };
  for (std::size_t i = 0; i < system.inputs.size(); ++i) {
    if (!write_variable(system.inputs[i], false, i)) return result;
  }
  for (std::size_t i = 0; i < system.outputs.size(); ++i) {
    if (!write_variable(system.outputs[i], true, i)) return result;
  }
  out += "\n[Rules]\n" + rules;
  result.ok = true;
  result.text = std::move(out);
  result.error.clear();
  return result;
}

}  // namespace terrafis::fis
