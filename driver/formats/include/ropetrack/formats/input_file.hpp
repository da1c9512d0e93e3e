#pragma once
// One answer, in every command, to "can this input path be read as a file?": a directory, a FIFO
// or a device given where a file is expected is named as such instead of failing later as "cannot
// open", "empty" or a read that never ends.
#include <string>

namespace ropetrack::formats {

/// "" when `path` is a regular file (after symlinks); otherwise why not, without the path: "no
/// such file", "is a directory, expected a file", "not a regular file (a FIFO or device is not
/// read)", or the system's error.
std::string input_file_problem(const std::string& path);

}  // namespace ropetrack::formats
