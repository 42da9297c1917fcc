/// RGB-D frames packed for a link: depth lossless, colour lossless or
/// JPEG, and blobs that are not frames refused with the reason.

#include <cstdlib>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include "io/vision/frame_pack.hpp"
#include "io/vision/render.hpp"

using namespace darwin;

namespace {

struct frame {
  uint32_t w = 0, h = 0;
  std::vector<uint8_t> bgr;
  std::vector<uint16_t> depth;
};

// The cell as the camera sees it, noise on (the frames a node sends).
frame rendered() {
  auto w = io::load_scene("fuse_box");
  auto cam = io::load_camera(io::camera_path("carmine"));
  auto f = io::render(w, cam);
  frame out;
  out.w = static_cast<uint32_t>(f.colour.cols);
  out.h = static_cast<uint32_t>(f.colour.rows);
  out.bgr.assign(f.colour.data, f.colour.data + f.colour.total() * 3);
  out.depth.assign(f.depth.ptr<uint16_t>(),
                   f.depth.ptr<uint16_t>() + f.depth.total());
  return out;
}

std::vector<uint8_t> packed(const frame& f, int quality) {
  io::frame_pack_options o;
  o.colour_quality = quality;
  std::vector<uint8_t> blob;
  REQUIRE(io::pack_frame(f.w, f.h, f.bgr, f.depth, o, blob));
  return blob;
}

} // namespace

SCENARIO("an RGB-D frame packed for a link comes back as it left",
         "[io][vision][frame_pack]") {
  const frame f = rendered();
  REQUIRE(f.w * f.h > 0);
  const std::size_t raw = f.bgr.size() + 2 * f.depth.size();
  GIVEN("lossless colour") {
    auto blob = packed(f, 0);
    std::vector<uint8_t> bgr;
    std::vector<uint16_t> depth;
    REQUIRE(io::unpack_frame(blob.data(), blob.size(), f.w, f.h, bgr, depth)
            == "");
    CHECK(bgr == f.bgr);
    CHECK(depth == f.depth);
    CHECK(blob.size() < raw / 2);
  }
  GIVEN("JPEG colour at 90") {
    auto blob = packed(f, 90);
    std::vector<uint8_t> bgr;
    std::vector<uint16_t> depth;
    REQUIRE(io::unpack_frame(blob.data(), blob.size(), f.w, f.h, bgr, depth)
            == "");
    CHECK(depth == f.depth); // depth is lossless at any colour quality
    REQUIRE(bgr.size() == f.bgr.size());
    double err = 0;
    for (std::size_t i = 0; i < bgr.size(); ++i)
      err += std::abs(static_cast<int>(bgr[i]) - static_cast<int>(f.bgr[i]));
    CHECK(err / static_cast<double>(bgr.size()) < 3.0); // grey levels
    CHECK(blob.size() < raw / 4);
    CHECK(blob.size() < packed(f, 0).size());
  }
  GIVEN("sizes that do not match, or no pixels") {
    io::frame_pack_options o;
    std::vector<uint8_t> blob;
    CHECK_FALSE(io::pack_frame(f.w + 1, f.h, f.bgr, f.depth, o, blob));
    CHECK_FALSE(io::pack_frame(0, 0, {}, {}, o, blob));
    CHECK(blob.empty());
  }
}

SCENARIO("a blob that is not a packed frame is refused, saying why",
         "[io][vision][frame_pack]") {
  const frame f = rendered();
  const auto blob = packed(f, 90);
  std::vector<uint8_t> bgr;
  std::vector<uint16_t> depth;
  auto why = [&](const std::vector<uint8_t>& b, uint32_t w, uint32_t h) {
    return io::unpack_frame(b.data(), b.size(), w, h, bgr, depth);
  };
  WHEN("it is cut anywhere") {
    for (std::size_t n : {std::size_t{0}, std::size_t{2}, std::size_t{9},
                          blob.size() / 2, blob.size() - 1}) {
      INFO("the first " << n << " bytes");
      CHECK(why({blob.begin(), blob.begin() + static_cast<long>(n)}, f.w, f.h)
            != "");
    }
  }
  WHEN("its header is not ours or a later version's") {
    auto b = blob;
    b[0] = 'X';
    CHECK(why(b, f.w, f.h).find("no DF header") != std::string::npos);
    b = blob;
    b[2] = 7;
    CHECK(why(b, f.w, f.h).find("version 7") != std::string::npos);
  }
  WHEN("the info's size is not the colour's") {
    CHECK(why(blob, f.w / 2, f.h).find("its info says") != std::string::npos);
    CHECK(why(blob, 100000, 100000).find("pixels") != std::string::npos);
  }
  WHEN("the JPEG declares a huge image") {
    // Its frame header rewritten to 60000 x 60000: refused before decoding.
    auto b = blob;
    const std::size_t jpeg = 3 + 5; // after the header and colour section
    bool found = false;
    for (std::size_t i = jpeg + 2; i + 9 < b.size(); ++i)
      if (b[i] == 0xff && b[i + 1] == 0xc0) {
        b[i + 5] = b[i + 7] = 0xea;
        b[i + 6] = b[i + 8] = 0x60;
        found = true;
        break;
      }
    REQUIRE(found);
    CHECK(why(b, f.w, f.h).find("60000x60000") != std::string::npos);
  }
  WHEN("a byte of the depth changes") {
    auto b = blob;
    b[b.size() - 3] ^= 0x5a;
    // zstd's frame carries no checksum by default: a changed byte gives
    // other depth or an error, never a crash or a wrong size.
    auto r = why(b, f.w, f.h);
    if (r.empty())
      CHECK(depth.size() == f.depth.size());
  }
}
