// Benchmark "frame_encoding": encoding and decoding one rgbd_frame_t per compression (none,
// lossless, jpeg), and its size: what daemon.frame_compression and `record --compression` cost.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "ropetrack/estimator/statistics.hpp"
#include "ropetrack/synthetic/scene.hpp"
#include "ropetrack/wire/codec.hpp"
#include "command.hpp"

namespace ropetrack::commands {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

const BenchRegistration kFrameEncodingBench(
    "frame_encoding", "encode and decode one rgbd_frame_t per frame compression, and its size (default scene arm_over)",
    [](const BenchOptions& options) {
      const std::string name = options.scene.empty() ? "arm_over" : options.scene;
      const synthetic::Scene scene = synthetic::Scene::make(name);
      const int frames = std::max(1, options.frames);
      // Rendered up front (at most 30 distinct frames, cycled): only the codec is timed.
      std::vector<RgbdFrame> input;
      for (int i = 0; i < std::min(frames, 30); ++i)
        input.push_back(scene.render(i * scene.frame_count() / std::min(frames, 30)).frame);
      std::vector<BenchRow> rows;
      for (wire::FrameCompression c :
           {wire::FrameCompression::kNone, wire::FrameCompression::kLossless, wire::FrameCompression::kJpeg}) {
        wire::FrameEncoding encoding;
        encoding.compression = c;
        std::vector<double> encode_ms, decode_ms;
        double bytes = 0;
        std::vector<uint8_t> buffer;
        for (int i = 0; i < frames; ++i) {
          const RgbdFrame& frame = input[static_cast<size_t>(i) % input.size()];
          auto t0 = std::chrono::steady_clock::now();
          const auto msg = wire::to_lcm(frame, encoding);
          buffer.resize(static_cast<size_t>(msg.getEncodedSize()));
          msg.encode(buffer.data(), 0, static_cast<int>(buffer.size()));
          encode_ms.push_back(ms_since(t0));
          bytes += static_cast<double>(buffer.size());
          RgbdFrame out;
          std::string error;
          t0 = std::chrono::steady_clock::now();
          if (!wire::decode_rgbd_frame(buffer.data(), buffer.size(), out, &error)) throw std::runtime_error(error);
          decode_ms.push_back(ms_since(t0));
        }
        char note[160];
        const double kb = bytes / frames / 1024.0;
        std::snprintf(note, sizeof note, "%.0f KB a frame, %.1f MB/s at 30 Hz; %dx%d, scene %s", kb,
                      kb * 1024.0 * 30.0 / 1e6, input.front().bgr.cols, input.front().bgr.rows, name.c_str());
        const std::string label = std::string("frame_encoding.") + wire::to_string(c);
        rows.push_back({label + ".encode", percentile(encode_ms, 0.5), percentile(encode_ms, 0.99), note});
        rows.push_back({label + ".decode", percentile(decode_ms, 0.5), percentile(decode_ms, 0.99), ""});
      }
      return rows;
    });

}  // namespace
}  // namespace ropetrack::commands
