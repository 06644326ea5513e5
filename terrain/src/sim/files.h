// Writing the simulator's output files: whole-file text writes that never leave a half-written
// file.
#pragma once

#include <string>

namespace terrafis::terrain::detail {

// Writes `text` to `path` through a temporary file and a rename; on failure sets *error (when
// given) to "PATH: cannot write[: reason]" and returns false.
bool WriteTextAtomically(const std::string& path, const std::string& text, std::string* error);

}  // namespace terrafis::terrain::detail
