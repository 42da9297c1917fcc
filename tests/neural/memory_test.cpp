#include <algorithm>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "neural/memory/episodic_memory.hpp"
#include "neural/memory/sheet.hpp"
#include "neural/memory/synthetic.hpp"

using namespace darwin::neural::memory;

namespace {

// The basic reach of docs/memory_and_hubs.md, The sheet: search ok, reach,
// reach ok, terminate, reward 2, then the goal rows (rea + the object's hub
// neurons).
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

// The dynamics (docs/memory_and_hubs.md, Memory) stepped plainly: every unit,
// every step, the product T V (over the columns of the units with V > 0), the
// sheet's and the context units' inhibition each from its own units, context
// units starting at rest; read out as recall() does (sheet units with V > 0 and
// T V > 0). `activity`: the units with V > 0 after each step, summed.
std::vector<int> stepped_recall(const episodic_memory& mem,
                                const std::vector<int>& cue,
                                const recall_params& p,
                                long* activity = nullptr) {
  const Eigen::MatrixXf T = mem.full_connectivity();
  const long N = T.rows(), H = N - neurons;
  Eigen::VectorXf u = Eigen::VectorXf::Zero(N);
  u.tail(H).setConstant(static_cast<float>(p.context_rest));
  for (int n : cue)
    u[n] = 1;
  const auto dt = static_cast<float>(p.dt);
  const auto leak = static_cast<float>(p.lambda);
  Eigen::VectorXf inh(N), TV(N);
  auto product = [&](const Eigen::VectorXf& V) {
    TV.setZero();
    for (long j = 0; j < N; ++j)
      if (V[j] > 0)
        TV += V[j] * T.col(j);
    return TV;
  };
  for (int k = 0; k < p.steps; ++k) {
    const Eigen::VectorXf V = u.cwiseMax(0.0f);
    inh.head(neurons).setConstant(std::max(
      0.0f, static_cast<float>(-p.alpha + p.beta * V.head(neurons).sum())));
    inh.tail(H).setConstant(std::max(
      0.0f,
      static_cast<float>(-p.context_alpha + p.context_beta * V.tail(H).sum())));
    u += dt * (product(V) - leak * u - inh);
    if (activity)
      *activity += (u.array() > 0).count();
  }
  const Eigen::VectorXf V = u.cwiseMax(0.0f);
  const Eigen::VectorXf held = product(V);
  std::vector<int> out;
  for (int i = 0; i < neurons; ++i)
    if (V[i] > 0 && held[i] > 0)
      out.push_back(i);
  return out;
}

} // namespace

TEST_CASE("the event-driven recall matches the plainly stepped dynamics",
          "[neural][memory]") {
  // 60 episodes: with the sheet alone enough for recalls that are not exact
  // (false and missing units), where a wrong shortcut would show; and the
  // same with a small context population (203 units, 6 per episode), whose
  // codes overlap and whose size is not a multiple of the 8 units the
  // recall handles at once, and with the default one. Cues: the goal rows,
  // the goal-object row, and every other unit of the episode with a unit
  // it does not have.
  synthetic_world w(7, 12);
  const auto rows = w.episodes(60);
  const recall_params p;
  for (const storage_params storage :
       {storage_params{0, 0}, storage_params{203, 6}, storage_params{}}) {
    CAPTURE(storage.context_units, storage.context_per_episode);
    episodic_memory mem(storage);
    std::vector<std::vector<int>> sheets;
    for (const auto& e : rows) {
      sheets.push_back(encode(e));
      mem.store(sheets.back());
    }
    int differing_from_stored = 0;
    for (std::size_t k = 0; k < sheets.size(); k += 6) {
      const std::vector<int>& stored = mem.episodes()[k]; // ascending
      std::vector<int> partial;
      for (std::size_t n = 0; n < stored.size(); n += 2)
        partial.push_back(stored[n]);
      for (int n = 0; n < neurons; ++n)
        if (!std::binary_search(stored.begin(), stored.end(), n)) {
          partial.push_back(n); // the first unit the episode does not have
          break;
        }
      for (const auto& cue :
           {goal_rows(sheets[k]), goal_object_row(sheets[k]), partial}) {
        const auto got = mem.recall(cue, p);
        long activity = 0;
        CHECK(got.active == stepped_recall(mem, cue, p, &activity));
        // Every join and leave at the same step (a unit evaluated too late
        // would join later): up to a unit or two at zero, where the two
        // sums round differently.
        CHECK(std::abs(got.activity - activity) <= 2);
        CHECK(got.steps == p.steps);
        differing_from_stored += got.active != sheets[k];
      }
    }
    if (storage.context_units == 0)
      CHECK(differing_from_stored > 0); // the comparison saw hard cases too
  }
}

TEST_CASE("a recall does not depend on its workspace's earlier recalls",
          "[neural][memory]") {
  // A workspace keeps the recall's per-slot buffers between recalls:
  // memories of different sizes in turn through one workspace (the large
  // one's 1-row cues grow it most), and a recall that failed, each recall
  // the same as through a fresh workspace.
  synthetic_world w(3, 12);
  const auto rows = w.episodes(120);
  episodic_memory big, small(storage_params{203, 6}),
    sheet(storage_params{0, 0});
  for (const auto& e : rows) {
    const auto active = encode(e);
    big.store(active);
    small.store(active);
    sheet.store(active);
  }
  std::vector<std::vector<int>> cues;
  for (std::size_t k = 0; k < rows.size(); k += 20) {
    cues.push_back(goal_object_row(encode(rows[k])));
    cues.push_back(goal_rows(encode(rows[k])));
  }
  std::vector<std::vector<recall_result>> first(3);
  const episodic_memory* mems[] = {&sheet, &small, &big};
  for (int m = 0; m < 3; ++m)
    for (const auto& cue : cues)
      first[static_cast<std::size_t>(m)].push_back(mems[m]->recall(cue));
  recall_workspace ws;
  for (int round = 0; round < 2; ++round)
    for (std::size_t c = 0; c < cues.size(); ++c)
      for (int m : {2, 0, 1}) {
        if (c == 3)
          CHECK_THROWS_AS(mems[m]->recall({cues[c][0], 1000}, ws), sheet_error);
        const auto again = mems[m]->recall(cues[c], ws);
        const auto& was = first[static_cast<std::size_t>(m)][c];
        CHECK(again.active == was.active);
        CHECK(again.activity == was.activity);
        CHECK(again.evaluations == was.evaluations);
      }
  CHECK(ws.bytes() > 100000); // it kept what the largest recall needed
}

TEST_CASE("the recall's kernels give the same recall", "[neural][memory]") {
  // A build without -march has the portable kernels only, an AVX2 build
  // the AVX2 ones and, on a CPU with AVX-512, the wide ones: each build
  // refuses the kernels it lacks.
  const recall_kernels best = best_recall_kernels();
  CHECK(recall_kernels_in_use() == best);
  CHECK_THROWS_AS(use_recall_kernels(best == recall_kernels::portable
                                       ? recall_kernels::avx2
                                       : recall_kernels::portable),
                  std::invalid_argument);
  if (best != recall_kernels::avx512) {
    WARN("no AVX-512 kernels here (" << to_string(best)
                                     << "): nothing to compare");
    return;
  }
  // The 1-row cues' burst fills hundreds of slots (odd numbers of groups of
  // 8 too), the 2-row cues few; memories of both context sizes and the
  // sheet alone; every field of the result the same with either kernels.
  struct restore {
    ~restore() { use_recall_kernels(recall_kernels::avx512); }
  } restore_best;
  synthetic_world w(5, 12);
  const auto rows = w.episodes(235);
  for (const storage_params storage :
       {storage_params{}, storage_params{203, 6}, storage_params{0, 0}}) {
    CAPTURE(storage.context_units);
    episodic_memory mem(storage);
    for (const auto& e : rows)
      mem.store(encode(e));
    long compared = 0, most = 0;
    for (std::size_t k = 0; k < rows.size(); k += 9)
      for (const auto& cue :
           {goal_object_row(encode(rows[k])), goal_rows(encode(rows[k]))}) {
        use_recall_kernels(recall_kernels::avx512);
        const auto wide = mem.recall(cue);
        use_recall_kernels(recall_kernels::avx2);
        const auto narrow = mem.recall(cue);
        CHECK(wide.active == narrow.active);
        CHECK(wide.activity == narrow.activity);
        CHECK(wide.evaluations == narrow.evaluations);
        CHECK(wide.rebuilds == narrow.rebuilds);
        CHECK(wide.most_active == narrow.most_active);
        CHECK(wide.steps == narrow.steps);
        ++compared;
        most = std::max<long>(most, wide.most_active);
      }
    CHECK(compared == 54);
    if (storage.context_units > 0)
      CHECK(most > 300); // the burst: many slots
  }
}

TEST_CASE("context units recall 235 stored episodes from their goal rows",
          "[neural][memory]") {
  // The claim of 235 episodes (docs/memory_and_hubs.md, Capacity) in the sheet.
  // With the sheet's T alone some stored episodes have a unit outside them
  // connected to all of theirs, so no recall can return them exactly; with
  // context units every episode is a clique of its own. Every 5th of 235
  // episodes shaped like the real ones, from its 2-row goal cue (the benchmark
  // does all of them).
  synthetic_world w(11);
  const auto rows = w.episodes(235);
  episodic_memory with_context, sheet_only(storage_params{0, 0});
  std::vector<std::vector<int>> sheets;
  for (const auto& e : rows) {
    sheets.push_back(encode(e));
    with_context.store(sheets.back());
    sheet_only.store(sheets.back());
  }
  REQUIRE(with_context.context_of(3).size()
          == static_cast<std::size_t>(storage_params{}.context_per_episode));
  CHECK(with_context.context_of(3) != with_context.context_of(4));
  int exact = 0, exact_sheet_only = 0, n = 0;
  for (std::size_t k = 0; k < sheets.size(); k += 5) {
    const auto cue = goal_rows(sheets[k]);
    ++n;
    exact += with_context.recall(cue).active == sheets[k];
    exact_sheet_only += sheet_only.recall(cue).active == sheets[k];
  }
  CHECK(exact >= n - 1);
  CHECK(exact_sheet_only < n / 2);
}

TEST_CASE("context codes are fixed by the episode's index",
          "[neural][memory]") {
  const auto a = context_code(41, 2000, 32);
  CHECK(a.size() == 32);
  CHECK(std::is_sorted(a.begin(), a.end()));
  CHECK(std::adjacent_find(a.begin(), a.end()) == a.end());
  CHECK(a.front() >= 0);
  CHECK(a.back() < 2000);
  CHECK(context_code(41, 2000, 32) == a);
  CHECK(context_code(42, 2000, 32) != a);
  // A stored memory rebuilt from its episodes has the same T.
  episodic_memory m1, m2;
  for (const auto& e : synthetic_world(3).episodes(20)) {
    m1.store(encode(e));
    m2.store(encode(e));
  }
  CHECK(m1.full_connectivity() == m2.full_connectivity());
  CHECK(m1.linked(neurons + m1.context_of(0)[0], m1.episodes()[0][0]));
  CHECK_THROWS_AS(context_code(0, 10, 11), std::invalid_argument);
  CHECK_THROWS_AS(episodic_memory(storage_params{10, 11}),
                  std::invalid_argument);
  CHECK_THROWS_AS(m1.context_of(20), std::out_of_range);
}
