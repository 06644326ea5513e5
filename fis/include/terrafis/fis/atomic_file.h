// Whole-file writes that never leave a half-written file: the one implementation every library
// and command of terrafis writes its output files with.
#pragma once

#include <string>
#include <string_view>

namespace terrafis::fis {

// Writes `bytes` to a temporary file beside `path` (same directory, so the rename never crosses
// file systems), flushes it to disk and renames it over `path` (atomic on POSIX file systems):
// readers see the old file or the new one, never a part, also when the disk fills up or the
// process is killed mid-write. An existing file keeps its permission bits; a new one gets 0666
// less the umask. On failure the temporary is removed, `path` is untouched, and `reason` (when
// given) says which step failed and why, e.g. "write failed: No space left on device" or
// "cannot create a temporary file in 'DIR': Permission denied"; callers add the path in their
// own message style.
bool WriteFileAtomically(const std::string& path, std::string_view bytes, std::string* reason);

}  // namespace terrafis::fis
