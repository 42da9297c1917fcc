#include "messages/frame_codec.hpp"

#include <atomic>

namespace darwin {

namespace {
std::atomic<const frame_codec*> installed{nullptr};
} // namespace

void set_frame_codec(const frame_codec* c) {
  installed.store(c, std::memory_order_release);
}

const frame_codec* current_frame_codec() {
  return installed.load(std::memory_order_acquire);
}

} // namespace darwin

// The wire form: the info, an encoding byte, then the raw buffers or the
// codec's blob.
#include <caf/deserializer.hpp>
#include <caf/serializer.hpp>

#include "messages/messages.hpp"

namespace darwin {

caf::error save_frame(caf::serializer& f, rgbd_image& x) {
  if (auto e = f(x.info))
    return e;
  const frame_codec* c = current_frame_codec();
  std::vector<uint8_t> blob;
  if (c != nullptr && c->pack != nullptr && c->pack(x, blob)) {
    auto enc = static_cast<uint8_t>(frame_encoding::packed);
    return f(enc, blob);
  }
  auto enc = static_cast<uint8_t>(frame_encoding::raw);
  return f(enc, x.colour_bgr, x.depth);
}

caf::error load_frame(caf::deserializer& f, rgbd_image& x) {
  if (auto e = f(x.info))
    return e;
  uint8_t enc = 0;
  if (auto e = f(enc))
    return e;
  if (enc == static_cast<uint8_t>(frame_encoding::raw))
    return f(x.colour_bgr, x.depth);
  if (enc != static_cast<uint8_t>(frame_encoding::packed))
    return make_error(errc::corrupt_data, "an RGB-D frame of unknown encoding "
                                            + std::to_string(enc)
                                            + " (0 raw, 1 packed)");
  std::vector<uint8_t> blob;
  if (auto e = f(blob))
    return e;
  const frame_codec* c = current_frame_codec();
  if (c == nullptr || c->unpack == nullptr)
    return make_error(errc::not_supported,
                      "an RGB-D frame arrived packed, but this process has "
                      "no frame codec to unpack it (a node installs it at "
                      "start: io::install_frame_codec)");
  if (auto why = c->unpack(blob.data(), blob.size(), x); !why.empty())
    return make_error(errc::corrupt_data, "an RGB-D frame from a peer: " + why);
  return {};
}

} // namespace darwin
