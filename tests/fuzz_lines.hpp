#pragma once
// Seeded generators of hostile protocol lines for the fuzz tests: random
// bytes, long lines, and known words with wrong, huge, negative, NaN or
// missing arguments. Deterministic for a seed (std::mt19937_64).

#include <random>
#include <string>
#include <vector>

namespace darwin::fuzz {

class lines {
public:
  lines(uint64_t seed, std::vector<std::string> words)
    : rng_(seed)
    , words_(std::move(words)) {}

  std::string number() {
    static const char* odd[] = {"nan",
                                "-nan",
                                "inf",
                                "-inf",
                                "1e308",
                                "-1e308",
                                "1e999",
                                "0x1p3",
                                "",
                                "-0",
                                "99999999999999999999",
                                "1,5",
                                "--1",
                                "+",
                                "3.",
                                ".5e",
                                "5e-400",
                                "abc",
                                "12abc",
                                "0"};
    switch (pick(6)) {
    case 0:
      return odd[pick(sizeof odd / sizeof *odd)];
    case 1:
      return std::to_string(static_cast<long long>(rng_()) % 100000);
    case 2:
      return std::to_string(std::uniform_real_distribution<>(-5, 5)(rng_));
    case 3:
      return std::to_string(
        std::uniform_real_distribution<>(-2000, 2000)(rng_));
    default:
      return std::to_string(static_cast<int>(pick(20)) - 5);
    }
  }

  std::string bytes(std::size_t n) {
    std::string s;
    for (std::size_t i = 0; i < n; ++i) {
      char c = static_cast<char>(pick(256));
      s += c == '\n' ? ' ' : c;
    }
    return s;
  }

  /// One line (no newline in it).
  std::string next() {
    switch (pick(10)) {
    case 0:
      return bytes(pick(80));
    case 1:
      return std::string(pick(3) == 0 ? 70000 + pick(1000) : pick(3000),
                         "x(1 2)#/"[pick(8)]);
    case 2:
      return "";
    default: {
      std::string s = words_[pick(words_.size())];
      const auto n = pick(9);
      for (std::size_t k = 0; k < n; ++k)
        s += (pick(4) == 0 ? "  " : " ")
             + (pick(5) == 0 ? words_[pick(words_.size())] : number());
      if (pick(8) == 0)
        s = "(" + s + ")";
      if (pick(10) == 0)
        s += '\r';
      return s;
    }
    }
  }

  std::size_t pick(std::size_t n) {
    return n == 0 ? 0 : static_cast<std::size_t>(rng_() % n);
  }

private:
  std::mt19937_64 rng_;
  std::vector<std::string> words_;
};

} // namespace darwin::fuzz
