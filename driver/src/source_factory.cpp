#include "ropetrack/driver/source_factory.hpp"

#include "ropetrack/driver/freenect_source.hpp"
#include "ropetrack/driver/lcmlog_source.hpp"
#include "ropetrack/driver/openni_source.hpp"
#include "ropetrack/driver/plugins.hpp"
#include "ropetrack/driver/tum_source.hpp"

namespace ropetrack {

SourceUri SourceUri::parse(const std::string& uri) {
  const auto colon = uri.find(':');
  return {uri.substr(0, colon), colon == std::string::npos ? "" : uri.substr(colon + 1)};
}

std::unique_ptr<FrameSource> open_source(const std::string& uri, const SourceOptions& options) {
  const auto [scheme, rest] = SourceUri::parse(uri);
  if (scheme == "openni") return OpenNiSource::open_live(rest, options);
  if (scheme == "freenect") return FreenectSource::open(rest, options);
  if (scheme == "oni") return OpenNiSource::open_file(rest, options);
  if (scheme == "tum") return std::make_unique<TumSource>(rest, options);
  if (scheme == "lcmlog") return std::make_unique<LcmLogSource>(rest, options);
  if (scheme == "synthetic") return open_synthetic_camera(rest, options);
  throw SourceError(SourceError::Kind::kFatal,
                    "source '" + uri + "': unknown scheme '" + scheme +
                        "' (expected openni, freenect, oni:, lcmlog:, tum: or synthetic:)");
}

}  // namespace ropetrack
