#include "ropetrack/driver/source_factory.hpp"

#include <cctype>
#include <filesystem>

#include "ropetrack/driver/backends.hpp"
#if ROPETRACK_WITH_FREENECT
#include "ropetrack/driver/freenect_source.hpp"
#endif
#include "ropetrack/driver/lcmlog_source.hpp"
#if ROPETRACK_WITH_OPENNI2
#include "ropetrack/driver/openni_source.hpp"
#endif
#include "ropetrack/driver/plugins.hpp"
#include "ropetrack/driver/tum_source.hpp"

namespace ropetrack::driver {

namespace {

bool known_scheme(const std::string& scheme) {
  for (const char* s : {"openni", "freenect", "oni", "lcmlog", "tum", "synthetic"}) {
    if (scheme == s) return true;
  }
  return false;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() > suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

SourceUri SourceUri::parse(const std::string& uri) {
  const auto colon = uri.find(':');
  SourceUri u{uri.substr(0, colon), colon == std::string::npos ? "" : uri.substr(colon + 1)};
  if (known_scheme(u.scheme) || uri.empty()) return u;
  // A bare path, recognised by its extension or, for a folder, by its rgb.txt.
  std::string lower = uri;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ends_with(lower, ".oni")) return {"oni", uri};
  if (ends_with(lower, ".lcmlog") || ends_with(lower, ".lcm")) return {"lcmlog", uri};
  std::error_code ec;
  if (std::filesystem::is_directory(uri, ec) &&
      std::filesystem::is_regular_file(std::filesystem::path(uri) / "rgb.txt", ec)) {
    return {"tum", uri};
  }
  return u;
}

std::unique_ptr<FrameSource> open_source(const std::string& uri, const SourceOptions& options) {
  const auto [scheme, rest] = SourceUri::parse(uri);
  // A calibration file given for a source that carries its own intrinsics would be ignored: refuse it.
  if (!options.camera_info_path.empty() && known_scheme(scheme) && scheme != "openni" && scheme != "oni" &&
      scheme != "freenect") {
    throw SourceError(SourceError::Kind::kFatal, "source '" + uri + "': a camera_info file (" +
                                                     options.camera_info_path +
                                                     ") applies to openni, oni: and freenect sources only; " + scheme +
                                                     ": carries its own intrinsics");
  }
  if (const std::string missing = missing_backend(scheme); !missing.empty())
    throw SourceError(SourceError::Kind::kFatal, "source '" + uri + "': " + missing);
#if ROPETRACK_WITH_OPENNI2
  if (scheme == "openni") return OpenNiSource::open_live(rest, options);
  if (scheme == "oni") return OpenNiSource::open_file(rest, options);
#endif
#if ROPETRACK_WITH_FREENECT
  if (scheme == "freenect") return FreenectSource::open(rest, options);
#endif
  if (scheme == "tum") return std::make_unique<TumSource>(rest, options);
  if (scheme == "lcmlog") return std::make_unique<LcmLogSource>(rest, options);
  if (scheme == "synthetic") return open_synthetic_camera(rest, options);
  throw SourceError(SourceError::Kind::kFatal,
                    "source '" + uri + "': unknown scheme '" + scheme +
                        "' (expected openni, freenect, oni:, lcmlog:, tum: or synthetic:, or a path to a .oni, a "
                        ".lcmlog or a folder with rgb.txt)");
}

}  // namespace ropetrack::driver
