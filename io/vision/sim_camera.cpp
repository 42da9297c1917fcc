/// @file
/// The simulated camera: the cell rendered through a calibrated camera.

#include "io/vision/frame_source.hpp"

namespace darwin::io {

rgbd_frame sim_camera::grab() {
  render_options o;
  o.seed = static_cast<unsigned>(++seq_);
  return world_->grab(cam_, o);
}

std::string sim_camera::describe() const {
  return "the simulated camera of the cell";
}

} // namespace darwin::io
