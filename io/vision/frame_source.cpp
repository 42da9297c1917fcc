#include "io/vision/frame_source.hpp"

#include "io/net/endpoint.hpp"

namespace darwin::io {

frame_source_spec parse_frame_source(const std::string& text) {
  using k = frame_source_spec::kind;
  if (text == "world")
    return {k::world, ""};
  if (text.rfind("tcp://", 0) == 0) {
    try {
      auto [host, port] = parse_endpoint(text);
      return {k::controller, host + ":" + std::to_string(port)};
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("darwin.vision.source '" + text
                                  + "': " + e.what());
    }
  }
  if (text == "openni")
    return {k::openni, ""};
  if (text.rfind("openni:", 0) == 0)
    return {k::openni, text.substr(7)};
  if (text.empty())
    throw std::invalid_argument(
      "darwin.vision.source is empty: give \"world\", a directory of "
      "recorded frames, tcp://HOST:PORT or openni[:URI]");
  return {k::recorded, text};
}

std::shared_ptr<frame_source>
open_frame_source(const frame_source_spec& s, const camera& cam,
                  std::chrono::milliseconds timeout) {
  using k = frame_source_spec::kind;
  switch (s.what) {
  case k::world:
    return nullptr;
  case k::recorded:
    return open_recorded_frames(s.where);
  case k::controller: {
    auto [host, port] = parse_endpoint(s.where);
    return open_controller_camera(host, port, cam, timeout);
  }
  case k::openni:
    return open_openni(s.where, cam);
  }
  return nullptr;
}

} // namespace darwin::io
