#include "ropetrack/formats/input_file.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

namespace ropetrack::formats {

std::string input_file_problem(const std::string& path) {
  struct stat st {};
  if (path.empty()) return "no file name given";
  if (::stat(path.c_str(), &st) != 0) return errno == ENOENT ? "no such file" : std::strerror(errno);
  if (S_ISDIR(st.st_mode)) return "is a directory, expected a file";
  if (!S_ISREG(st.st_mode)) return "not a regular file (a FIFO or device is not read)";
  return "";
}

}  // namespace ropetrack::formats
