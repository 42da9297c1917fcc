#pragma once
/// @file
/// Where vision's RGB-D frames come from: one interface, one file per
/// backend, chosen once from `darwin.vision.source`:
///
///   world            the world service's simulated camera (asked through
///                    the node; no frame_source is opened here)
///   DIR              recorded frames (DIR/rgb, DIR/depth), in a loop:
///                    io/vision/recorded_frames.cpp
///   tcp://HOST:PORT  a darwin-controller's camera (`frame`):
///                    io/vision/controller_camera.cpp
///   openni[:URI]     an OpenNI2 sensor or .oni recording:
///                    io/vision/openni.cpp
///
/// The simulated camera over a local io::cell (io/vision/sim_camera.cpp)
/// is what the world service renders with.

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>

#include "io/coded_error.hpp"
#include "io/vision/render.hpp"

namespace darwin::io {

/// A grab failed. `code`: "connection_lost" (a TCP camera went away),
/// "not_found" (a recorded frame is missing) or "hardware_failure".
class frame_error : public coded_error {
public:
  using coded_error::coded_error;
};

class frame_source {
public:
  virtual ~frame_source() = default;
  /// The next frame, its intrinsics and pose those of the source's camera.
  /// Blocks up to the source's timeout; throws frame_error.
  virtual rgbd_frame grab() = 0;
  /// What it is, for messages: "recorded frames in DIR (12)", ...
  virtual std::string describe() const = 0;
};

struct frame_source_spec {
  enum class kind { world, recorded, controller, openni };
  kind what = kind::world;
  std::string where; ///< the directory, "host:port", or the OpenNI URI
};

/// Reads `darwin.vision.source`; throws std::invalid_argument naming the
/// text and the four forms.
frame_source_spec parse_frame_source(const std::string& text);

/// Opens the source (nullptr for `world`): `cam` is the calibrated camera
/// the frames are taken with, `timeout` a TCP grab's deadline. Throws
/// std::runtime_error naming what cannot be opened (no rgb/ folder, no
/// sensor).
std::shared_ptr<frame_source>
open_frame_source(const frame_source_spec& s, const camera& cam,
                  std::chrono::milliseconds timeout);

/// The backends (each in its own file).
std::shared_ptr<frame_source> open_recorded_frames(const std::string& dir);
std::shared_ptr<frame_source>
open_controller_camera(const std::string& host, uint16_t port,
                       const camera& cam, std::chrono::milliseconds timeout);
std::shared_ptr<frame_source> open_openni(const std::string& uri,
                                          const camera& cam);

/// The simulated camera: the cell `w` (which must outlive it) renders
/// through `cam` (ray cast, or MuJoCo's renderer), frame N with noise seed
/// N; `frames_before` continues a count.
class sim_camera : public frame_source {
public:
  sim_camera(const cell& w, camera cam, uint64_t frames_before = 0)
    : world_(&w)
    , cam_(std::move(cam))
    , seq_(frames_before) {}
  rgbd_frame grab() override;
  std::string describe() const override;
  uint64_t frames() const { return seq_; }

private:
  const cell* world_;
  camera cam_;
  uint64_t seq_;
};

} // namespace darwin::io
