// The .rules checker: the parse tree to a `Model`, with every semantic error and warning.
//
// Errors: unknown keywords, variables and terms (with "did you mean"), wrong parameter counts,
// bad ranges, duplicate names, reading a later system's output. Warnings (reported only when the
// file has no errors, since a broken file makes them noise): terms no rule uses, trapezoid and
// triangle points out of order or outside the range, coverage gaps, duplicate and contradictory
// rules. Every check is linear or near-linear in the file size so that 100 000-rule files check
// quickly: names are looked up through hash maps and duplicates are found by hashing a normalised
// form of each condition.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include "eval_internal.h"
#include "rules_document.h"
#include "terrafis/fis/defuzzifier_types.h"
#include "terrafis/fis/rules.h"
#include "terrafis/fis/term_types.h"

namespace terrafis::fis::detail {
namespace {

using Kind = Item::Kind;

constexpr double kFiringThreshold = 1e-6;  // fuzzylite's tolerance: a rule fires above it
constexpr int kMaxWarningsPerKind = 10;

// --- Keyword tables --------------------------------------------------------------------------

template <typename T>
struct Spelling {
  const char* name;
  T value;
};

const std::vector<Spelling<TermType>>& TermTypes() {
  static const std::vector<Spelling<TermType>> table = [] {
    std::vector<Spelling<TermType>> t;
    for (const TermTypeInfo& info : fis::TermTypes()) t.push_back({info.name, info.type});
    t.push_back({"singleton", TermType::kConstant});
    return t;
  }();
  return table;
}

const std::vector<Spelling<TNorm>>& TNorms() {
  static const std::vector<Spelling<TNorm>> table = [] {
    std::vector<Spelling<TNorm>> t;
    for (int i = 0; i <= static_cast<int>(TNorm::kNilpotentMinimum); ++i) {
      t.push_back({ToString(static_cast<TNorm>(i)), static_cast<TNorm>(i)});
    }
    return t;
  }();
  return table;
}

const std::vector<Spelling<SNorm>>& SNorms() {
  static const std::vector<Spelling<SNorm>> table = [] {
    std::vector<Spelling<SNorm>> t;
    for (int i = 0; i <= static_cast<int>(SNorm::kUnboundedSum); ++i) {
      t.push_back({ToString(static_cast<SNorm>(i)), static_cast<SNorm>(i)});
    }
    return t;
  }();
  return table;
}

const std::vector<Spelling<DefuzzifierType>>& Defuzzifiers() {
  static const std::vector<Spelling<DefuzzifierType>> table = [] {
    std::vector<Spelling<DefuzzifierType>> t;
    for (const DefuzzifierTypeInfo& info : DefuzzifierTypes()) {
      t.push_back({info.name, info.type});
      if (info.alias != nullptr) t.push_back({info.alias, info.type});
    }
    return t;
  }();
  return table;
}

const std::vector<Spelling<SystemType>>& SystemTypes() {
  static const std::vector<Spelling<SystemType>> table = {
      {"mamdani", SystemType::kMamdani},
      {"tsk", SystemType::kTakagiSugeno},
      {"tsukamoto", SystemType::kTsukamoto},
  };
  return table;
}

Hedge HedgeOf(std::string_view word) {
  if (word == "not") return Hedge::kNot;
  if (word == "very") return Hedge::kVery;
  if (word == "somewhat") return Hedge::kSomewhat;
  if (word == "extremely") return Hedge::kExtremely;
  return Hedge::kSeldom;
}

template <typename T>
std::vector<std::string> NamesOf(const std::vector<Spelling<T>>& table) {
  std::vector<std::string> names;
  for (const auto& s : table) names.emplace_back(s.name);
  return names;
}

std::string Join(const std::vector<std::string>& names, const char* separator) {
  std::string out;
  for (const std::string& n : names) {
    if (!out.empty()) out += separator;
    out += n;
  }
  return out;
}

std::string DidYouMean(std::string_view name, const std::vector<std::string>& candidates) {
  const std::string best = ClosestMatch(name, candidates);
  // Any one-letter name is one edit from any other: that is no hint.
  if (best.empty() || (best.size() == 1 && name.size() == 1)) return {};
  return "; did you mean '" + best + "'?";
}

bool IsPiecewiseLinear(TermType type) { return TermTypeOf(type).piecewise_linear; }

std::string Num(double v) { return FormatNumber(v); }

// --- Checker ---------------------------------------------------------------------------------

struct DefuzzSpec {
  DefuzzifierType type = DefuzzifierType::kCentroid;
  enum class Mode { kAuto, kExact, kResolution } mode = Mode::kAuto;
  int resolution = 0;
  WeightedType weighted = WeightedType::kAutomatic;
  std::string spelling;
  SourcePos pos;
};

struct SystemSettings {
  std::optional<TNorm> conjunction, implication;
  std::optional<SNorm> disjunction, aggregation;
  std::optional<DefuzzSpec> defuzzifier;
  bool allow_gap = false;
  bool allow_contradiction = false;
};

struct OutputSettings {
  std::optional<SNorm> aggregation;
  std::optional<DefuzzSpec> defuzzifier;
};

// Normal forms of rule conditions and conclusions, interned as integers: two conditions get the
// same id exactly when they are equal once and/or chains are flattened and their operands sorted
// (both are commutative and associative, so "a and b" and "b and a" are the same condition), and
// two conclusions the same id when they conclude the same set of propositions. Each node is keyed
// by its tag and its operands' ids, so a 100 000-rule base is checked with a few hash look-ups per
// rule and no strings.
class NormalForms {
 public:
  int OfCondition(const Expression& e) {
    switch (e.kind) {
      case Expression::Kind::kProposition:
        key_.assign({kProposition, e.variable.output ? 1 : 0, e.variable.index, e.term});
        for (Hedge h : e.hedges) key_.push_back(static_cast<int>(h));
        return Intern();
      case Expression::Kind::kNot: {
        const int child = OfCondition(e.children[0]);
        key_.assign({kNot, child});
        return Intern();
      }
      case Expression::Kind::kAnd:
      case Expression::Kind::kOr: {
        // The operands' ids go on a shared stack (nested chains push above and pop back).
        const std::size_t from = operands_.size();
        Flatten(e, e.kind);
        std::sort(operands_.begin() + static_cast<std::ptrdiff_t>(from), operands_.end());
        key_.assign({e.kind == Expression::Kind::kAnd ? kAnd : kOr});
        key_.insert(key_.end(), operands_.begin() + static_cast<std::ptrdiff_t>(from),
                    operands_.end());
        operands_.resize(from);
        return Intern();
      }
    }
    return -1;
  }

  int OfConclusion(const Rule& rule) {
    const std::size_t from = operands_.size();
    for (const Consequent& c : rule.consequents) {
      key_.assign({kConsequent, c.output, c.term});
      for (Hedge h : c.hedges) key_.push_back(static_cast<int>(h));
      operands_.push_back(Intern());
    }
    std::sort(operands_.begin() + static_cast<std::ptrdiff_t>(from), operands_.end());
    key_.assign({kConclusion});
    key_.insert(key_.end(), operands_.begin() + static_cast<std::ptrdiff_t>(from), operands_.end());
    operands_.resize(from);
    return Intern();
  }

 private:
  enum Tag : int { kProposition, kNot, kAnd, kOr, kConsequent, kConclusion };

  struct KeyHash {
    std::size_t operator()(const std::vector<int>& key) const {
      std::size_t h = key.size();
      for (int v : key) h = h * 1000003u ^ static_cast<std::size_t>(static_cast<unsigned>(v));
      return h;
    }
  };

  void Flatten(const Expression& e, Expression::Kind kind) {
    if (e.kind == kind) {
      for (const Expression& c : e.children) Flatten(c, kind);
    } else {
      const int id = OfCondition(e);
      operands_.push_back(id);
    }
  }

  int Intern() { return ids_.try_emplace(key_, static_cast<int>(ids_.size())).first->second; }

  std::unordered_map<std::vector<int>, int, KeyHash> ids_;
  std::vector<int> key_;       // the key being built
  std::vector<int> operands_;  // operand ids of the chains being flattened
};

class Checker {
 public:
  Checker(const RulesDocument& document, Reporter& reporter, Model& model)
      : document_(document), reporter_(reporter), model_(model) {}

  void Run() {
    for (const Item& item : document_.items) {
      if (reporter_.stopped()) return;
      if (item.syntax_error) continue;
      if (item.kind == Kind::kBlock && !item.words.empty() && item.words[0].text == "system") {
        CheckSystem(item);
      } else if (item.kind == Kind::kStatement && !item.words.empty() &&
                 item.words[0].text == "system") {
        Error(item.pos, "expected '{' after 'system NAME'");
      } else {
        const std::string what = ItemWord(item);
        Error(item.pos, "expected 'system NAME { … }' at the top level, found '" + what + "'" +
                            DidYouMean(what, {"system"}));
      }
    }
    CheckChaining();
    if (model_.systems.empty() && !reporter_.has_errors()) {
      Error(SourcePos{1, 1}, "the file defines no system");
    }
    if (!reporter_.has_errors()) {
      std::stable_sort(warnings_.begin(), warnings_.end(), [](const auto& a, const auto& b) {
        return a.first.line < b.first.line ||
               (a.first.line == b.first.line && a.first.column < b.first.column);
      });
      for (auto& [pos, message] : warnings_) reporter_.Warning(pos, std::move(message));
      for (auto& [pos, message] : notes_) reporter_.Note(pos, std::move(message));
    }
  }

 private:
  void Error(SourcePos pos, std::string message) { reporter_.Error(pos, std::move(message)); }
  void Warn(SourcePos pos, std::string message) { warnings_.emplace_back(pos, std::move(message)); }

  static std::string ItemWord(const Item& item) {
    if (item.kind == Kind::kRule) return "if";
    if (item.kind == Kind::kTable) return "table";
    if (item.words.empty()) return "{";
    return std::string(item.words[0].text);
  }

  static bool NumberOf(const Word& w, double* value) {
    if (w.kind == TokenKind::kNumber) {
      *value = w.number();
      return true;
    }
    if (w.kind == TokenKind::kIdentifier && w.text == "nan") {
      *value = std::numeric_limits<double>::quiet_NaN();
      return true;
    }
    if (w.kind == TokenKind::kIdentifier && w.text == "inf") {
      *value = std::numeric_limits<double>::infinity();
      return true;
    }
    return false;
  }

  static std::string Quote(const Word& w) {
    if (w.kind == TokenKind::kString) return QuoteString(w.text);
    return "'" + w.text + "'";
  }

  // `keyword VALUE` where VALUE is one of `table`; reports and returns nullopt otherwise.
  template <typename T>
  std::optional<T> OneOf(const Item& item, const std::vector<Spelling<T>>& table, const char* what,
                         bool allow_none = true) {
    const std::string_view keyword = item.words[0].text;
    std::vector<std::string> names;
    for (const auto& s : table) {
      if (allow_none || std::string_view(s.name) != "none") names.emplace_back(s.name);
    }
    if (item.words.size() < 2) {
      Error(item.pos, "'" + keyword + "' needs one of: " + Join(names, ", "));
      return std::nullopt;
    }
    const Word& value = item.words[1];
    if (item.words.size() > 2) {
      Error(item.words[2].pos,
            "unexpected " + Quote(item.words[2]) + " after '" + keyword + " " + value.text + "'");
      return std::nullopt;
    }
    for (const auto& s : table) {
      if (value.kind == TokenKind::kIdentifier && value.text == s.name &&
          (allow_none || std::string_view(s.name) != "none")) {
        return s.value;
      }
    }
    Error(value.pos, "unknown " + std::string(what) + " " + Quote(value) +
                         DidYouMean(value.text, names) + " (one of: " + Join(names, ", ") + ")");
    return std::nullopt;
  }

  std::optional<DefuzzSpec> ParseDefuzzifier(const Item& item) {
    DefuzzSpec spec;
    spec.pos = item.pos;
    const std::vector<std::string> names = NamesOf(Defuzzifiers());
    if (item.words.size() < 2) {
      Error(item.pos, "'defuzzifier' needs one of: " + Join(names, ", "));
      return std::nullopt;
    }
    const Word& name = item.words[1];
    bool found = false;
    for (const auto& s : Defuzzifiers()) {
      if (name.kind == TokenKind::kIdentifier && name.text == s.name) {
        spec.type = s.value;
        spec.spelling = s.name;
        found = true;
      }
    }
    if (!found) {
      Error(name.pos, "unknown defuzzifier " + Quote(name) + DidYouMean(name.text, names) +
                          " (one of: " + Join(names, ", ") + ")");
      return std::nullopt;
    }
    const bool weighted = spec.type == DefuzzifierType::kWeightedAverage ||
                          spec.type == DefuzzifierType::kWeightedSum;
    std::size_t next = 2;
    if (next < item.words.size()) {
      const Word& mode = item.words[next];
      if (weighted) {
        if (mode.text == "auto") {
          spec.weighted = WeightedType::kAutomatic;
        } else if (mode.text == "tsk") {
          spec.weighted = WeightedType::kTakagiSugeno;
        } else if (mode.text == "tsukamoto") {
          spec.weighted = WeightedType::kTsukamoto;
        } else {
          Error(mode.pos, "expected 'auto', 'tsk' or 'tsukamoto' after '" + name.text +
                              "', found " + Quote(mode));
          return std::nullopt;
        }
        ++next;
      } else if (mode.text == "exact") {
        spec.mode = DefuzzSpec::Mode::kExact;
        ++next;
      } else if (mode.text == "resolution") {
        double n = 0;
        if (next + 1 >= item.words.size() || !NumberOf(item.words[next + 1], &n)) {
          Error(next + 1 < item.words.size() ? item.words[next + 1].pos : mode.pos,
                "expected a number of samples after 'resolution'");
          return std::nullopt;
        }
        if (!(n >= 1 && n <= 10'000'000 && n == std::floor(n))) {
          Error(item.words[next + 1].pos,
                "resolution must be a whole number from 1 to 10000000, found " +
                    item.words[next + 1].text);
          return std::nullopt;
        }
        spec.mode = DefuzzSpec::Mode::kResolution;
        spec.resolution = static_cast<int>(n);
        next += 2;
      } else {
        Error(mode.pos,
              "expected 'exact' or 'resolution N' after '" + name.text + "', found " + Quote(mode));
        return std::nullopt;
      }
    }
    if (next < item.words.size()) {
      Error(item.words[next].pos,
            "unexpected " + Quote(item.words[next]) + " after the defuzzifier");
      return std::nullopt;
    }
    return spec;
  }

  bool ExpectNoArgs(const Item& item) {
    if (item.words.size() > 1) {
      Error(item.words[1].pos,
            "unexpected " + Quote(item.words[1]) + " after '" + item.words[0].text + "'");
      return false;
    }
    return true;
  }

  bool ParseDescription(const Item& item, std::string* out) {
    if (item.words.size() < 2 || item.words[1].kind != TokenKind::kString) {
      Error(item.words.size() < 2 ? item.pos : item.words[1].pos,
            "'description' needs a string, e.g. description \"what this is\"");
      return false;
    }
    if (item.words.size() > 2) {
      Error(item.words[2].pos, "unexpected " + Quote(item.words[2]) + " after the description");
      return false;
    }
    *out = item.words[1].text;
    return true;
  }

  // --- Systems -------------------------------------------------------------------------------

  void CheckSystem(const Item& item) {
    System system;
    system.pos = item.pos;
    if (item.words.size() < 2 || item.words[1].kind != TokenKind::kIdentifier) {
      Error(item.words.size() < 2 ? item.pos : item.words[1].pos,
            "expected a system name after 'system'");
      return;
    }
    system.name = item.words[1].text;
    system.pos = item.words[1].pos;
    if (item.words.size() > 2) {
      Error(item.words[2].pos,
            "unexpected " + Quote(item.words[2]) + " after 'system " + system.name + "'");
    }
    if (auto it = system_lines_.find(system.name); it != system_lines_.end()) {
      Error(item.words[1].pos, "a system named '" + system.name + "' is already defined at line " +
                                   std::to_string(it->second));
      return;
    }

    SystemSettings settings;
    std::vector<const Item*> inputs, outputs, blocks;
    static const std::vector<std::string> kSystemWords = {
        "description", "type",  "and",   "or",     "implication", "aggregation",
        "defuzzifier", "allow", "input", "output", "rules",       "table"};
    std::unordered_map<std::string, SourcePos> names;  // variable names, in source order
    for (const Item& child : item.braces().children) {
      if (reporter_.stopped()) return;
      if (child.syntax_error) continue;
      const std::string word = ItemWord(child);
      if ((word == "input" || word == "output") && child.words.size() >= 2 &&
          child.words[1].kind == TokenKind::kIdentifier) {
        const Word& name = child.words[1];
        if (auto [it, fresh] = names.emplace(name.text, name.pos); !fresh) {
          Error(name.pos, "a variable named '" + name.text + "' is already defined at line " +
                              std::to_string(it->second.line) + " in system '" + system.name + "'");
          continue;
        }
      }
      if (child.kind == Kind::kRule) {
        Error(child.pos, "a rule must be inside a 'rules { … }' block");
      } else if (child.kind == Kind::kTable) {
        blocks.push_back(&child);
      } else if (word == "input") {
        inputs.push_back(&child);
      } else if (word == "output") {
        outputs.push_back(&child);
      } else if (word == "rules") {
        if (child.kind != Kind::kBlock) {
          Error(child.pos, "expected '{' after 'rules'");
        } else {
          blocks.push_back(&child);
        }
      } else if (child.kind == Kind::kBlock) {
        Error(child.pos, "unknown block '" + word + "' in a system" +
                             DidYouMean(word, {"input", "output", "rules", "table"}));
      } else if (word == "description") {
        ParseDescription(child, &system.description);
      } else if (word == "type") {
        if (auto t = OneOf(child, SystemTypes(), "system type")) system.type = *t;
      } else if (word == "and") {
        if (auto t = OneOf(child, TNorms(), "and-operator (T-norm)", false)) {
          settings.conjunction = *t;
        }
      } else if (word == "or") {
        if (auto s = OneOf(child, SNorms(), "or-operator (S-norm)", false)) {
          settings.disjunction = *s;
        }
      } else if (word == "implication") {
        if (auto t = OneOf(child, TNorms(), "implication (T-norm)")) settings.implication = *t;
      } else if (word == "aggregation") {
        if (auto s = OneOf(child, SNorms(), "aggregation (S-norm)")) settings.aggregation = *s;
      } else if (word == "defuzzifier") {
        if (auto d = ParseDefuzzifier(child)) settings.defuzzifier = *d;
      } else if (word == "allow") {
        if (child.words.size() == 2 && child.words[1].text == "gap") {
          settings.allow_gap = true;
        } else if (child.words.size() == 2 && child.words[1].text == "contradiction") {
          settings.allow_contradiction = true;
        } else {
          Error(child.words.size() > 1 ? child.words[1].pos : child.pos,
                "expected 'allow gap' or 'allow contradiction'");
        }
      } else {
        Error(child.pos,
              "unknown keyword '" + word + "' in a system" + DidYouMean(word, kSystemWords));
      }
    }

    // Variables: inputs first, so that a linear term can count the system's inputs.
    for (const Item* v : inputs) {
      if (reporter_.stopped()) return;
      Variable variable;
      if (CheckVariable(*v, false, system, &variable, nullptr)) {
        system.inputs.push_back(std::move(variable));
      }
    }
    std::vector<OutputSettings> output_settings;
    for (const Item* v : outputs) {
      if (reporter_.stopped()) return;
      Variable variable;
      OutputSettings own;
      if (CheckVariable(*v, true, system, &variable, &own)) {
        system.outputs.push_back(std::move(variable));
        output_settings.push_back(own);
      }
    }

    // Rule blocks (a table outside a `rules` block is a block of its own).
    std::unordered_set<std::string> block_names;
    for (const Item* b : blocks) {
      if (reporter_.stopped()) return;
      RuleBlock block;
      block.conjunction = settings.conjunction.value_or(TNorm::kMinimum);
      block.disjunction = settings.disjunction.value_or(SNorm::kMaximum);
      block.implication = settings.implication.value_or(TNorm::kMinimum);
      block.pos = b->pos;
      if (b->kind == Kind::kTable) {
        CheckTable(*b, system, block);
      } else {
        CheckRuleBlock(*b, system, block);
        if (!block.name.empty() && !block_names.insert(block.name).second) {
          Error(b->words[1].pos, "a rule block named '" + block.name +
                                     "' is already defined in system '" + system.name + "'");
        }
      }
      system.blocks.push_back(std::move(block));
    }

    // Output settings that depend on the rules (exact integration needs piecewise-linear sets).
    for (std::size_t o = 0; o < system.outputs.size(); ++o) {
      Variable& out = system.outputs[o];
      out.aggregation =
          output_settings[o].aggregation.value_or(settings.aggregation.value_or(SNorm::kMaximum));
      DefuzzSpec spec;
      if (output_settings[o].defuzzifier) {
        spec = *output_settings[o].defuzzifier;
      } else if (settings.defuzzifier) {
        spec = *settings.defuzzifier;
      } else {
        spec.type = system.type == SystemType::kMamdani ? DefuzzifierType::kCentroid
                                                        : DefuzzifierType::kWeightedAverage;
        spec.spelling = ToString(spec.type);
        spec.pos = out.pos;
      }
      FinishDefuzzifier(system, static_cast<int>(o), spec);
    }

    if (!reporter_.has_errors()) {
      CheckUsage(system);
      CheckDuplicates(system, settings.allow_contradiction);
      if (!settings.allow_gap) CheckCoverage(system);
    }
    system_lines_.emplace(system.name, system.pos.line);
    for (std::size_t o = 0; o < system.outputs.size(); ++o) {
      earlier_outputs_.emplace(system.outputs[o].name, std::make_pair(model_.systems.size(), o));
    }
    model_.systems.push_back(std::move(system));
  }

  void FinishDefuzzifier(System& system, int output, const DefuzzSpec& spec) {
    Variable& out = system.outputs[output];
    out.defuzzifier.type = spec.type;
    out.defuzzifier.weighted = spec.weighted;
    const bool weighted = spec.type == DefuzzifierType::kWeightedAverage ||
                          spec.type == DefuzzifierType::kWeightedSum;
    if (system.type != SystemType::kMamdani && !weighted) {
      Error(spec.pos,
            "a " + std::string(system.type == SystemType::kTakagiSugeno ? "tsk" : "tsukamoto") +
                " system needs 'defuzzifier weighted_average' or 'weighted_sum', not '" +
                spec.spelling + "'");
      return;
    }
    if (weighted) {
      out.defuzzifier.resolution = 0;
      return;
    }
    if (spec.mode == DefuzzSpec::Mode::kResolution) {
      out.defuzzifier.resolution = spec.resolution;
      return;
    }
    const std::string reason = NotPiecewiseLinearReason(system, output);
    if (spec.mode == DefuzzSpec::Mode::kExact && !reason.empty()) {
      Error(spec.pos, "'" + spec.spelling + " exact' needs a piecewise-linear output set, but " +
                          reason + "; use 'resolution N'");
      return;
    }
    out.defuzzifier.resolution = reason.empty() ? 0 : 100;
  }

  // Why the aggregated set of `output` is not piecewise linear (empty when it is).
  static std::string NotPiecewiseLinearReason(const System& system, int output) {
    const Variable& out = system.outputs[output];
    for (const Term& t : out.terms) {
      if (!IsPiecewiseLinear(t.type)) {
        return "term '" + t.name + "' of '" + out.name + "' is a " + ToString(t.type);
      }
    }
    if (out.aggregation != SNorm::kMaximum && out.aggregation != SNorm::kBoundedSum &&
        out.aggregation != SNorm::kUnboundedSum && out.aggregation != SNorm::kNone) {
      return std::string("aggregation '") + ToString(out.aggregation) + "' is not piecewise linear";
    }
    for (const RuleBlock& block : system.blocks) {
      bool concludes = false;
      for (const Rule& rule : block.rules) {
        for (const Consequent& c : rule.consequents) {
          if (c.output != output) continue;
          concludes = true;
          if (!c.hedges.empty()) {
            return "a rule at line " + std::to_string(rule.pos.line) + " hedges '" + out.name + "'";
          }
        }
      }
      if (concludes && block.implication != TNorm::kMinimum &&
          block.implication != TNorm::kAlgebraicProduct) {
        return std::string("implication '") + ToString(block.implication) +
               "' is not piecewise linear";
      }
    }
    return {};
  }

  // --- Variables -----------------------------------------------------------------------------

  // Finds an output of an earlier system with this name (the file's chaining).
  const Variable* ChainedOutput(const std::string& name) const {
    const auto it = earlier_outputs_.find(name);
    if (it == earlier_outputs_.end()) return nullptr;
    return &model_.systems[it->second.first].outputs[it->second.second];
  }

  bool CheckVariable(const Item& item, bool is_output, const System& system, Variable* variable,
                     OutputSettings* own) {
    const char* kind = is_output ? "output" : "input";
    const auto& w = item.words;
    if (w.size() < 2 || w[1].kind != TokenKind::kIdentifier) {
      Error(w.size() < 2 ? item.pos : w[1].pos,
            std::string("expected a variable name after '") + kind + "'");
      return false;
    }
    variable->name = w[1].text;
    variable->pos = w[1].pos;
    std::size_t next = 2;
    bool has_range = false;
    if (next < w.size() && w[next].kind == TokenKind::kLBracket) {
      double lo = 0, hi = 0;
      if (w.size() < next + 5 || !NumberOf(w[next + 1], &lo) ||
          w[next + 2].kind != TokenKind::kComma || !NumberOf(w[next + 3], &hi) ||
          w[next + 4].kind != TokenKind::kRBracket) {
        Error(w[next].pos, "expected a range '[min, max]' after '" + std::string(kind) + " " +
                               variable->name + "'");
        return false;
      }
      if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
        Error(w[next].pos, "bad range [" + w[next + 1].text + ", " + w[next + 3].text + "] of '" +
                               variable->name + "': min must be less than max, both finite");
        return false;
      }
      variable->min = lo;
      variable->max = hi;
      variable->min_span = w[next + 1].span();
      variable->max_span = w[next + 3].span();
      has_range = true;
      next += 5;
    }
    if (next < w.size() && w[next].kind == TokenKind::kIdentifier && w[next].text == "tune") {
      variable->tune = true;
      ++next;
    }
    if (next < w.size()) {
      Error(w[next].pos, "unexpected " + Quote(w[next]) + " after '" + std::string(kind) + " " +
                             variable->name + "'" +
                             (has_range ? "" : " (a range is written '[min, max]')"));
      return false;
    }
    if (!has_range) {
      const Variable* source = is_output ? nullptr : ChainedOutput(variable->name);
      if (source == nullptr) {
        Error(w[1].pos, std::string(kind) + " '" + variable->name +
                            "' needs a range '[min, max]' (only an input that reads an earlier "
                            "system's output may leave it out)");
        return false;
      }
      variable->min = source->min;
      variable->max = source->max;
    }

    std::unordered_map<std::string, int> term_lines;
    static const std::vector<std::string> kInputWords = {"description", "clamp", "disabled",
                                                         "term"};
    static const std::vector<std::string> kOutputWords = {
        "description", "clamp", "disabled", "term", "default", "aggregation", "defuzzifier"};
    for (const Item& child : item.braces().children) {
      if (reporter_.stopped()) return false;
      if (child.syntax_error) continue;
      const std::string word = ItemWord(child);
      if (child.kind != Kind::kStatement) {
        Error(child.pos, "unexpected '" + word + "' in " + kind + " '" + variable->name +
                             "' (rules go in a 'rules { … }' block of the system)");
      } else if (word == "term") {
        Term term;
        if (CheckTerm(child, is_output, system, *variable, &term)) {
          if (auto [it, fresh] = term_lines.emplace(term.name, term.pos.line); !fresh) {
            Error(term.pos, "a term named '" + term.name + "' is already defined at line " +
                                std::to_string(it->second) + " in '" + variable->name + "'");
          } else {
            variable->terms.push_back(std::move(term));
          }
        }
      } else if (word == "description") {
        ParseDescription(child, &variable->description);
      } else if (word == "clamp") {
        if (ExpectNoArgs(child)) variable->clamp = true;
      } else if (word == "disabled") {
        if (ExpectNoArgs(child)) variable->enabled = false;
      } else if (is_output && word == "default") {
        CheckDefault(child, variable);
      } else if (is_output && word == "aggregation") {
        if (auto s = OneOf(child, SNorms(), "aggregation (S-norm)")) own->aggregation = *s;
      } else if (is_output && word == "defuzzifier") {
        if (auto d = ParseDefuzzifier(child)) own->defuzzifier = *d;
      } else if (!is_output &&
                 (word == "default" || word == "aggregation" || word == "defuzzifier")) {
        Error(child.pos, "'" + word + "' applies to outputs only");
      } else {
        Error(child.pos, "unknown keyword '" + word + "' in " + kind + " '" + variable->name + "'" +
                             DidYouMean(word, is_output ? kOutputWords : kInputWords));
      }
    }
    return true;
  }

  void CheckDefault(const Item& item, Variable* variable) {
    const auto& w = item.words;
    double value = 0;
    if (w.size() == 2 && NumberOf(w[1], &value)) {
      variable->default_value = value;
      return;
    }
    if (w.size() >= 2 && w[1].text == "previous") {
      if (w.size() == 2) {
        variable->lock_previous = true;
        return;
      }
      if (w.size() == 4 && w[2].text == "or" && NumberOf(w[3], &value)) {
        variable->lock_previous = true;
        variable->default_value = value;
        return;
      }
    }
    Error(w.size() > 1 ? w[1].pos : item.pos,
          "expected 'default NUMBER', 'default nan', 'default previous' or "
          "'default previous or NUMBER'");
  }

  bool CheckTerm(const Item& item, bool is_output, const System& system, const Variable& variable,
                 Term* term) {
    const auto& w = item.words;
    if (w.size() < 2 || w[1].kind != TokenKind::kIdentifier) {
      Error(w.size() < 2 ? item.pos : w[1].pos, "expected a term name after 'term'");
      return false;
    }
    term->name = w[1].text;
    term->pos = w[1].pos;
    const std::vector<std::string> type_names = NamesOf(TermTypes());
    if (w.size() < 3 || w[2].kind != TokenKind::kIdentifier) {
      Error(w.size() < 3 ? w[1].pos : w[2].pos, "expected a term type after 'term " + term->name +
                                                    "' (" + Join(type_names, ", ") + ")");
      return false;
    }
    bool found = false;
    for (const auto& s : TermTypes()) {
      if (w[2].text == s.name) {
        term->type = s.value;
        found = true;
        break;
      }
    }
    if (!found) {
      Error(w[2].pos, "unknown term type '" + w[2].text + "'" + DidYouMean(w[2].text, type_names));
      return false;
    }
    const std::string type_name(w[2].text);
    std::size_t next = 3;
    if (term->type == TermType::kFunction) {
      if (next >= w.size() || w[next].kind != TokenKind::kString) {
        Error(next < w.size() ? w[next].pos : w[2].pos,
              "a function term needs its formula as a string, e.g. term F function \"2*x + 1\"");
        return false;
      }
      term->formula = w[next].text;
      ++next;
    }
    double value = 0;
    while (next < w.size() && NumberOf(w[next], &value)) {
      if (!std::isfinite(value)) {
        Error(w[next].pos, "parameter " + Quote(w[next]) + " of term '" + term->name +
                               "' is not a finite number");
        return false;
      }
      term->params.push_back(value);
      term->param_spans.push_back(w[next].span());
      ++next;
    }
    while (next < w.size()) {
      if (w[next].text == "height" && w[next].kind == TokenKind::kIdentifier) {
        if (next + 1 >= w.size() || !NumberOf(w[next + 1], &value) || !std::isfinite(value)) {
          Error(w[next].pos, "expected a number after 'height'");
          return false;
        }
        term->height = value;
        next += 2;
      } else if (w[next].text == "tune" && w[next].kind == TokenKind::kIdentifier) {
        term->tune = true;
        ++next;
      } else {
        Error(w[next].pos, "unexpected " + Quote(w[next]) + " in term '" + term->name +
                               "' (after the parameters come only 'height H' and 'tune')");
        return false;
      }
    }
    if (!is_output && (term->type == TermType::kLinear || term->type == TermType::kFunction)) {
      Error(w[2].pos, "'" + type_name + "' terms belong to outputs (TSK consequents)");
      return false;
    }
    if (is_output && system.type == SystemType::kMamdani &&
        (term->type == TermType::kLinear || term->type == TermType::kFunction)) {
      Error(w[2].pos, "'" + type_name + "' terms need a 'type tsk' system");
      return false;
    }
    const int count = static_cast<int>(term->params.size());
    const int expected = ParameterCount(term->type);
    if (term->type == TermType::kLinear) {
      const int want = static_cast<int>(system.inputs.size()) + 1;
      if (count != want) {
        Error(w[2].pos, "'linear' takes " + std::to_string(want) + " parameter" +
                            (want == 1 ? "" : "s") + " here (one per input of system '" +
                            system.name + "' and a constant), found " + std::to_string(count));
        return false;
      }
    } else if (term->type == TermType::kDiscrete) {
      if (count < 2 || count % 2 != 0) {
        Error(w[2].pos, "'discrete' takes pairs of numbers 'x y', found " + std::to_string(count) +
                            " number" + (count == 1 ? "" : "s"));
        return false;
      }
    } else if (count != expected) {
      Error(w[2].pos, "'" + type_name + "' takes " + std::to_string(expected) + " parameter" +
                          (expected == 1 ? "" : "s") + ", found " + std::to_string(count));
      return false;
    }
    CheckTermShape(*term, type_name, variable);
    return true;
  }

  void CheckTermShape(const Term& term, const std::string& type_name, const Variable& variable) {
    // Shapes given by ordered points: the points in order, within the variable's range.
    const TermTypeInfo& info = TermTypeOf(term.type);
    if (!info.ordered) return;
    const auto& p = term.params;
    bool ordered = true;
    std::string order;  // "a <= b <= c <= d" in the letters of the parameters
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (i > 0) {
        ordered = ordered && p[i - 1] <= p[i];
        order += " <= ";
      }
      order += static_cast<char>('a' + i);
    }
    if (!ordered) {
      Warn(term.pos, "the points of " + type_name + " '" + term.name +
                         "' are out of order (expected " + order + ")");
    }
    for (double x : p) {
      if (x < variable.min || x > variable.max) {
        Warn(term.pos, "point " + Num(x) + " of " + type_name + " '" + term.name +
                           "' lies outside the range [" + Num(variable.min) + ", " +
                           Num(variable.max) + "] of '" + variable.name + "'");
        break;
      }
    }
  }

  // --- Rules ---------------------------------------------------------------------------------

  void CheckRuleBlock(const Item& item, const System& system, RuleBlock& block) {
    const auto& w = item.words;
    if (w.size() >= 2) {
      if (w[1].kind != TokenKind::kIdentifier) {
        Error(w[1].pos, "expected a block name or '{' after 'rules', found " + Quote(w[1]));
      } else {
        block.name = w[1].text;
      }
      if (w.size() > 2) {
        Error(w[2].pos, "unexpected " + Quote(w[2]) + " after 'rules " + w[1].text + "'");
      }
    }
    static const std::vector<std::string> kBlockWords = {"description", "disabled", "and",  "or",
                                                         "implication", "if",       "table"};
    block.rules.reserve(item.braces().children.size());  // usually one rule an item
    for (const Item& child : item.braces().children) {
      if (reporter_.stopped()) return;
      if (child.syntax_error) continue;
      const std::string word = ItemWord(child);
      if (child.kind == Kind::kRule) {
        Rule rule;
        if (CheckRule(child, system, &rule)) block.rules.push_back(std::move(rule));
      } else if (child.kind == Kind::kTable) {
        CheckTable(child, system, block);
      } else if (child.kind == Kind::kBlock) {
        Error(child.pos, "unexpected block '" + word + "' in a rule block");
      } else if (word == "description") {
        ParseDescription(child, &block.description);
      } else if (word == "disabled") {
        if (ExpectNoArgs(child)) block.enabled = false;
      } else if (word == "and") {
        if (auto t = OneOf(child, TNorms(), "and-operator (T-norm)", false)) block.conjunction = *t;
      } else if (word == "or") {
        if (auto s = OneOf(child, SNorms(), "or-operator (S-norm)", false)) block.disjunction = *s;
      } else if (word == "implication") {
        if (auto t = OneOf(child, TNorms(), "implication (T-norm)")) block.implication = *t;
      } else {
        Error(child.pos, "unknown keyword '" + word + "' in a rule block" +
                             DidYouMean(word, kBlockWords) + " (rules start with 'if')");
      }
    }
  }

  std::vector<std::string> VariableNames(const System& system) const {
    std::vector<std::string> names;
    for (const Variable& v : system.inputs) names.push_back(v.name);
    for (const Variable& v : system.outputs) names.push_back(v.name);
    return names;
  }
  static std::vector<std::string> TermNames(const Variable& v) {
    std::vector<std::string> names;
    for (const Term& t : v.terms) names.push_back(t.name);
    return names;
  }

  // Resolves `term` of `variable`; -1 with an error when it is not one of its terms.
  int ResolveTerm(const Variable& variable, const Word& term) {
    const int index = variable.FindTerm(std::string(term.text));
    if (index < 0) {
      Error(term.pos, "'" + term.text + "' is not a term of '" + variable.name + "'" +
                          DidYouMean(term.text, TermNames(variable)));
    }
    return index;
  }

  bool ResolveProposition(const ExprNode& node, const System& system, Expression* out) {
    out->kind = Expression::Kind::kProposition;
    out->pos = node.variable.pos;
    const std::string name(node.variable.text);  // Find* take a std::string
    const Variable* variable = nullptr;
    if (node.activation) {
      const int o = system.FindOutput(name);
      if (o < 0) {
        std::vector<std::string> outputs;
        for (const Variable& v : system.outputs) outputs.push_back(v.name);
        Error(node.variable.pos, "'" + name + "' is not an output of system '" + system.name + "'" +
                                     DidYouMean(name, outputs));
        return false;
      }
      out->variable = VariableRef{true, o};
      variable = &system.outputs[o];
    } else {
      const int i = system.FindInput(name);
      if (i < 0) {
        if (system.FindOutput(name) >= 0) {
          Error(node.variable.pos, "'" + name + "' is an output of system '" + system.name +
                                       "'; to read the activation degree of its term write "
                                       "'activation(" +
                                       name + ") is " + node.term.text + "'");
        } else {
          Error(node.variable.pos, "unknown variable '" + name + "' in system '" + system.name +
                                       "'" + DidYouMean(name, VariableNames(system)));
        }
        return false;
      }
      out->variable = VariableRef{false, i};
      variable = &system.inputs[i];
    }
    for (const Word& h : node.hedges) out->hedges.push_back(HedgeOf(h.text));
    if (node.term.text == "any") {
      if (!node.hedges.empty()) {
        Error(node.hedges.front().pos, "'any' takes no hedges");
        return false;
      }
      out->hedges.push_back(Hedge::kAny);
      out->term = -1;
      return true;
    }
    out->term = ResolveTerm(*variable, node.term);
    return out->term >= 0;
  }

  bool Resolve(const ExprNode& node, const System& system, Expression* out) {
    switch (node.kind) {
      case ExprNode::Kind::kProposition:
        return ResolveProposition(node, system, out);
      case ExprNode::Kind::kNot:
        out->kind = Expression::Kind::kNot;
        out->pos = node.pos;
        out->children.emplace_back();
        return Resolve(node.children[0], system, &out->children[0]);
      case ExprNode::Kind::kAnd:
      case ExprNode::Kind::kOr: {
        // A chain joins left to right: ((a and b) and c), as fuzzylite reads it.
        const Expression::Kind kind =
            node.kind == ExprNode::Kind::kAnd ? Expression::Kind::kAnd : Expression::Kind::kOr;
        Expression acc;
        bool ok = Resolve(node.children[0], system, &acc);
        for (std::size_t i = 1; i < node.children.size(); ++i) {
          Expression joined;
          joined.kind = kind;
          joined.pos = acc.pos;
          joined.children.resize(2);
          joined.children[0] = std::move(acc);
          ok = Resolve(node.children[i], system, &joined.children[1]) && ok;
          acc = std::move(joined);
        }
        *out = std::move(acc);
        return ok;
      }
    }
    return false;
  }

  bool ResolveConsequent(const Word& variable_word, Parts<Word> hedges, const Word& term_word,
                         const System& system, Consequent* out) {
    out->pos = variable_word.pos;
    const int o = system.FindOutput(std::string(variable_word.text));
    if (o < 0) {
      std::vector<std::string> outputs;
      for (const Variable& v : system.outputs) outputs.push_back(v.name);
      Error(variable_word.pos, "'" + variable_word.text + "' is not an output of system '" +
                                   system.name + "'" + DidYouMean(variable_word.text, outputs));
      return false;
    }
    out->output = o;
    for (const Word& h : hedges) out->hedges.push_back(HedgeOf(h.text));
    if (term_word.text == "any") {
      Error(term_word.pos, "'any' cannot be a conclusion");
      return false;
    }
    out->term = ResolveTerm(system.outputs[o], term_word);
    return out->term >= 0;
  }

  bool CheckRule(const Item& item, const System& system, Rule* rule) {
    rule->pos = item.pos;
    rule->text = PrintRule(item.rule);
    bool ok = Resolve(item.rule.antecedent, system, &rule->antecedent);
    for (const ConsequentNode& c : item.rule.consequents) {
      Consequent consequent;
      if (!ResolveConsequent(c.variable, c.hedges, c.term, system, &consequent)) {
        ok = false;
        continue;
      }
      for (const Consequent& earlier : rule->consequents) {
        if (earlier.output == consequent.output) {
          Error(c.variable.pos, "output '" + c.variable.text + "' is concluded twice in one rule");
          ok = false;
        }
      }
      rule->consequents.push_back(std::move(consequent));
    }
    if (item.rule.has_weight && !CheckWeight(item.rule.weight, &rule->weight)) ok = false;
    return ok;
  }

  bool CheckWeight(const Word& word, double* weight) {
    double w = 0;
    if (!NumberOf(word, &w) || !(w >= 0 && w <= 1)) {
      Error(word.pos, "a rule weight must be a number from 0 to 1, found " + Quote(word));
      return false;
    }
    *weight = w;
    return true;
  }

  // --- Tables --------------------------------------------------------------------------------

  struct Cell {
    bool none = true;  // '-'
    Word term;
    bool has_weight = false;
    Word weight;
    SourcePos pos;
  };

  // Splits a table row into cells: `-`, `TERM` or `TERM@W`; `->` is returned as its own cell
  // with term.text "->".
  bool SplitCells(const TableRow& row, std::vector<Cell>* cells) {
    const auto& w = row.words;
    for (std::size_t i = 0; i < w.size(); ++i) {
      Cell cell;
      cell.pos = w[i].pos;
      if (w[i].kind == TokenKind::kDash) {
        cells->push_back(cell);
        continue;
      }
      if (w[i].kind == TokenKind::kArrow) {
        cell.none = false;
        cell.term = w[i];
        cells->push_back(cell);
        continue;
      }
      if (w[i].kind != TokenKind::kIdentifier) {
        Error(w[i].pos, "expected a term name, '-' or '->' in the table, found " + Quote(w[i]));
        return false;
      }
      cell.none = false;
      cell.term = w[i];
      if (i + 1 < w.size() && w[i + 1].kind == TokenKind::kAt) {
        if (i + 2 >= w.size()) {
          Error(w[i + 1].pos, "expected a weight after '@'");
          return false;
        }
        cell.has_weight = true;
        cell.weight = w[i + 2];
        i += 2;
      }
      cells->push_back(cell);
    }
    return true;
  }

  void AddTableRule(const System& system, RuleBlock& block,
                    const std::vector<std::pair<int, const Cell*>>& conditions, int output,
                    const Cell& conclusion) {
    Rule rule;
    rule.pos = conclusion.pos;
    std::string text = "if ";
    bool ok = true;
    Expression acc;
    bool first = true;
    for (const auto& [input, cell] : conditions) {
      Expression prop;
      prop.kind = Expression::Kind::kProposition;
      prop.pos = cell->pos;
      prop.variable = VariableRef{false, input};
      prop.term = ResolveTerm(system.inputs[input], cell->term);
      ok = ok && prop.term >= 0;
      if (!first) text += " and ";
      text += system.inputs[input].name + " is " + cell->term.text;
      if (first) {
        acc = std::move(prop);
        first = false;
      } else {
        Expression joined;
        joined.kind = Expression::Kind::kAnd;
        joined.pos = acc.pos;
        joined.children.push_back(std::move(acc));
        joined.children.push_back(std::move(prop));
        acc = std::move(joined);
      }
    }
    if (first) {
      // A row of don't-cares always fires.
      acc.kind = Expression::Kind::kProposition;
      acc.pos = conclusion.pos;
      acc.variable = VariableRef{false, 0};
      acc.hedges = {Hedge::kAny};
      acc.term = -1;
      text += system.inputs[0].name + " is any";
    }
    rule.antecedent = std::move(acc);
    Consequent c;
    c.output = output;
    c.pos = conclusion.pos;
    c.term = ResolveTerm(system.outputs[output], conclusion.term);
    ok = ok && c.term >= 0;
    text += " then " + system.outputs[output].name + " is " + conclusion.term.text;
    rule.consequents.push_back(c);
    if (conclusion.has_weight) {
      ok = CheckWeight(conclusion.weight, &rule.weight) && ok;
      text += " with " + Num(rule.weight);
    }
    rule.text = std::move(text);
    if (ok) block.rules.push_back(std::move(rule));
  }

  int InputIndex(const System& system, const Word& word) {
    const int i = system.FindInput(std::string(word.text));
    if (i < 0) {
      std::vector<std::string> inputs;
      for (const Variable& v : system.inputs) inputs.push_back(v.name);
      Error(word.pos, "'" + word.text + "' is not an input of system '" + system.name + "'" +
                          DidYouMean(word.text, inputs));
    }
    return i;
  }
  int OutputIndex(const System& system, const Word& word) {
    const int o = system.FindOutput(std::string(word.text));
    if (o < 0) {
      std::vector<std::string> outputs;
      for (const Variable& v : system.outputs) outputs.push_back(v.name);
      Error(word.pos, "'" + word.text + "' is not an output of system '" + system.name + "'" +
                          DidYouMean(word.text, outputs));
    }
    return o;
  }

  void CheckTable(const Item& item, const System& system, RuleBlock& block) {
    const auto& w = item.words;
    if (w.size() == 1) return CheckListTable(item, system, block);
    if (w.size() != 6 || w[1].kind != TokenKind::kIdentifier || w[2].kind != TokenKind::kEquals ||
        w[3].kind != TokenKind::kIdentifier || w[4].text != "x" ||
        w[5].kind != TokenKind::kIdentifier) {
      Error(w.size() > 1 ? w[1].pos : item.pos,
            "expected 'table OUTPUT = ROW_INPUT x COLUMN_INPUT {' (a matrix) or 'table {' (a "
            "list)");
      return;
    }
    const int output = OutputIndex(system, w[1]);
    const int row_input = InputIndex(system, w[3]);
    const int column_input = InputIndex(system, w[5]);
    if (output < 0 || row_input < 0 || column_input < 0) return;
    if (item.braces().rows.empty()) {
      Error(item.pos, "the table has no header row (the terms of '" + w[5].text + "')");
      return;
    }
    std::vector<Cell> header;
    if (!SplitCells(item.braces().rows[0], &header)) return;
    std::vector<int> column_terms;
    for (const Cell& cell : header) {
      if (cell.none || cell.has_weight || cell.term.kind != TokenKind::kIdentifier) {
        Error(cell.pos, "the header row names the terms of '" + w[5].text + "'");
        return;
      }
      column_terms.push_back(ResolveTerm(system.inputs[column_input], cell.term));
      if (column_terms.back() < 0) return;
    }
    for (std::size_t r = 1; r < item.braces().rows.size(); ++r) {
      if (reporter_.stopped()) return;
      std::vector<Cell> cells;
      if (!SplitCells(item.braces().rows[r], &cells)) continue;
      if (cells.empty()) continue;
      if (cells[0].none || cells[0].has_weight) {
        Error(cells[0].pos, "a row starts with a term of '" + w[3].text + "'");
        continue;
      }
      if (ResolveTerm(system.inputs[row_input], cells[0].term) < 0) continue;
      if (cells.size() != header.size() + 1) {
        Error(cells[0].pos, "row '" + cells[0].term.text + "' has " +
                                std::to_string(cells.size() - 1) + " cells, expected " +
                                std::to_string(header.size()) + " (one per column)");
        continue;
      }
      for (std::size_t c = 1; c < cells.size(); ++c) {
        if (cells[c].none) continue;
        if (cells[c].term.kind == TokenKind::kArrow) {
          Error(cells[c].pos, "'->' belongs in a list table ('table {')");
          break;
        }
        AddTableRule(system, block, {{row_input, &cells[0]}, {column_input, &header[c - 1]}},
                     output, cells[c]);
      }
    }
  }

  void CheckListTable(const Item& item, const System& system, RuleBlock& block) {
    if (item.braces().rows.empty()) {
      Error(item.pos, "the table has no header row ('input … -> output …')");
      return;
    }
    const TableRow& head = item.braces().rows[0];
    std::vector<int> inputs, outputs;
    int arrows = 0;
    for (const Word& word : head.words) arrows += word.kind == TokenKind::kArrow ? 1 : 0;
    if (arrows == 0) {
      Error(head.words.empty() ? item.pos : head.words[0].pos,
            "the header row of a list table is 'input … -> output …'");
      return;
    }
    bool arrow = false;
    for (const Word& word : head.words) {
      if (word.kind == TokenKind::kArrow) {
        if (arrow) {
          Error(word.pos, "the header row has more than one '->'");
          return;
        }
        arrow = true;
        continue;
      }
      if (word.kind != TokenKind::kIdentifier) {
        Error(word.pos, "expected a variable name in the table header, found " + Quote(word));
        return;
      }
      const int index = arrow ? OutputIndex(system, word) : InputIndex(system, word);
      if (index < 0) return;
      const std::vector<int>& seen = arrow ? outputs : inputs;
      if (std::find(seen.begin(), seen.end(), index) != seen.end()) {
        Error(word.pos, "'" + word.text + "' appears twice in the table header");
        return;
      }
      (arrow ? outputs : inputs).push_back(index);
    }
    if (!arrow || outputs.empty() || inputs.empty()) {
      Error(head.words.empty() ? item.pos : head.words[0].pos,
            "the header row of a list table is 'input … -> output …'");
      return;
    }
    for (std::size_t r = 1; r < item.braces().rows.size(); ++r) {
      if (reporter_.stopped()) return;
      std::vector<Cell> cells;
      if (!SplitCells(item.braces().rows[r], &cells) || cells.empty()) continue;
      const std::size_t width = inputs.size() + 1 + outputs.size();
      if (cells.size() != width || cells[inputs.size()].none ||
          cells[inputs.size()].term.kind != TokenKind::kArrow) {
        Error(cells[0].pos, "expected " + std::to_string(inputs.size()) + " input cell" +
                                (inputs.size() == 1 ? "" : "s") + ", '->' and " +
                                std::to_string(outputs.size()) + " output cell" +
                                (outputs.size() == 1 ? "" : "s") + " in this row");
        continue;
      }
      std::vector<std::pair<int, const Cell*>> conditions;
      bool ok = true;
      for (std::size_t c = 0; c < inputs.size(); ++c) {
        if (cells[c].none) continue;
        if (cells[c].has_weight || cells[c].term.kind == TokenKind::kArrow) {
          Error(cells[c].pos, "an input cell is a term name or '-'");
          ok = false;
          break;
        }
        conditions.emplace_back(inputs[c], &cells[c]);
      }
      if (!ok) continue;
      for (std::size_t o = 0; o < outputs.size(); ++o) {
        const Cell& cell = cells[inputs.size() + 1 + o];
        if (cell.none) continue;
        if (cell.term.kind == TokenKind::kArrow) {
          Error(cell.pos, "the row has more than one '->'");
          break;
        }
        AddTableRule(system, block, conditions, outputs[o], cell);
      }
    }
  }

  // --- Cross-system checks -------------------------------------------------------------------

  void CheckChaining() {
    std::unordered_map<std::string, std::size_t> producer;  // output name -> system index
    for (std::size_t s = 0; s < model_.systems.size(); ++s) {
      for (const Variable& out : model_.systems[s].outputs) {
        auto [it, fresh] = producer.emplace(out.name, s);
        if (!fresh) {
          Error(out.pos, "'" + out.name + "' is already an output of system '" +
                             model_.systems[it->second].name + "'");
        }
      }
    }
    for (std::size_t s = 0; s < model_.systems.size(); ++s) {
      for (const Variable& in : model_.systems[s].inputs) {
        auto it = producer.find(in.name);
        if (it != producer.end() && it->second > s) {
          Error(in.pos, "input '" + in.name + "' of system '" + model_.systems[s].name +
                            "' is an output of the later system '" +
                            model_.systems[it->second].name +
                            "'; a system can read only outputs of systems before it");
        }
      }
    }
  }

  // --- Warnings ------------------------------------------------------------------------------

  static void MarkUsed(const Expression& e, std::vector<std::vector<bool>>& in,
                       std::vector<std::vector<bool>>& out) {
    if (e.kind == Expression::Kind::kProposition) {
      if (e.term >= 0) (e.variable.output ? out : in)[e.variable.index][e.term] = true;
      return;
    }
    for (const Expression& c : e.children) MarkUsed(c, in, out);
  }

  void CheckUsage(const System& system) {
    std::vector<std::vector<bool>> in, out;
    for (const Variable& v : system.inputs) in.emplace_back(v.terms.size(), false);
    for (const Variable& v : system.outputs) out.emplace_back(v.terms.size(), false);
    for (const RuleBlock& block : system.blocks) {
      for (const Rule& rule : block.rules) {
        MarkUsed(rule.antecedent, in, out);
        for (const Consequent& c : rule.consequents) out[c.output][c.term] = true;
      }
    }
    for (std::size_t v = 0; v < system.inputs.size(); ++v) {
      for (std::size_t t = 0; t < in[v].size(); ++t) {
        if (!in[v][t]) {
          Warn(system.inputs[v].terms[t].pos, "term '" + system.inputs[v].terms[t].name +
                                                  "' of input '" + system.inputs[v].name +
                                                  "' is not used by any rule");
        }
      }
    }
    for (std::size_t v = 0; v < system.outputs.size(); ++v) {
      for (std::size_t t = 0; t < out[v].size(); ++t) {
        if (!out[v][t]) {
          Warn(system.outputs[v].terms[t].pos, "term '" + system.outputs[v].terms[t].name +
                                                   "' of output '" + system.outputs[v].name +
                                                   "' is not used by any rule");
        }
      }
    }
  }

  void CheckDuplicates(const System& system, bool allow_contradiction) {
    struct Seen {
      std::unordered_map<int, int> conclusions;                // conclusion id -> line
      std::unordered_map<int, std::pair<int, int>> by_output;  // output -> (term, line)
    };
    NormalForms forms;
    std::unordered_map<int, Seen> seen;  // by condition id
    int duplicates = 0, contradictions = 0;
    for (const RuleBlock& block : system.blocks) {
      for (const Rule& rule : block.rules) {
        Seen& s = seen[forms.OfCondition(rule.antecedent)];
        if (auto [it, fresh] = s.conclusions.try_emplace(forms.OfConclusion(rule), rule.pos.line);
            !fresh) {
          if (++duplicates <= kMaxWarningsPerKind) {
            Warn(rule.pos, "duplicate rule: the rule at line " + std::to_string(it->second) +
                               " says the same");
          }
          continue;
        }
        bool contradicts = false;
        for (const Consequent& c : rule.consequents) {
          auto [it, fresh] = s.by_output.try_emplace(c.output, c.term, rule.pos.line);
          if (!fresh && it->second.first != c.term && !contradicts && !allow_contradiction) {
            contradicts = true;
            if (++contradictions <= kMaxWarningsPerKind) {
              const Variable& out = system.outputs[c.output];
              Warn(rule.pos, "contradictory rule: the rule at line " +
                                 std::to_string(it->second.second) +
                                 " has the same condition but concludes '" + out.name + " is " +
                                 out.terms[it->second.first].name +
                                 "' (mark the system 'allow "
                                 "contradiction' if this is deliberate)");
            }
          }
        }
      }
    }
    if (duplicates > kMaxWarningsPerKind) {
      notes_.emplace_back(system.pos, std::to_string(duplicates - kMaxWarningsPerKind) +
                                          " more duplicate rules in system '" + system.name +
                                          "' not shown");
    }
    if (contradictions > kMaxWarningsPerKind) {
      notes_.emplace_back(system.pos, std::to_string(contradictions - kMaxWarningsPerKind) +
                                          " more contradictory rules in system '" + system.name +
                                          "' not shown");
    }
  }

  // Coverage: the inputs that rules read are sampled on a grid (101 points per input for one or
  // two inputs, fewer for more inputs so that the grid stays near 20 000 points, at least 3 per
  // input) and every grid point where no rule's degree exceeds 1e-6 is uncovered. For this check
  // `and` is min, `or` is max and `not` is 1 − x whatever the system's operators (they agree
  // about whether a degree is zero, except for products of tiny degrees).

  struct Grid {
    std::vector<int> sampled;                 // input index -> grid axis, -1 when not read
    std::vector<std::vector<double>> points;  // axis -> sample values
    std::vector<std::vector<std::vector<double>>> degree;  // input -> term -> sample
    std::vector<int> at;                                   // axis -> current sample
  };

  static double Degree(const Expression& e, const Grid& g) {
    switch (e.kind) {
      case Expression::Kind::kProposition: {
        double d = 1.0;
        if (e.term >= 0) {
          const int axis = g.sampled[e.variable.index];
          d = g.degree[e.variable.index][e.term][g.at[axis]];
        }
        for (auto h = e.hedges.rbegin(); h != e.hedges.rend(); ++h) d = ApplyHedge(*h, d);
        return d;
      }
      case Expression::Kind::kNot:
        return 1.0 - Degree(e.children[0], g);
      case Expression::Kind::kAnd:
        return std::min(Degree(e.children[0], g), Degree(e.children[1], g));
      case Expression::Kind::kOr:
        return std::max(Degree(e.children[0], g), Degree(e.children[1], g));
    }
    return 0.0;
  }

  static bool ReadsActivation(const Expression& e) {
    if (e.kind == Expression::Kind::kProposition) return e.variable.output;
    for (const Expression& c : e.children) {
      if (ReadsActivation(c)) return true;
    }
    return false;
  }

  static void MarkRead(const Expression& e, std::vector<bool>& read) {
    if (e.kind == Expression::Kind::kProposition) {
      if (!e.variable.output && e.term >= 0) read[e.variable.index] = true;
      return;
    }
    for (const Expression& c : e.children) MarkRead(c, read);
  }

  void CheckCoverage(const System& system) {
    std::vector<const Rule*> rules;
    std::vector<bool> read(system.inputs.size(), false);
    for (const RuleBlock& block : system.blocks) {
      if (!block.enabled) continue;
      for (const Rule& rule : block.rules) {
        // fuzzylite-style chaining depends on the other rules; the check does not model it.
        if (ReadsActivation(rule.antecedent)) return;
        rules.push_back(&rule);
        MarkRead(rule.antecedent, read);
      }
    }
    if (system.outputs.empty()) return;
    if (rules.empty()) {
      Warn(system.pos, "system '" + system.name + "' has no rules, so no rule ever fires");
      return;
    }
    Grid g;
    g.sampled.assign(system.inputs.size(), -1);
    int axes = 0;
    for (std::size_t i = 0; i < read.size(); ++i) {
      if (read[i]) g.sampled[i] = axes++;
    }
    if (axes == 0) return;  // only `any`: always fires
    int per_axis = 101;
    while (per_axis > 3 && std::pow(per_axis, axes) > 20000.0) --per_axis;
    const double total = std::pow(per_axis, axes);
    // Keep the check fast on huge rule bases and many inputs; it is a warning, not a proof.
    if (total > 1e6 || total * static_cast<double>(rules.size()) > 5e8) return;
    g.points.resize(axes);
    g.degree.resize(system.inputs.size());
    for (std::size_t i = 0; i < system.inputs.size(); ++i) {
      if (g.sampled[i] < 0) continue;
      const Variable& v = system.inputs[i];
      std::vector<double>& xs = g.points[g.sampled[i]];
      for (int k = 0; k < per_axis; ++k) {
        xs.push_back(k == per_axis - 1 ? v.max : v.min + (v.max - v.min) * k / (per_axis - 1));
      }
      for (const Term& t : v.terms) {
        std::vector<double> d;
        for (double x : xs) {
          const double m = Membership(t, x);
          d.push_back(std::isnan(m) ? 0.0 : m);
        }
        g.degree[i].push_back(std::move(d));
      }
    }
    g.at.assign(axes, 0);
    long long uncovered = 0;
    std::vector<int> lo(axes, per_axis), hi(axes, -1), example;
    std::size_t last_fired = 0;
    const long long count = static_cast<long long>(total);
    for (long long p = 0; p < count; ++p) {
      bool fired = false;
      // Start at the rule that fired last: neighbouring points are usually covered by it.
      for (std::size_t k = 0; k < rules.size() && !fired; ++k) {
        const std::size_t r = (last_fired + k) % rules.size();
        if (rules[r]->weight * Degree(rules[r]->antecedent, g) > kFiringThreshold) {
          fired = true;
          last_fired = r;
        }
      }
      if (!fired) {
        ++uncovered;
        if (example.empty()) example = g.at;
        for (int a = 0; a < axes; ++a) {
          lo[a] = std::min(lo[a], g.at[a]);
          hi[a] = std::max(hi[a], g.at[a]);
        }
      }
      for (int a = 0; a < axes; ++a) {
        if (++g.at[a] < per_axis) break;
        g.at[a] = 0;
      }
    }
    if (uncovered == 0) return;
    std::string region, at;
    for (std::size_t i = 0; i < system.inputs.size(); ++i) {
      const int a = g.sampled[i];
      if (a < 0) continue;
      if (!region.empty()) {
        region += ", ";
        at += ", ";
      }
      region += system.inputs[i].name + " in [" + Num(g.points[a][lo[a]]) + ", " +
                Num(g.points[a][hi[a]]) + "]";
      at += system.inputs[i].name + " = " + Num(g.points[a][example[a]]);
    }
    Warn(system.pos, "coverage gap in system '" + system.name + "': no rule fires at " +
                         std::to_string(uncovered) + " of " + std::to_string(count) +
                         " sampled points, within " + region + " (e.g. at " + at +
                         "); mark the system 'allow gap' if this is deliberate");
  }

  const RulesDocument& document_;
  Reporter& reporter_;
  Model& model_;
  std::vector<std::pair<SourcePos, std::string>> warnings_;
  std::vector<std::pair<SourcePos, std::string>> notes_;
  // Hash lookups keep files with many systems linear.
  std::unordered_map<std::string, int> system_lines_;
  std::unordered_map<std::string, std::pair<std::size_t, std::size_t>> earlier_outputs_;
};

}  // namespace

void Check(const RulesDocument& document, Reporter& reporter, Model& model) {
  Checker(document, reporter, model).Run();
}

}  // namespace terrafis::fis::detail
