// File helpers of the terrafis CLI (see files.h).
#include "files.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <vector>

#include "terrafis/fis/atomic_file.h"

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
  std::string why;
  if (fis::WriteFileAtomically(path, content, &why)) return true;
  *error = "error: cannot write '" + path + "': " + why;
  return false;
}

}  // namespace terrafis::cli
