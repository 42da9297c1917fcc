#include "neural/memory/planner.hpp"

#include <algorithm>
#include <mutex>
#include <set>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace darwin::neural::memory {

double anticipated_reward(int energy, int reward_row) {
  if (energy < 0 || energy >= failure_reward)
    return 0;
  const double share =
    static_cast<double>(failure_reward - energy) / failure_reward;
  return share / (0.5 * std::max(1, reward_row));
}

namespace {

constexpr int tag_action = 43, tag_body = 46, tag_object = 47;

bool has(const std::vector<int>& sorted, int x) {
  return std::binary_search(sorted.begin(), sorted.end(), x);
}

// Units of `wanted` that episode `k` has, or nothing when none of the
// payload units (columns 0-41) is among them: a cue must carry content,
// not only row tags.
std::vector<int> gate(const std::vector<int>& episode,
                      const std::vector<int>& wanted) {
  std::vector<int> cue;
  bool content = false;
  for (int n : wanted)
    if (has(episode, n)) {
      cue.push_back(n);
      content = content || n % cols < payload_cols;
    }
  if (!content)
    return {};
  std::sort(cue.begin(), cue.end());
  cue.erase(std::unique(cue.begin(), cue.end()), cue.end());
  return cue;
}

// RememberPast's three queries against one stored episode.
std::vector<int> goal_cue(const std::vector<int>& e, const plan_query& q) {
  std::vector<int> want;
  for (int r : rows_tagged(e, {48, 49}, true)) {
    const int a = q.goal_action;
    for (int c : {a, a + actions, a + 2 * actions, 48, 49})
      want.push_back(r * cols + c);
  }
  // A goal cue needs the goal's verb: gate() alone would accept any root
  // goal row of the right place.
  auto cue = gate(e, want);
  bool verb = false;
  for (int n : cue)
    verb = verb || n % cols == q.goal_action;
  if (!verb)
    return {};
  for (int r : rows_tagged(e, {47, 49}, true)) {
    std::vector<int> obj{r * cols + 47, r * cols + 49};
    for (int j : q.goal_object)
      obj.push_back(r * cols + j);
    for (int n : obj)
      if (has(e, n))
        cue.push_back(n);
  }
  std::sort(cue.begin(), cue.end());
  cue.erase(std::unique(cue.begin(), cue.end()), cue.end());
  return cue;
}

std::vector<int> hub_cue(const std::vector<int>& e, const std::vector<int>& hub,
                         int tag) {
  std::vector<int> want;
  for (int r : rows_tagged(e, {tag}, false)) {
    bool hit = false;
    for (int j : hub)
      if (has(e, r * cols + j)) {
        want.push_back(r * cols + j);
        hit = true;
      }
    if (hit)
      for (int t = payload_cols; t < cols; ++t)
        if (has(e, r * cols + t))
          want.push_back(r * cols + t);
  }
  return gate(e, want);
}

bool same_steps(const std::vector<plan_step>& a,
                const std::vector<plan_step>& b) {
  if (a.size() != b.size())
    return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].action != b[i].action || a[i].sub_goal != b[i].sub_goal
        || a[i].objects != b[i].objects)
      return false;
  return true;
}

// |a and b| / |a or b| of two hub codes (units once each).
double jaccard(const std::vector<int>& a, const std::vector<int>& b) {
  std::size_t shared = 0;
  for (int j : a)
    shared += std::count(b.begin(), b.end(), j) > 0;
  const std::size_t all = a.size() + b.size() - shared;
  return all == 0 ? 0.0
                  : static_cast<double>(shared) / static_cast<double>(all);
}

bool in_scene(const std::vector<int>& object,
              const std::vector<std::vector<int>>& scene) {
  for (const auto& s : scene) {
    // An object is in the scene when its hub code overlaps a scene
    // object's code by more than half.
    std::size_t shared = 0;
    for (int j : object)
      shared += std::count(s.begin(), s.end(), j) > 0;
    if (2 * shared > object.size())
      return true;
  }
  return false;
}

// MemComb: A then B; a pair shared at the junction is kept once, and A's
// closing terminate does not interrupt the joined plan.
std::vector<plan_step> join(std::vector<plan_step> a,
                            const std::vector<plan_step>& b, int terminate) {
  while (!a.empty() && a.back().action == terminate && !a.back().sub_goal)
    a.pop_back();
  std::size_t from = 0;
  if (!a.empty() && !b.empty() && a.back().action == b.front().action
      && a.back().objects == b.front().objects)
    from = 1;
  a.insert(a.end(), b.begin() + static_cast<long>(from), b.end());
  return a;
}

} // namespace

namespace {

// The plan part of a sheet read once: each step with the body state written
// after it ({} when none), up to the reward row.
struct step_and_body {
  plan_step s;
  std::vector<int> body;
};

std::vector<step_and_body>
steps_and_bodies(const std::vector<sheet_row>& rows) {
  std::vector<step_and_body> steps;
  for (const auto& row : rows) {
    if (row.kind == row_kind::reward || row.kind == row_kind::user_reward)
      break;
    if ((row.kind == row_kind::action || row.kind == row_kind::sub_goal)
        && !row.payload.empty()) {
      step_and_body o;
      o.s.action = row.payload.at(0);
      o.s.sub_goal = row.kind == row_kind::sub_goal;
      steps.push_back(std::move(o));
    } else if (row.kind == row_kind::object_arg && !steps.empty()) {
      steps.back().s.objects.push_back(row.payload);
    } else if (row.kind == row_kind::body_state && !steps.empty()) {
      steps.back().body = row.payload;
    }
  }
  return steps;
}

} // namespace

std::vector<plan_step> plan_steps(const std::vector<sheet_row>& rows) {
  std::vector<plan_step> out;
  for (auto& x : steps_and_bodies(rows))
    out.push_back(std::move(x.s));
  return out;
}

std::vector<plan_step> straight_path(const std::vector<sheet_row>& rows) {
  const auto steps = steps_and_bodies(rows);
  std::vector<plan_step> out;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    // The last later run of the same step that ended otherwise: this one
    // failed, and what lies between is how it was recovered.
    std::size_t again = i;
    for (std::size_t j = i + 1; j < steps.size(); ++j)
      if (steps[j].s.action == steps[i].s.action
          && steps[j].s.objects == steps[i].s.objects
          && steps[j].s.sub_goal == steps[i].s.sub_goal
          && !steps[i].body.empty() && steps[j].body != steps[i].body)
        again = j;
    i = again;
    out.push_back(steps[i].s);
  }
  return out;
}

namespace {

// The index of the first step whose body state matches `body` (more than
// half of each side's units shared), or steps.size().
template <class Steps>
std::size_t step_reaching(const Steps& steps, const std::vector<int>& body) {
  auto matches = [&](const std::vector<int>& p) {
    std::size_t shared = 0;
    for (int j : p)
      shared += std::count(body.begin(), body.end(), j) > 0;
    return 2 * shared > p.size() && 2 * shared > body.size();
  };
  for (std::size_t i = 0; i < steps.size(); ++i)
    if (!body.empty() && !steps[i].body.empty() && matches(steps[i].body))
      return i;
  return steps.size();
}

} // namespace

std::vector<plan_step> plan_steps_after(const std::vector<sheet_row>& rows,
                                        const std::vector<int>& body) {
  const auto steps = steps_and_bodies(rows);
  std::vector<plan_step> out;
  for (std::size_t j = step_reaching(steps, body) + 1; j < steps.size(); ++j)
    out.push_back(steps[j].s);
  return out;
}

bool recovery_retries(const std::vector<sheet_row>& rows,
                      const std::vector<int>& body) {
  const auto steps = steps_and_bodies(rows);
  const std::size_t i = step_reaching(steps, body);
  if (i + 1 >= steps.size())
    return false;
  const auto &failed = steps[i].s, &next = steps[i + 1].s;
  return failed.action == next.action && failed.sub_goal == next.sub_goal
         && failed.objects == next.objects;
}

namespace {

void check_query(const plan_query& q) {
  if (q.goal_action < 0 || q.goal_action >= actions)
    throw sheet_error("goal action " + std::to_string(q.goal_action)
                      + " is not an action slot 0-11");
  for (const auto* v : {&q.goal_object, &q.body})
    for (int j : *v)
      if (j < 0 || j >= payload_cols)
        throw sheet_error("hub neuron " + std::to_string(j)
                          + " is not a payload column 0-41");
}

// The object-hub neurons of the goal's object and the scene's, once each.
std::vector<int> objects_of(const plan_query& q) {
  std::vector<int> objects = q.goal_object;
  for (const auto& s : q.scene)
    objects.insert(objects.end(), s.begin(), s.end());
  std::sort(objects.begin(), objects.end());
  objects.erase(std::unique(objects.begin(), objects.end()), objects.end());
  return objects;
}

// 1. RememberPast's cues: the goal cues first, then the failure context,
// then the objects; every distinct cue once.
std::vector<std::vector<int>> remember_cues(const episodic_memory& mem,
                                            const plan_query& q,
                                            const std::vector<int>& objects) {
  std::vector<std::vector<int>> cues;
  std::set<std::vector<int>> seen_cue;
  auto add = [&](std::vector<int> c) {
    if (!c.empty() && seen_cue.insert(c).second)
      cues.push_back(std::move(c));
  };
  // Only an episode of the goal's verb can answer the goal, so only those
  // give cues (the gating by episode k's own units of docs/memory_and_hubs.md,
  // Memory).
  std::vector<const std::vector<int>*> own;
  for (const auto& e : mem.episodes())
    for (int r : rows_tagged(e, {48, 49}, true))
      if (has(e, r * cols + q.goal_action))
        own.push_back(&e);
  // The episodes of the goal's own object first, the closest first (units
  // of the goal's object code in their goal-object row), then in the order
  // stored: RememberPast keeps the first max_memories memories, and with
  // hundreds of episodes of one verb those of the goal's object came after
  // the fifteenth (bench_memory at 1000 episodes: 80.5 % right plans).
  auto closeness = [&](const std::vector<int>& e) {
    int best = 0;
    for (int r : rows_tagged(e, {47, 49}, true)) {
      int n = 0;
      for (int j : q.goal_object)
        n += has(e, r * cols + j) ? 1 : 0;
      best = std::max(best, n);
    }
    return best;
  };
  std::vector<std::pair<int, const std::vector<int>*>> ranked;
  ranked.reserve(own.size());
  for (const auto* e : own)
    ranked.emplace_back(-closeness(*e), e);
  std::stable_sort(
    ranked.begin(), ranked.end(),
    [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t k = 0; k < own.size(); ++k)
    own[k] = ranked[k].second;
  for (const auto* e : own)
    add(goal_cue(*e, q));
  if (!q.body.empty())
    for (const auto* e : own)
      add(hub_cue(*e, q.body, tag_body));
  if (!objects.empty())
    for (const auto* e : own)
      add(hub_cue(*e, objects, tag_object));
  return cues;
}

// A recalled sheet read as a memory: its rows, root goal and reward; false
// for a blend with no reading, or one whose single-column rows hold none or
// several columns.
bool read_memory(std::vector<int> sheet, recalled_memory& m) {
  m.sheet = std::move(sheet);
  try {
    m.rows = decode(m.sheet);
  } catch (const sheet_error&) {
    return false;
  }
  for (const auto& row : m.rows)
    if (row.kind != row_kind::body_state && row.kind != row_kind::goal_object
        && row.kind != row_kind::object_arg && row.kind != row_kind::root_goal
        && row.kind != row_kind::sub_goal_state
        && row.kind != row_kind::goal_sub_goal_state && row.payload.size() != 1)
      return false;
  for (const auto& row : m.rows) {
    if (row.kind == row_kind::root_goal && !row.payload.empty())
      m.goal_action = row.payload[0];
    if ((row.kind == row_kind::reward || row.kind == row_kind::user_reward)
        && m.reward < 0 && !row.payload.empty()) {
      m.reward = row.payload[0];
      // The reward row's place on the sheet, not in the decoded list.
      for (int n : m.sheet)
        if (n % cols == (row.kind == row_kind::reward ? 44 : 45)) {
          m.reward_row = n / cols;
          break;
        }
    }
  }
  return true;
}

// 1. RememberPast: every cue through the recall dynamics, the distinct
// readable memories kept (at most p.max_memories) in res.memories.
//
// The recalls are independent (the memory is only read, each thread
// writes its own workspace): the threads of one parallel region take the
// next cue from a shared counter, and whoever finishes a recall takes every
// finished one in the cues' order (under a lock), so the outcome is the
// sequential one; once max_memories are kept no cue is taken any more (at
// most threads - 1 recalls are wasted). One region per plan, not one per
// few cues: where the node's cores are shared, a thread the kernel has set
// aside delays the plan once, at the region's end, not at every barrier.
void remember_past(const episodic_memory& mem,
                   const std::vector<std::vector<int>>& cues,
                   const planner_params& p, plan_workspace& ws,
                   plan_result& res) {
  std::set<std::vector<int>> seen_memory;
  std::vector<std::vector<int>> recalled(cues.size());
  std::vector<char> done(cues.size(), 0);
  std::size_t taken = 0;    // cues handed out (under the lock)
  std::size_t consumed = 0; // cues taken in order (under the lock)
  bool enough = static_cast<int>(res.memories.size()) >= p.max_memories;
  // Under the lock: the finished recalls at the front, in order.
  auto consume = [&] {
    while (!enough && consumed < cues.size() && done[consumed]) {
      ++res.cues;
      auto got = std::move(recalled[consumed++]);
      if (got.empty() || !seen_memory.insert(got).second)
        continue;
      recalled_memory m;
      if (!read_memory(std::move(got), m))
        continue;
      ++res.recalls;
      res.memories.push_back(std::move(m));
      enough = static_cast<int>(res.memories.size()) >= p.max_memories;
    }
  };
#ifdef _OPENMP
  const int threads =
    std::max(1, std::min(p.threads > 0 ? p.threads : omp_get_max_threads(),
                         static_cast<int>(cues.size())));
#else
  const int threads = 1;
#endif
  if (ws.recalls.size() < static_cast<std::size_t>(threads))
    ws.recalls.resize(static_cast<std::size_t>(threads));
  std::mutex lock;
  // Cues come from stored sheets: recall has nothing to throw for them.
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
#ifdef _OPENMP
    auto& mine = ws.recalls[static_cast<std::size_t>(omp_get_thread_num())];
#else
    auto& mine = ws.recalls[0];
#endif
    for (;;) {
      std::size_t k = 0;
      {
        std::lock_guard<std::mutex> hold(lock);
        if (enough || taken == cues.size())
          break;
        k = taken++;
      }
      auto active = mem.recall(cues[k], mine, p.recall).active;
      std::lock_guard<std::mutex> hold(lock);
      recalled[k] = std::move(active);
      done[k] = 1;
      consume();
    }
  }
}

// 3. TDMemCompBodyHub: after a failure, among the candidates whose plan was
// not sent yet, those that met the failure's body state, then the least
// energy.
void least_energy_plan(std::vector<recalled_memory*> cand, const plan_query& q,
                       plan_result& res) {
  std::vector<std::vector<plan_step>> sent;
  for (const auto& s : q.already_sent) {
    try {
      sent.push_back(plan_steps(decode(s)));
    } catch (const sheet_error&) {
    }
  }
  // A memory already sent is tried again once when it knows the failure's
  // body state: its straight path was sent, its recovery was not; one
  // whose recovery is a retry of the failed step, each time the failure
  // recurs (the goal's budget of new plans bounds it).
  cand.erase(std::remove_if(cand.begin(), cand.end(),
                            [&](recalled_memory* m) {
                              auto st = plan_steps(m->rows);
                              int times = 0;
                              for (const auto& s : sent)
                                times += same_steps(s, st);
                              if (times == 0)
                                return false;
                              if (plan_steps_after(m->rows, q.body).empty())
                                return true;
                              return times > 1
                                     && !recovery_retries(m->rows, q.body);
                            }),
             cand.end());
  if (cand.empty()) {
    res.why = "no memory of this goal covers the failure context beyond "
              "what was already tried";
    return;
  }
  // The memories that met the failure's body state first (the body hub's
  // winners: they know what to do from there), then the least energy.
  std::vector<char> knows(cand.size());
  for (std::size_t i = 0; i < cand.size(); ++i)
    knows[i] = !plan_steps_after(cand[i]->rows, q.body).empty();
  std::size_t bi = 0;
  for (std::size_t i = 1; i < cand.size(); ++i) {
    const auto *a = cand[i], *b = cand[bi];
    if (knows[i] != knows[bi]    ? knows[i] > knows[bi]
        : a->reward != b->reward ? a->reward < b->reward
                                 : a->reward_row < b->reward_row)
      bi = i;
  }
  auto best = cand[bi];
  res.found = true;
  res.reward = best->reward;
  res.sources = {best->sheet};
  res.why = "failure context recalled a memory with reward "
            + std::to_string(best->reward);
  // The robot is where the memory was when it reached the failure's body
  // state: the plan goes on from there (manual 7.5: what it did next).
  // A memory that never met this failure gives its straight path: not the
  // failures it recovered from elsewhere.
  res.steps = plan_steps_after(best->rows, q.body);
  if (res.steps.empty())
    res.steps = straight_path(best->rows);
  else if (res.steps.size() < plan_steps(best->rows).size())
    res.why += ", going on after the body state it reached there";
}

// TDMemCompHub's sweeps over the top-down object-hub activity ht (one row
// per candidate): each row inhibited by the others where they share a
// neuron, the activity below p.floor zeroed, the rest scaled to a maximum
// of 1.
void compete(std::vector<std::vector<double>>& ht, const planner_params& p) {
  const std::size_t n = ht.size();
  for (int sweep = 0; sweep < p.sweeps; ++sweep) {
    std::vector<double> sums(n);
    for (std::size_t s = 0; s < n; ++s)
      for (double x : ht[s])
        sums[s] += x;
    auto next = ht;
    for (std::size_t r = 0; r < n; ++r)
      for (std::size_t s = 0; s < n; ++s)
        if (s != r)
          for (std::size_t j = 0; j < ht[r].size(); ++j)
            next[r][j] -= p.rate * ht[r][j] * ht[s][j] * sums[s];
    double mx = 0;
    for (auto& h : next)
      for (double& x : h) {
        if (x < p.floor)
          x = 0;
        mx = std::max(mx, x);
      }
    if (mx > 0)
      for (auto& h : next)
        for (double& x : h)
          x /= mx;
    ht = std::move(next);
  }
}

// 2. TDMemCompHub: the candidates' top-down object-hub activity, weighed by
// the reward each anticipates (anticipated_reward, schemas.hpp), competing for
// the hub; the winners (indices into cand, best first, at most two), each
// candidate's value set.
std::vector<std::size_t> hub_winners(const std::vector<recalled_memory*>& cand,
                                     const std::vector<int>& objects,
                                     const std::vector<int>& goal_object,
                                     const planner_params& p,
                                     plan_result& res) {
  const std::size_t n = cand.size();
  std::vector<std::vector<double>> ht(n, std::vector<double>(payload_cols));
  for (std::size_t r = 0; r < n; ++r) {
    auto& m = *cand[r];
    const double nom = anticipated_reward(m.reward, m.reward_row);
    for (int row : rows_tagged(m.sheet, {tag_object}, false))
      for (int j = 0; j < payload_cols; ++j)
        if (has(m.sheet, row * cols + j) && has(objects, j))
          ht[r][static_cast<std::size_t>(j)] += nom;
    m.value = nom; // until the competition says more
  }
  bool any = false;
  for (auto& h : ht)
    for (double x : h)
      any = any || x > 0;
  std::vector<std::size_t> winners;
  if (any) {
    compete(ht, p);
    for (std::size_t r = 0; r < n; ++r) {
      double sum = 0;
      for (double x : ht[r])
        sum += x;
      cand[r]->value = sum;
      if (sum > p.win)
        winners.push_back(r);
    }
  }
  // The goal's own memories: those whose goal-object row is the goal's
  // object (the closest match, Jaccard >= 0.5: object codes share units, so
  // more than half is not enough). The one anticipating the most reward
  // leads, whatever the rivals that share its objects in the hub (more of
  // them are recalled as memory fills). The others may still join as a
  // second chunk. See docs/memory_and_hubs.md, Plans at scale.
  std::size_t own = n;
  double own_match = 0.5, own_nom = -1;
  for (std::size_t r = 0; r < n; ++r) {
    double match = 0;
    for (const auto& row : cand[r]->rows)
      if (row.kind == row_kind::goal_object)
        match = std::max(match, jaccard(row.payload, goal_object));
    const auto& m = *cand[r];
    const double nom = anticipated_reward(m.reward, m.reward_row);
    if (match > own_match + 1e-9
        || (match >= own_match - 1e-9 && own < n && nom > own_nom)
        || (match >= own_match - 1e-9 && own == n)) {
      own = r;
      own_match = match;
      own_nom = nom;
    }
  }
  if (own < n && !goal_object.empty()) {
    winners.erase(std::remove(winners.begin(), winners.end(), own),
                  winners.end());
    std::sort(winners.begin(), winners.end(),
              [&](std::size_t a, std::size_t b) {
                return cand[a]->value > cand[b]->value;
              });
    winners.insert(winners.begin(), own);
  } else if (winners.empty()) {
    // No memory speaks of these objects: the verb's own schema, the most
    // anticipated reward, is the plan (the basic reach serves any object).
    std::size_t best = 0;
    for (std::size_t r = 1; r < n; ++r)
      if (cand[r]->value > cand[best]->value)
        best = r;
    winners = {best};
    res.why = "no memory of these objects; the goal's best schema";
  } else
    std::sort(winners.begin(), winners.end(),
              [&](std::size_t a, std::size_t b) {
                return cand[a]->value > cand[b]->value;
              });
  if (winners.size() > 2)
    winners.resize(2);
  // A second winner is a chunk to join only when it brings objects the
  // first one does not act on; otherwise it is a rival plan for the same
  // thing, and it lost.
  if (winners.size() == 2) {
    auto first = plan_steps(cand[winners[0]]->rows);
    auto second = plan_steps(cand[winners[1]]->rows);
    bool adds = false;
    for (const auto& s2 : second)
      for (const auto& o2 : s2.objects) {
        bool known = false;
        for (const auto& s1 : first)
          for (const auto& o1 : s1.objects)
            known = known || o1 == o2;
        adds = adds || !known;
      }
    if (!adds)
      winners.resize(1);
  }
  return winners;
}

// 4. FindOverlap / MemComb: the pairs whose objects are in the scene, the
// winning chunks joined, an exploration row per uncovered scene object.
void combine(const std::vector<recalled_memory*>& cand,
             const std::vector<std::size_t>& winners, const plan_query& q,
             const planner_params& p, plan_result& res) {
  const int terminate = 6;
  std::vector<plan_step> steps;
  // A plan acts when it holds a step other than terminate and looking.
  auto acts = [&](const std::vector<plan_step>& st) {
    for (const auto& s : st)
      if (s.action != terminate && s.action != p.explore_action)
        return true;
    return false;
  };
  for (std::size_t w : winners) {
    auto st = straight_path(cand[w]->rows);
    auto kept = st;
    if (!q.scene.empty())
      kept.erase(std::remove_if(kept.begin(), kept.end(),
                                [&](const plan_step& s) {
                                  for (const auto& o : s.objects)
                                    if (!in_scene(o, q.scene))
                                      return true;
                                  return false;
                                }),
                 kept.end());
    // The scene never empties a memory's plan: when none of its steps but
    // looks acts on what is there, they are all kept, and the first one's
    // missing
    // object fails its binding on the robot (a failed search), from which
    // the goal recovers or explores, rather than being "done" at once.
    if (acts(kept) || !acts(st))
      st = std::move(kept);
    steps = steps.empty() ? st : join(steps, st, terminate);
    res.sources.push_back(cand[w]->sheet);
  }
  bool has_objects = false;
  for (const auto& s : steps)
    has_objects = has_objects || !s.objects.empty();
  if (has_objects)
    for (const auto& o : q.scene) {
      bool covered = false;
      for (const auto& s : steps)
        for (const auto& so : s.objects)
          covered = covered || in_scene(so, {o});
      if (!covered) {
        plan_step x;
        x.action = p.explore_action;
        x.objects = {o};
        x.exploration = true;
        steps.insert(steps.end() - (steps.back().action == terminate ? 1 : 0),
                     x);
      }
    }
  if (steps.empty()) {
    res.why = "the recalled plans act on objects not in the scene";
    return;
  }
  res.found = true;
  res.steps = std::move(steps);
  res.reward = cand[winners.front()]->reward;
  if (res.why.empty())
    res.why = winners.size() == 1 ? "one memory won the object hub"
                                  : "two memories won and were joined";
}

} // namespace

plan_result make_plan(const episodic_memory& mem, const plan_query& q,
                      const planner_params& p, plan_workspace& ws) {
  check_query(q);
  const std::vector<int> objects = objects_of(q);
  plan_result res;
  remember_past(mem, remember_cues(mem, q, objects), p, ws, res);
  // Only memories of this goal's verb with a readable plan can answer it.
  std::vector<recalled_memory*> cand;
  for (auto& m : res.memories)
    if (m.goal_action == q.goal_action && m.reward >= 0
        && !plan_steps(m.rows).empty())
      cand.push_back(&m);
  if (!q.body.empty()) { // a failure: replan
    least_energy_plan(std::move(cand), q, res);
    return res;
  }
  if (cand.empty()) {
    res.why = "no memory of this goal was recalled";
    return res;
  }
  combine(cand, hub_winners(cand, objects, q.goal_object, p, res), q, p, res);
  return res;
}

plan_result make_plan(const episodic_memory& mem, const plan_query& q,
                      const planner_params& p) {
  plan_workspace ws;
  return make_plan(mem, q, p, ws);
}

} // namespace darwin::neural::memory
