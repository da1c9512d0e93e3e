// `view --live`: the renderer of decoded messages, the MJPEG server on loopback, and the two
// together fed through LCM's in-process memq:// provider.
#include <catch2/catch.hpp>

#include <poll.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "ropetrack/offline/live_view.hpp"
#include "ropetrack/offline/mjpeg_server.hpp"
#include "ropetrack/tracker_status_t.hpp"
#include "ropetrack/wire/codec.hpp"

using namespace ropetrack;
using namespace ropetrack::offline;

namespace {

tracker::TrackResult straight_rope(int64_t utime) {
  tracker::TrackResult r;
  r.utime = utime;
  r.sequence = 7;
  r.status = tracker::TrackingStatus::kTracking;
  r.has_state = true;
  const int n = 12;
  r.nodes.resize(n, 3);
  for (int i = 0; i < n; ++i) r.nodes.row(i) << -0.25 + 0.5 * i / (n - 1), -0.05, 1.0;  // 1 m in front
  r.velocities = Eigen::MatrixX3d::Zero(n, 3);
  r.registered_nodes = r.nodes;
  r.node_visible.assign(static_cast<size_t>(n), 1);
  r.rope_length = 0.5;
  r.cloud.points = r.nodes;
  r.cloud.recovered.assign(static_cast<size_t>(n), false);
  return r;
}

template <class Msg>
std::vector<uint8_t> encoded(const Msg& msg) {
  std::vector<uint8_t> bytes(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

/// Pixels within `tol` (per channel) of a BGR colour, above the legend (bottom left, which shows
/// every colour).
int count_colour(const cv::Mat& img, const cv::Scalar& c, int tol) {
  int n = 0;
  for (int y = 0; y < img.rows - 110; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const auto& p = img.at<cv::Vec3b>(y, x);
      bool near = true;
      for (int k = 0; k < 3; ++k) near = near && std::abs(p[k] - static_cast<int>(c[k])) <= tol;
      n += near;
    }
  }
  return n;
}

/// A 320x240 frame of one grey, the table 1 m away.
RgbdFrame plain_frame(int64_t utime, int grey) {
  RgbdFrame f;
  f.utime = utime;
  f.intrinsics.width = 320;
  f.intrinsics.height = 240;
  f.intrinsics.fx = f.intrinsics.fy = 262.5;
  f.intrinsics.cx = 159.5;
  f.intrinsics.cy = 119.5;
  f.bgr = cv::Mat(240, 320, CV_8UC3, cv::Scalar(grey, grey, grey));
  f.depth_mm = cv::Mat(240, 320, CV_16UC1, cv::Scalar(1000));
  return f;
}

/// Pixels of exactly a BGR colour, in all of `img`.
int pixels_of(const cv::Mat& img, const cv::Scalar& c) {
  cv::Mat same;
  cv::inRange(img, c, c, same);
  return cv::countNonZero(same);
}
/// One HTTP exchange on 127.0.0.1:port; reads until the server closes or `enough` bytes arrived.
// A connection to the server on loopback (a failure, not a hang, if it never answers).
int connect_to(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  REQUIRE(fd >= 0);
  const timeval timeout{10, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
  return fd;
}

std::string http_get(int port, const std::string& path, size_t enough = SIZE_MAX) {
  const int fd = connect_to(port);
  const std::string request = "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  REQUIRE(::send(fd, request.data(), request.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(request.size()));
  std::string reply;
  char buf[4096];
  while (reply.size() < enough) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    reply.append(buf, static_cast<size_t>(n));
  }
  ::close(fd);
  return reply;
}

std::string body_of(const std::string& reply) {
  const size_t end = reply.find("\r\n\r\n");
  return end == std::string::npos ? std::string() : reply.substr(end + 4);
}

cv::Mat decode(const std::string& jpeg) {
  const std::vector<uint8_t> bytes(jpeg.begin(), jpeg.end());
  return cv::imdecode(bytes, cv::IMREAD_COLOR);
}

}  // namespace

TEST_CASE("live view: the renderer draws a decoded rope state over a dark 640x480 canvas", "[tools][live]") {
  LiveRenderer r;
  const auto result = straight_rope(1000);
  const auto state = encoded(wire::make_rope_state_msg(result, "camera_optical", 2000, 1.0f));
  const auto cloud = encoded(wire::make_point_cloud_msg(result, "camera_optical"));
  CHECK(r.on_cloud(cloud.data(), cloud.size()));
  CHECK(r.on_rope_state(state.data(), state.size()));
  const cv::Mat jpeg = cv::imdecode(encode_jpeg(r.render()), cv::IMREAD_COLOR);
  REQUIRE(!jpeg.empty());
  CHECK(jpeg.cols == 640);
  CHECK(jpeg.rows == 480);
  CHECK(count_colour(jpeg, overlay_colors::kNode, 40) > 20);  // orange nodes (JPEG shifts colours a little)
  CHECK(r.counters().states == 1);
  CHECK(r.counters().clouds == 1);
  CHECK(r.counters().malformed == 0);

  // Before any state: the canvas with no rope.
  LiveRenderer empty;
  CHECK(count_colour(empty.render(), overlay_colors::kNode, 0) == 0);
}

TEST_CASE("live view: the last gripper message is drawn; one in a robot frame is counted, not drawn",
          "[tools][live][grippers]") {
  LiveRenderer r;
  const auto state = encoded(wire::make_rope_state_msg(straight_rope(1000), "camera_optical", 2000, 1.0f));
  CHECK(r.on_rope_state(state.data(), state.size()));
  CHECK(count_colour(r.render(), overlay_colors::kGripper, 0) == 0);
  GripperState g;
  g.id = 3;
  g.closed = true;
  g.position = Eigen::Vector3d(0.05, 0.05, 1.0);
  const auto in_camera = encoded(wire::to_lcm(1000, "camera_optical", {g}));
  CHECK(r.on_grippers(in_camera.data(), in_camera.size()));
  CHECK(count_colour(r.render(), overlay_colors::kGripper, 0) > 100);  // a filled disc
  CHECK(r.counters().grippers == 1);
  const auto in_base = encoded(wire::to_lcm(1001, "base_link", {g}));
  CHECK_FALSE(r.on_grippers(in_base.data(), in_base.size()));
  CHECK(r.counters().malformed == 1);
}

TEST_CASE("live view: the camera frame sets the image size and malformed messages are counted", "[tools][live]") {
  LiveRenderer r;
  RgbdFrame frame;
  frame.utime = 1000;
  frame.intrinsics.width = 320;
  frame.intrinsics.height = 240;
  frame.intrinsics.fx = frame.intrinsics.fy = 262.5;
  frame.intrinsics.cx = 159.5;
  frame.intrinsics.cy = 119.5;
  frame.bgr = cv::Mat(240, 320, CV_8UC3, cv::Scalar(90, 90, 90));
  frame.depth_mm = cv::Mat(240, 320, CV_16UC1, cv::Scalar(1000));
  const auto frame_bytes = encoded(wire::to_lcm(frame));
  const auto state = encoded(wire::make_rope_state_msg(straight_rope(1000), "camera_optical", 2000, 1.0f));
  CHECK(r.on_frame(frame_bytes.data(), frame_bytes.size()));
  CHECK(r.on_rope_state(state.data(), state.size()));
  const cv::Mat img = r.render();
  CHECK(img.cols == 320);
  CHECK(img.rows == 240);
  CHECK(count_colour(img, overlay_colors::kNode, 0) > 10);
  CHECK(count_colour(img, cv::Scalar(90, 90, 90), 0) > 10000);  // the frame is the background

  // Garbage, a truncated state, an oversize size field: skipped and counted, never thrown.
  const std::vector<uint8_t> garbage(37, 0xAB);
  std::vector<uint8_t> truncated(state.begin(), state.begin() + static_cast<std::ptrdiff_t>(state.size() / 2));
  std::vector<uint8_t> oversize = state;
  oversize[8 + 3 * 8 + 4 + std::string("camera_optical").size() + 1 + 1 + 8] = 0x7F;  // num_nodes' high byte
  CHECK_FALSE(r.on_rope_state(garbage.data(), garbage.size()));
  CHECK_FALSE(r.on_rope_state(truncated.data(), truncated.size()));
  CHECK_FALSE(r.on_rope_state(oversize.data(), oversize.size()));
  CHECK_FALSE(r.on_cloud(garbage.data(), garbage.size()));
  CHECK_FALSE(r.on_status(garbage.data(), garbage.size()));
  CHECK_FALSE(r.on_frame(garbage.data(), garbage.size()));
  // A status decodes (stage names are strings, bounded like every other size field); cut short
  // it is malformed too.
  ropetrack::tracker_status_t status{};
  status.source_uri = "synthetic:static";
  status.device_state = ropetrack::tracker_status_t::DEVICE_STREAMING;
  status.num_stages = 2;
  status.stage_names = {"segmentation", "total"};
  status.stage_median_ms = {1.0f, 9.0f};
  status.stage_p99_ms = {2.0f, 12.0f};
  const auto status_bytes = encoded(status);
  CHECK(r.on_status(status_bytes.data(), status_bytes.size()));
  CHECK_FALSE(r.on_status(status_bytes.data(), status_bytes.size() - 5));
  CHECK(r.counters().statuses == 1);
  CHECK(r.counters().malformed == 7);
  CHECK(r.counters().states == 1);
  CHECK(!r.last_error().empty());
  CHECK(r.render().cols == 320);
}

TEST_CASE("live view: each state is drawn over the frame of its own time, not the last one", "[tools][live]") {
  LiveRenderer r;
  auto frame_at = [](int64_t utime, int grey) { return encoded(wire::to_lcm(plain_frame(utime, grey))); };
  // Frames at 1000, 2000, 3000 µs, then the state of 2000 (a daemon whose state lags its frames).
  for (int k = 1; k <= 3; ++k) {
    const auto bytes = frame_at(1000 * k, 60 + 30 * k);
    REQUIRE(r.on_frame(bytes.data(), bytes.size()));
  }
  auto state_at = [&](int64_t utime) {
    const auto bytes = encoded(wire::make_rope_state_msg(straight_rope(utime), "camera_optical", utime + 500, 1.0f));
    REQUIRE(r.on_rope_state(bytes.data(), bytes.size()));
  };
  state_at(2000);
  cv::Mat img = r.render();
  CHECK(count_colour(img, cv::Scalar(120, 120, 120), 0) > 10000);  // its own frame
  CHECK(count_colour(img, cv::Scalar(150, 150, 150), 0) <
        100);  // not the last one (a few edge pixels of the text may match)
  // A state with no frame of its time: the dark canvas, never another frame's image.
  state_at(9000);
  img = r.render();
  CHECK(count_colour(img, cv::Scalar(40, 40, 40), 0) > 10000);
  CHECK(count_colour(img, cv::Scalar(150, 150, 150), 0) < 100);
  // Frames older than the last kFramesKept are forgotten.
  for (int k = 4; k < 4 + static_cast<int>(LiveRenderer::kFramesKept); ++k) {
    const auto bytes = frame_at(1000 * k, 200);
    REQUIRE(r.on_frame(bytes.data(), bytes.size()));
  }
  state_at(2000);
  CHECK(count_colour(r.render(), cv::Scalar(120, 120, 120), 0) < 100);
  // Marked stale: still an image of the right size (the text says so).
  CHECK(r.render(2.5).cols == 320);
}

TEST_CASE("live view --mask: the HSV and foreground masks of the state's own frame beside the overlay",
          "[tools][live]") {
  LiveRenderer r;
  perception::PerceptionOptions options;
  r.draw_masks(options);
  const int w = 320, h = 240;
  // Before any frame: the overlay and two panels that say the masks need PREFIX_FRAME.
  {
    LiveRenderer fresh;
    fresh.draw_masks(options);
    const cv::Mat img = fresh.render();
    CHECK(img.cols == 3 * 640);
    CHECK(count_colour(img.colRange(640, 3 * 640), cv::Scalar(40, 40, 40), 0) > 100000);
  }
  auto frame_at = [&](int64_t utime, bool rope) {
    RgbdFrame f = plain_frame(utime, 90);
    if (rope) {  // a red band 10 px tall, 50 mm in front of the table
      f.bgr(cv::Rect(40, 100, 240, 10)).setTo(cv::Scalar(0, 0, 200));
      f.depth_mm(cv::Rect(40, 100, 240, 10)).setTo(cv::Scalar(950));
    }
    return encoded(wire::to_lcm(f));
  };
  // The background (its frames), then frames with the rope; the state of one of them.
  int64_t utime = 0;
  for (int k = 0; k < options.background.frames + 3; ++k) {
    const auto bytes = frame_at(utime += 33000, k >= options.background.frames);
    REQUIRE(r.on_frame(bytes.data(), bytes.size()));
  }
  const auto state = encoded(wire::make_rope_state_msg(straight_rope(utime), "camera_optical", utime, 1.0f));
  REQUIRE(r.on_rope_state(state.data(), state.size()));
  const cv::Mat img = r.render();
  REQUIRE(img.cols == 3 * w);
  REQUIRE(img.rows >= h);
  // White where the band is, in both masks; black away from it (below the captions).
  const cv::Mat hsv = img(cv::Rect(w, 0, w, h)), fg = img(cv::Rect(2 * w, 0, w, h));
  CHECK(pixels_of(hsv(cv::Rect(60, 102, 200, 6)), cv::Scalar(255, 255, 255)) == 200 * 6);
  CHECK(pixels_of(hsv(cv::Rect(0, 150, w, 80)), cv::Scalar(0, 0, 0)) == w * 80);
  CHECK(pixels_of(fg(cv::Rect(60, 103, 200, 4)), cv::Scalar(255, 255, 255)) == 200 * 4);
  CHECK(pixels_of(fg(cv::Rect(0, 150, w, 80)), cv::Scalar(0, 0, 0)) == w * 80);
  // A state with no frame of its time: a note, never another frame's masks.
  const auto late = encoded(wire::make_rope_state_msg(straight_rope(utime + 500000), "camera_optical", utime, 1.0f));
  REQUIRE(r.on_rope_state(late.data(), late.size()));
  const cv::Mat none = r.render();
  CHECK(pixels_of(none(cv::Rect(w + 60, 102, 200, 6)), cv::Scalar(255, 255, 255)) == 0);
}

TEST_CASE("live view: the MJPEG server answers frame.jpg and stream and 404 on loopback", "[tools][live][http]") {
  MjpegServer server("127.0.0.1:0");
  REQUIRE(server.port() > 0);
  CHECK(http_get(server.port(), "/frame.jpg").rfind("HTTP/1.0 503", 0) == 0);  // nothing published yet

  const cv::Mat img(120, 160, CV_8UC3, cv::Scalar(0, 140, 255));
  server.publish(encode_jpeg(img));
  const std::string one = http_get(server.port(), "/frame.jpg");
  CHECK(one.rfind("HTTP/1.0 200 OK\r\n", 0) == 0);
  CHECK(one.find("Content-Type: image/jpeg") != std::string::npos);
  const cv::Mat decoded = decode(body_of(one));
  REQUIRE(!decoded.empty());
  CHECK(decoded.cols == 160);
  CHECK(decoded.rows == 120);

  // The stream sends the last image at once: read the header and one whole part, then hang up.
  std::string stream;
  for (size_t enough = 256;; enough *= 2) {
    stream = http_get(server.port(), "/stream", enough);
    const size_t len_at = stream.find("Content-Length: ", stream.find("--ropetrackframe"));
    if (len_at != std::string::npos) {
      const size_t part = stream.find("\r\n\r\n", len_at);
      const size_t length = std::stoul(stream.substr(len_at + 16));
      if (part != std::string::npos && stream.size() >= part + 4 + length) {
        CHECK(!decode(stream.substr(part + 4, length)).empty());
        break;
      }
    }
    REQUIRE(enough < (1u << 20));
  }
  CHECK(stream.rfind("HTTP/1.0 200 OK\r\n", 0) == 0);
  CHECK(stream.find("Content-Type: multipart/x-mixed-replace; boundary=ropetrackframe") != std::string::npos);
  CHECK(http_get(server.port(), "/", 128).find("multipart/x-mixed-replace") != std::string::npos);
  CHECK(http_get(server.port(), "/nope").rfind("HTTP/1.0 404", 0) == 0);
  server.stop();
}

TEST_CASE("live view: clients that trickle a request in neither hold every slot nor stay past the deadline",
          "[tools][live][http]") {
  // Issue 23, item 7: sixteen connections sending one byte every 3 s held all 16 slots, and every
  // real viewer got 503.
  MjpegServer server("127.0.0.1:0");
  server.publish(encode_jpeg(cv::Mat(60, 80, CV_8UC3, cv::Scalar(0, 140, 255))));
  std::vector<int> slow;
  for (int i = 0; i < 2 * MjpegServer::kMaxClients; ++i) {
    slow.push_back(connect_to(server.port()));
    REQUIRE(::send(slow.back(), "G", 1, MSG_NOSIGNAL) == 1);
    // Every slot taken by now: a real viewer still gets its image, at once.
    if (i >= MjpegServer::kMaxClients) CHECK(http_get(server.port(), "/frame.jpg").rfind("HTTP/1.0 200 OK", 0) == 0);
  }
  for (const int fd : slow) ::close(fd);
  // One that keeps trickling bytes is answered 408 and dropped at the deadline, whatever arrives.
  const int trickle = connect_to(server.port());
  std::string reply;
  char buf[512];
  for (int i = 0; i < 40 && reply.empty(); ++i) {
    ::send(trickle, "E", 1, MSG_NOSIGNAL);
    pollfd p{trickle, POLLIN, 0};
    if (::poll(&p, 1, 200) > 0) {  // the trickle's pace: a byte every 0.2 s, for at most 8 s
      const ssize_t n = ::recv(trickle, buf, sizeof buf, 0);
      if (n > 0) reply.assign(buf, static_cast<size_t>(n));
      if (n <= 0) break;
    }
  }
  ::close(trickle);
  CHECK(reply.rfind("HTTP/1.0 408 Request Timeout", 0) == 0);  // within the 8 s of trickling: the deadline holds
  server.stop();
  CHECK(is_loopback_host("127.0.0.1"));
  CHECK(is_loopback_host("127.1.2.3"));
  CHECK(is_loopback_host("localhost"));
  CHECK_FALSE(is_loopback_host("0.0.0.0"));
  CHECK_FALSE(is_loopback_host("192.168.1.10"));
}

#if !defined(__SANITIZE_ADDRESS__)  // ASan reserves terabytes of address space: no RLIMIT_AS run
TEST_CASE("live view: a client the server has no thread for is refused with 503, and the server goes on",
          "[tools][live][http]") {
  // Issue 23, item 7: when a client thread could not be created (ulimit -v, a full pids cgroup)
  // the viewer aborted with std::system_error (134). In a child: the address space capped a few
  // thread stacks above what it uses, then more clients than stacks.
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    MjpegServer server("127.0.0.1:0");
    server.publish(encode_jpeg(cv::Mat(60, 80, CV_8UC3, cv::Scalar(0, 140, 255))));
    long vm_kb = 0;
    std::ifstream status("/proc/self/status");
    for (std::string line; std::getline(status, line);)
      if (line.rfind("VmSize:", 0) == 0) vm_kb = std::atol(line.c_str() + 7);
    const rlimit cap{static_cast<rlim_t>(vm_kb + 24 * 1024) * 1024, static_cast<rlim_t>(vm_kb + 24 * 1024) * 1024};
    if (vm_kb <= 0 || setrlimit(RLIMIT_AS, &cap) != 0) _exit(2);
    std::vector<int> held;
    bool refused = false;
    for (int i = 0; i < MjpegServer::kMaxClients - 1 && !refused; ++i) {
      const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
      const timeval timeout{10, 0};
      ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
      sockaddr_in addr{};
      addr.sin_family = AF_INET;
      addr.sin_port = htons(static_cast<uint16_t>(server.port()));
      addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) _exit(3);
      const std::string get = "GET /stream HTTP/1.0\r\n\r\n";  // a viewer that stays
      ::send(fd, get.data(), get.size(), MSG_NOSIGNAL);
      char buf[64] = {};
      const ssize_t n = ::recv(fd, buf, sizeof buf - 1, 0);
      if (n <= 0) _exit(4);
      refused = std::string(buf).rfind("HTTP/1.0 503 Service Unavailable", 0) == 0;
      held.push_back(fd);
    }
    // Refused (fewer clients than kMaxClients: not for want of a slot), and the process went on.
    if (!refused) _exit(5);
    for (const int fd : held) ::close(fd);
    _exit(0);
  }
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  REQUIRE(WIFEXITED(status));  // not killed by an abort
  CHECK(WEXITSTATUS(status) == 0);
}
#endif

TEST_CASE("live view: a rope state published on memq is drawn and served", "[tools][live][lcm]") {
  lcm::LCM lcm("memq://");
  REQUIRE(lcm.good());
  LiveSubscriber live(lcm, "LIVETEST");
  const auto ch = wire::ChannelNames::with_prefix("LIVETEST");
  const auto result = straight_rope(5000);
  const std::vector<uint8_t> garbage(20, 0x55);
  lcm.publish(ch.cloud, garbage.data(), static_cast<unsigned>(garbage.size()));  // skipped and counted
  const auto cloud = wire::make_point_cloud_msg(result, "camera_optical");
  const auto state = wire::make_rope_state_msg(result, "camera_optical", 6000, 2.0f);
  lcm.publish(ch.cloud, &cloud);
  lcm.publish(ch.rope_state, &state);
  lcm.publish("OTHER_ROPE_STATE", &state);  // not ours

  // As `view --live --max-frames 1`: poll until one frame is drawn (messages are already queued).
  std::optional<cv::Mat> img;
  for (int i = 0; i < 50 && !img; ++i) img = live.poll(100);
  REQUIRE(img);
  CHECK(img->cols == 640);
  CHECK(count_colour(*img, overlay_colors::kNode, 0) > 10);
  CHECK(live.renderer().counters().states == 1);
  CHECK(live.renderer().counters().clouds == 1);
  CHECK(live.renderer().counters().malformed == 1);

  MjpegServer server("127.0.0.1:0");
  server.publish(encode_jpeg(*img));
  const cv::Mat served = decode(body_of(http_get(server.port(), "/frame.jpg")));
  REQUIRE(!served.empty());
  CHECK(count_colour(served, overlay_colors::kNode, 40) > 10);
}
