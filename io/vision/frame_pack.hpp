#pragma once
/// @file
/// An RGB-D frame packed for a link between nodes: depth lossless (each
/// row's differences between neighbours, split into low and high byte
/// planes, zstd), colour lossless (the same differences, green's and the
/// others' less green's, zstd) or as JPEG of a chosen quality. A rendered
/// 640x480 frame (1.54 MB raw) packs to 0.62 MB lossless, 0.19 MB with
/// JPEG 90 colour (bench_nodes). The actors' codec (actors/deployment.hpp,
/// install_frame_codec) calls these for rgbd_image; no CAF here.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace darwin::io {

/// How the colour is packed: 0 lossless, 1-100 JPEG of that quality (JPEG
/// also halves the colour's resolution: colour segmentation suffers).
struct frame_pack_options {
  int colour_quality = 0;
  int zstd_level = 1; ///< the fastest: a link is faster than a better ratio
};

/// The largest frame packed or unpacked (either side), pixels: an unpacked
/// header asking for more is refused before anything is allocated.
constexpr std::size_t max_frame_pixels = 8192u * 8192u;

/// Appends the packed frame to `out`; bgr holds width*height*3 bytes and
/// depth width*height values. Returns false (out unchanged) when a size is
/// zero or above max_frame_pixels, or when the sizes do not match.
bool pack_frame(uint32_t width, uint32_t height,
                const std::vector<uint8_t>& bgr,
                const std::vector<uint16_t>& depth, const frame_pack_options& o,
                std::vector<uint8_t>& out);

/// Restores the colour and depth of a frame of width x height from a blob
/// of pack_frame. Returns "" or why the blob is not such a frame (what was
/// wrong, in words); the outputs are then unspecified.
std::string unpack_frame(const uint8_t* data, std::size_t size, uint32_t width,
                         uint32_t height, std::vector<uint8_t>& bgr,
                         std::vector<uint16_t>& depth);

} // namespace darwin::io
