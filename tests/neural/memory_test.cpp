#include <algorithm>

#include <catch2/catch.hpp>

#include "neural/memory/episodic_memory.hpp"
#include "neural/memory/sheet.hpp"
#include "neural/memory/synthetic.hpp"

using namespace darwin::neural::memory;

namespace {

// ALGORITHMS 2.1's example: search ok, reach, reach ok, terminate, reward
// 2, then the goal rows (rea + the object's hub neurons).
std::vector<sheet_row> reach_episode() {
  return {
    {row_kind::action, {2}},    {row_kind::body_state, {18, 19, 23}},
    {row_kind::action, {0}},    {row_kind::body_state, {0, 3}},
    {row_kind::action, {6}},    {row_kind::reward, {2}},
    {row_kind::root_goal, {0}}, {row_kind::goal_object, {38, 39, 40, 41}}};
}

// Another plan: search, grasp, reward 3, goal grsp on other object units.
std::vector<sheet_row> grasp_episode() {
  return {{row_kind::action, {2}},    {row_kind::body_state, {18, 19, 23}},
          {row_kind::action, {1}},    {row_kind::body_state, {6, 7, 11}},
          {row_kind::action, {6}},    {row_kind::body_state, {28, 29, 30}},
          {row_kind::action, {6}},    {row_kind::reward, {3}},
          {row_kind::root_goal, {1}}, {row_kind::goal_object, {30, 31, 32}}};
}

std::vector<int> rows_of(const std::vector<int>& active, std::vector<int> rs) {
  std::vector<int> out;
  for (int n : active)
    if (std::find(rs.begin(), rs.end(), n / cols) != rs.end())
      out.push_back(n);
  return out;
}

episodic_memory memory_of(const std::vector<std::vector<int>>& episodes) {
  episodic_memory mem;
  for (auto& e : episodes)
    mem.store(e);
  return mem;
}

} // namespace

TEST_CASE("the sheet grammar encodes and decodes episodes",
          "[neural][memory]") {
  auto active = encode(reach_episode());
  // Row 6 is the root goal "rea" (action 0): columns 0, 12, 24, 48, 49.
  CHECK(rows_of(active, {6})
        == std::vector<int>{300 + 0, 300 + 12, 300 + 24, 300 + 48, 300 + 49});
  auto back = decode(active);
  REQUIRE(back.size() == 8);
  CHECK(back[6].kind == row_kind::root_goal);
  CHECK(back[6].payload == std::vector<int>{0});
  CHECK(back[7].kind == row_kind::goal_object);
  CHECK(back[5].kind == row_kind::reward);
  CHECK(back[5].payload == std::vector<int>{2});
  CHECK_THROWS_AS(encode({{row_kind::action, {1, 2}}}), sheet_error);
  CHECK_THROWS_AS(encode({{row_kind::body_state, {45}}}), sheet_error);
  CHECK_THROWS_AS(decode({42}), sheet_error); // a lone tag 42: no kind
}

TEST_CASE("a one- or two-row cue recalls its episode exactly",
          "[neural][memory]") {
  const auto a = encode(reach_episode()), b = encode(grasp_episode());
  auto mem = memory_of({a, b});
  // The goal rows of "reach" (rows 6 and 7).
  auto r2 = mem.recall(rows_of(a, {6, 7}));
  CHECK(r2.active == a);
  // One row: the goal object of "grasp" (row 9).
  auto r1 = mem.recall(rows_of(b, {9}));
  CHECK(r1.active == b);
}

TEST_CASE("a cue shared by two episodes recalls the larger one whole",
          "[neural][memory]") {
  const auto a = encode(reach_episode()), b = encode(grasp_episode());
  auto mem = memory_of({a, b});
  // Rows 0-1 (search ok) are the same in both; "grasp" is larger.
  REQUIRE(rows_of(a, {0, 1}) == rows_of(b, {0, 1}));
  REQUIRE(b.size() > a.size());
  auto r = mem.recall(rows_of(a, {0, 1}));
  CHECK(r.active == b);
}

TEST_CASE("a cue of nothing stored recalls nothing", "[neural][memory]") {
  episodic_memory mem;
  CHECK(mem.recall({5, 60, 777}).active.empty());
  mem.store(encode(reach_episode()));
  CHECK(mem.recall({999, 998, 997}).active.empty());
  CHECK(mem.density() > 0);
  CHECK_THROWS_AS(mem.store({}), sheet_error);
  CHECK_THROWS_AS(mem.recall({1000}), sheet_error);
}

namespace {

// The dynamics of ALGORITHMS 2.3 stepped plainly: every unit, every step,
// the full product T V; read out as recall() does (V > 0 and T V > 0).
std::vector<int> stepped_recall(const Eigen::MatrixXf& T,
                                const std::vector<int>& cue,
                                const recall_params& p) {
  Eigen::VectorXf u = Eigen::VectorXf::Zero(neurons);
  for (int n : cue)
    u[n] = 1;
  const auto dt = static_cast<float>(p.dt);
  const auto leak = static_cast<float>(p.lambda);
  for (int k = 0; k < p.steps; ++k) {
    const Eigen::VectorXf V = u.cwiseMax(0.0f);
    const float inh =
      std::max(0.0f, static_cast<float>(-p.alpha + p.beta * V.sum()));
    u += dt * (T * V - leak * u - Eigen::VectorXf::Constant(neurons, inh));
  }
  const Eigen::VectorXf V = u.cwiseMax(0.0f);
  const Eigen::VectorXf held = T * V;
  std::vector<int> out;
  for (int i = 0; i < neurons; ++i)
    if (V[i] > 0 && held[i] > 0)
      out.push_back(i);
  return out;
}

} // namespace

TEST_CASE("the event-driven recall matches the plainly stepped dynamics",
          "[neural][memory]") {
  // 60 episodes: enough for recalls that are not exact (false and missing
  // units), where a wrong shortcut would show.
  synthetic_world w(7, 12);
  episodic_memory mem;
  std::vector<std::vector<int>> sheets;
  for (const auto& e : w.episodes(60)) {
    sheets.push_back(encode(e));
    mem.store(sheets.back());
  }
  const recall_params p;
  int differing_from_stored = 0;
  for (std::size_t k = 0; k < sheets.size(); k += 6) {
    for (const auto& cue : {goal_rows(sheets[k]), goal_object_row(sheets[k])}) {
      const auto got = mem.recall(cue, p);
      CHECK(got.active == stepped_recall(mem.connectivity(), cue, p));
      CHECK(got.steps == p.steps);
      differing_from_stored += got.active != sheets[k];
    }
  }
  CHECK(differing_from_stored > 0); // the comparison saw hard cases too
}
