// Atomic file writes and the tuned .rules text (see output.h).
#include "terrafis/tuner/output.h"

#include "terrafis/fis/atomic_file.h"

namespace terrafis::tuner {

bool WriteFileAtomically(const std::string& path, const std::string& content, std::string* error) {
  std::string reason;
  if (fis::WriteFileAtomically(path, content, &reason)) return true;
  if (error != nullptr) *error = "cannot write '" + path + "': " + reason;
  return false;
}

std::string TunedRulesText(const fis::RulesFile& original, const fis::Model& tuned) {
  return original.RewriteNumbers(tuned);
}

}  // namespace terrafis::tuner
