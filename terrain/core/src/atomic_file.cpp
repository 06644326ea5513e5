// Terrain's atomic file writer (see atomic_file.h): the message style over fis' implementation.
#include "terrafis/terrain/atomic_file.h"

#include "terrafis/fis/atomic_file.h"

namespace terrafis::terrain {

bool WriteFileAtomically(const std::string& path, std::string_view bytes, std::string* error) {
  std::string reason;
  if (fis::WriteFileAtomically(path, bytes, &reason)) return true;
  if (error) *error = path + ": cannot write: " + reason;
  return false;
}

}  // namespace terrafis::terrain
