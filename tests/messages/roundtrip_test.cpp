#include <algorithm>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include <caf/actor_system.hpp>
#include <caf/actor_system_config.hpp>
#include <caf/binary_deserializer.hpp>
#include <caf/binary_serializer.hpp>
#include <caf/deep_to_string.hpp>
#include <caf/message.hpp>

#include "messages/errc.hpp"
#include "messages/frame_codec.hpp"
#include "messages/registry.hpp"
#include "messages/type_ids.hpp"

namespace {

struct registered_config : caf::actor_system_config {
  registered_config() { darwin::add_message_types(*this); }
};

// Serializes `msg` as a peer would and reads it back.
caf::expected<caf::message> round_trip(caf::actor_system& sys,
                                       const caf::message& msg) {
  std::vector<char> buf;
  caf::binary_serializer sink{sys, buf};
  auto copy = msg;
  if (auto err = sink(copy))
    return err;
  caf::message out;
  caf::binary_deserializer source{sys, buf};
  if (auto err = source(out))
    return err;
  return out;
}

template <class T>
void check_type(caf::actor_system& sys, const char* name, T value = T{}) {
  INFO("type " << name);
  auto msg = caf::make_message(std::move(value));
  auto back = round_trip(sys, msg);
  REQUIRE(back);
  REQUIRE(back->template match_elements<T>());
  CHECK(caf::to_string(*back) == caf::to_string(msg));
}

template <caf::type_id_t... Is>
std::size_t check_block(caf::actor_system& sys,
                        std::integer_sequence<caf::type_id_t, Is...>) {
  constexpr auto first = caf::id_block::darwin::begin;
  (check_type<typename caf::type_by_id<first + Is>::type>(
     sys, caf::type_name_by_id<first + Is>::value),
   ...);
  return sizeof...(Is);
}

} // namespace

TEST_CASE("every registered darwin type survives CAF's binary serializer",
          "[messages]") {
  registered_config cfg;
  caf::actor_system sys{cfg};
  constexpr auto n = caf::id_block::darwin::end - caf::id_block::darwin::begin;
  auto checked =
    check_block(sys, std::make_integer_sequence<caf::type_id_t, n>{});
  CHECK(checked == n);
  CHECK(n >= 39);
}

TEST_CASE("filled messages keep every field through serialization",
          "[messages]") {
  registered_config cfg;
  caf::actor_system sys{cfg};
  darwin::pmp_request req;
  req.goal = darwin::pmp_goal::reach_curve;
  req.execute = true;
  req.target_m = {-0.350, 0.080, 0.080};
  req.has_via = true;
  req.via_m = {-0.300, 0, 0.200};
  req.object_id = "fuse#1";
  check_type(sys, "pmp_request", req);

  darwin::plan p;
  p.found = true;
  p.steps = {{4, {{38, 39}, {30, 31}}, false, false}, {9, {}, true, true}};
  p.reward = 3;
  p.sources = {{3, {2, 43, 68}, "taught", ""}};
  p.why = "one memory won the object hub";
  p.cues = 4;
  p.recalls = 2;
  check_type(sys, "plan", p);

  darwin::plan_request pr;
  pr.goal_action = 9;
  pr.goal_object = {12, 13, 14};
  pr.scene = {{38, 39}, {30, 31, 32}};
  pr.body = {20, 21};
  pr.already_sent = {{0, {2, 43}, "", ""}};
  check_type(sys, "plan_request", pr);

  darwin::goal_progress gp{7,
                           darwin::progress_kind::prompt,
                           0,
                           true,
                           "the reward for what 'rea fuse' learnt",
                           {},
                           darwin::prompt_kind::reward};
  check_type(sys, "goal_progress", gp);
  darwin::user_answer ua{7, darwin::answer_kind::unclear, 0, "banana"};
  check_type(sys, "user_answer", ua);
  check_type(sys, "user_answer",
             darwin::user_answer{7, darwin::answer_kind::reward, 2, {}});

  darwin::scene s;
  s.objects.push_back(
    {"fuse#1", "fuse", {{0.5, 0.1, 0.02}, 1, 0, 0, 0}, 0.97, 123});
  s.stamp_ns = 99;
  check_type(sys, "scene", s);

  darwin::trace_record r{1,   "cell",    "a#1@cell", "b#2@cell",
                         "t", "request", "cell/1/1", "content"};
  check_type(sys, "trace_record", r);
}

TEST_CASE("a type missing from the registry fails the round trip",
          "[messages]") {
  // The guard works: without darwin's block, a peer cannot read our types.
  caf::actor_system_config cfg;
  caf::actor_system sys{cfg};
  auto msg = caf::make_message(darwin::vec3{1, 2, 3});
  auto back = round_trip(sys, msg);
  CHECK_FALSE((back && back->match_elements<darwin::vec3>()));
}

TEST_CASE("darwin errors render with their code and context", "[messages]") {
  auto e = darwin::make_error(darwin::errc::unreachable_target,
                              "target (0, 0, 5000) mm is outside the "
                              "learnt workspace");
  CHECK(darwin::is(e, darwin::errc::unreachable_target));
  CHECK(darwin::describe(e)
        == "darwin::unreachable_target: target (0, 0, 5000) mm is outside "
           "the learnt workspace");
  caf::error timeout = caf::sec::request_timeout;
  CHECK(darwin::describe(timeout) == "system::request_timeout");
}

namespace {

// A stand-in codec: the colour's bytes reversed, then the depth's.
bool reversing_pack(const darwin::rgbd_image& x, std::vector<uint8_t>& out) {
  if (x.colour_bgr.empty())
    return false; // as the real one: nothing to pack, sent raw
  out.assign(x.colour_bgr.rbegin(), x.colour_bgr.rend());
  for (auto d : x.depth) {
    out.push_back(static_cast<uint8_t>(d & 0xff));
    out.push_back(static_cast<uint8_t>(d >> 8));
  }
  return true;
}

std::string reversing_unpack(const uint8_t* p, std::size_t n,
                             darwin::rgbd_image& x) {
  const std::size_t px = std::size_t{x.info.width_px} * x.info.height_px;
  if (n != 5 * px)
    return "holds " + std::to_string(n) + " bytes";
  x.colour_bgr.assign(std::make_reverse_iterator(p + 3 * px),
                      std::make_reverse_iterator(p));
  x.depth.resize(px);
  for (std::size_t i = 0; i < px; ++i)
    x.depth[i] =
      static_cast<uint16_t>(p[3 * px + 2 * i] | p[3 * px + 2 * i + 1] << 8);
  return {};
}

const darwin::frame_codec reversing{reversing_pack, reversing_unpack};

darwin::rgbd_image small_frame() {
  darwin::rgbd_image img;
  img.info.camera = "carmine";
  img.info.width_px = 4;
  img.info.height_px = 2;
  for (int i = 0; i < 24; ++i)
    img.colour_bgr.push_back(static_cast<uint8_t>(10 * i));
  for (int i = 0; i < 8; ++i)
    img.depth.push_back(static_cast<uint16_t>(700 + 300 * i));
  return img;
}

// Serialized by this process's codec, read back by `reader`'s.
caf::expected<darwin::rgbd_image>
frame_trip(caf::actor_system& sys, darwin::rgbd_image img,
           const darwin::frame_codec* writer,
           const darwin::frame_codec* reader) {
  darwin::set_frame_codec(writer);
  std::vector<char> buf;
  caf::binary_serializer sink{sys, buf};
  if (auto err = sink(img))
    return err;
  darwin::set_frame_codec(reader);
  darwin::rgbd_image out;
  caf::binary_deserializer source{sys, buf};
  auto err = source(out);
  darwin::set_frame_codec(nullptr);
  if (err)
    return err;
  return out;
}

} // namespace

TEST_CASE("an RGB-D frame crosses a link through the process's frame codec",
          "[messages][frame_codec]") {
  registered_config cfg;
  caf::actor_system sys{cfg};
  const auto img = small_frame();
  SECTION("packed by the codec and unpacked by the peer's") {
    auto back = frame_trip(sys, img, &reversing, &reversing);
    REQUIRE(back);
    CHECK(back->colour_bgr == img.colour_bgr);
    CHECK(back->depth == img.depth);
    CHECK(back->info.camera == "carmine");
  }
  SECTION("raw from a process without a codec, read by one with it") {
    auto back = frame_trip(sys, img, nullptr, &reversing);
    REQUIRE(back);
    CHECK(back->colour_bgr == img.colour_bgr);
    CHECK(back->depth == img.depth);
  }
  SECTION("packed, to a process without a codec: refused, naming why") {
    auto back = frame_trip(sys, img, &reversing, nullptr);
    REQUIRE_FALSE(back);
    CHECK(darwin::is(back.error(), darwin::errc::not_supported));
    CHECK(caf::to_string(back.error()).find("no frame codec")
          != std::string::npos);
  }
  SECTION("a blob the peer's codec cannot read: corrupt_data with its reason") {
    darwin::set_frame_codec(&reversing);
    std::vector<char> buf;
    caf::binary_serializer sink{sys, buf};
    auto copy = img;
    REQUIRE_FALSE(sink(copy));
    darwin::set_frame_codec(nullptr);
    // The info's width 4 (beside its height 2) rewritten to 3: the blob no
    // longer fits the info the peer reads first.
    bool rewritten = false;
    for (std::size_t i = 0; i + 8 <= buf.size() && !rewritten; ++i) {
      const char be[] = {0, 0, 0, 4, 0, 0, 0, 2};
      const char le[] = {4, 0, 0, 0, 2, 0, 0, 0};
      if (std::equal(be, be + 8, buf.begin() + static_cast<long>(i))) {
        buf[i + 3] = 3;
        rewritten = true;
      } else if (std::equal(le, le + 8, buf.begin() + static_cast<long>(i))) {
        buf[i] = 3;
        rewritten = true;
      }
    }
    REQUIRE(rewritten);
    darwin::set_frame_codec(&reversing);
    darwin::rgbd_image out;
    caf::binary_deserializer source{sys, buf};
    auto err = source(out);
    darwin::set_frame_codec(nullptr);
    REQUIRE(err);
    CHECK(darwin::is(err, darwin::errc::corrupt_data));
    CHECK(caf::to_string(err).find("holds 40 bytes") != std::string::npos);
  }
  SECTION("as text: its info and sizes, not a megabyte of numbers") {
    auto text = caf::deep_to_string(img);
    CHECK(text.find("24 colour bytes, 8 depth values") != std::string::npos);
    CHECK(text.find("carmine") != std::string::npos);
  }
}
