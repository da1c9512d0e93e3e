// `ropetrack view --source URI --log FILE --out DIR|FILE.mp4`: the colour image with the recovered
// cloud (observed cyan, recovered yellow), the rope nodes and the status, from an output log.
#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "ropetrack/driver/source_factory.hpp"
#include "ropetrack/point_cloud_t.hpp"
#include "ropetrack/rope_state_t.hpp"
#include "ropetrack/wire/codec.hpp"
#include "ropetrack/driver/lcmlog_source.hpp"
#include "command.hpp"
#include "ropetrack/offline/output_files.hpp"
#include "ropetrack/formats/input_file.hpp"
#include "ropetrack/offline/overlay.hpp"

namespace ropetrack::tools {
namespace {

int run_view(const std::string& uri, const std::string& log_path, const std::string& out, const std::string& prefix) {
  std::vector<InputPath> inputs = source_inputs(uri);
  inputs.push_back({log_path, false, "--log"});
  check_outputs(inputs, {{out, "--out"}});
  if (const std::string problem = input_file_problem(log_path); !problem.empty()) throw std::runtime_error(log_path + ": " + problem);
  std::ifstream file(log_path, std::ios::binary);
  if (!file) throw std::runtime_error(log_path + ": cannot open as an LCM log");
  // The bounded reader and decoder: a log is outside input (ropetrack/wire/codec.hpp says why).
  wire::LcmLogReader log(file, log_path);
  std::map<int64_t, OverlayInput> by_utime;
  wire::LcmLogEvent event;
  const wire::LcmLogEvent* e = &event;
  while (log.next(event)) {
    if (e->channel == prefix + "_ROPE_STATE") {
      ropetrack::rope_state_t msg;
      wire::RopeStateValues s;
      if (!wire::safe_decode(e->data.data(), e->data.size(), msg, nullptr) || !wire::from_lcm(msg, s, nullptr)) continue;
      auto& in = by_utime[s.utime];
      in.nodes = s.nodes;
      in.node_visible.assign(s.visible.begin(), s.visible.end());
      in.status = to_string(s.status);
    } else if (e->channel == prefix + "_CLOUD") {
      ropetrack::point_cloud_t c;
      if (!wire::safe_decode(e->data.data(), e->data.size(), c, nullptr)) continue;
      auto& in = by_utime[c.utime];
      in.cloud.points.resize(c.num_points, 3);
      in.cloud.recovered.resize(static_cast<size_t>(c.num_points));
      for (int i = 0; i < c.num_points; ++i) {
        for (int k = 0; k < 3; ++k) in.cloud.points(i, k) = c.points[static_cast<size_t>(i)][static_cast<size_t>(k)];
        in.cloud.recovered[static_cast<size_t>(i)] = c.source[static_cast<size_t>(i)] == ropetrack::point_cloud_t::SOURCE_RECOVERED;
      }
    }
  }
  auto source = open_source(uri);
  const bool video = out.size() > 4 && out.substr(out.size() - 4) == ".mp4";
  cv::VideoWriter writer;
  if (!video) std::filesystem::create_directories(out);
  RgbdFrame frame;
  int written = 0;
  while (true) {
    const auto s = source->read(frame);
    if (s == SourceStatus::kEndOfStream) break;
    if (s != SourceStatus::kFrame) continue;
    OverlayInput in;
    if (auto it = by_utime.find(frame.utime); it != by_utime.end()) in = it->second;
    if (in.status.empty()) in.status = "no state";
    const cv::Mat img = draw_overlay(frame, in);
    if (video) {
      if (!writer.isOpened() && !writer.open(out, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 30.0, img.size())) {
        throw std::runtime_error(out + ": cannot open a video writer (try a folder for PNG frames)");
      }
      writer.write(img);
    } else {
      const std::string path = out + "/" + std::to_string(1000000 + frame.sequence).substr(1) + ".png";
      if (!cv::imwrite(path, img)) throw std::runtime_error(path + ": cannot write");
    }
    ++written;
  }
  std::cerr << "wrote " << written << " frames to " << out << " (" << by_utime.size() << " logged states)\n";
  return 0;
}

const CommandRegistration registration{
    "view", "draw the rope and the recovered cloud over the colour images (PNG frames or MP4)", [](CLI::App& sub) {
      auto uri = std::make_shared<std::string>();
      auto log = std::make_shared<std::string>();
      auto out = std::make_shared<std::string>();
      auto prefix = std::make_shared<std::string>("ROPETRACK");
      sub.add_option("--source", *uri, "the source the log was made from")->required();
      sub.add_option("--log", *log, "LCM log from `ropetrack play --out-log` or the daemon")->required();
      sub.add_option("--out", *out, "output folder (PNG frames) or FILE.mp4")->required();
      sub.add_option("--channel-prefix", *prefix, "channel prefix of the log");
      return [=]() { return run_view(*uri, *log, *out, *prefix); };
    }};

}  // namespace
}  // namespace ropetrack::tools
