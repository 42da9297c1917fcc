#include <cstdio>
#include <fstream>
#include <set>
#include <unistd.h>

#include <catch2/catch.hpp>

#include "io/hubs/hub_maps.hpp"
#include "io/hubs/vocabulary_file.hpp"
#include "neural/memory/schemas.hpp"

using namespace darwin;

namespace {

const neural::hubs& shipped() {
  static const neural::hubs h{
    io::load_vocabulary(DARWIN_SOURCE_DIR "/config/hubs/vocabulary.json")};
  return h;
}

} // namespace

TEST_CASE("a Kohonen map separates what it learnt", "[neural][hubs]") {
  neural::som m(30, 3, {1, 40, 0.035});
  std::vector<Eigen::VectorXd> xs = {Eigen::Vector3d{200, 40, 40},
                                     Eigen::Vector3d{40, 60, 210},
                                     Eigen::Vector3d{120, 120, 120}};
  m.train(xs);
  std::set<int> winners;
  for (auto& x : xs) {
    winners.insert(m.winner(x));
    auto a = m.activate(x);
    CHECK(a.maxCoeff() == Approx(1.0));
    CHECK(a[m.winner(x)] == Approx(1.0));
  }
  CHECK(winners.size() == 3);
  CHECK_THROWS_AS(m.activate(Eigen::Vector2d{1, 2}), std::invalid_argument);
  CHECK_THROWS_AS(m.train({}), std::invalid_argument);
}

SCENARIO("the hubs understand the proto-language", "[neural][hubs]") {
  const auto& h = shipped();
  GIVEN("the shipped vocabulary") {
    THEN("every verb activates its action slot") {
      for (const auto& v : h.words().verbs)
        CHECK(h.verb(v.word) == v.action);
      CHECK(h.verb("ASM") == neural::memory::act::assemble);
    }
    THEN("a longer form of a verb still activates it") {
      CHECK(h.verb("reach") == neural::memory::act::reach);
      CHECK(h.verb("pushing") == neural::memory::act::push);
    }
    THEN("a word that is no verb is refused, naming the closest") {
      CHECK_THROWS_WITH(h.verb("rae"), Catch::Contains("not a verb")
                                         && Catch::Contains("closest"));
      CHECK_THROWS_AS(h.verb("42"), neural::unencodable_word);
    }
    THEN("every noun retro-activates its object, coded as memory codes it") {
      for (const auto& n : h.words().nouns) {
        auto m = h.noun(n.word);
        CHECK(m.word == n.word);
        CHECK(m.margin > 0.1);
        CHECK(m.hub == neural::memory::object_code(n.word));
      }
      CHECK_THROWS_WITH(h.noun("table"), Catch::Contains("not an object"));
    }
    THEN("what vision sees activates the same object, without a word") {
      for (const auto& n : h.words().nouns) {
        Eigen::Vector3d colour = n.colour + Eigen::Vector3d{8, -6, 5};
        Eigen::Vector3d shape = n.shape + Eigen::Vector3d{-5, 4, 6};
        CHECK(h.object(h.maps_from_vision(colour, shape)).word == n.word);
      }
    }
    THEN("a failed search proposes seeking help or observing") {
      CHECK(h.explorative_actions(neural::memory::body::search_fail)
            == std::vector<int>{neural::memory::act::seek_help,
                                neural::memory::act::observe});
      CHECK(h.explorative_actions(neural::memory::body::search_ok).empty());
    }
  }
}

TEST_CASE("a bad vocabulary is refused by name", "[neural][hubs]") {
  neural::vocabulary v;
  v.verbs = {{"rea", 0}, {"rea", 1}};
  CHECK_THROWS_WITH(neural::validate(v), Catch::Contains("appears twice"));
  v.verbs = {{"rea", 12}};
  CHECK_THROWS_WITH(neural::validate(v), Catch::Contains("not 0-11"));
  v.verbs = {};
  v.nouns = {{"fuse", {0, 0, 0}, {0, 0, 0}, {1, 2}},
             {"stan", {0, 0, 0}, {0, 0, 0}, {2, 3}}};
  CHECK_THROWS_WITH(neural::validate(v), Catch::Contains("already codes"));
  CHECK_THROWS_WITH(io::load_vocabulary("/nonexistent.json"),
                    Catch::Contains("/nonexistent.json"));
}

TEST_CASE("the hub maps persist and refuse another vocabulary",
          "[neural][hubs]") {
  auto v =
    io::load_vocabulary(DARWIN_SOURCE_DIR "/config/hubs/vocabulary.json");
  auto path = "/tmp/darwin_hubs_" + std::to_string(::getpid()) + ".json";
  std::remove(path.c_str());
  bool learnt = false;
  auto a = io::load_or_learn_hubs(path, v, &learnt);
  CHECK(learnt);
  auto b = io::load_or_learn_hubs(path, v, &learnt);
  CHECK_FALSE(learnt);
  CHECK(b.W_object.isApprox(a.W_object));
  CHECK(b.word_map.W.isApprox(a.word_map.W));
  CHECK(b.noun("stan").hub == a.noun("stan").hub);
  auto other = v;
  other.verbs.push_back({"wave", 8});
  CHECK_THROWS_WITH(io::load_hub_maps(path, other),
                    Catch::Contains("another vocabulary"));
  io::load_or_learn_hubs(path, other, &learnt);
  CHECK(learnt);
  std::ofstream(path) << "{\"format\": \"darwin-hub-maps\"}";
  CHECK_THROWS_WITH(io::load_or_learn_hubs(path, v),
                    Catch::Contains("checksum mismatch"));
  std::remove(path.c_str());
}
