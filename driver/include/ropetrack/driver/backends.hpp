#pragma once
// The camera SDKs this build has: each an option of its own (CMake ROPETRACK_WITH_OPENNI2,
// ROPETRACK_WITH_FREENECT, on by default; docs/cameras.md). A source whose back end is not in
// the build is refused by name, never silently absent.
#include <string>
#include <vector>

namespace ropetrack::driver {

struct Backend {
  const char* name;  ///< "OpenNI2", "libfreenect"
  const char* option;  ///< the CMake option, e.g. "ROPETRACK_WITH_OPENNI2"
  const char* package;  ///< the Debian package it builds against
  const char* sources;  ///< what it serves, e.g. "openni, oni:"
  bool built;
};

/// Every optional back end, built or not.
const std::vector<Backend>& camera_backends();

/// "" when the source scheme ("openni", "oni", "freenect"; any other: "") is in this build, else
/// e.g. "this ropetrack was built without OpenNI2 (cmake -DROPETRACK_WITH_OPENNI2=ON, with
/// libopenni2-dev)".
std::string missing_backend(const std::string& scheme);

}  // namespace ropetrack::driver
