#pragma once
// Cameras provided by plugin modules, loaded when their URI is opened: `synthetic:SCENE`
// (libropetrack_synthetic_camera.so). Searched in $ROPETRACK_PLUGIN_DIR if set, then in
// <directory of the executable>/../lib/ropetrack (the build tree's build/<preset>/lib/ropetrack,
// or /usr/lib/ropetrack for /usr/bin and /usr/sbin), then in the install prefix's lib/ropetrack.
#include <memory>
#include <string>

#include "ropetrack/driver/frame_source.hpp"
#include "ropetrack/driver/source_factory.hpp"

namespace ropetrack::driver {

/// Throws SourceError(kFatal) naming the module and every place searched when it cannot be
/// loaded, and the scene when the plugin refuses it.
std::unique_ptr<FrameSource> open_synthetic_camera(const std::string& scene, const SourceOptions& options);

/// Why `path` is not a whole 64-bit ELF shared object of this machine, or "" if it is: a regular
/// file, an ELF header, and every program header, loadable segment and the section header table
/// inside the file. A module cut short (an interrupted copy) would otherwise be mapped past its
/// end by dlopen, and the process killed by SIGBUS with nothing said.
std::string check_shared_object(const std::string& path);

}  // namespace ropetrack::driver
