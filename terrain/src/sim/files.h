// Writing the simulator's output files: whole-file writes that never leave a half-written file or
// a stray temporary, also when the disk fills up or the process is killed mid-write.
#pragma once

#include <string>
#include <string_view>

namespace terrafis::terrain::detail {

// Writes `bytes` to `path` through a temporary file beside it (flushed to disk, then renamed over
// `path`); on failure removes the temporary, leaves any previous `path` untouched, sets *error
// (when given) to "PATH: cannot write: REASON" and returns false.
bool WriteFileAtomically(const std::string& path, std::string_view bytes, std::string* error);

inline bool WriteTextAtomically(const std::string& path, const std::string& text,
                                std::string* error) {
  return WriteFileAtomically(path, text, error);
}

}  // namespace terrafis::terrain::detail
