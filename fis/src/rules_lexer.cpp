// The .rules lexer: bytes to tokens, with line/column (1-based, in bytes) and byte offsets.
//
// It never fails: a bad byte, invalid UTF-8, an unterminated string or a number out of range
// becomes a kError token that the parser reports where it meets it, so that messages come in
// source order. A run of bad bytes is one error, so binary garbage cannot flood the output.
#include <charconv>
#include <cstdio>

#include "rules_document.h"

namespace terrafis::fis::detail {
namespace {

bool IsIdentStart(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool IsIdentChar(char c) { return IsIdentStart(c) || (c >= '0' && c <= '9'); }
bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// Length of the valid UTF-8 sequence starting at text[i], or 0 when it is not valid.
std::size_t Utf8Length(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = byte(i);
  std::size_t n = 0;
  std::uint32_t code = 0;
  if (c < 0x80) return 1;
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
    code = c & 0x1F;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    code = c & 0x0F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    code = c & 0x07;
  } else {
    return 0;
  }
  if (i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    code = (code << 6) | (byte(i + k) & 0x3F);
  }
  // Reject overlong forms, surrogates and values past U+10FFFF.
  if ((n == 3 && code < 0x800) || (n == 4 && code < 0x10000) || code > 0x10FFFF ||
      (code >= 0xD800 && code <= 0xDFFF)) {
    return 0;
  }
  return n;
}

std::string HexByte(unsigned char c) {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "0x%02X", c);
  return buffer;
}

class Lexer {
 public:
  explicit Lexer(std::string_view text) : text_(text) {}

  Lexed Run() {
    // Rule text averages more than three bytes a token; reserving spares a huge file the copies
    // of a growing vector.
    out_.tokens.reserve(text_.size() / 3 + 16);
    while (i_ < text_.size()) Step();
    Push(TokenKind::kEnd, text_.size(), 0);
    return std::move(out_);
  }

 private:
  void Step() {
    const char c = text_[i_];
    if (c == ' ' || c == '\t' || c == '\r') {
      Advance(1);
      return;
    }
    if (c == '\n') {
      Push(TokenKind::kNewline, i_, 1);
      ++i_;
      ++line_;
      out_.line_starts.push_back(static_cast<std::uint32_t>(i_));
      return;
    }
    if (c == '#') return LexComment();
    if (c == '"') return LexString();
    if (IsDigit(c) || (c == '.' && i_ + 1 < text_.size() && IsDigit(text_[i_ + 1]))) {
      return LexNumber();
    }
    if (c == '-') {
      const char next = i_ + 1 < text_.size() ? text_[i_ + 1] : '\0';
      if (next == '>') return Single(TokenKind::kArrow, 2);
      if (IsDigit(next) || next == '.') return LexNumber();
      if (text_.substr(i_ + 1, 3) == "inf" &&
          (i_ + 4 >= text_.size() || !IsIdentChar(text_[i_ + 4]))) {
        return LexNumber();
      }
      return Single(TokenKind::kDash, 1);
    }
    if (IsIdentStart(c)) {
      std::size_t j = i_ + 1;
      while (j < text_.size() && IsIdentChar(text_[j])) ++j;
      return Single(TokenKind::kIdentifier, j - i_);
    }
    switch (c) {
      case ';':
        return Single(TokenKind::kSemicolon, 1);
      case '{':
        return Single(TokenKind::kLBrace, 1);
      case '}':
        return Single(TokenKind::kRBrace, 1);
      case '[':
        return Single(TokenKind::kLBracket, 1);
      case ']':
        return Single(TokenKind::kRBracket, 1);
      case '(':
        return Single(TokenKind::kLParen, 1);
      case ')':
        return Single(TokenKind::kRParen, 1);
      case ',':
        return Single(TokenKind::kComma, 1);
      case '=':
        return Single(TokenKind::kEquals, 1);
      case '@':
        return Single(TokenKind::kAt, 1);
      default:
        break;
    }
    LexBadRun();
  }

  // Bytes that cannot start a token, up to the next byte that can: one error for the whole run.
  void LexBadRun() {
    const std::size_t start = i_;
    const unsigned char first = static_cast<unsigned char>(text_[i_]);
    std::string message;
    const std::size_t n = Utf8Length(text_, i_);
    if (n == 0) {
      message = "invalid UTF-8 byte " + HexByte(first);
    } else if (first < 0x20 || first == 0x7F) {
      message = "unexpected control character " + HexByte(first);
    } else {
      message = "unexpected character '" + std::string(text_.substr(i_, n)) + "'";
    }
    std::size_t j = i_ + (n == 0 ? 1 : n);
    while (j < text_.size()) {
      const char c = text_[j];
      const unsigned char u = static_cast<unsigned char>(c);
      const bool starts_token = c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '#' ||
                                c == '"' || c == '-' || IsIdentChar(c) || c == '.' ||
                                std::string_view(";{}[](),=@").find(c) != std::string_view::npos;
      if (starts_token && u < 0x80) break;
      ++j;
    }
    PushError(start, j - start, std::move(message));
    i_ = j;
  }

  void LexComment() {
    std::size_t j = i_;
    while (j < text_.size() && text_[j] != '\n') {
      const std::size_t n = Utf8Length(text_, j);
      if (n == 0 || static_cast<unsigned char>(text_[j]) == 0) {
        PushError(j, 1,
                  (n == 0 ? "invalid UTF-8 byte " : "unexpected control character ") +
                      HexByte(static_cast<unsigned char>(text_[j])) + " in a comment");
        j = text_.find('\n', j);
        if (j == std::string_view::npos) j = text_.size();
        i_ = j;
        return;
      }
      j += n;
    }
    Push(TokenKind::kComment, i_, j - i_);
    i_ = j;
  }

  void LexString() {
    std::size_t j = i_ + 1;
    while (j < text_.size()) {
      const char c = text_[j];
      if (c == '"') {
        Push(TokenKind::kString, i_, j + 1 - i_);
        i_ = j + 1;
        return;
      }
      if (c == '\n') break;
      if (c == '\\') {
        const char e = j + 1 < text_.size() ? text_[j + 1] : '\0';
        if (e != '"' && e != '\\') {
          PushError(j, 2,
                    e == '\n' || e == '\0' ? std::string("unterminated string")
                                           : "unknown escape '\\" + std::string(1, e) +
                                                 "' in a string (only \\\" and \\\\ are allowed)");
          SkipToLineEnd();
          return;
        }
        j += 2;
        continue;
      }
      const std::size_t n = Utf8Length(text_, j);
      if (n == 0 || static_cast<unsigned char>(c) < 0x20) {
        PushError(j, 1,
                  (n == 0 ? "invalid UTF-8 byte " : "unexpected control character ") +
                      HexByte(static_cast<unsigned char>(c)) + " in a string");
        SkipToLineEnd();
        return;
      }
      j += n;
    }
    PushError(i_, 1, "unterminated string");
    SkipToLineEnd();
  }

  void LexNumber() {
    std::size_t j = i_;
    if (text_[j] == '-') ++j;
    if (text_.substr(j, 3) == "inf") {
      Push(TokenKind::kNumber, i_, j + 3 - i_);
      i_ = j + 3;
      return;
    }
    while (j < text_.size() && IsDigit(text_[j])) ++j;
    if (j < text_.size() && text_[j] == '.') {
      ++j;
      while (j < text_.size() && IsDigit(text_[j])) ++j;
    }
    if (j < text_.size() && (text_[j] == 'e' || text_[j] == 'E')) {
      std::size_t k = j + 1;
      if (k < text_.size() && (text_[k] == '+' || text_[k] == '-')) ++k;
      if (k < text_.size() && IsDigit(text_[k])) {
        while (k < text_.size() && IsDigit(text_[k])) ++k;
        j = k;
      }
    }
    // A number glued to letters ("3abc", "1.2.3") is one bad word, not two tokens.
    if (j < text_.size() && (IsIdentChar(text_[j]) || text_[j] == '.')) {
      std::size_t k = j;
      while (k < text_.size() && (IsIdentChar(text_[k]) || text_[k] == '.')) ++k;
      PushError(i_, k - i_, "malformed number '" + std::string(text_.substr(i_, k - i_)) + "'");
      i_ = k;
      return;
    }
    const std::string_view word = text_.substr(i_, j - i_);
    double value = 0;
    const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
    if (ec == std::errc::result_out_of_range) {
      PushError(i_, j - i_, "number '" + std::string(word) + "' is out of range");
    } else if (ec != std::errc() || end != word.data() + word.size()) {
      PushError(i_, j - i_, "malformed number '" + std::string(word) + "'");
    } else {
      Push(TokenKind::kNumber, i_, j - i_);
    }
    i_ = j;
  }

  void SkipToLineEnd() {
    const std::size_t j = text_.find('\n', i_);
    i_ = j == std::string_view::npos ? text_.size() : j;
  }

  void Single(TokenKind kind, std::size_t length) {
    Push(kind, i_, length);
    i_ += length;
  }
  void Advance(std::size_t n) { i_ += n; }

  void Push(TokenKind kind, std::size_t offset, std::size_t length) {
    Token t;
    t.kind = kind;
    t.offset = static_cast<std::uint32_t>(offset);
    t.length = static_cast<std::uint32_t>(length);
    t.line = line_;
    out_.tokens.push_back(t);
  }
  void PushError(std::size_t offset, std::size_t length, std::string message) {
    Push(TokenKind::kError, offset, length);
    out_.errors.push_back(std::move(message));
  }

  std::string_view text_;
  std::size_t i_ = 0;
  std::int32_t line_ = 1;
  Lexed out_;
};

}  // namespace

Lexed Lex(std::string_view text) { return Lexer(text).Run(); }

}  // namespace terrafis::fis::detail
