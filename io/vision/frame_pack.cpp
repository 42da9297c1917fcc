#include "io/vision/frame_pack.hpp"

#include <cstring>
#include <zstd.h>

#include <opencv2/imgcodecs.hpp>

namespace darwin::io {

namespace {

// The blob: "DF", version 1, the colour's method, u32 colour length, the
// colour, the depth's method, u32 depth length, the depth. Little-endian.
constexpr uint8_t magic0 = 'D', magic1 = 'F', version = 1;
enum : uint8_t { colour_delta_zstd = 0, colour_jpeg = 1, depth_delta_zstd = 1 };

void put_u32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i)
    out.push_back(static_cast<uint8_t>(v >> (8 * i)));
}

// A section's length, written into the u32 put at `len_at` once its bytes
// follow it.
void end_section(std::vector<uint8_t>& out, std::size_t len_at) {
  const auto len = static_cast<uint32_t>(out.size() - len_at - 4);
  for (int i = 0; i < 4; ++i)
    out[len_at + i] = static_cast<uint8_t>(len >> (8 * i));
}

uint32_t get_u32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8
         | static_cast<uint32_t>(p[2]) << 16
         | static_cast<uint32_t>(p[3]) << 24;
}

// zstd of `n` bytes appended to out; false when zstd fails.
bool zstd_append(const void* src, std::size_t n, int level,
                 std::vector<uint8_t>& out) {
  thread_local ZSTD_CCtx* ctx = ZSTD_createCCtx();
  const std::size_t at = out.size();
  out.resize(at + ZSTD_compressBound(n));
  std::size_t k =
    ZSTD_compressCCtx(ctx, out.data() + at, out.size() - at, src, n, level);
  if (ZSTD_isError(k) != 0) {
    out.resize(at);
    return false;
  }
  out.resize(at + k);
  return true;
}

// Exactly `n` bytes from a zstd frame, or why not.
std::string zstd_exact(const uint8_t* src, std::size_t size, void* dst,
                       std::size_t n) {
  thread_local ZSTD_DCtx* ctx = ZSTD_createDCtx();
  const unsigned long long declared = ZSTD_getFrameContentSize(src, size);
  if (declared == ZSTD_CONTENTSIZE_ERROR)
    return "not a zstd frame";
  if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != n)
    return "it holds " + std::to_string(declared) + " bytes, the frame needs "
           + std::to_string(n);
  std::size_t k = ZSTD_decompressDCtx(ctx, dst, n, src, size);
  if (ZSTD_isError(k) != 0)
    return ZSTD_getErrorName(k);
  if (k != n)
    return "it holds " + std::to_string(k) + " bytes, the frame needs "
           + std::to_string(n);
  return {};
}

// Depth as the difference to the left neighbour (the row's first pixel to
// 0), low bytes then high bytes: smooth surfaces become runs of small
// numbers and their high bytes runs of 0 and 255.
void depth_planes(const std::vector<uint16_t>& d, uint32_t w,
                  std::vector<uint8_t>& planes) {
  const std::size_t n = d.size();
  planes.resize(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const uint16_t left = i % w == 0 ? 0 : d[i - 1];
    const auto v = static_cast<uint16_t>(d[i] - left);
    planes[i] = static_cast<uint8_t>(v & 0xff);
    planes[n + i] = static_cast<uint8_t>(v >> 8);
  }
}

void depth_from_planes(const std::vector<uint8_t>& planes, uint32_t w,
                       std::vector<uint16_t>& d) {
  const std::size_t n = planes.size() / 2;
  d.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto v = static_cast<uint16_t>(planes[i] | planes[n + i] << 8);
    const uint16_t left = i % w == 0 ? 0 : d[i - 1];
    d[i] = static_cast<uint16_t>(left + v);
  }
}

// Colour as planes of differences to the left neighbour (the row's first
// pixel to 0): green's, then blue's and red's less green's (neighbouring
// pixels of a surface change their channels together), so that a
// lit surface becomes runs of small numbers.
void colour_planes(const std::vector<uint8_t>& bgr, uint32_t w,
                   std::vector<uint8_t>& planes) {
  const std::size_t n = bgr.size() / 3;
  planes.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const bool first = i % w == 0;
    const auto d = [&](int c) {
      return static_cast<uint8_t>(bgr[3 * i + c]
                                  - (first ? 0 : bgr[3 * (i - 1) + c]));
    };
    const uint8_t db = d(0), dg = d(1), dr = d(2);
    planes[i] = dg;
    planes[n + i] = static_cast<uint8_t>(db - dg);
    planes[2 * n + i] = static_cast<uint8_t>(dr - dg);
  }
}

void colour_from_planes(const std::vector<uint8_t>& planes, uint32_t w,
                        std::vector<uint8_t>& bgr) {
  const std::size_t n = planes.size() / 3;
  bgr.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const bool first = i % w == 0;
    const uint8_t dg = planes[i];
    const auto db = static_cast<uint8_t>(planes[n + i] + dg);
    const auto dr = static_cast<uint8_t>(planes[2 * n + i] + dg);
    const uint8_t deltas[3] = {db, dg, dr};
    for (int c = 0; c < 3; ++c)
      bgr[3 * i + c] =
        static_cast<uint8_t>(deltas[c] + (first ? 0 : bgr[3 * (i - 1) + c]));
  }
}

// The size a JPEG's frame header declares, before anything is decoded (a
// hostile header could otherwise ask the decoder for gigabytes); false
// when no frame header is found.
bool jpeg_size(const uint8_t* p, std::size_t n, uint32_t& w, uint32_t& h) {
  if (n < 4 || p[0] != 0xff || p[1] != 0xd8)
    return false;
  std::size_t at = 2;
  while (at + 4 <= n) {
    if (p[at] != 0xff)
      return false;
    const uint8_t marker = p[at + 1];
    if (marker == 0xff) { // fill byte
      ++at;
      continue;
    }
    const std::size_t len =
      static_cast<std::size_t>(p[at + 2]) << 8 | p[at + 3];
    const bool sof = marker >= 0xc0 && marker <= 0xcf && marker != 0xc4
                     && marker != 0xc8 && marker != 0xcc;
    if (sof) {
      if (at + 9 > n || len < 7)
        return false;
      h = static_cast<uint32_t>(p[at + 5]) << 8 | p[at + 6];
      w = static_cast<uint32_t>(p[at + 7]) << 8 | p[at + 8];
      return true;
    }
    if (marker == 0xda || len < 2) // scan data before a frame header
      return false;
    at += 2 + len;
  }
  return false;
}

} // namespace

bool pack_frame(uint32_t width, uint32_t height,
                const std::vector<uint8_t>& bgr,
                const std::vector<uint16_t>& depth, const frame_pack_options& o,
                std::vector<uint8_t>& out) {
  const std::size_t px = static_cast<std::size_t>(width) * height;
  if (px == 0 || px > max_frame_pixels || bgr.size() != 3 * px
      || depth.size() != px)
    return false;
  const std::size_t start = out.size();
  out.insert(out.end(), {magic0, magic1, version});
  // Colour.
  const bool jpeg = o.colour_quality >= 1 && o.colour_quality <= 100;
  out.push_back(jpeg ? colour_jpeg : colour_delta_zstd);
  const std::size_t colour_len_at = out.size();
  put_u32(out, 0);
  if (jpeg) {
    // cv::Mat over the bytes, not a copy (imencode only reads it).
    const cv::Mat m(static_cast<int>(height), static_cast<int>(width), CV_8UC3,
                    const_cast<uint8_t*>(bgr.data()));
    std::vector<uint8_t> enc;
    if (!cv::imencode(".jpg", m, enc,
                      {cv::IMWRITE_JPEG_QUALITY, o.colour_quality})) {
      out.resize(start);
      return false;
    }
    out.insert(out.end(), enc.begin(), enc.end());
  } else {
    thread_local std::vector<uint8_t> planes;
    colour_planes(bgr, width, planes);
    if (!zstd_append(planes.data(), planes.size(), o.zstd_level, out)) {
      out.resize(start);
      return false;
    }
  }
  end_section(out, colour_len_at);
  // Depth.
  out.push_back(depth_delta_zstd);
  const std::size_t depth_len_at = out.size();
  put_u32(out, 0);
  thread_local std::vector<uint8_t> planes;
  depth_planes(depth, width, planes);
  if (!zstd_append(planes.data(), planes.size(), o.zstd_level, out)) {
    out.resize(start);
    return false;
  }
  end_section(out, depth_len_at);
  return true;
}

std::string unpack_frame(const uint8_t* data, std::size_t size, uint32_t width,
                         uint32_t height, std::vector<uint8_t>& bgr,
                         std::vector<uint16_t>& depth) {
  const std::size_t px = static_cast<std::size_t>(width) * height;
  if (px == 0 || px > max_frame_pixels)
    return "its info says " + std::to_string(width) + "x"
           + std::to_string(height) + " pixels (1 to "
           + std::to_string(max_frame_pixels) + " are accepted)";
  if (size < 3 + 5 + 5 || data[0] != magic0 || data[1] != magic1)
    return "not a packed frame (no DF header)";
  if (data[2] != version)
    return "packed by version " + std::to_string(data[2])
           + " of the frame format, this node reads version 1";
  std::size_t at = 3;
  // One section: method, length, bytes; within the blob.
  auto section = [&](uint8_t& method, const uint8_t*& p, std::size_t& n,
                     const char* what) -> std::string {
    if (size - at < 5)
      return std::string("it ends before its ") + what;
    method = data[at];
    n = get_u32(data + at + 1);
    at += 5;
    if (n > size - at)
      return std::string("its ") + what + " says " + std::to_string(n)
             + " bytes, " + std::to_string(size - at) + " are left";
    p = data + at;
    at += n;
    return {};
  };
  uint8_t cm = 0, dm = 0;
  const uint8_t *cp = nullptr, *dp = nullptr;
  std::size_t cn = 0, dn = 0;
  if (auto why = section(cm, cp, cn, "colour"); !why.empty())
    return why;
  if (auto why = section(dm, dp, dn, "depth"); !why.empty())
    return why;
  if (at != size)
    return std::to_string(size - at) + " bytes follow the depth";
  // Colour.
  if (cm == colour_jpeg) {
    uint32_t jw = 0, jh = 0;
    if (!jpeg_size(cp, cn, jw, jh))
      return "its colour is not a JPEG image";
    if (jw != width || jh != height)
      return "its colour is " + std::to_string(jw) + "x" + std::to_string(jh)
             + ", its info says " + std::to_string(width) + "x"
             + std::to_string(height);
    const cv::Mat enc(1, static_cast<int>(cn), CV_8UC1,
                      const_cast<uint8_t*>(cp));
    cv::Mat img = cv::imdecode(enc, cv::IMREAD_COLOR);
    if (img.empty())
      return "its colour is not a JPEG image";
    if (img.cols != static_cast<int>(width)
        || img.rows != static_cast<int>(height))
      return "its colour is " + std::to_string(img.cols) + "x"
             + std::to_string(img.rows) + ", its info says "
             + std::to_string(width) + "x" + std::to_string(height);
    bgr.assign(img.data, img.data + 3 * px);
  } else if (cm == colour_delta_zstd) {
    thread_local std::vector<uint8_t> planes;
    planes.resize(3 * px);
    if (auto why = zstd_exact(cp, cn, planes.data(), planes.size());
        !why.empty())
      return "its colour: " + why;
    colour_from_planes(planes, width, bgr);
  } else {
    return "its colour's method " + std::to_string(cm) + " is unknown";
  }
  // Depth.
  if (dm != depth_delta_zstd)
    return "its depth's method " + std::to_string(dm) + " is unknown";
  thread_local std::vector<uint8_t> planes;
  planes.resize(2 * px);
  if (auto why = zstd_exact(dp, dn, planes.data(), planes.size()); !why.empty())
    return "its depth: " + why;
  depth_from_planes(planes, width, depth);
  return {};
}

} // namespace darwin::io
