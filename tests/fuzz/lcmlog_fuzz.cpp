// Fuzz target: the LCM log reader (wire::LcmLogReader over the bytes, and LcmLogSource over the same
// bytes written to a temporary file). Contract: no crash, no allocation beyond the log's size, an
// event's lengths fit in the log; the source throws only SourceError naming the path, and its
// frames are valid.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "fuzz_util.hpp"
#include "ropetrack/wire/codec.hpp"
#include "ropetrack/driver/lcmlog_source.hpp"

using ropetrack::driver::LcmLogSource;
using ropetrack::driver::SourceError;
using ropetrack::driver::SourceOptions;
using ropetrack::driver::SourceStatus;

using namespace ropetrack;

namespace {

const std::string& temp_log_path() {
  static const std::string path =
      (std::filesystem::temp_directory_path() / ("ropetrack-lcmlog-fuzz-" + std::to_string(::getpid()) + ".lcmlog"))
          .string();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  {
    std::istringstream in(bytes);
    wire::LcmLogReader reader(in, "fuzz.lcmlog");
    wire::LcmLogEvent event;
    int events = 0;
    while (reader.next(event)) {
      if (event.channel.empty() || event.channel.size() + event.data.size() > size) {
        fuzz::violation("event larger than the log");
      }
      if (++events > static_cast<int>(size / 28) + 1) fuzz::violation("more events than the log can hold");
    }
    if (reader.corrupt_regions() > 0 && !fuzz::names_input(reader.last_error(), "fuzz.lcmlog: byte ")) {
      fuzz::violation("reader error does not name the log and offset: " + reader.last_error());
    }
  }
  const std::string& path = temp_log_path();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  try {
    SourceOptions options;
    LcmLogSource source(path, options);
    RgbdFrame frame;
    int frames = 0;
    while (source.read(frame) == SourceStatus::kFrame) {
      std::string error;
      if (!frame.is_valid(&error)) fuzz::violation("lcmlog frame invalid: " + error);
      if (++frames > 100000) fuzz::violation("endless source");
    }
  } catch (const SourceError& e) {
    if (std::string(e.what()).find(path) == std::string::npos)
      fuzz::violation(std::string("error does not name the path: ") + e.what());
  }
  std::remove(path.c_str());
  return 0;
}
