// The formula language of fuzzylite's Function term, compiled to a flat postfix program.
//
// Grammar (precedence from loosest to tightest, as fuzzylite 6 registers its operators):
//   or  <  and  <  + -  <  * / %  <  unary -  <  ^ (right-associative)  <  ! ~ (prefix)
// plus parentheses, numbers (including nan and inf), variable names and the functions fuzzylite
// registers (sin, fabs, pow, atan2, min, …; `min`/`max` ignore a NaN operand as fuzzylite does).
// fuzzylite itself has no unary minus (it uses `~`); here `-x` is accepted with the usual
// mathematical precedence (-x^2 = -(x^2)).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace terrafis::fis::detail {

struct FormulaOp {
  enum Code : std::uint8_t { kConst, kVar, kX, kUnary, kBinary };
  Code code = kConst;
  std::uint8_t function = 0;  // kUnary / kBinary: which function
  std::int32_t slot = 0;      // kVar: value slot
  double value = 0.0;         // kConst
};

struct Formula {
  std::vector<FormulaOp> ops;
  int max_stack = 0;
  std::vector<int> slots;  // every variable slot read, for dependency analysis
};

// Resolves a variable name to a value slot, or -1 when unknown. "x" is built in (the value the
// term is evaluated at) and never reaches the resolver.
using SlotResolver = std::function<int(std::string_view name)>;

// Compiles `text`; on error returns false with a message and the byte offset it refers to.
bool CompileFormula(std::string_view text, const SlotResolver& resolve, Formula* out,
                    std::string* error, std::size_t* error_offset);

// Evaluates a compiled formula; `stack` must hold max_stack doubles. Never throws.
double EvaluateFormula(const FormulaOp* ops, std::size_t count, const double* slots, double x,
                       double* stack) noexcept;

}  // namespace terrafis::fis::detail
