#include "ropetrack/driver/lcmlog_source.hpp"

#include <array>
#include <filesystem>
#include <istream>

#include "ropetrack/driver/lcm_frame_codec.hpp"

namespace ropetrack {
namespace {

constexpr uint32_t kMagic = 0xEDA1DA01u;
constexpr int64_t kHeaderBytes = 4 + 8 + 8 + 4 + 4;

uint64_t big_endian(const uint8_t* p, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}

// Opens the file first so that the reader's stream is ready when it is constructed.
std::ifstream& opened(std::ifstream& file, const std::string& path) {
  if (path.empty() || !std::filesystem::is_regular_file(path)) {
    throw SourceError(SourceError::Kind::kFatal, "source 'lcmlog:" + path + "': not a file");
  }
  file.open(path, std::ios::binary);
  if (!file) throw SourceError(SourceError::Kind::kFatal, "source 'lcmlog:" + path + "': cannot open");
  return file;
}

}  // namespace

LcmLogReader::LcmLogReader(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {
  in_.seekg(0, std::ios::end);
  size_ = in_ ? static_cast<int64_t>(in_.tellg()) : 0;
  in_.clear();
  in_.seekg(0, std::ios::beg);
  if (size_ < 0) size_ = 0;
}

void LcmLogReader::fault(int64_t offset, const std::string& what) {
  ++corrupt_;
  last_error_ = name_ + ": byte " + std::to_string(offset) + ": " + what;
}

bool LcmLogReader::next(LcmLogEvent& event) {
  for (;;) {
    // Find the magic; anything before it is a skipped region.
    const int64_t scan_start = static_cast<int64_t>(in_.tellg());
    if (scan_start < 0 || scan_start >= size_) return false;
    uint32_t window = 0;
    int64_t pos = scan_start;
    bool found = false;
    while (pos < size_) {
      const int c = in_.get();
      if (c == std::char_traits<char>::eof()) break;
      ++pos;
      window = (window << 8) | static_cast<uint32_t>(c);
      if (pos - scan_start >= 4 && window == kMagic) {
        found = true;
        break;
      }
    }
    const int64_t start = pos - 4;  // of the magic
    // After a corrupt header the bytes up to the next magic belong to that fault (already
    // reported); otherwise they are a region of their own.
    const bool resyncing = resyncing_;
    resyncing_ = false;
    if (!found) {
      if (!resyncing) fault(scan_start, std::to_string(size_ - scan_start) + " bytes without an event header at the end");
      return false;
    }
    if (start > scan_start && !resyncing) {
      fault(scan_start, std::to_string(start - scan_start) + " bytes without an event header skipped");
    }
    std::array<uint8_t, kHeaderBytes - 4> header{};
    if (size_ - pos < static_cast<int64_t>(header.size()) ||
        !in_.read(reinterpret_cast<char*>(header.data()), static_cast<std::streamsize>(header.size()))) {
      fault(start, "event header truncated (" + std::to_string(size_ - pos) + " of 24 bytes)");
      return false;
    }
    pos += static_cast<int64_t>(header.size());
    const auto channel_length = static_cast<int32_t>(big_endian(header.data() + 16, 4));
    const auto data_length = static_cast<int32_t>(big_endian(header.data() + 20, 4));
    const int64_t left = size_ - pos;
    std::string bad;
    if (channel_length < 1 || channel_length > kMaxChannelLength) {
      bad = "channel length " + std::to_string(channel_length) + " not in 1.." + std::to_string(kMaxChannelLength);
    } else if (data_length < 0) {
      bad = "negative data length " + std::to_string(data_length);
    } else if (int64_t{channel_length} + data_length > left) {
      bad = "event of " + std::to_string(int64_t{channel_length} + data_length) + " bytes but only " +
            std::to_string(left) + " left (truncated, or an oversize length field)";
    }
    if (!bad.empty()) {
      fault(start, bad);
      in_.clear();
      in_.seekg(start + 1);  // resynchronise at the next magic
      resyncing_ = true;
      continue;
    }
    event.eventnum = static_cast<int64_t>(big_endian(header.data(), 8));
    event.timestamp = static_cast<int64_t>(big_endian(header.data() + 8, 8));
    event.channel.resize(static_cast<size_t>(channel_length));
    event.data.resize(static_cast<size_t>(data_length));
    in_.read(event.channel.data(), channel_length);
    if (data_length > 0) in_.read(reinterpret_cast<char*>(event.data.data()), data_length);
    if (!in_) {
      fault(start, "read error");
      return false;
    }
    return true;
  }
}

LcmLogSource::LcmLogSource(const std::string& path, const SourceOptions& options)
    : path_(path), channel_(options.lcm_channel), reader_(opened(file_, path), path), pacer_(options.realtime) {
  // The first event header must be at byte 0: anything else is not an LCM log (a wrong file).
  const auto fatal = [&](const std::string& what) {
    throw SourceError(SourceError::Kind::kFatal, "source 'lcmlog:" + path + "': " + what);
  };
  if (reader_.size_bytes() == 0) fatal("empty file (no LCM events)");
  std::array<uint8_t, 4> magic{};
  if (!file_.read(reinterpret_cast<char*>(magic.data()), 4) || big_endian(magic.data(), 4) != kMagic) {
    fatal("not an LCM log (no event header at byte 0: wrong magic)");
  }
  file_.clear();
  file_.seekg(0);
}

LcmLogSource::~LcmLogSource() = default;

SourceStatus LcmLogSource::read(RgbdFrame& frame) {
  // A truncated last event ends the stream; a corrupt header is skipped (counted in
  // malformed_messages(), named in last_error()).
  while (reader_.next(event_)) {
    if (event_.channel != channel_) continue;
    std::string error;
    if (!decode_rgbd_frame(event_.data.data(), event_.data.size(), frame, &error)) {
      ++malformed_;
      last_error_ = path_ + ": event " + std::to_string(event_.eventnum) + " on " + event_.channel + ": " + error;
      continue;
    }
    pacer_.wait_for(frame.utime);
    return SourceStatus::kFrame;
  }
  return SourceStatus::kEndOfStream;
}

}  // namespace ropetrack
