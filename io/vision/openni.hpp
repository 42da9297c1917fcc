#pragma once
/// @file
/// A real RGB-D sensor through OpenNI2 (PrimeSense Carmine 1.08/1.09, Asus
/// Xtion, Kinect with the right driver), or an OpenNI `.oni` recording
/// played back. Built only with -DDARWIN_WITH_OPENNI2=ON (Debian:
/// libopenni2-dev); without it, opening one throws an error that says how
/// to get it. Only openni.cpp includes OpenNI's headers.
///
/// The streams are 640x480 at 30 Hz: depth in mm (PIXEL_FORMAT_DEPTH_1_MM)
/// registered to the colour image by the device (IMAGE_REGISTRATION_DEPTH_
/// TO_COLOR) and colour as RGB888, so a frame is what the rendered and the
/// recorded paths give: BGR colour and 16-bit depth in mm of the same size.
/// The camera model (intrinsics and pose in the robot's base) comes from a
/// camera file (`darwin calibrate`), not from the device.

#include <memory>
#include <string>

#include "io/vision/render.hpp"

namespace darwin::io {

/// Whether this build has the OpenNI2 grabber.
bool openni_built();

class openni_grabber {
public:
  /// `uri`: "" for the first device found, a device URI, or the path of an
  /// `.oni` file. Throws std::runtime_error naming the device or file and
  /// OpenNI's own message (no device, no such file, no depth or colour
  /// stream, mode not supported), or saying the build has no OpenNI2.
  explicit openni_grabber(const std::string& uri, int width = 640,
                          int height = 480);
  ~openni_grabber();
  openni_grabber(const openni_grabber&) = delete;
  openni_grabber& operator=(const openni_grabber&) = delete;

  /// The next depth and colour pair, within `timeout_ms`; `cam` is copied
  /// into the frame and must have the streams' size. Throws
  /// std::runtime_error on a timeout, a size mismatch or a read error.
  rgbd_frame grab(const camera& cam, int timeout_ms = 2000);

  /// What was opened: device name and URI, or the recording.
  const std::string& description() const;

private:
  struct impl;
  std::unique_ptr<impl> p_;
};

} // namespace darwin::io
