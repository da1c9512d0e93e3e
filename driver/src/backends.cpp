#include "ropetrack/driver/backends.hpp"

namespace ropetrack::driver {

const std::vector<Backend>& camera_backends() {
  static const std::vector<Backend> backends{
      {"OpenNI2", "ROPETRACK_WITH_OPENNI2", "libopenni2-dev", "openni, oni:", ROPETRACK_WITH_OPENNI2 != 0},
      {"libfreenect", "ROPETRACK_WITH_FREENECT", "libfreenect-dev", "freenect", ROPETRACK_WITH_FREENECT != 0},
  };
  return backends;
}

std::string missing_backend(const std::string& scheme) {
  const Backend* backend = nullptr;
  if (scheme == "openni" || scheme == "oni") backend = &camera_backends()[0];
  if (scheme == "freenect") backend = &camera_backends()[1];
  if (backend == nullptr || backend->built) return "";
  return std::string("this ropetrack was built without ") + backend->name + " (cmake -D" + backend->option +
         "=ON, with " + backend->package + ")";
}

}  // namespace ropetrack::driver
