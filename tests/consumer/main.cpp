// Uses an installed terrafis: parses a small Takagi-Sugeno rule text, compiles and evaluates it,
// and prints y at a few x values (the test compares them with hand-computed values).
#include <terrafis/fis/program.h>
#include <terrafis/fis/rules.h>

#include <cstdio>

namespace fis = terrafis::fis;

constexpr const char* kRules = R"(
system tiny {
  type tsk
  defuzzifier weighted_average
  input x [0, 1] {
    term LOW left_shoulder 0 1
    term HIGH right_shoulder 0 1
  }
  output y [0, 10] {
    term ZERO constant 0
    term TEN constant 10
  }
  rules {
    if x is LOW then y is ZERO
    if x is HIGH then y is TEN
  }
}
)";

int main() {
  fis::RulesFile file = fis::ParseRules(kRules, "tiny.rules");
  if (!file.ok()) {
    std::fputs(fis::FormatAll(file.diagnostics()).c_str(), stderr);
    return 1;
  }
  fis::CompileResult compiled = fis::Compile(file.model());
  if (!compiled.ok) {
    std::fputs(fis::FormatAll(compiled.diagnostics).c_str(), stderr);
    return 1;
  }
  fis::Scratch scratch(compiled.program);
  for (double x : {0.25, 0.5, 1.0}) {
    double y = 0.0;
    fis::Evaluate(compiled.program, &x, &y, scratch);
    std::printf("y(%.17g) = %.17g\n", x, y);
  }
  return 0;
}
