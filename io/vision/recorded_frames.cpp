/// @file
/// Recorded frames (DIR/rgb/NNNNNN.png, DIR/depth/NNNNNN.png) as a frame
/// source, played in a loop.

#include <filesystem>

#include "io/vision/frame_source.hpp"

namespace darwin::io {

namespace {

class recorded_frames : public frame_source {
public:
  recorded_frames(std::string dir, int frames)
    : dir_(std::move(dir))
    , frames_(frames) {}

  rgbd_frame grab() override {
    try {
      auto f = read_frame(dir_, next_);
      next_ = (next_ + 1) % frames_;
      return f;
    } catch (const std::exception& e) {
      throw frame_error(errc::not_found, e.what());
    }
  }
  std::string describe() const override {
    return "recorded frames in " + dir_ + " (" + std::to_string(frames_) + ")";
  }

private:
  std::string dir_;
  int frames_;
  int next_ = 0;
};

} // namespace

std::shared_ptr<frame_source> open_recorded_frames(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(fs::path(dir) / "rgb", ec))
    throw std::runtime_error("darwin.vision.source '" + dir
                             + "' is neither \"world\", tcp://HOST:PORT, "
                               "openni[:URI] nor a directory of recorded "
                               "frames (no rgb/ in it)");
  int frames = 0;
  for (const auto& e : fs::directory_iterator(fs::path(dir) / "rgb"))
    frames += e.path().extension() == ".png";
  if (frames == 0)
    throw std::runtime_error("darwin.vision.source '" + dir + "': no frames in "
                             + dir + "/rgb");
  return std::make_shared<recorded_frames>(dir, frames);
}

} // namespace darwin::io
