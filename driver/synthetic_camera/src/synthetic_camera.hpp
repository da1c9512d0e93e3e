#pragma once
// `synthetic:SCENE`: a scene of ropetrack::synthetic rendered on the fly, as a camera plugin
// (libropetrack_synthetic_camera.so) that the driver loads when a `synthetic:` URI is opened, so
// that programs which never open one (ropetrackd on a robot) carry no renderer.
#include <memory>
#include <string>

#include "ropetrack/driver/frame_source.hpp"
#include "ropetrack/driver/pacer.hpp"
#include "ropetrack/driver/source_factory.hpp"

namespace ropetrack::synthetic {
class Scene;
}  // namespace ropetrack::synthetic

namespace ropetrack::driver {

class SyntheticSource : public FrameSource {
 public:
  /// Throws SourceError(kFatal) for an unknown scene, listing the known ones.
  SyntheticSource(const std::string& scene, const SourceOptions& options);
  ~SyntheticSource() override;
  SourceStatus read(RgbdFrame& frame) override;
  bool is_live() const override { return false; }
  std::string uri() const override;
  int64_t length() const override;
  const synthetic::Scene& scene() const { return *scene_; }

 private:
  std::unique_ptr<synthetic::Scene> scene_;
  int next_ = 0;
  Pacer pacer_;
};

}  // namespace ropetrack::driver
