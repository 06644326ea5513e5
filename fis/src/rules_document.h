// The parse tree of a .rules file and the internal entry points of its front end (lexer, parser,
// checker, printer). The tree keeps every word with its position and byte span and every comment,
// so that the canonical printer can keep comments and the tuner can rewrite numbers in place.
// Every word and comment is a view into the document's own copy of the source (or, for a string
// with escapes, into its unescaped copy), so a node holds no heap string: a 100 000-rule file
// makes a million words.
//
// The parser is deliberately shallow: a file is a list of items (statements, `{ … }` blocks, rules
// and tables) and it knows the syntax of rules and tables only; what a statement means (`type`,
// `term`, `default`, …) is the checker's business, so that keyword errors come with "did you mean".
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <memory_resource>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "terrafis/fis/diagnostic.h"
#include "terrafis/fis/model.h"

namespace terrafis::fis::detail {

enum class TokenKind : std::uint8_t {
  kIdentifier,
  kNumber,
  kString,
  kNewline,
  kSemicolon,
  kLBrace,
  kRBrace,
  kLBracket,
  kRBracket,
  kLParen,
  kRParen,
  kComma,
  kEquals,
  kArrow,  // ->
  kDash,   // a lone '-' (table: "no rule" / "don't care")
  kAt,     // @ (table cell weight)
  kComment,
  kError,  // a lexical error; its message is the next one in Lexed::errors
  kEnd,
};

// 16 bytes: a 100 000-rule file has over a million tokens. The column is derived from the line's
// start (Lexed::Column), and a kError token's message is the next one in Lexed::errors (errors
// are kept in token order).
struct Token {
  std::uint32_t offset = 0;
  std::uint32_t length = 0;
  std::int32_t line = 0;
  TokenKind kind = TokenKind::kEnd;
};

struct Lexed {
  std::vector<Token> tokens;                  // always ends with kEnd
  std::vector<std::string> errors;            // one per kError token, in token order
  std::vector<std::uint32_t> line_starts{0};  // byte offset of each line (line n at [n - 1])
  std::int32_t Column(const Token& t) const {
    return static_cast<std::int32_t>(t.offset - line_starts[static_cast<std::size_t>(t.line - 1)] +
                                     1);
  }
};

// Splits `text` into tokens; never fails (errors become kError tokens).
Lexed Lex(std::string_view text);

// The parts of a rule (a condition's operands, a proposition's hedges, the conclusions) are kept
// in the document's arena as a pointer and a count: no vector and no heap block per node, and a
// rule's nodes lie next to each other.
template <typename T>
class Parts {
 public:
  Parts() = default;
  Parts(const T* data, std::size_t size) : data_(data), size_(static_cast<std::uint32_t>(size)) {}
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  const T& front() const { return data_[0]; }
  const T& back() const { return data_[size_ - 1]; }

 private:
  const T* data_ = nullptr;
  std::uint32_t size_ = 0;
};

// Copies `parts` into `arena`; the arena never runs destructors, hence trivially destructible.
template <typename T>
Parts<T> Keep(std::pmr::memory_resource& arena, const T* parts, std::size_t count) {
  static_assert(std::is_trivially_destructible_v<T>);
  if (count == 0) return {};
  T* copy = static_cast<T*>(arena.allocate(count * sizeof(T), alignof(T)));
  std::uninitialized_copy(parts, parts + count, copy);
  return {copy, count};
}

// One word of a statement, a block header or a table row.
// 40 bytes: a number's value is converted from its text when asked for (only term parameters,
// ranges and weights are), not stored in every word.
struct Word {
  std::string_view text;  // as written; for strings the unescaped value
  SourcePos pos;
  std::uint32_t offset = 0, length = 0;  // the token's bytes in the source (32-bit, as in Token)
  TokenKind kind = TokenKind::kIdentifier;
  SourceSpan span() const { return SourceSpan{offset, length}; }
  double number() const;  // kNumber only (0 otherwise)
};

struct Comment {
  std::string_view text;  // from '#' to the end of the line, trailing blanks removed
  bool blank_line_before = false;
};

// The comments that belong to an item: whole-line comments before it (and any written inside a
// multi-line rule), and the comment at the end of its (last) line.
struct Comments {
  std::vector<Comment> leading;
  std::string_view trailing;
  bool blank_line_before = false;
};

// A rule antecedent as written: and/or are n-ary (a chain of `and` is one node), parentheses are
// remembered so that the printer writes them back.
struct ExprNode {
  enum class Kind : std::uint8_t { kProposition, kAnd, kOr, kNot };
  Kind kind = Kind::kProposition;
  bool parenthesized = false;
  // kProposition: `variable is hedges… term` or `activation(variable) is hedges… term`; the term
  // word is `any` for "is any".
  bool activation = false;
  SourcePos pos;
  Word variable;
  Parts<Word> hedges;
  Word term;
  Parts<ExprNode> children;
};

struct ConsequentNode {
  Word variable;
  Parts<Word> hedges;
  Word term;
};

struct RuleNode {
  ExprNode antecedent;
  Parts<ConsequentNode> consequents;
  bool has_weight = false;
  Word weight;
};

struct TableRow {
  std::vector<Word> words;
  Comments comments;
};

struct Item;

// What only blocks and tables have, kept apart so that a rule's item (most of a big file) is small.
struct Braces {
  // kBlock.
  std::vector<Item> children;
  // The comment after '{' on its line, comments before '}', the comment after '}'.
  std::string_view open_trailing;
  std::vector<Comment> closing_comments;
  std::string_view close_trailing;
  // kTable.
  std::vector<TableRow> rows;
};

struct Item {
  enum class Kind { kStatement, kBlock, kRule, kTable };
  Kind kind = Kind::kStatement;
  bool syntax_error = false;  // already reported; the checker skips it
  Comments comments;
  SourcePos pos;
  // kStatement: its words (keyword first); kBlock and kTable: the header before '{'.
  std::vector<Word> words;
  // kRule.
  RuleNode rule;

  // kBlock and kTable (empty for the others).
  const Braces& braces() const;
  Braces& MutableBraces() {
    if (!braces_) braces_ = std::make_unique<Braces>();
    return *braces_;
  }

 private:
  std::unique_ptr<Braces> braces_;
};

inline const Braces& Item::braces() const {
  static const Braces kNone;
  return braces_ ? *braces_ : kNone;
}

struct RulesDocument {
  RulesDocument() = default;
  // The views point into `source` and `unescaped`: the document is neither copied nor moved.
  RulesDocument(const RulesDocument&) = delete;
  RulesDocument& operator=(const RulesDocument&) = delete;

  std::string source;                 // what the words and comments view
  std::deque<std::string> unescaped;  // string literals with escapes, unescaped (stable addresses)
  std::pmr::monotonic_buffer_resource arena;  // what the rules' Parts point into
  std::vector<Item> items;
  std::vector<Comment> closing_comments;  // comments after the last item
};

// Collects diagnostics and stops the front end after too many errors.
class Reporter {
 public:
  static constexpr int kMaxErrors = 20;
  explicit Reporter(DiagnosticSink& sink) : sink_(sink) {}
  void Error(SourcePos pos, std::string message);
  void Warning(SourcePos pos, std::string message);
  void Note(SourcePos pos, std::string message);
  bool stopped() const { return stopped_; }
  bool has_errors() const { return sink_.has_errors(); }
  int error_count() const { return sink_.error_count(); }

 private:
  DiagnosticSink& sink_;
  bool stopped_ = false;
};

// Messages are built from words: `"'" + word.text + "'"`.
inline std::string operator+(std::string a, std::string_view b) { return a.append(b); }
inline std::string operator+(std::string_view a, const std::string& b) {
  return std::string(a).append(b);
}
inline std::string operator+(const char* a, std::string_view b) { return std::string(a).append(b); }
inline std::string operator+(std::string_view a, const char* b) { return std::string(a).append(b); }

// Parses `text` into `document` (which keeps its own copy of it); syntax errors go to `reporter`.
void Parse(std::string_view text, const Lexed& lexed, Reporter& reporter, RulesDocument& document);

// Checks the tree and builds the model (with positions and number spans).
void Check(const RulesDocument& document, Reporter& reporter, Model& model);

// The canonical text of a tree.
std::string Print(const RulesDocument& document);

// Spelling helpers shared by the printer and the checker.
std::string QuoteString(std::string_view value);
bool IsHedgeWord(std::string_view word);
// A rule on one line in canonical form ("if a is X and b is Y then z is Z with 0.5").
std::string PrintRule(const RuleNode& rule);

}  // namespace terrafis::fis::detail
