// The simulator's atomic file writer (see files.h). POSIX calls, because std::filesystem can
// neither create a unique temporary nor flush a file to disk before the rename.
#include "files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <vector>

namespace terrafis::terrain::detail {

bool WriteFileAtomically(const std::string& path, std::string_view bytes, std::string* error) {
  auto fail = [&](const std::string& reason) {
    if (error) *error = path + ": cannot write: " + reason;
    return false;
  };
  const std::filesystem::path target(path);
  std::filesystem::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  // Hidden and in the target's directory, so that the rename never crosses file systems.
  std::string temp_name = ".";  // appended piecewise: `"." + string&&` trips GCC 12's -Wrestrict
  temp_name += target.filename().string();
  temp_name += ".tmp.XXXXXX";
  const std::string pattern = (dir / temp_name).string();
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) return fail(std::string("cannot create a temporary file: ") + std::strerror(errno));
  const std::string temp(name.data());
  auto abandon = [&](const char* what, int saved_errno, bool close_fd) {
    if (close_fd) ::close(fd);
    ::unlink(temp.c_str());
    return fail(std::string(what) + ": " + std::strerror(saved_errno));
  };
  // mkstemp creates 0600; the result gets the usual 0666 less the umask.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return abandon("write failed", errno, true);
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) return abandon("fsync failed", errno, true);
  if (::close(fd) != 0) return abandon("close failed", errno, false);
  if (::rename(temp.c_str(), path.c_str()) != 0) return abandon("rename failed", errno, false);
  return true;
}

}  // namespace terrafis::terrain::detail
