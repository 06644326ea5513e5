// The canonical printer of .rules files (`terrafis fmt`), the model-to-.rules exporter and the
// number formatting they share.
//
// Canonical form: two-space indentation, one item per line, single spaces between words, numbers
// in their shortest round-trip spelling, term names and types aligned in columns, table cells
// aligned, comments kept where they were (whole-line comments before their item, end-of-line
// comments after it) and at most one blank line where the source had any. It is a function of the
// parse tree only, so printing the tree of its own output gives the same text (idempotence).
#include <algorithm>
#include <charconv>
#include <cmath>

#include "rules_document.h"
#include "terrafis/fis/rules.h"

namespace terrafis::fis {

std::string FormatNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  if (ec != std::errc()) return "nan";
  return std::string(buffer, end);
}

namespace detail {
namespace {

std::string WordText(const Word& w) {
  switch (w.kind) {
    case TokenKind::kNumber:
      return FormatNumber(w.number());
    case TokenKind::kString:
      return QuoteString(w.text);
    default:
      return std::string(w.text);
  }
}

bool NoSpaceAfter(TokenKind k) {
  return k == TokenKind::kLBracket || k == TokenKind::kLParen || k == TokenKind::kAt;
}
bool NoSpaceBefore(TokenKind k) {
  return k == TokenKind::kRBracket || k == TokenKind::kRParen || k == TokenKind::kComma ||
         k == TokenKind::kAt;
}

std::string PrintWords(const std::vector<Word>& words, std::size_t from = 0) {
  std::string out;
  for (std::size_t i = from; i < words.size(); ++i) {
    if (i > from && !NoSpaceAfter(words[i - 1].kind) && !NoSpaceBefore(words[i].kind)) {
      out += ' ';
    }
    out += WordText(words[i]);
  }
  return out;
}

// " is very TERM": the part of a condition or a conclusion after the variable.
void AppendIsHedgesTerm(std::string& s, Parts<Word> hedges, const Word& term) {
  s += " is ";
  for (const Word& h : hedges) {
    s += h.text;
    s += ' ';
  }
  s += term.text;
}

// Appends rather than returns: a rule base of 100 000 rules prints every rule once while it is
// checked (Rule::text), and temporaries per node would dominate that.
void AppendExpr(std::string& s, const ExprNode& node) {
  if (node.parenthesized) s += '(';
  switch (node.kind) {
    case ExprNode::Kind::kProposition:
      if (node.activation) {
        s += "activation(";
        s += node.variable.text;
        s += ')';
      } else {
        s += node.variable.text;
      }
      AppendIsHedgesTerm(s, node.hedges, node.term);
      break;
    case ExprNode::Kind::kNot:
      s += "not ";
      AppendExpr(s, node.children[0]);
      break;
    case ExprNode::Kind::kAnd:
    case ExprNode::Kind::kOr: {
      const char* joiner = node.kind == ExprNode::Kind::kAnd ? " and " : " or ";
      for (std::size_t i = 0; i < node.children.size(); ++i) {
        if (i > 0) s += joiner;
        AppendExpr(s, node.children[i]);
      }
      break;
    }
  }
  if (node.parenthesized) s += ')';
}

void Line(std::string& out, int indent, std::string_view text, std::string_view trailing) {
  out.append(indent, ' ');
  out += text;
  if (!trailing.empty()) {
    if (!text.empty()) out += "  ";
    out += trailing;
  }
  out += '\n';
}

void PrintComments(std::string& out, int indent, const std::vector<Comment>& comments,
                   bool blank_first) {
  for (std::size_t i = 0; i < comments.size(); ++i) {
    if (comments[i].blank_line_before && (i > 0 || blank_first)) out += '\n';
    Line(out, indent, comments[i].text, "");
  }
}

std::string Pad(const std::string& s, std::size_t width) {
  return s.size() >= width ? s : s + std::string(width - s.size(), ' ');
}

// A table row as cells: `TERM@W` is one cell.
std::vector<std::string> Cells(const TableRow& row) {
  std::vector<std::string> cells;
  for (std::size_t i = 0; i < row.words.size(); ++i) {
    std::string cell = WordText(row.words[i]);
    if (i + 1 < row.words.size() && row.words[i + 1].kind == TokenKind::kAt) {
      cell += "@";
      if (i + 2 < row.words.size()) cell += WordText(row.words[i + 2]);
      i += 2;
    }
    cells.push_back(std::move(cell));
  }
  return cells;
}

void PrintItems(std::string& out, const std::vector<Item>& items, int indent);

void PrintTable(std::string& out, const Item& item, int indent) {
  const bool matrix = item.words.size() > 1;
  std::vector<std::vector<std::string>> rows;
  for (std::size_t r = 0; r < item.braces().rows.size(); ++r) {
    rows.push_back(Cells(item.braces().rows[r]));
    // The header of a matrix names the columns; it starts one cell to the right.
    if (matrix && r == 0) rows.back().insert(rows.back().begin(), std::string());
  }
  std::vector<std::size_t> widths;
  for (const auto& row : rows) {
    if (widths.size() < row.size()) widths.resize(row.size(), 0);
    for (std::size_t c = 0; c < row.size(); ++c) widths[c] = std::max(widths[c], row[c].size());
  }
  Line(out, indent, PrintWords(item.words) + " {", item.braces().open_trailing);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const Comments& comments = item.braces().rows[r].comments;
    if (r > 0 && comments.blank_line_before) out += '\n';
    PrintComments(out, indent + 2, comments.leading, false);
    std::string text;
    for (std::size_t c = 0; c < rows[r].size(); ++c) {
      if (c > 0) text += "  ";
      text += c + 1 < rows[r].size() ? Pad(rows[r][c], widths[c]) : rows[r][c];
    }
    Line(out, indent + 2, text, comments.trailing);
  }
  PrintComments(out, indent + 2, item.braces().closing_comments, !rows.empty());
  Line(out, indent, "}", item.braces().close_trailing);
}

void PrintBlock(std::string& out, const Item& item, int indent) {
  const std::string header = PrintWords(item.words);
  if (item.braces().children.empty() && item.braces().closing_comments.empty() &&
      item.braces().open_trailing.empty()) {
    Line(out, indent, header + " {}", item.braces().close_trailing);
    return;
  }
  Line(out, indent, header + " {", item.braces().open_trailing);
  PrintItems(out, item.braces().children, indent + 2);
  PrintComments(out, indent + 2, item.braces().closing_comments, !item.braces().children.empty());
  Line(out, indent, "}", item.braces().close_trailing);
}

void PrintItems(std::string& out, const std::vector<Item>& items, int indent) {
  // Term names and types line up in columns within a block.
  std::size_t name_width = 0, type_width = 0;
  for (const Item& item : items) {
    if (item.kind == Item::Kind::kStatement && item.words.size() >= 3 &&
        item.words[0].text == "term") {
      name_width = std::max(name_width, WordText(item.words[1]).size());
      type_width = std::max(type_width, WordText(item.words[2]).size());
    }
  }
  for (std::size_t i = 0; i < items.size(); ++i) {
    const Item& item = items[i];
    if (i > 0 && item.comments.blank_line_before) out += '\n';
    PrintComments(out, indent, item.comments.leading, false);
    switch (item.kind) {
      case Item::Kind::kStatement: {
        std::string text;
        if (item.words.size() >= 3 && item.words[0].text == "term") {
          const std::string rest = PrintWords(item.words, 3);
          text = "term " + Pad(WordText(item.words[1]), name_width) + " " +
                 (rest.empty() ? WordText(item.words[2])
                               : Pad(WordText(item.words[2]), type_width) + " " + rest);
        } else {
          text = PrintWords(item.words);
        }
        Line(out, indent, text, item.comments.trailing);
        break;
      }
      case Item::Kind::kRule:
        Line(out, indent, PrintRule(item.rule), item.comments.trailing);
        break;
      case Item::Kind::kBlock:
        PrintBlock(out, item, indent);
        break;
      case Item::Kind::kTable:
        PrintTable(out, item, indent);
        break;
    }
  }
}

// --- The exporter -----------------------------------------------------------------------------

std::string PrintModelExpr(const Expression& e, const System& system, bool parenthesize) {
  std::string s;
  switch (e.kind) {
    case Expression::Kind::kProposition: {
      const Variable& v =
          e.variable.output ? system.outputs[e.variable.index] : system.inputs[e.variable.index];
      s = e.variable.output ? "activation(" + v.name + ")" : v.name;
      s += " is ";
      for (Hedge h : e.hedges) {
        if (h != Hedge::kAny) s += std::string(ToString(h)) + " ";
      }
      s += e.term >= 0 ? v.terms[e.term].name : "any";
      return s;
    }
    case Expression::Kind::kNot:
      return "not " + PrintModelExpr(e.children[0], system, true);
    case Expression::Kind::kAnd:
    case Expression::Kind::kOr: {
      // Left operands of the same kind print as a flat chain; anything else that is not a
      // proposition or a `not` gets parentheses, so the text parses back to the same tree.
      const auto operand = [&](const Expression& c, bool left) {
        const bool flat = left && c.kind == e.kind;
        const bool simple =
            c.kind == Expression::Kind::kProposition || c.kind == Expression::Kind::kNot;
        return PrintModelExpr(c, system, !flat && !simple);
      };
      s = operand(e.children[0], true) + (e.kind == Expression::Kind::kAnd ? " and " : " or ") +
          operand(e.children[1], false);
      break;
    }
  }
  return parenthesize ? "(" + s + ")" : s;
}

std::string PrintDefuzzifier(const Defuzzifier& d) {
  std::string s = std::string("defuzzifier ") + ToString(d.type);
  if (d.type == DefuzzifierType::kWeightedAverage || d.type == DefuzzifierType::kWeightedSum) {
    if (d.weighted == WeightedType::kTakagiSugeno) s += " tsk";
    if (d.weighted == WeightedType::kTsukamoto) s += " tsukamoto";
    return s;
  }
  return s + (d.resolution <= 0 ? " exact" : " resolution " + std::to_string(d.resolution));
}

void WriteVariable(std::string& out, const Variable& v, bool is_output) {
  out += std::string("  ") + (is_output ? "output " : "input ") + v.name + " [" +
         FormatNumber(v.min) + ", " + FormatNumber(v.max) + "]" + (v.tune ? " tune" : "") + " {\n";
  if (!v.description.empty()) out += "    description " + QuoteString(v.description) + "\n";
  if (v.clamp) out += "    clamp\n";
  if (!v.enabled) out += "    disabled\n";
  for (const Term& t : v.terms) {
    out += "    term " + t.name + " " + ToString(t.type);
    if (t.type == TermType::kFunction) {
      out += ' ';
      out += QuoteString(t.formula);
    }
    for (double p : t.params) {
      out += ' ';
      out += FormatNumber(p);
    }
    if (t.height != 1.0) {
      out += " height ";
      out += FormatNumber(t.height);
    }
    if (t.tune) out += " tune";
    out += "\n";
  }
  if (is_output) {
    if (v.lock_previous) {
      out += "    default previous";
      if (!std::isnan(v.default_value)) out += " or " + FormatNumber(v.default_value);
      out += "\n";
    } else if (!std::isnan(v.default_value)) {
      out += "    default " + FormatNumber(v.default_value) + "\n";
    }
    out += std::string("    aggregation ") + ToString(v.aggregation) + "\n";
    out += "    " + PrintDefuzzifier(v.defuzzifier) + "\n";
  }
  out += "  }\n";
}

std::string WriteModelText(const Model& model) {
  std::string out;
  for (std::size_t s = 0; s < model.systems.size(); ++s) {
    const System& system = model.systems[s];
    if (s > 0) out += "\n";
    out += "system " + system.name + " {\n";
    if (!system.description.empty()) {
      out += "  description " + QuoteString(system.description) + "\n";
    }
    out += std::string("  type ") +
           (system.type == SystemType::kMamdani        ? "mamdani"
            : system.type == SystemType::kTakagiSugeno ? "tsk"
                                                       : "tsukamoto") +
           "\n";
    for (const Variable& v : system.inputs) {
      out += "\n";
      WriteVariable(out, v, false);
    }
    for (const Variable& v : system.outputs) {
      out += "\n";
      WriteVariable(out, v, true);
    }
    for (const RuleBlock& block : system.blocks) {
      out += "\n  rules" + (block.name.empty() ? std::string() : " " + block.name) + " {\n";
      if (!block.description.empty()) {
        out += "    description " + QuoteString(block.description) + "\n";
      }
      if (!block.enabled) out += "    disabled\n";
      out += std::string("    and ") + ToString(block.conjunction) + "\n";
      out += std::string("    or ") + ToString(block.disjunction) + "\n";
      out += std::string("    implication ") + ToString(block.implication) + "\n";
      for (const Rule& rule : block.rules) {
        out += "    if " + PrintModelExpr(rule.antecedent, system, false) + " then ";
        for (std::size_t c = 0; c < rule.consequents.size(); ++c) {
          const Consequent& q = rule.consequents[c];
          const Variable& v = system.outputs[q.output];
          if (c > 0) out += " and ";
          out += v.name + " is ";
          for (Hedge h : q.hedges) out += std::string(ToString(h)) + " ";
          out += v.terms[q.term].name;
        }
        if (rule.weight != 1.0) out += " with " + FormatNumber(rule.weight);
        out += "\n";
      }
      out += "  }\n";
    }
    out += "}\n";
  }
  return out;
}

}  // namespace

std::string QuoteString(std::string_view value) {
  std::string out = "\"";
  for (char c : value) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string PrintRule(const RuleNode& rule) {
  std::string s;
  s.reserve(64);
  s += "if ";
  AppendExpr(s, rule.antecedent);
  s += " then ";
  for (std::size_t i = 0; i < rule.consequents.size(); ++i) {
    const ConsequentNode& c = rule.consequents[i];
    if (i > 0) s += " and ";
    s += c.variable.text;
    AppendIsHedgesTerm(s, c.hedges, c.term);
  }
  if (rule.has_weight) {
    s += " with ";
    s += WordText(rule.weight);
  }
  return s;
}

std::string Print(const RulesDocument& document) {
  std::string out;
  PrintItems(out, document.items, 0);
  PrintComments(out, 0, document.closing_comments, !document.items.empty());
  return out;
}

}  // namespace detail

std::string WriteRules(const Model& model) {
  // Printed through the parse tree so that the result is exactly the canonical form.
  const std::string text = detail::WriteModelText(model);
  DiagnosticSink sink(model.source_name, text);
  detail::Reporter reporter(sink);
  const detail::Lexed lexed = detail::Lex(text);
  detail::RulesDocument document;
  detail::Parse(text, lexed, reporter, document);
  if (reporter.has_errors()) return text;
  return detail::Print(document);
}

}  // namespace terrafis::fis
