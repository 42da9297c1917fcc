// One error code for every layer (io/errc.hpp): every code has a name,
// its name reads back as the code, and it survives a caf::error and an
// io::coded_error unchanged.

#include <set>
#include <string>

#include <catch2/catch.hpp>

#include <caf/actor_system.hpp>
#include <caf/actor_system_config.hpp>

#include "io/coded_error.hpp"
#include "io/errc.hpp"
#include "messages/errc.hpp"
#include "messages/registry.hpp"

using namespace darwin;

TEST_CASE("every error code maps back exactly, by name, as a caf::error and "
          "as a backend's error",
          "[messages][errc]") {
  // A caf::error's context is a message: CAF's types must be set up.
  struct config : caf::actor_system_config {
    config() { darwin::add_message_types(*this); }
  } cfg;
  caf::actor_system sys{cfg};
  std::set<std::string> names;
  for (int k = 0; k <= static_cast<int>(errc_last); ++k) {
    const auto x = static_cast<errc>(k);
    const std::string name = to_string(x);
    INFO("code " << k << " " << name);
    CHECK(name != "unknown");
    CHECK(names.insert(name).second); // no two codes share a name
    errc back = errc::none;
    REQUIRE(errc_named(name, back));
    CHECK(back == x);
    CHECK(io::coded_error(x, "what").code() == x);
    if (x == errc::none)
      continue; // code 0 is CAF's "no error": never made into one
    const auto e = make_error(x, "context");
    CHECK(is(e, x));
    CHECK(e.code() == static_cast<uint8_t>(x));
  }
  errc untouched = errc::busy;
  CHECK_FALSE(errc_named("no_such_code", untouched));
  CHECK(untouched == errc::busy);
  CHECK_FALSE(errc_named("", untouched));
}
