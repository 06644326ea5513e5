// The tuner's files: the tuned .rules (the original text with only the moved numbers rewritten)
// and reports, all written atomically so that a run killed at any point, SIGKILL included, leaves
// the previous file intact.
#pragma once

#include <string>

#include "terrafis/fis/model.h"
#include "terrafis/fis/rules.h"

namespace terrafis::tuner {

// Writes `content` to `path` atomically (fis::WriteFileAtomically: the previous file stays intact
// on any failure); `error` is "cannot write 'PATH': REASON".
bool WriteFileAtomically(const std::string& path, const std::string& content, std::string* error);

// The tuned system as .rules text: `original`'s text with the numbers of `tuned` written in place
// (comments and layout kept; fis::RulesFile::RewriteNumbers).
std::string TunedRulesText(const fis::RulesFile& original, const fis::Model& tuned);

}  // namespace terrafis::tuner
