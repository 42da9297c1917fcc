#include <catch2/catch.hpp>

#include "neural/hubs/word_encoding.hpp"

using darwin::neural::unencodable_word;
using darwin::neural::word_encoder;

TEST_CASE("the word code puts one unit per letter position", "[neural][hubs]") {
  word_encoder enc;
  REQUIRE(enc.size() == 120);
  // a=slot 2, s=6, m=13: positions 0, 1, 2.
  CHECK(enc.active_units("asm") == std::vector<std::size_t>{2, 26, 53});
  // c=11, o=3, m=13, f=15.
  CHECK(enc.active_units("comf") == std::vector<std::size_t>{11, 23, 53, 75});
  auto v = enc.encode("fuse");
  CHECK(v.size() == 120);
  CHECK(v.sum() == 4.0);
}

TEST_CASE("the word code ignores case", "[neural][hubs]") {
  word_encoder enc;
  CHECK(enc.active_units("Comf") == enc.active_units("comf"));
  CHECK(enc.active_units("ASM") == enc.active_units("asm"));
}

TEST_CASE("letters without a slot keep their position", "[neural][hubs]") {
  word_encoder enc;
  // b has no slot: "box" codes only o at position 1 (x has none either).
  CHECK(enc.active_units("box") == std::vector<std::size_t>{20 + 3});
}

TEST_CASE("long words are truncated, never overflowed", "[neural][hubs]") {
  word_encoder enc;
  auto units = enc.active_units("assemblyassembly");
  for (auto u : units)
    CHECK(u < enc.size());
  CHECK(units == enc.active_units("assemb"));
}

TEST_CASE("unencodable words are clear errors", "[neural][hubs]") {
  word_encoder enc;
  CHECK_THROWS_AS(enc.active_units(""), unencodable_word);
  CHECK_THROWS_WITH(enc.active_units("k9"), Catch::Contains("not a letter"));
  CHECK_THROWS_WITH(enc.active_units("zzz"),
                    Catch::Contains("none of its letters"));
}
