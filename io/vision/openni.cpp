#include "io/vision/openni.hpp"

#include <stdexcept>

#include "io/vision/frame_source.hpp"

#ifdef DARWIN_WITH_OPENNI2
#include <OpenNI.h>
#include <cstring>
#endif

namespace darwin::io {

#ifndef DARWIN_WITH_OPENNI2

bool openni_built() {
  return false;
}

struct openni_grabber::impl {
  std::string description;
};

openni_grabber::openni_grabber(const std::string& uri, int, int) {
  throw std::runtime_error(
    "cannot open RGB-D sensor '" + (uri.empty() ? std::string("any") : uri)
    + "': this darwin was built without OpenNI2 (apt-get install "
      "libopenni2-dev, then configure with -DDARWIN_WITH_OPENNI2=ON)");
}

openni_grabber::~openni_grabber() = default;

rgbd_frame openni_grabber::grab(const camera&, int) {
  throw std::logic_error("no OpenNI2 in this build");
}

const std::string& openni_grabber::description() const {
  return p_->description;
}

#else

bool openni_built() {
  return true;
}

namespace {

// OpenNI's last message, on one line.
std::string oni_error(const std::string& what) {
  std::string msg = openni::OpenNI::getExtendedError();
  for (auto& ch : msg)
    if (ch == '\n' || ch == '\t')
      ch = ' ';
  const auto b = msg.find_first_not_of(' '), e = msg.find_last_not_of(' ');
  return what + ": "
         + (b == std::string::npos ? std::string("no reason given")
                                   : msg.substr(b, e - b + 1));
}

// A stream of `sensor` in a mode of the given size and format.
void open_stream(openni::Device& dev, openni::VideoStream& s,
                 openni::SensorType sensor, openni::PixelFormat format,
                 int width, int height, const std::string& name,
                 const std::string& who) {
  if (!dev.hasSensor(sensor))
    throw std::runtime_error(who + " has no " + name + " stream");
  if (s.create(dev, sensor) != openni::STATUS_OK)
    throw std::runtime_error(
      oni_error(who + ": cannot create the " + name + " stream"));
  // A recording plays the mode it was recorded in.
  if (!dev.isFile()) {
    bool found = false;
    const auto& modes = s.getSensorInfo().getSupportedVideoModes();
    for (int i = 0; i < modes.getSize() && !found; ++i) {
      const auto& m = modes[i];
      if (m.getResolutionX() == width && m.getResolutionY() == height
          && m.getPixelFormat() == format && m.getFps() == 30) {
        found = s.setVideoMode(m) == openni::STATUS_OK;
      }
    }
    if (!found)
      throw std::runtime_error(who + ": the " + name + " stream has no "
                               + std::to_string(width) + "x"
                               + std::to_string(height) + " mode at 30 Hz "
                               + "in the needed pixel format");
  }
  if (s.start() != openni::STATUS_OK)
    throw std::runtime_error(
      oni_error(who + ": cannot start the " + name + " stream"));
}

} // namespace

struct openni_grabber::impl {
  std::string description;
  openni::Device dev;
  openni::VideoStream depth, colour;
  bool initialised = false;
  ~impl() {
    depth.stop();
    colour.stop();
    depth.destroy();
    colour.destroy();
    if (dev.isValid())
      dev.close();
    if (initialised)
      openni::OpenNI::shutdown();
  }
};

openni_grabber::openni_grabber(const std::string& uri, int width, int height)
  : p_(std::make_unique<impl>()) {
  const std::string who =
    "RGB-D sensor '" + (uri.empty() ? std::string("any") : uri) + "'";
  if (openni::OpenNI::initialize() != openni::STATUS_OK)
    throw std::runtime_error(oni_error("OpenNI2 does not start"));
  p_->initialised = true;
  if (p_->dev.open(uri.empty() ? openni::ANY_DEVICE : uri.c_str())
      != openni::STATUS_OK)
    throw std::runtime_error(oni_error("cannot open " + who));
  open_stream(p_->dev, p_->depth, openni::SENSOR_DEPTH,
              openni::PIXEL_FORMAT_DEPTH_1_MM, width, height, "depth", who);
  open_stream(p_->dev, p_->colour, openni::SENSOR_COLOR,
              openni::PIXEL_FORMAT_RGB888, width, height, "colour", who);
  if (!p_->dev.isFile()) {
    if (!p_->dev.isImageRegistrationModeSupported(
          openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR)
        || p_->dev.setImageRegistrationMode(
             openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR)
             != openni::STATUS_OK)
      throw std::runtime_error(who + " cannot register depth to colour");
    p_->dev.setDepthColorSyncEnabled(true);
  }
  const auto& info = p_->dev.getDeviceInfo();
  p_->description = std::string(info.getVendor()) + " " + info.getName() + " ("
                    + info.getUri() + ")";
}

openni_grabber::~openni_grabber() = default;

rgbd_frame openni_grabber::grab(const camera& cam, int timeout_ms) {
  openni::VideoFrameRef d, c;
  for (auto [stream, frame, name] :
       {std::tuple{&p_->depth, &d, "depth"}, {&p_->colour, &c, "colour"}}) {
    openni::VideoStream* one[] = {stream};
    int ready = -1;
    if (openni::OpenNI::waitForAnyStream(one, 1, &ready, timeout_ms)
        != openni::STATUS_OK)
      throw std::runtime_error(oni_error(p_->description + ": no " + name
                                         + " frame within "
                                         + std::to_string(timeout_ms) + " ms"));
    if (stream->readFrame(frame) != openni::STATUS_OK || !frame->isValid())
      throw std::runtime_error(
        oni_error(p_->description + ": cannot read a " + name + " frame"));
  }
  if (d.getWidth() != c.getWidth() || d.getHeight() != c.getHeight())
    throw std::runtime_error(p_->description + ": depth "
                             + std::to_string(d.getWidth()) + "x"
                             + std::to_string(d.getHeight()) + " and colour "
                             + std::to_string(c.getWidth()) + "x"
                             + std::to_string(c.getHeight()) + " differ");
  if (d.getWidth() != cam.width || d.getHeight() != cam.height)
    throw std::runtime_error(
      p_->description + " gives " + std::to_string(d.getWidth()) + "x"
      + std::to_string(d.getHeight()) + " frames, the camera file "
      + std::to_string(cam.width) + "x" + std::to_string(cam.height));
  rgbd_frame f;
  f.cam = cam;
  f.depth = cv::Mat(d.getHeight(), d.getWidth(), CV_16UC1);
  f.colour = cv::Mat(c.getHeight(), c.getWidth(), CV_8UC3);
  for (int v = 0; v < d.getHeight(); ++v) {
    std::memcpy(f.depth.ptr(v),
                static_cast<const char*>(d.getData())
                  + v * d.getStrideInBytes(),
                static_cast<std::size_t>(d.getWidth()) * 2);
    const auto* rgb =
      static_cast<const unsigned char*>(c.getData()) + v * c.getStrideInBytes();
    auto* bgr = f.colour.ptr<unsigned char>(v);
    for (int u = 0; u < c.getWidth(); ++u) {
      bgr[3 * u + 0] = rgb[3 * u + 2];
      bgr[3 * u + 1] = rgb[3 * u + 1];
      bgr[3 * u + 2] = rgb[3 * u + 0];
    }
  }
  return f;
}

const std::string& openni_grabber::description() const {
  return p_->description;
}

#endif

namespace {

/// The grabber as vision's frame source (opened once per node).
class openni_source : public frame_source {
public:
  openni_source(const std::string& uri, camera cam)
    : grabber_(uri)
    , cam_(std::move(cam)) {}
  rgbd_frame grab() override {
    try {
      return grabber_.grab(cam_);
    } catch (const std::exception& e) {
      throw frame_error(errc::hardware_failure, e.what());
    }
  }
  std::string describe() const override { return grabber_.description(); }

private:
  openni_grabber grabber_;
  camera cam_;
};

} // namespace

std::shared_ptr<frame_source> open_openni(const std::string& uri,
                                          const camera& cam) {
  return std::make_shared<openni_source>(uri, cam);
}

} // namespace darwin::io
