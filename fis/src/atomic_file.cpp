// The atomic file writer (see atomic_file.h). POSIX calls, because std::filesystem can neither
// create a unique temporary nor flush a file to disk before the rename.
#include "terrafis/fis/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <vector>

namespace terrafis::fis {

bool WriteFileAtomically(const std::string& path, std::string_view bytes, std::string* reason) {
  auto fail = [&](const std::string& what, int saved_errno) {
    if (reason != nullptr) *reason = what + ": " + std::strerror(saved_errno);
    return false;
  };
  const std::filesystem::path target(path);
  std::filesystem::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  // Hidden and in the target's directory.
  std::string temp_name = ".";  // appended piecewise: `"." + string&&` trips GCC 12's -Wrestrict
  temp_name += target.filename().string();
  temp_name += ".tmp.XXXXXX";
  const std::string pattern = (dir / temp_name).string();
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) return fail("cannot create a temporary file in '" + dir.string() + "'", errno);
  const std::string temp(name.data());
  auto abandon = [&](const char* what, bool close_fd) {
    const int saved = errno;
    if (close_fd) ::close(fd);
    ::unlink(temp.c_str());
    return fail(what, saved);
  };
  struct stat existing;
  if (::stat(path.c_str(), &existing) == 0) {
    ::fchmod(fd, existing.st_mode & 07777);
  } else {
    // mkstemp creates 0600; a new file gets the usual 0666 less the umask.
    const mode_t mask = ::umask(0);
    ::umask(mask);
    ::fchmod(fd, 0666 & ~mask);
  }
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return abandon("write failed", true);
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) return abandon("fsync failed", true);
  if (::close(fd) != 0) return abandon("close failed", false);
  if (::rename(temp.c_str(), path.c_str()) != 0) return abandon("rename failed", false);
  return true;
}

}  // namespace terrafis::fis
