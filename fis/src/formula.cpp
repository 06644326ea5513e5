// Parser and evaluator of fuzzylite Function formulas (see formula.h for the grammar).
#include "formula.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <string>

#include "eval_internal.h"

namespace terrafis::fis::detail {
namespace {

enum Fn : std::uint8_t {
  // unary
  kNeg,
  kLogicalNot,
  kAcos,
  kAsin,
  kAtan,
  kCeil,
  kCos,
  kCosh,
  kExp,
  kAbs,
  kFloor,
  kLog,
  kLog10,
  kRound,
  kSin,
  kSinh,
  kSqrt,
  kTan,
  kTanh,
  kLog1p,
  kAcosh,
  kAsinh,
  kAtanh,
  // binary
  kAdd,
  kSub,
  kMul,
  kDiv,
  kMod,
  kPow,
  kAnd,
  kOr,
  kGt,
  kGe,
  kEq,
  kNeq,
  kLe,
  kLt,
  kMin,
  kMax,
  kAtan2,
  kFmod,
};

struct NamedFunction {
  const char* name;
  Fn fn;
  int arity;
};

constexpr NamedFunction kFunctions[] = {
    {"acos", kAcos, 1},   {"asin", kAsin, 1},   {"atan", kAtan, 1},   {"ceil", kCeil, 1},
    {"cos", kCos, 1},     {"cosh", kCosh, 1},   {"exp", kExp, 1},     {"abs", kAbs, 1},
    {"fabs", kAbs, 1},    {"floor", kFloor, 1}, {"log", kLog, 1},     {"log10", kLog10, 1},
    {"round", kRound, 1}, {"sin", kSin, 1},     {"sinh", kSinh, 1},   {"sqrt", kSqrt, 1},
    {"tan", kTan, 1},     {"tanh", kTanh, 1},   {"log1p", kLog1p, 1}, {"acosh", kAcosh, 1},
    {"asinh", kAsinh, 1}, {"atanh", kAtanh, 1}, {"gt", kGt, 2},       {"ge", kGe, 2},
    {"eq", kEq, 2},       {"neq", kNeq, 2},     {"le", kLe, 2},       {"lt", kLt, 2},
    {"min", kMin, 2},     {"max", kMax, 2},     {"pow", kPow, 2},     {"atan2", kAtan2, 2},
    {"fmod", kFmod, 2},
};

constexpr int kMaxDepth = 200;

class Parser {
 public:
  Parser(std::string_view text, const SlotResolver& resolve, Formula* out)
      : text_(text), resolve_(resolve), out_(out) {}

  bool Parse(std::string* error, std::size_t* offset) {
    Next();
    if (tok_ == kEnd) return Fail("empty formula", error, offset);
    if (!ParseOr(0)) return Report(error, offset);
    if (tok_ != kEnd) {
      SetError("unexpected '" + std::string(tok_text_) + "'");
      return Report(error, offset);
    }
    return true;
  }

 private:
  enum Tok { kEnd, kNumber, kName, kOp, kLParen, kRParen, kComma, kBad };

  bool Fail(const std::string& message, std::string* error, std::size_t* offset) {
    SetError(message);
    return Report(error, offset);
  }
  bool Report(std::string* error, std::size_t* offset) {
    if (error) *error = error_;
    if (offset) *offset = error_offset_;
    return false;
  }
  void SetError(const std::string& message) {
    if (error_.empty()) {
      error_ = message;
      error_offset_ = tok_start_;
    }
  }

  void Next() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    tok_start_ = pos_;
    if (pos_ >= text_.size()) {
      tok_ = kEnd;
      tok_text_ = {};
      return;
    }
    const char c = text_[pos_];
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      std::size_t end = pos_;
      while (end < text_.size() &&
             (std::isdigit(static_cast<unsigned char>(text_[end])) || text_[end] == '.'))
        ++end;
      if (end < text_.size() && (text_[end] == 'e' || text_[end] == 'E')) {
        std::size_t e = end + 1;
        if (e < text_.size() && (text_[e] == '+' || text_[e] == '-')) ++e;
        if (e < text_.size() && std::isdigit(static_cast<unsigned char>(text_[e]))) {
          while (e < text_.size() && std::isdigit(static_cast<unsigned char>(text_[e]))) ++e;
          end = e;
        }
      }
      tok_text_ = text_.substr(pos_, end - pos_);
      const std::string number(tok_text_);
      char* parsed_end = nullptr;
      value_ = std::strtod(number.c_str(), &parsed_end);
      tok_ = (parsed_end == number.c_str() + number.size()) ? kNumber : kBad;
      pos_ = end;
      return;
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      std::size_t end = pos_;
      while (end < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[end])) ||
                                    text_[end] == '_' || text_[end] == '.'))
        ++end;
      tok_text_ = text_.substr(pos_, end - pos_);
      tok_ = kName;
      pos_ = end;
      return;
    }
    tok_text_ = text_.substr(pos_, 1);
    ++pos_;
    switch (c) {
      case '(':
        tok_ = kLParen;
        return;
      case ')':
        tok_ = kRParen;
        return;
      case ',':
        tok_ = kComma;
        return;
      case '+':
      case '-':
      case '*':
      case '/':
      case '%':
      case '^':
      case '!':
      case '~':
        tok_ = kOp;
        return;
      default:
        tok_ = kBad;
        return;
    }
  }

  bool IsOp(char c) const { return tok_ == kOp && tok_text_[0] == c; }
  bool IsWord(std::string_view w) const { return tok_ == kName && tok_text_ == w; }

  void Emit(FormulaOp op, int stack_delta) {
    out_->ops.push_back(op);
    depth_ += stack_delta;
    if (depth_ > out_->max_stack) out_->max_stack = depth_;
  }
  void EmitBinary(Fn fn) {
    FormulaOp op;
    op.code = FormulaOp::kBinary;
    op.function = fn;
    Emit(op, -1);
  }
  void EmitUnary(Fn fn) {
    FormulaOp op;
    op.code = FormulaOp::kUnary;
    op.function = fn;
    Emit(op, 0);
  }

  bool Enter(int level) {
    if (level > kMaxDepth) {
      SetError("formula nested too deeply");
      return false;
    }
    return true;
  }

  bool ParseOr(int level) {
    if (!Enter(level) || !ParseAnd(level + 1)) return false;
    while (IsWord("or")) {
      Next();
      if (!ParseAnd(level + 1)) return false;
      EmitBinary(kOr);
    }
    return true;
  }
  bool ParseAnd(int level) {
    if (!ParseAdditive(level + 1)) return false;
    while (IsWord("and")) {
      Next();
      if (!ParseAdditive(level + 1)) return false;
      EmitBinary(kAnd);
    }
    return true;
  }
  bool ParseAdditive(int level) {
    if (!ParseMultiplicative(level + 1)) return false;
    while (IsOp('+') || IsOp('-')) {
      const Fn fn = IsOp('+') ? kAdd : kSub;
      Next();
      if (!ParseMultiplicative(level + 1)) return false;
      EmitBinary(fn);
    }
    return true;
  }
  bool ParseMultiplicative(int level) {
    if (!ParseNegation(level + 1)) return false;
    while (IsOp('*') || IsOp('/') || IsOp('%')) {
      const Fn fn = IsOp('*') ? kMul : IsOp('/') ? kDiv : kMod;
      Next();
      if (!ParseNegation(level + 1)) return false;
      EmitBinary(fn);
    }
    return true;
  }
  bool ParseNegation(int level) {
    if (!Enter(level)) return false;
    if (IsOp('-')) {
      Next();
      if (!ParseNegation(level + 1)) return false;
      EmitUnary(kNeg);
      return true;
    }
    if (IsOp('+')) {
      Next();
      return ParseNegation(level + 1);
    }
    return ParsePower(level + 1);
  }
  bool ParsePower(int level) {
    if (!ParsePrefix(level + 1)) return false;
    if (IsOp('^')) {
      Next();
      if (!ParseNegation(level + 1)) return false;  // right-associative
      EmitBinary(kPow);
    }
    return true;
  }
  bool ParsePrefix(int level) {
    if (!Enter(level)) return false;
    if (IsOp('~') || IsOp('!')) {
      const Fn fn = IsOp('~') ? kNeg : kLogicalNot;
      Next();
      if (!ParsePrefix(level + 1)) return false;
      EmitUnary(fn);
      return true;
    }
    return ParsePrimary(level + 1);
  }
  bool ParsePrimary(int level) {
    if (!Enter(level)) return false;
    if (tok_ == kNumber) {
      FormulaOp op;
      op.code = FormulaOp::kConst;
      op.value = value_;
      Emit(op, 1);
      Next();
      return true;
    }
    if (tok_ == kLParen) {
      Next();
      if (!ParseOr(level + 1)) return false;
      if (tok_ != kRParen) {
        SetError("expected ')'");
        return false;
      }
      Next();
      return true;
    }
    if (tok_ == kName) {
      const std::string_view name = tok_text_;
      const std::size_t name_start = tok_start_;
      Next();
      if (tok_ == kLParen) {
        const NamedFunction* function = nullptr;
        for (const NamedFunction& f : kFunctions) {
          if (name == f.name) function = &f;
        }
        if (!function) {
          error_ = "unknown function '" + std::string(name) + "'";
          error_offset_ = name_start;
          return false;
        }
        Next();
        for (int arg = 0; arg < function->arity; ++arg) {
          if (arg > 0) {
            if (tok_ != kComma) {
              SetError("function '" + std::string(name) + "' takes " +
                       std::to_string(function->arity) + " arguments");
              return false;
            }
            Next();
          }
          if (!ParseOr(level + 1)) return false;
        }
        if (tok_ != kRParen) {
          SetError(tok_ == kComma ? "function '" + std::string(name) + "' takes " +
                                        std::to_string(function->arity) + " argument" +
                                        (function->arity == 1 ? "" : "s")
                                  : "expected ')'");
          return false;
        }
        Next();
        if (function->arity == 1)
          EmitUnary(function->fn);
        else
          EmitBinary(function->fn);
        return true;
      }
      FormulaOp op;
      if (name == "x") {
        op.code = FormulaOp::kX;
      } else if (name == "nan" || name == "inf") {
        op.code = FormulaOp::kConst;
        op.value = name == "nan" ? kNaN : kInf;
      } else {
        const int slot = resolve_ ? resolve_(name) : -1;
        if (slot < 0) {
          error_ = "unknown variable '" + std::string(name) + "'";
          error_offset_ = name_start;
          return false;
        }
        op.code = FormulaOp::kVar;
        op.slot = slot;
        out_->slots.push_back(slot);
      }
      Emit(op, 1);
      return true;
    }
    if (tok_ == kEnd)
      SetError("unexpected end of formula");
    else
      SetError("unexpected '" + std::string(tok_text_) + "'");
    return false;
  }

  std::string_view text_;
  const SlotResolver& resolve_;
  Formula* out_;
  std::size_t pos_ = 0;
  Tok tok_ = kEnd;
  std::string_view tok_text_;
  std::size_t tok_start_ = 0;
  double value_ = 0.0;
  int depth_ = 0;
  std::string error_;
  std::size_t error_offset_ = 0;
};

double Round(double x) { return (x > 0.0) ? std::floor(x + 0.5) : std::ceil(x - 0.5); }

}  // namespace

bool CompileFormula(std::string_view text, const SlotResolver& resolve, Formula* out,
                    std::string* error, std::size_t* error_offset) {
  *out = Formula{};
  Parser parser(text, resolve, out);
  return parser.Parse(error, error_offset);
}

double EvaluateFormula(const FormulaOp* ops, std::size_t count, const double* slots, double x,
                       double* stack) noexcept {
  int top = -1;
  for (std::size_t i = 0; i < count; ++i) {
    const FormulaOp& op = ops[i];
    switch (op.code) {
      case FormulaOp::kConst:
        stack[++top] = op.value;
        break;
      case FormulaOp::kVar:
        stack[++top] = slots[op.slot];
        break;
      case FormulaOp::kX:
        stack[++top] = x;
        break;
      case FormulaOp::kUnary: {
        double& a = stack[top];
        switch (static_cast<Fn>(op.function)) {
          case kNeg:
            a = -a;
            break;
          case kLogicalNot:
            a = IsEq(a, 1.0) ? 0.0 : 1.0;
            break;
          case kAcos:
            a = std::acos(a);
            break;
          case kAsin:
            a = std::asin(a);
            break;
          case kAtan:
            a = std::atan(a);
            break;
          case kCeil:
            a = std::ceil(a);
            break;
          case kCos:
            a = std::cos(a);
            break;
          case kCosh:
            a = std::cosh(a);
            break;
          case kExp:
            a = std::exp(a);
            break;
          case kAbs:
            a = std::fabs(a);
            break;
          case kFloor:
            a = std::floor(a);
            break;
          case kLog:
            a = std::log(a);
            break;
          case kLog10:
            a = std::log10(a);
            break;
          case kRound:
            a = Round(a);
            break;
          case kSin:
            a = std::sin(a);
            break;
          case kSinh:
            a = std::sinh(a);
            break;
          case kSqrt:
            a = std::sqrt(a);
            break;
          case kTan:
            a = std::tan(a);
            break;
          case kTanh:
            a = std::tanh(a);
            break;
          case kLog1p:
            a = std::log1p(a);
            break;
          case kAcosh:
            a = std::acosh(a);
            break;
          case kAsinh:
            a = std::asinh(a);
            break;
          case kAtanh:
            a = std::atanh(a);
            break;
          default:
            a = kNaN;
            break;
        }
        break;
      }
      case FormulaOp::kBinary: {
        const double b = stack[top--];
        double& a = stack[top];
        switch (static_cast<Fn>(op.function)) {
          case kAdd:
            a = a + b;
            break;
          case kSub:
            a = a - b;
            break;
          case kMul:
            a = a * b;
            break;
          case kDiv:
            a = a / b;
            break;
          case kMod:
            a = std::fmod(a, b);
            break;
          case kPow:
            a = std::pow(a, b);
            break;
          case kAnd:
            a = (IsEq(a, 1.0) && IsEq(b, 1.0)) ? 1.0 : 0.0;
            break;
          case kOr:
            a = (IsEq(a, 1.0) || IsEq(b, 1.0)) ? 1.0 : 0.0;
            break;
          case kGt:
            a = IsGt(a, b);
            break;
          case kGe:
            a = IsGE(a, b);
            break;
          case kEq:
            a = IsEq(a, b);
            break;
          case kNeq:
            a = !IsEq(a, b);
            break;
          case kLe:
            a = IsLE(a, b);
            break;
          case kLt:
            a = IsLt(a, b);
            break;
          case kMin:
            a = FlMin(a, b);
            break;
          case kMax:
            a = FlMax(a, b);
            break;
          case kAtan2:
            a = std::atan2(a, b);
            break;
          case kFmod:
            a = std::fmod(a, b);
            break;
          default:
            a = kNaN;
            break;
        }
        break;
      }
    }
  }
  return top >= 0 ? stack[top] : kNaN;
}

}  // namespace terrafis::fis::detail
