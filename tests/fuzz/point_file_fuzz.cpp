// Fuzz target: the xyz / PLY ASCII / PCD ASCII readers of `ropetrack register`.
// Contract: a matrix of points, or std::runtime_error whose message starts with the file's name.
#include <stdexcept>
#include <string>

#include "fuzz_util.hpp"
#include "ropetrack/formats/point_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const Eigen::MatrixX3d points = ropetrack::formats::parse_point_text(text, "fuzz.pts");
    // Each point comes from a line of at least 3 one-character tokens.
    if (static_cast<size_t>(points.rows()) > size / 5 + 1) ropetrack::fuzz::violation("more points than lines");
  } catch (const std::runtime_error& e) {
    if (!ropetrack::fuzz::names_input(e.what(), "fuzz.pts:")) {
      ropetrack::fuzz::violation(std::string("error does not name the file: ") + e.what());
    }
  }
  return 0;
}
