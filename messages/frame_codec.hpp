#pragma once
/// @file
/// How an rgbd_image crosses a link between nodes. In one process a frame
/// is never serialised (CAF hands the same buffers on); between nodes its
/// inspect() (messages/messages.hpp) asks the process's frame codec to pack the
/// colour and depth into one blob (io/vision/frame_pack.hpp: depth lossless,
/// colour lossless or as JPEG), and the receiving node's codec unpacks it. A
/// node without a codec sends the raw buffers, tagged so; a receiver without
/// one refuses a packed frame with an error naming the cause.
///
/// No compression library here: the codec is installed by the node at
/// start (actors/deployment.hpp, install_frame_codec), and messages/
/// keeps to CAF and std.

#include <cstdint>
#include <string>
#include <vector>

namespace darwin {

struct rgbd_image;

/// The codec's two halves. `pack` appends the packed colour and depth of
/// `x` to `out` (x.info says the size); `unpack` restores them from the
/// blob into `x`, whose info is already read, or returns why it cannot.
struct frame_codec {
  bool (*pack)(const rgbd_image& x, std::vector<uint8_t>& out) = nullptr;
  std::string (*unpack)(const uint8_t* data, std::size_t size,
                        rgbd_image& x) = nullptr;
};

/// Installs the process's codec (nullptr: frames cross links raw). The
/// codec must outlive every serialisation (a static object).
void set_frame_codec(const frame_codec* c);
const frame_codec* current_frame_codec();

/// The encodings a serialised rgbd_image says it carries.
enum class frame_encoding : uint8_t { raw = 0, packed = 1 };

} // namespace darwin
