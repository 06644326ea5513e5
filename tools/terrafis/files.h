// File helpers of the terrafis CLI: whole-file reads (with `-` for stdin) and atomic writes, so
// that no command ever leaves a half-written file behind.
#pragma once

#include <string>

namespace terrafis::cli {

// Reads all of `path` (or standard input when `path` is "-") into `text`. On failure returns false
// and sets `error` to a message naming the file and the reason.
bool ReadWholeFile(const std::string& path, std::string* text, std::string* error);

// Writes `content` to `path` atomically: a temporary file in the same directory is written, flushed
// to disk and renamed over `path`, so readers see either the old or the new file, never a part.
// An existing file keeps its permission bits. On failure nothing is left behind.
bool WriteFileAtomically(const std::string& path, const std::string& content, std::string* error);

// The name a path is shown under in messages ("<stdin>" for "-").
std::string DisplayName(const std::string& path);

}  // namespace terrafis::cli
