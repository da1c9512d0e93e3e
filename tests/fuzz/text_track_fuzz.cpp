// Fuzz target: the text track reader (`ropetrack eval --truth / --track`, ground truth files).
// Contract: frames with one node count, finite coordinates within kMaxTrackCoordinate and
// strictly increasing timestamps, or std::runtime_error whose message starts with the file's name
// and a line number, with no control byte in it (input is quoted escaped).
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "fuzz_util.hpp"
#include "ropetrack/formats/text_track.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const auto frames = ropetrack::formats::read_track(in, "fuzz.txt");
    for (size_t i = 0; i < frames.size(); ++i) {
      const auto& f = frames[i];
      if (f.nodes.rows() < 1 || f.nodes.rows() != frames[0].nodes.rows())
        ropetrack::fuzz::violation("node count accepted");
      if (i && !(f.timestamp > frames[i - 1].timestamp))
        ropetrack::fuzz::violation("unsorted or repeated timestamp accepted");
      if (!std::isfinite(f.timestamp)) ropetrack::fuzz::violation("non-finite timestamp accepted");
      for (Eigen::Index k = 0; k < f.nodes.size(); ++k) {
        const double v = f.nodes.data()[k];
        if (!std::isfinite(v) || std::abs(v) > ropetrack::formats::kMaxTrackCoordinate)
          ropetrack::fuzz::violation("coordinate accepted");
      }
    }
  } catch (const std::runtime_error& e) {
    ropetrack::fuzz::check_text_error(e.what(), "fuzz.txt:");
  }
  return 0;
}
