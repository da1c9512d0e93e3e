// Fuzz target: grippers.txt (`tum:` folders, formats/gripper_file.hpp).
// Contract: samples with finite coordinates within kMaxGripperCoordinate, unit quaternions,
// non-decreasing times, no gripper twice at one time; or std::runtime_error whose message starts
// with the file's name and a line number, with no control byte in it (input is quoted escaped).
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include "fuzz_util.hpp"
#include "ropetrack/formats/gripper_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const auto samples =
        ropetrack::formats::parse_gripper_file(std::string(reinterpret_cast<const char*>(data), size), "fuzz.txt");
    std::set<std::pair<int64_t, int>> seen;
    for (size_t i = 0; i < samples.size(); ++i) {
      const auto& s = samples[i];
      if (i && s.utime < samples[i - 1].utime) ropetrack::fuzz::violation("times out of order accepted");
      if (!seen.insert({s.utime, s.state.id}).second)
        ropetrack::fuzz::violation("a gripper twice at one time accepted");
      if (!s.state.position.allFinite() ||
          s.state.position.cwiseAbs().maxCoeff() > ropetrack::formats::kMaxGripperCoordinate)
        ropetrack::fuzz::violation("coordinate accepted");
      if (std::abs(s.state.orientation.norm() - 1.0) > 1e-3) ropetrack::fuzz::violation("non-unit quaternion accepted");
      if (s.state.id < 0) ropetrack::fuzz::violation("negative id accepted");
    }
  } catch (const std::runtime_error& e) {
    ropetrack::fuzz::check_text_error(e.what(), "fuzz.txt:");
  }
  return 0;
}
