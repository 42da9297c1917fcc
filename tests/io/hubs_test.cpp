#include <set>

#include <catch2/catch.hpp>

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
