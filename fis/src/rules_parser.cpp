// The .rules parser: tokens to the parse tree (items, blocks, rules, tables) with comments.
//
// Recursive descent with explicit limits, so that no input can overflow the stack: `{ … }` blocks
// nest at most kMaxBlockDepth deep (the language needs two levels), rule conditions at most
// kMaxExpressionDepth levels of parentheses and `not`, and a rule joins at most kMaxConditions
// propositions. On a syntax error the parser reports it and resumes at the next line.
#include <charconv>
#include <cmath>
#include <limits>

#include "rules_document.h"

namespace terrafis::fis::detail {
namespace {

constexpr int kMaxBlockDepth = 8;
constexpr int kMaxExpressionDepth = 256;
constexpr int kMaxConditions = 1024;

struct PendingComment {
  Comment comment;
  int line = 0;
};

std::string_view TrimRight(std::string_view s) {
  std::size_t n = s.size();
  while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r')) --n;
  return s.substr(0, n);
}

class Parser {
 public:
  // `text` is the document's own source, which the words view.
  Parser(std::string_view text, const Lexed& lexed, Reporter& reporter,
         std::deque<std::string>& unescaped, std::pmr::memory_resource& arena)
      : text_(text), lexed_(lexed), reporter_(reporter), unescaped_(unescaped), arena_(arena) {}

  void Run(RulesDocument& document) {
    while (true) {
      ParseItems(document.items, 0);
      const Token& t = Peek();
      if (t.kind == TokenKind::kEnd) break;
      // Only a stray '}' stops ParseItems at the top level.
      reporter_.Error(PosOf(t), "unexpected '}' with no open block");
      Consume();
    }
    for (PendingComment& p : pending_) document.closing_comments.push_back(std::move(p.comment));
    pending_.clear();
  }

 private:
  // --- Token access -----------------------------------------------------------------------------

  const Token& End() const { return lexed_.tokens.back(); }

  // The current significant token; comments are collected into pending_, lexical errors reported.
  // The common case (an ordinary token, no stop) is inline: the parser peeks several times a word.
  const Token& Peek() {
    const Token& t = lexed_.tokens[index_];
    if (t.kind != TokenKind::kComment && t.kind != TokenKind::kError && !reporter_.stopped()) {
      return t;
    }
    return PeekSlow();
  }
  [[gnu::noinline]] const Token& PeekSlow() {
    while (true) {
      if (reporter_.stopped()) return End();
      const Token& t = lexed_.tokens[index_];
      if (t.kind == TokenKind::kComment) {
        PendingComment p;
        p.comment.text = TrimRight(text_.substr(t.offset, t.length));
        p.comment.blank_line_before = t.line > last_line_ + 1;
        p.line = t.line;
        pending_.push_back(std::move(p));
        last_line_ = t.line;
        ++index_;
        continue;
      }
      if (t.kind == TokenKind::kError) {
        reporter_.Error(PosOf(t), lexed_.errors[next_error_++]);
        ++index_;
        continue;
      }
      return t;
    }
  }

  const Token& Consume() {
    const Token& t = Peek();
    if (t.kind != TokenKind::kEnd) ++index_;
    if (t.kind != TokenKind::kNewline && t.kind != TokenKind::kEnd) last_line_ = t.line;
    return t;
  }

  // The kind of the first token after any newlines and comments, without consuming anything.
  const Token& LookPastNewlines() const {
    std::size_t j = index_;
    while (lexed_.tokens[j].kind == TokenKind::kNewline ||
           lexed_.tokens[j].kind == TokenKind::kComment) {
      ++j;
    }
    return lexed_.tokens[j];
  }
  const Token& LookAt(const Token& from, int ahead) const {
    std::size_t j = static_cast<std::size_t>(&from - lexed_.tokens.data());
    for (int k = 0; k < ahead && lexed_.tokens[j].kind != TokenKind::kEnd; ++k) {
      ++j;
      while (lexed_.tokens[j].kind == TokenKind::kComment) ++j;
    }
    return lexed_.tokens[j];
  }

  // An upper bound on the items of the block whose body starts here: its line ends and
  // semicolons outside nested blocks, plus one. Reserving that many keeps a rule block of 100 000
  // rules from moving its large items around as the vector grows.
  std::size_t CountLinesOfBlock() const {
    std::size_t count = 1;
    int depth = 0;
    for (std::size_t j = index_; lexed_.tokens[j].kind != TokenKind::kEnd; ++j) {
      const TokenKind kind = lexed_.tokens[j].kind;
      if (kind == TokenKind::kLBrace) ++depth;
      if (kind == TokenKind::kRBrace && depth-- == 0) break;
      if (depth == 0 && (kind == TokenKind::kNewline || kind == TokenKind::kSemicolon)) ++count;
    }
    return count;
  }

  void SkipNewlines() {
    while (Peek().kind == TokenKind::kNewline) Consume();
  }

  std::string_view TextOf(const Token& t) const { return text_.substr(t.offset, t.length); }
  SourcePos PosOf(const Token& t) const { return SourcePos{t.line, lexed_.Column(t)}; }
  bool IsWord(const Token& t, std::string_view word) const {
    return t.kind == TokenKind::kIdentifier && TextOf(t) == word;
  }

  std::string Describe(const Token& t) const {
    switch (t.kind) {
      case TokenKind::kNewline:
        return "end of line";
      case TokenKind::kEnd:
        return "end of file";
      case TokenKind::kString:
        return "a string";
      default: {
        std::string quoted = "'";
        quoted += TextOf(t);
        quoted += '\'';
        return quoted;
      }
    }
  }

  Word MakeWord(const Token& t) const {
    Word w;
    w.kind = t.kind;
    w.pos = PosOf(t);
    w.offset = t.offset;
    w.length = t.length;
    const std::string_view s = TextOf(t);
    if (t.kind == TokenKind::kString) {
      const std::string_view inside =
          s.size() >= 2 ? s.substr(1, s.size() - 2) : std::string_view();
      if (inside.find('\\') == std::string_view::npos) {
        w.text = inside;
        return w;
      }
      std::string& value = unescaped_.emplace_back();
      for (std::size_t i = 1; i + 1 < s.size(); ++i) {
        if (s[i] == '\\' && i + 2 < s.size()) ++i;
        value += s[i];
      }
      w.text = value;
      return w;
    }
    w.text = s;
    return w;
  }

  // --- Comments -----------------------------------------------------------------------------

  void StartItem(Item& item, const Token& first) {
    item.pos = PosOf(first);
    for (PendingComment& p : pending_) item.comments.leading.push_back(std::move(p.comment));
    pending_.clear();
    item.comments.blank_line_before = item.comments.leading.empty()
                                          ? first.line > last_line_ + 1
                                          : item.comments.leading.front().blank_line_before;
  }

  // Moves pending comments into `comments`: the one on `line` is the trailing comment, any
  // others (written inside a multi-line item) go before it.
  void TakeComments(std::vector<Comment>& leading, std::string_view& trailing, int line) {
    for (PendingComment& p : pending_) {
      if (p.line == line && trailing.empty()) {
        trailing = p.comment.text;
      } else {
        leading.push_back(std::move(p.comment));
      }
    }
    pending_.clear();
  }

  // After an item: the next token must end the line (or the block).
  void EndItem(Item& item) {
    const Token& t = Peek();
    TakeComments(item.comments.leading, item.comments.trailing, last_line_);
    switch (t.kind) {
      case TokenKind::kNewline:
      case TokenKind::kRBrace:
      case TokenKind::kEnd:
        return;
      case TokenKind::kSemicolon:
        Consume();
        return;
      default:
        reporter_.Error(PosOf(t), "expected the end of the line, found " + Describe(t));
        SkipLine();
    }
  }

  // Error recovery: drop the rest of the line (not the newline, nor a closing brace).
  void SkipLine() {
    while (true) {
      const Token& t = Peek();
      if (t.kind == TokenKind::kNewline || t.kind == TokenKind::kEnd ||
          t.kind == TokenKind::kRBrace) {
        return;
      }
      Consume();
    }
  }

  // Error recovery for a block that cannot be parsed: skip to its matching '}'.
  void SkipBalanced() {
    int depth = 1;
    while (depth > 0) {
      const Token& t = Consume();
      if (t.kind == TokenKind::kEnd) return;
      if (t.kind == TokenKind::kLBrace) ++depth;
      if (t.kind == TokenKind::kRBrace) --depth;
    }
  }

  // --- Items --------------------------------------------------------------------------------

  void ParseItems(std::vector<Item>& out, int depth) {
    while (true) {
      const Token& t = Peek();
      if (t.kind == TokenKind::kNewline || t.kind == TokenKind::kSemicolon) {
        Consume();
        continue;
      }
      if (t.kind == TokenKind::kEnd || t.kind == TokenKind::kRBrace) return;
      // Built in place: an Item is large, and a rule block holds one per rule.
      Item& item = out.emplace_back();
      StartItem(item, t);
      const int errors = reporter_.error_count();
      if (IsWord(t, "if")) {
        ParseRule(item);
      } else if (IsWord(t, "table")) {
        ParseTable(item);
      } else {
        ParseStatement(item, depth);
      }
      // A broken statement, rule or table is not checked again (its errors would only repeat this
      // one).
      if (item.kind != Item::Kind::kBlock) {
        item.syntax_error = item.syntax_error || reporter_.error_count() > errors;
      }
    }
  }

  void ParseStatement(Item& item, int depth) {
    while (true) {
      const Token& t = Peek();
      if (t.kind == TokenKind::kNewline) {
        if (LookPastNewlines().kind != TokenKind::kLBrace) break;
        SkipNewlines();
        continue;
      }
      if (t.kind == TokenKind::kSemicolon || t.kind == TokenKind::kRBrace ||
          t.kind == TokenKind::kEnd) {
        break;
      }
      if (t.kind == TokenKind::kLBrace) {
        ParseBlockBody(item, depth);
        return;
      }
      item.words.push_back(MakeWord(t));
      Consume();
    }
    EndItem(item);
  }

  // At the '{' of a block whose header is in item.words.
  void ParseBlockBody(Item& item, int depth) {
    item.kind = Item::Kind::kBlock;
    const Token& open = Consume();
    const SourcePos open_pos = PosOf(open);
    const int open_line = open.line;
    std::string_view unused;
    TakeComments(item.comments.leading, unused, -1);
    if (depth + 1 >= kMaxBlockDepth) {
      reporter_.Error(open_pos, "blocks nested too deeply (at most " +
                                    std::to_string(kMaxBlockDepth) + " levels)");
      item.syntax_error = true;
      SkipBalanced();
      return;
    }
    Peek();
    TakeComments(item.comments.leading, item.MutableBraces().open_trailing, open_line);
    item.MutableBraces().children.reserve(CountLinesOfBlock());
    ParseItems(item.MutableBraces().children, depth + 1);
    FinishBraces(item, open_pos);
  }

  // At the expected '}' of a block or table.
  void FinishBraces(Item& item, SourcePos open_pos) {
    const Token& t = Peek();
    std::string_view unused;
    TakeComments(item.MutableBraces().closing_comments, unused, -1);
    if (t.kind != TokenKind::kRBrace) {
      reporter_.Error(open_pos, "this '{' is never closed");
      return;
    }
    const int close_line = t.line;
    Consume();
    Peek();
    TakeComments(item.MutableBraces().closing_comments, item.MutableBraces().close_trailing,
                 close_line);
  }

  void ParseTable(Item& item) {
    item.kind = Item::Kind::kTable;
    while (true) {
      const Token& t = Peek();
      if (t.kind == TokenKind::kLBrace) break;
      if (t.kind == TokenKind::kNewline && LookPastNewlines().kind == TokenKind::kLBrace) {
        SkipNewlines();
        continue;
      }
      if (t.kind == TokenKind::kNewline || t.kind == TokenKind::kSemicolon ||
          t.kind == TokenKind::kRBrace || t.kind == TokenKind::kEnd) {
        reporter_.Error(PosOf(t), "expected '{' to start the table, found " + Describe(t));
        EndItem(item);
        return;
      }
      item.words.push_back(MakeWord(t));
      Consume();
    }
    const Token& open = Consume();
    const SourcePos open_pos = PosOf(open);
    const int open_line = open.line;
    std::string_view unused;
    TakeComments(item.comments.leading, unused, -1);
    Peek();
    TakeComments(item.comments.leading, item.MutableBraces().open_trailing, open_line);
    while (true) {
      const Token& t = Peek();
      if (t.kind == TokenKind::kNewline || t.kind == TokenKind::kSemicolon) {
        Consume();
        continue;
      }
      if (t.kind == TokenKind::kRBrace || t.kind == TokenKind::kEnd) break;
      if (t.kind == TokenKind::kLBrace) {
        reporter_.Error(PosOf(t), "unexpected '{' in a table");
        Consume();
        continue;
      }
      TableRow row;
      for (PendingComment& p : pending_) row.comments.leading.push_back(std::move(p.comment));
      pending_.clear();
      row.comments.blank_line_before = row.comments.leading.empty()
                                           ? t.line > last_line_ + 1
                                           : row.comments.leading.front().blank_line_before;
      while (true) {
        const Token& c = Peek();
        if (c.kind == TokenKind::kNewline || c.kind == TokenKind::kSemicolon ||
            c.kind == TokenKind::kRBrace || c.kind == TokenKind::kEnd ||
            c.kind == TokenKind::kLBrace) {
          break;
        }
        row.words.push_back(MakeWord(c));
        Consume();
      }
      TakeComments(row.comments.leading, row.comments.trailing, last_line_);
      item.MutableBraces().rows.push_back(std::move(row));
    }
    FinishBraces(item, open_pos);
  }

  // --- Rules --------------------------------------------------------------------------------

  void ParseRule(Item& item) {
    item.kind = Item::Kind::kRule;
    Consume();  // if
    conditions_ = 0;
    paren_depth_ = 0;
    bool ok = ParseCondition(item.rule.antecedent);
    if (ok) {
      ContinueAntecedent();
      const Token& t = Peek();
      if (!IsWord(t, "then")) {
        reporter_.Error(PosOf(t), "expected 'then' after the condition, found " + Describe(t));
        ok = false;
      } else {
        Consume();
        SkipNewlines();
      }
    }
    consequents_.clear();
    while (ok) {
      ConsequentNode c;
      ok = ParseProposition(c.variable, c.hedges, c.term, nullptr, "a conclusion");
      if (!ok) break;
      consequents_.push_back(c);
      // "and" continues the conclusion, also at the start of the next line if a proposition
      // follows (a block-level `and prod` has no `is`).
      const Token& t = Peek();
      const Token& next = t.kind == TokenKind::kNewline ? LookPastNewlines() : t;
      if (IsWord(next, "and") && LookAt(next, 1).kind == TokenKind::kIdentifier &&
          IsWord(LookAt(next, 2), "is")) {
        SkipNewlines();
        Consume();
        SkipNewlines();
        continue;
      }
      if (IsWord(next, "with")) {
        SkipNewlines();
        Consume();
        SkipNewlines();
        const Token& w = Peek();
        if (w.kind == TokenKind::kNumber || IsWord(w, "nan") || IsWord(w, "inf")) {
          item.rule.has_weight = true;
          item.rule.weight = MakeWord(w);
          Consume();
        } else {
          reporter_.Error(PosOf(w), "expected a number after 'with', found " + Describe(w));
          ok = false;
        }
      }
      break;
    }
    item.rule.consequents = Keep(arena_, consequents_.data(), consequents_.size());
    if (!ok) {
      paren_depth_ = 0;
      SkipLine();
    }
    EndItem(item);
  }

  // Inside parentheses newlines are ignored; at the top level of a condition a line starting
  // with `and`, `or` or `then` continues it.
  void ContinueAntecedent() {
    if (Peek().kind != TokenKind::kNewline) return;
    const Token& next = LookPastNewlines();
    if (paren_depth_ > 0 || IsWord(next, "and") || IsWord(next, "or") || IsWord(next, "then")) {
      SkipNewlines();
    }
  }

  bool ParseCondition(ExprNode& out) { return ParseOr(out, 0); }

  bool ParseOr(ExprNode& out, int depth) {
    ExprNode first;
    if (!ParseAnd(first, depth)) return false;
    ContinueAntecedent();
    if (!IsWord(Peek(), "or")) {
      out = std::move(first);
      return true;
    }
    out.kind = ExprNode::Kind::kOr;
    out.pos = first.pos;
    const std::size_t base = operands_.size();
    operands_.push_back(first);
    bool ok = true;
    while (ok && IsWord(Peek(), "or")) {
      Consume();
      SkipNewlines();
      ExprNode next;
      ok = ParseAnd(next, depth);
      if (!ok) break;  // a failed operand is not kept
      operands_.push_back(next);
      ContinueAntecedent();
    }
    out.children = KeepOperands(base);
    return ok;
  }

  bool ParseAnd(ExprNode& out, int depth) {
    ExprNode first;
    if (!ParseUnary(first, depth)) return false;
    ContinueAntecedent();
    if (!IsWord(Peek(), "and")) {
      out = first;
      return true;
    }
    out.kind = ExprNode::Kind::kAnd;
    out.pos = first.pos;
    const std::size_t base = operands_.size();
    operands_.push_back(first);
    bool ok = true;
    while (ok && IsWord(Peek(), "and")) {
      Consume();
      SkipNewlines();
      ExprNode next;
      ok = ParseUnary(next, depth);
      if (!ok) break;  // a failed operand is not kept
      operands_.push_back(next);
      ContinueAntecedent();
    }
    out.children = KeepOperands(base);
    return ok;
  }

  // The operands of the and/or being parsed are stacked in operands_ above `base` (a nested
  // one's are kept and popped before the next is pushed); they go to the arena together.
  Parts<ExprNode> KeepOperands(std::size_t base) {
    const Parts<ExprNode> kept = Keep(arena_, operands_.data() + base, operands_.size() - base);
    operands_.resize(base);
    return kept;
  }

  bool ParseUnary(ExprNode& out, int depth) {
    const Token& t = Peek();
    if (depth >= kMaxExpressionDepth) {
      reporter_.Error(PosOf(t), "condition nested too deeply (more than " +
                                    std::to_string(kMaxExpressionDepth) +
                                    " levels of parentheses and 'not')");
      return false;
    }
    out.pos = PosOf(t);
    if (IsWord(t, "not")) {
      Consume();
      SkipNewlines();
      out.kind = ExprNode::Kind::kNot;
      ExprNode operand;
      const bool ok = ParseUnary(operand, depth + 1);
      out.children = Keep(arena_, &operand, 1);
      return ok;
    }
    if (t.kind == TokenKind::kLParen) {
      const SourcePos open = PosOf(t);
      Consume();
      ++paren_depth_;
      SkipNewlines();
      if (!ParseOr(out, depth + 1)) return false;
      SkipNewlines();
      const Token& close = Peek();
      if (close.kind != TokenKind::kRParen) {
        reporter_.Error(PosOf(close), "expected ')' to close the '(' at line " +
                                          std::to_string(open.line) + ", column " +
                                          std::to_string(open.column) + ", found " +
                                          Describe(close));
        return false;
      }
      Consume();
      --paren_depth_;
      out.parenthesized = true;
      return true;
    }
    out.kind = ExprNode::Kind::kProposition;
    if (++conditions_ > kMaxConditions) {
      reporter_.Error(PosOf(t),
                      "a rule may have at most " + std::to_string(kMaxConditions) + " conditions");
      return false;
    }
    return ParseProposition(out.variable, out.hedges, out.term, &out.activation, "a condition");
  }

  // `variable is hedges… term`, or with `activation` non-null also `activation(variable) is …`.
  bool ParseProposition(Word& variable, Parts<Word>& hedges, Word& term, bool* activation,
                        const char* what) {
    const Token& t = Peek();
    if (activation != nullptr && IsWord(t, "activation") &&
        LookAt(t, 1).kind == TokenKind::kLParen) {
      Consume();
      Consume();
      const Token& name = Peek();
      if (name.kind != TokenKind::kIdentifier) {
        reporter_.Error(PosOf(name),
                        "expected an output name after 'activation(', found " + Describe(name));
        return false;
      }
      variable = MakeWord(name);
      Consume();
      const Token& close = Peek();
      if (close.kind != TokenKind::kRParen) {
        reporter_.Error(PosOf(close), "expected ')' after 'activation(" + variable.text +
                                          "', found " + Describe(close));
        return false;
      }
      Consume();
      *activation = true;
    } else if (t.kind == TokenKind::kIdentifier && !IsReserved(TextOf(t))) {
      variable = MakeWord(t);
      Consume();
    } else {
      reporter_.Error(PosOf(t), std::string("expected ") + what + " ('variable is TERM'), found " +
                                    Describe(t));
      return false;
    }
    if (paren_depth_ > 0) SkipNewlines();
    const Token& is = Peek();
    if (!IsWord(is, "is")) {
      reporter_.Error(PosOf(is),
                      "expected 'is' after '" + variable.text + "', found " + Describe(is));
      return false;
    }
    Consume();
    SkipNewlines();
    hedges_.clear();
    while (true) {
      const Token& h = Peek();
      if (h.kind != TokenKind::kIdentifier || !IsHedgeWord(TextOf(h))) break;
      hedges_.push_back(MakeWord(h));
      Consume();
      SkipNewlines();
    }
    hedges = Keep(arena_, hedges_.data(), hedges_.size());
    const Token& name = Peek();
    if (name.kind != TokenKind::kIdentifier || (IsReserved(TextOf(name)) && !IsWord(name, "any"))) {
      reporter_.Error(PosOf(name), "expected a term name after '" +
                                       (hedges.empty() ? std::string("is") : hedges.back().text) +
                                       "', found " + Describe(name));
      return false;
    }
    term = MakeWord(name);
    Consume();
    return true;
  }

  static bool IsReserved(std::string_view word) {
    return word == "if" || word == "then" || word == "and" || word == "or" || word == "is" ||
           word == "with" || word == "any" || IsHedgeWord(word);
  }

  std::string_view text_;
  const Lexed& lexed_;
  Reporter& reporter_;
  std::deque<std::string>& unescaped_;
  std::size_t index_ = 0;
  std::size_t next_error_ = 0;  // the message of the next kError token
  int last_line_ = 0;
  int paren_depth_ = 0;
  int conditions_ = 0;
  std::vector<PendingComment> pending_;
  std::pmr::memory_resource& arena_;
  std::vector<ExprNode> operands_;
  std::vector<Word> hedges_;
  std::vector<ConsequentNode> consequents_;
};

}  // namespace

bool IsHedgeWord(std::string_view word) {
  return word == "not" || word == "very" || word == "somewhat" || word == "extremely" ||
         word == "seldom";
}

void Reporter::Error(SourcePos pos, std::string message) {
  if (stopped_) return;
  if (sink_.error_count() >= kMaxErrors) {
    sink_.Note(pos, "too many errors; stopping after " + std::to_string(kMaxErrors));
    stopped_ = true;
    return;
  }
  sink_.Error(pos, std::move(message));
}
void Reporter::Warning(SourcePos pos, std::string message) {
  if (!stopped_) sink_.Warning(pos, std::move(message));
}
void Reporter::Note(SourcePos pos, std::string message) {
  if (!stopped_) sink_.Note(pos, std::move(message));
}

double Word::number() const {
  if (kind != TokenKind::kNumber) return 0.0;
  if (text == "inf") return std::numeric_limits<double>::infinity();
  if (text == "-inf") return -std::numeric_limits<double>::infinity();
  double value = 0.0;
  std::from_chars(text.data(), text.data() + text.size(), value);
  return value;
}

void Parse(std::string_view text, const Lexed& lexed, Reporter& reporter, RulesDocument& document) {
  document.source.assign(text);
  Parser(document.source, lexed, reporter, document.unescaped, document.arena).Run(document);
}

}  // namespace terrafis::fis::detail
