/// @file
/// A darwin-controller's camera (`frame` of the darwin-controller
/// protocol, docs/protocols.md) as a frame source.

#include "io/robot/controller_client.hpp"
#include "io/vision/frame_source.hpp"

namespace darwin::io {

namespace {

class controller_camera : public frame_source {
public:
  controller_camera(const std::string& host, uint16_t port, camera cam,
                    std::chrono::milliseconds timeout)
    : client_(host, port, timeout)
    , cam_(std::move(cam)) {}

  rgbd_frame grab() override {
    try {
      auto f = client_.frame();
      f.cam = cam_; // the calibrated camera, not the controller's own
      return f;
    } catch (const controller_error& e) {
      throw frame_error(e.code() == errc::connection_lost
                          ? errc::connection_lost
                          : errc::hardware_failure,
                        std::string("vision camera: ") + e.what());
    }
  }
  std::string describe() const override {
    return "the camera of controller " + client_.address();
  }

private:
  controller_client client_;
  camera cam_;
};

} // namespace

std::shared_ptr<frame_source>
open_controller_camera(const std::string& host, uint16_t port,
                       const camera& cam, std::chrono::milliseconds timeout) {
  return std::make_shared<controller_camera>(host, port, cam, timeout);
}

} // namespace darwin::io
