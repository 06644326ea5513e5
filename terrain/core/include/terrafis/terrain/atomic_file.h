// Writing the robot's and the simulator's output files (images, calibrations, reports, taught
// paths) atomically: fis::WriteFileAtomically with terrain's message style.
#pragma once

#include <string>
#include <string_view>

namespace terrafis::terrain {

// Writes `bytes` to `path` through a temporary file beside it (flushed, then renamed over `path`);
// on failure leaves any previous `path` untouched, sets *error (when given) to
// "PATH: cannot write: REASON" and returns false.
bool WriteFileAtomically(const std::string& path, std::string_view bytes, std::string* error);

}  // namespace terrafis::terrain
