// The one number parser of every text edge: whole tokens, finite, in range.
#include <catch2/catch.hpp>

#include "io/text/numbers.hpp"
#include "io/text/words.hpp"

using namespace darwin;

TEST_CASE("numbers are whole tokens, finite and in range", "[io][text]") {
  CHECK(io::to_double("500") == 500.0);
  CHECK(io::to_double("-1.5e2") == -150.0);
  CHECK_FALSE(io::to_double("500abc")); // the console once read it as 500
  CHECK_FALSE(io::to_double(""));
  CHECK_FALSE(io::to_double(" 5"));
  CHECK_FALSE(io::to_double("nan"));
  CHECK_FALSE(io::to_double("inf"));
  CHECK_FALSE(io::to_double("1e999"));
  CHECK_FALSE(io::to_double(std::string(100, '1')));
  // #38 S17: hex was read as a number ("reach 650 50 0x10" reached z 16).
  CHECK_FALSE(io::to_double("0x10"));
  CHECK_FALSE(io::to_double("0x1p4"));
  CHECK_FALSE(io::to_double("1e"));
  CHECK_FALSE(io::to_double("."));
  CHECK_FALSE(io::to_double("+-1"));
  CHECK(io::to_double(".5") == 0.5);
  CHECK(io::to_double("5.") == 5.0);
  CHECK(io::to_double("+2E-3") == 0.002);
  CHECK(io::to_integer("42") == 42);
  CHECK_FALSE(io::to_integer("0x10"));
  CHECK_FALSE(io::to_integer("4.2"));
  CHECK_FALSE(io::to_integer("99999999999999999999"));
  CHECK_THROWS_WITH(io::parse_double("500abc", "reach X (mm)"),
                    "reach X (mm) must be a number, not '500abc'");
  CHECK_THROWS_WITH(io::parse_integer("99", "the hole", 0, 2),
                    "the hole must be an integer from 0 to 2, not '99'");
  CHECK(io::quoted(std::string(100, 'x')).size() == 42);
  // Control characters never reach a terminal raw (#38 S19).
  CHECK(io::quoted("a\x1b[2Jb") == "'a\\x1b[2Jb'");
  CHECK(io::quoted("x\r\n\x7f\ty") == "'x\\x0d\\x0a\\x7f\\x09y'");
  CHECK(io::quoted("f\xc3\xbcse") == "'f\xc3\xbcse'"); // UTF-8 as is
  CHECK(io::quoted(std::string(60, '\x1b')).find('\x1b') == std::string::npos);
  CHECK(io::format_mm(0.65, 0.05, 0.2) == "(650.0 50.0 200.0) mm");
  CHECK(io::format_mm(1e305, 0, -1e305) == "(1e+308 0.0 -1e+308) mm");
}

TEST_CASE("the closest word to a typo, and none for a word far from all",
          "[io][text]") {
  const std::vector<std::string> words = {"reach",  "release", "scene",
                                          "status", "rea",     "grsp"};
  CHECK(io::closest_word("raech", words) == "reach"); // a swap is one edit
  CHECK(io::closest_word("STATSU", words) == "status");
  CHECK(io::closest_word("grp", words) == "grsp");
  CHECK(io::closest_word("xyzzy", words).empty());
  CHECK(io::closest_word("", words).empty());
  // A huge token is far from every word and costs nothing to compare.
  CHECK(io::closest_word(std::string(70000, ')'), words).empty());
  CHECK(io::typo_distance("ab", "ba") == 1);
  CHECK(io::edit_distance("kitten", "sitting") == 3);
}
