// File helpers of the terrafis CLI (see files.h). POSIX calls are used for the atomic write because
// std::filesystem has no way to flush a file to disk before the rename.
#include "files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <vector>

namespace terrafis::cli {

std::string DisplayName(const std::string& path) { return path == "-" ? "<stdin>" : path; }

bool ReadWholeFile(const std::string& path, std::string* text, std::string* error) {
  if (path == "-") {
    std::ostringstream buffer;
    buffer << std::cin.rdbuf();
    if (std::cin.bad()) {
      *error = "<stdin>: error: cannot read standard input";
      return false;
    }
    *text = buffer.str();
    return true;
  }
  struct stat info;
  if (::stat(path.c_str(), &info) != 0) {
    *error = path + ": error: cannot open file: " + std::strerror(errno);
    return false;
  }
  if (S_ISDIR(info.st_mode)) {
    *error = path + ": error: is a directory, not a file";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": error: cannot open file: " + std::strerror(errno);
    return false;
  }
  text->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) {
    *error = path + ": error: cannot read file";
    return false;
  }
  return true;
}

bool WriteFileAtomically(const std::string& path, const std::string& content, std::string* error) {
  std::string temp = path + ".tmp.XXXXXX";
  std::vector<char> name(temp.begin(), temp.end());
  name.push_back('\0');
  int fd = ::mkstemp(name.data());
  if (fd < 0) {
    *error = path + ": error: cannot create temporary file: " + std::strerror(errno);
    return false;
  }
  temp.assign(name.data());
  auto fail = [&](const char* what) {
    *error = path + ": error: " + what + ": " + std::strerror(errno);
    ::close(fd);
    ::unlink(temp.c_str());
    return false;
  };

  struct stat info;
  mode_t mode = 0644;
  if (::stat(path.c_str(), &info) == 0) mode = info.st_mode & 07777;
  if (::fchmod(fd, mode) != 0) return fail("cannot set permissions of temporary file");

  const char* data = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    ssize_t written = ::write(fd, data, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      return fail("cannot write temporary file");
    }
    data += written;
    left -= static_cast<std::size_t>(written);
  }
  if (::fsync(fd) != 0) return fail("cannot flush temporary file");
  if (::close(fd) != 0) {
    *error = path + ": error: cannot close temporary file: " + std::strerror(errno);
    ::unlink(temp.c_str());
    return false;
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    *error = path + ": error: cannot replace file: " + std::strerror(errno);
    ::unlink(temp.c_str());
    return false;
  }
  return true;
}

}  // namespace terrafis::cli
