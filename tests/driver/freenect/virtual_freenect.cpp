// A virtual Kinect v1 behind libfreenect's API: a shared library named libfreenect.so.0.5 (the
// SONAME of Debian's libfreenect0.5), loaded instead of it through LD_LIBRARY_PATH by the tests'
// ctest entries, like fakenect. It covers what fakenect cannot: registration data from the device
// (freenect_copy_registration), a device that goes away and comes back, lost colour frames, the
// camera clock's 32-bit wrap. Only the calls the `freenect` source makes are here.
//
// Frames (30 Hz, real time): raw depth rows 0-9 = 500 + k, the rest 700 + (x % 100), k = frame
// number % 400; colour pixel (0, 0) = (k, 0, 255) RGB, the rest grey. The device's tables:
// raw -> mm = 2 raw + 300; registration: every pixel moves VFREENECT_SHIFT_PX (default 3) columns
// right at every depth; zero plane: reference distance 120 mm, pixel 0.1042 mm.
// Environment: VFREENECT_CONTROL (a file holding "plug" or "unplug"; no file: plugged),
// VFREENECT_DROP_VIDEO_EVERY=N (every Nth colour frame is lost). Camera serial: VF0001.
#include <libfreenect.h>
#include <libfreenect_registration.h>
#include <sys/time.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

struct _freenect_context {
  int dummy = 0;
};
struct _freenect_device {
  void* user = nullptr;
  freenect_depth_cb depth_cb = nullptr;
  freenect_video_cb video_cb = nullptr;
  bool depth_on = false, video_on = false;
  long frame = 0;
  std::chrono::steady_clock::time_point next;
  std::vector<uint16_t> depth;
  std::vector<uint8_t> video;
};

namespace {

constexpr int kW = 640, kH = 480;
constexpr uint32_t kTicksPerFrame = 2000000;  // 60 MHz / 30 Hz
constexpr uint32_t kFirstTick = 0xffffffffu - 5 * kTicksPerFrame + 1;  // wraps after 5 frames
freenect_device g_device;
bool g_open = false;
freenect_device_attributes g_attributes{nullptr, "VF0001"};

bool plugged() {
  const char* path = std::getenv("VFREENECT_CONTROL");
  if (path == nullptr) return true;
  std::ifstream in(path);
  std::string word;
  return !(in >> word) || word != "unplug";
}

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::atoi(v) : fallback;
}

freenect_frame_mode mode(bool depth) {
  freenect_frame_mode m{};
  m.resolution = FREENECT_RESOLUTION_MEDIUM;
  if (depth)
    m.depth_format = FREENECT_DEPTH_11BIT;
  else
    m.video_format = FREENECT_VIDEO_RGB;
  m.bytes = depth ? kW * kH * 2 : kW * kH * 3;
  m.width = kW;
  m.height = kH;
  m.data_bits_per_pixel = depth ? 11 : 24;
  m.padding_bits_per_pixel = depth ? 5 : 0;
  m.framerate = 30;
  m.is_valid = 1;
  return m;
}

void emit(freenect_device* d) {
  const long i = d->frame++;
  const int k = static_cast<int>(i % 400);
  const uint32_t ts = kFirstTick + static_cast<uint32_t>(i) * kTicksPerFrame;  // wraps like the device's
  d->depth.resize(static_cast<size_t>(kW) * kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      d->depth[static_cast<size_t>(y) * kW + x] = static_cast<uint16_t>(y < 10 ? 500 + k : 700 + x % 100);
  d->video.assign(static_cast<size_t>(kW) * kH * 3, 128);
  d->video[0] = static_cast<uint8_t>(k % 256);
  d->video[1] = static_cast<uint8_t>(k / 256);
  d->video[2] = 255;
  if (d->depth_on && d->depth_cb) d->depth_cb(d, d->depth.data(), ts);
  const int drop = env_int("VFREENECT_DROP_VIDEO_EVERY", 0);
  if (d->video_on && d->video_cb && !(drop > 0 && i % drop == drop - 1)) d->video_cb(d, d->video.data(), ts + 3000);
}

}  // namespace

extern "C" {

int freenect_init(freenect_context** ctx, freenect_usb_context*) {
  *ctx = new freenect_context;
  return 0;
}
int freenect_shutdown(freenect_context* ctx) {
  delete ctx;
  return 0;
}
void freenect_set_log_level(freenect_context*, freenect_loglevel) {}
void freenect_select_subdevices(freenect_context*, freenect_device_flags) {}
int freenect_num_devices(freenect_context*) { return plugged() ? 1 : 0; }
int freenect_list_device_attributes(freenect_context*, freenect_device_attributes** list) {
  *list = plugged() ? &g_attributes : nullptr;
  return plugged() ? 1 : 0;
}
void freenect_free_device_attributes(freenect_device_attributes*) {}

int freenect_open_device(freenect_context*, freenect_device** dev, int index) {
  if (!plugged() || index != 0 || g_open) return -1;
  g_open = true;
  g_device = freenect_device{};
  *dev = &g_device;
  return 0;
}
int freenect_open_device_by_camera_serial(freenect_context* ctx, freenect_device** dev, const char* serial) {
  if (std::strcmp(serial, g_attributes.camera_serial) != 0) return -1;
  return freenect_open_device(ctx, dev, 0);
}
int freenect_close_device(freenect_device*) {
  g_open = false;
  return 0;
}
void freenect_set_user(freenect_device* dev, void* user) { dev->user = user; }
void* freenect_get_user(freenect_device* dev) { return dev->user; }
void freenect_set_depth_callback(freenect_device* dev, freenect_depth_cb cb) { dev->depth_cb = cb; }
void freenect_set_video_callback(freenect_device* dev, freenect_video_cb cb) { dev->video_cb = cb; }
freenect_frame_mode freenect_find_video_mode(freenect_resolution res, freenect_video_format fmt) {
  freenect_frame_mode m = mode(false);
  m.is_valid = res == FREENECT_RESOLUTION_MEDIUM && fmt == FREENECT_VIDEO_RGB;
  return m;
}
freenect_frame_mode freenect_find_depth_mode(freenect_resolution res, freenect_depth_format fmt) {
  freenect_frame_mode m = mode(true);
  m.is_valid = res == FREENECT_RESOLUTION_MEDIUM && fmt == FREENECT_DEPTH_11BIT;
  return m;
}
int freenect_set_video_mode(freenect_device*, freenect_frame_mode m) { return m.is_valid ? 0 : -1; }
int freenect_set_depth_mode(freenect_device*, const freenect_frame_mode m) { return m.is_valid ? 0 : -1; }
int freenect_start_depth(freenect_device* dev) {
  dev->depth_on = true;
  dev->next = std::chrono::steady_clock::now();
  return 0;
}
int freenect_start_video(freenect_device* dev) {
  dev->video_on = true;
  return 0;
}
int freenect_stop_depth(freenect_device* dev) {
  dev->depth_on = false;
  return 0;
}
int freenect_stop_video(freenect_device* dev) {
  dev->video_on = false;
  return 0;
}

int freenect_process_events_timeout(freenect_context*, timeval* timeout) {
  if (!g_open) return 0;
  if (!plugged()) return -1;  // as libfreenect when the camera's transfers fail: "device dead"
  const auto now = std::chrono::steady_clock::now();
  if (now < g_device.next) {
    const auto limit = std::chrono::microseconds(timeout ? timeout->tv_sec * 1000000L + timeout->tv_usec : 100000L);
    std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(g_device.next - now, limit));
    return 0;
  }
  g_device.next += std::chrono::microseconds(33333);
  emit(&g_device);
  return 0;
}

freenect_registration freenect_copy_registration(freenect_device*) {
  freenect_registration reg{};
  reg.zero_plane_info.reference_distance = 120.0f;
  reg.zero_plane_info.reference_pixel_size = 0.1042f;
  reg.zero_plane_info.dcmos_emitter_dist = 7.5f;
  reg.zero_plane_info.dcmos_rcmos_dist = 2.3f;
  reg.raw_to_mm_shift = static_cast<uint16_t*>(std::malloc(sizeof(uint16_t) * FREENECT_DEPTH_RAW_MAX_VALUE));
  for (int i = 0; i < FREENECT_DEPTH_RAW_MAX_VALUE; ++i)
    reg.raw_to_mm_shift[i] = i == FREENECT_DEPTH_RAW_NO_VALUE ? 0 : static_cast<uint16_t>(2 * i + 300);
  const int shift = env_int("VFREENECT_SHIFT_PX", 3);
  reg.depth_to_rgb_shift = static_cast<int32_t*>(std::malloc(sizeof(int32_t) * FREENECT_DEPTH_MM_MAX_VALUE));
  for (int i = 0; i < FREENECT_DEPTH_MM_MAX_VALUE; ++i) reg.depth_to_rgb_shift[i] = shift * 256;
  reg.registration_table = static_cast<int32_t(*)[2]>(std::malloc(sizeof(int32_t) * 2 * kW * kH));
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      reg.registration_table[y * kW + x][0] = x * 256;
      reg.registration_table[y * kW + x][1] = y;
    }
  return reg;
}
int freenect_destroy_registration(freenect_registration* reg) {
  std::free(reg->raw_to_mm_shift);
  std::free(reg->depth_to_rgb_shift);
  std::free(reg->registration_table);
  reg->raw_to_mm_shift = nullptr;
  reg->depth_to_rgb_shift = nullptr;
  reg->registration_table = nullptr;
  return 0;
}

}  // extern "C"
