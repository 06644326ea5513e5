// Atomic file writes and the tuned .rules text (see output.h).
#include "terrafis/tuner/output.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <vector>

namespace terrafis::tuner {

bool WriteFileAtomically(const std::string& path, const std::string& content, std::string* error) {
  const std::filesystem::path target(path);
  std::filesystem::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  std::string temp_name = ".";
  temp_name += target.filename().string();
  temp_name += ".tmp.XXXXXX";
  const std::string pattern = (dir / temp_name).string();
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = mkstemp(name.data());
  auto fail = [&](const std::string& what, int saved_errno) {
    if (error != nullptr)
      *error = "cannot write '" + path + "': " + what + ": " + std::strerror(saved_errno);
    return false;
  };
  if (fd < 0) return fail("cannot create a temporary file in '" + dir.string() + "'", errno);
  const std::string temp(name.data());
  auto abandon = [&](const std::string& what) {
    const int saved = errno;
    close(fd);
    unlink(temp.c_str());
    return fail(what, saved);
  };
  struct stat existing;
  if (stat(path.c_str(), &existing) == 0) {
    fchmod(fd, existing.st_mode & 07777);
  } else {
    // mkstemp creates 0600; a new file gets the usual 0666 less the umask.
    const mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, 0666 & ~mask);
  }
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      return abandon("write failed");
    }
    written += static_cast<std::size_t>(n);
  }
  if (fsync(fd) != 0) return abandon("fsync failed");
  if (close(fd) != 0) {
    const int saved = errno;
    unlink(temp.c_str());
    return fail("close failed", saved);
  }
  if (rename(temp.c_str(), path.c_str()) != 0) {
    const int saved = errno;
    unlink(temp.c_str());
    return fail("rename failed", saved);
  }
  return true;
}

std::string TunedRulesText(const fis::RulesFile& original, const fis::Model& tuned) {
  return original.RewriteNumbers(tuned);
}

}  // namespace terrafis::tuner
