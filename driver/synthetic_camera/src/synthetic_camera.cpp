#include "synthetic_camera.hpp"

#include <stdexcept>

#include "ropetrack/synthetic/scene.hpp"

namespace ropetrack::driver {

SyntheticSource::SyntheticSource(const std::string& scene, const SourceOptions& options) : pacer_(options.realtime) {
  try {
    scene_ = std::make_unique<synthetic::Scene>(synthetic::Scene::make(scene));
  } catch (const std::invalid_argument& e) {
    throw SourceError(SourceError::Kind::kFatal, std::string("source 'synthetic:") + scene + "': " + e.what());
  }
}

SyntheticSource::~SyntheticSource() = default;

std::string SyntheticSource::uri() const { return "synthetic:" + scene_->name(); }
int64_t SyntheticSource::length() const { return scene_->frame_count(); }

SourceStatus SyntheticSource::read(RgbdFrame& frame) {
  if (next_ >= scene_->frame_count()) return SourceStatus::kEndOfStream;
  frame = scene_->render(next_++).frame;
  pacer_.wait_for(frame.utime);
  return SourceStatus::kFrame;
}

}  // namespace ropetrack::driver

// The plugin's one entry point (driver/src/plugins.cpp): a new source, or nullptr with `error`
// naming the scene (no exception crosses the library boundary).
extern "C" __attribute__((visibility("default"))) ropetrack::driver::FrameSource* ropetrack_open_synthetic_camera(
    const std::string* scene, const ropetrack::driver::SourceOptions* options, std::string* error) {
  try {
    return new ropetrack::driver::SyntheticSource(*scene, *options);
  } catch (const std::exception& e) {
    *error =
        (ropetrack::driver::is_out_of_memory(e) ? std::string(ropetrack::driver::kOutOfMemoryPrefix) : std::string()) +
        e.what();
    return nullptr;
  }
}
