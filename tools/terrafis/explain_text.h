// The text of one evaluation's explanation: per system, each input's membership degrees, each
// rule's firing degree, each output's activations and aggregated set drawn in ASCII with a '^'
// under the defuzzified value.
#pragma once

#include <string>

#include "terrafis/fis/program.h"

namespace terrafis::cli {

std::string FormatExplanation(const fis::Program& program, const fis::Explanation& explanation);

}  // namespace terrafis::cli
