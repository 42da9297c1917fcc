/// @file
/// The episodic-memory capacity benchmark (issue: episodic memory). For P
/// stored episodes shaped like real ones (see neural/memory/synthetic.hpp:
/// goal rows, action and body rows, terminate, reward; 1.5-5 % of the sheet
/// active), every stored episode is recalled from
///   - a 2-row cue: its root-goal row and its goal-object row;
///   - a 1-row cue: its goal-object row (only episodes whose goal-object row
///     no other stored episode shares at that place: a shared cue has no
///     single right answer);
/// and compared with the stored sheet: exact (no missing, no false unit),
/// mean missing and false units, time per recall, and for the event-driven
/// recall its mean evaluations of inactive units and largest active set. Side
/// by side in the same run, on the same cues: the memory with its context units
/// (the default storage), the sheet alone (the original's storage, recalled by
/// the same event-driven code) and the original's dense loop on the sheet alone
/// (500 Euler steps of the full 1000 x 1000 product, readout V > 0). The
/// event-driven recalls run the fastest kernels this CPU has (--kernels
/// chooses); on a CPU with AVX-512 the memory with context units is
/// recalled with the AVX2 kernels too, side by side. The event-driven
/// passes over the cues (one method, one kind of cue each) run in turn,
/// --passes rounds (3): the time per recall is the fastest pass's, beside
/// the median pass's (the machine's speed changes from second to second);
/// the dense loop runs once.
///
///   build-bench/tests/bench/bench_memory [--dense-max P] [--seed S]
///       [--context-units H] [--context-per-episode K] [--steps K]
///       [--alpha A] [--beta B] [--dt DT] [--rest U]
///       [--kernels portable|avx2|avx512] [--passes N] [--plans-only]
///       [--sizes P,P,...] [--shared-cores [--rounds N]]
///
/// --shared-cores: at 235 episodes only, the plan requests with one
/// recall thread and with one per core, on an idle machine and with one
/// or two other threads of this process spinning (services busy on the
/// node's cores), the six in turn for --rounds rounds (5): mean, median
/// and max per plan request of each, over every round.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "neural/memory/episodic_memory.hpp"
#include "neural/memory/planner.hpp"
#include "neural/memory/synthetic.hpp"

using namespace darwin::neural::memory;

namespace {

using clock_type = std::chrono::steady_clock;

// The original's RetrievalfromCue: dense u and V, the full product T V at
// every step, readout V > 0.
std::vector<int> dense_recall(const Eigen::MatrixXf& T,
                              const std::vector<int>& cue,
                              const recall_params& p) {
  Eigen::VectorXf u = Eigen::VectorXf::Zero(neurons);
  for (int n : cue)
    u[n] = 1;
  Eigen::VectorXf V = u;
  const auto dt = static_cast<float>(p.dt);
  const auto leak = static_cast<float>(p.lambda);
  for (int k = 0; k < p.steps; ++k) {
    const float inh =
      std::max(0.0f, static_cast<float>(-p.alpha + p.beta * V.sum()));
    u += dt * (T * V - leak * u - Eigen::VectorXf::Constant(neurons, inh));
    V = u.cwiseMax(0.0f);
  }
  std::vector<int> out;
  for (int i = 0; i < neurons; ++i)
    if (V[i] > 0)
      out.push_back(i);
  return out;
}

struct tally {
  int recalls = 0, exact = 0;
  long missing = 0, extra = 0;
  double seconds = 0;
  double median_seconds = -1; // of the passes, when there were several
  void add(const std::vector<int>& want, const std::vector<int>& got,
           double s) {
    std::vector<int> miss, more;
    std::set_difference(want.begin(), want.end(), got.begin(), got.end(),
                        std::back_inserter(miss));
    std::set_difference(got.begin(), got.end(), want.begin(), want.end(),
                        std::back_inserter(more));
    ++recalls;
    exact += miss.empty() && more.empty();
    missing += static_cast<long>(miss.size());
    extra += static_cast<long>(more.size());
    seconds += s;
  }
  // The event-driven recall's diagnostics (recall_result), summed.
  long evaluations = 0, most_active = 0;
  bool event_driven = false;
  void print(const char* what, int P) const {
    if (recalls == 0) {
      std::printf("| %3d | %-22s |    - |       - |     - |     - |        - "
                  "|      - |       - |    - |\n",
                  P, what);
      return;
    }
    std::printf("| %3d | %-22s | %4d | %6.1f %% | %5.2f | %5.2f | %8.3f |", P,
                what, recalls, 100.0 * exact / recalls,
                static_cast<double>(missing) / recalls,
                static_cast<double>(extra) / recalls, 1e3 * seconds / recalls);
    if (median_seconds >= 0)
      std::printf(" %6.3f |", 1e3 * median_seconds / recalls);
    else
      std::printf("      - |");
    if (event_driven)
      std::printf(" %7.0f | %4.0f |\n",
                  static_cast<double>(evaluations) / recalls,
                  static_cast<double>(most_active) / recalls);
    else
      std::printf("       - |    - |\n");
  }
};

template <class F>
double timed(F&& f) {
  auto t0 = clock_type::now();
  f();
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

struct options {
  int dense_max = 1 << 30;
  unsigned seed = 7;
  bool chosen = false; // --kernels given
  int passes = 3;
  bool plans_only = false; // --plans-only: the plan requests alone
  std::vector<int> sizes{10, 25, 50, 100, 150, 235, 300, 400, 500};
  bool shared_cores = false; // --shared-cores
  int rounds = 5;            // of --shared-cores
  recall_params params;
  storage_params storage;
};

// The command line; false (after the usage) for anything else.
bool parse(int argc, char** argv, options& o) {
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--dense-max") && i + 1 < argc)
      o.dense_max = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--steps") && i + 1 < argc)
      o.params.steps = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--alpha") && i + 1 < argc)
      o.params.alpha = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--beta") && i + 1 < argc)
      o.params.beta = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--dt") && i + 1 < argc)
      o.params.dt = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--context-units") && i + 1 < argc)
      o.storage.context_units = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--context-per-episode") && i + 1 < argc)
      o.storage.context_per_episode = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--rest") && i + 1 < argc)
      o.params.context_rest = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc)
      o.seed = static_cast<unsigned>(std::stoul(argv[++i]));
    else if (!std::strcmp(argv[i], "--passes") && i + 1 < argc)
      o.passes = std::max(1, std::stoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--plans-only"))
      o.plans_only = true;
    else if (!std::strcmp(argv[i], "--sizes") && i + 1 < argc) {
      o.sizes.clear();
      for (const char* p = argv[++i]; *p != 0;) {
        char* end = nullptr;
        const long v = std::strtol(p, &end, 10);
        if (end == p || v < 1 || v > 100000) {
          std::fprintf(stderr, "bench_memory: --sizes wants episode counts "
                               "such as 500,1000\n");
          return false;
        }
        o.sizes.push_back(static_cast<int>(v));
        p = *end == ',' ? end + 1 : end;
      }
    } else if (!std::strcmp(argv[i], "--shared-cores"))
      o.shared_cores = true;
    else if (!std::strcmp(argv[i], "--rounds") && i + 1 < argc)
      o.rounds = std::max(1, std::stoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--kernels") && i + 1 < argc) {
      try {
        use_recall_kernels(recall_kernels_named(argv[++i]));
      } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "bench_memory: %s\n", e.what());
        return false;
      }
      o.chosen = true;
    } else {
      std::fprintf(
        stderr, "usage: bench_memory [--dense-max P] [--seed S] "
                "[--context-units H] [--context-per-episode K] [--steps K] "
                "[--alpha A] [--beta B] [--dt DT] [--rest U] "
                "[--kernels portable|avx2|avx512] [--passes N] [--plans-only] "
                "[--sizes P,P,...] [--shared-cores [--rounds N]]\n");
      return false;
    }
  }
  return true;
}

using cue_list = std::vector<std::pair<std::size_t, std::vector<int>>>;

// Every episode's goal rows (two), and its goal-object row (one) when no
// other episode has the same one: (episode, cue).
void cues_of(const episodic_memory& mem, cue_list& two, cue_list& one) {
  const auto& episodes = mem.episodes();
  for (std::size_t k = 0; k < episodes.size(); ++k) {
    const auto& want = episodes[k];
    two.emplace_back(k, goal_rows(want));
    auto cue1 = goal_object_row(want);
    bool shared = false;
    for (std::size_t o = 0; o < episodes.size() && !shared; ++o)
      shared = o != k && goal_object_row(episodes[o]) == cue1;
    if (!shared)
      one.emplace_back(k, cue1);
  }
}

// One method and kind of cue, timed pass by pass.
struct job {
  tally* t;
  const episodic_memory* m;
  const cue_list* of;
  recall_kernels with;
  std::vector<double> took; // per pass
};

// Each method and kind of cue in a pass of its own, as recalls come in a
// plan request (one memory, one after the other): interleaved, each
// memory's recalls would find the other's state in the caches. The passes
// of every method in turn, `passes` rounds: the fastest and the median of
// a method's passes come from different moments. Outcomes are compared
// with the stored episodes of `stored`.
void run_passes(std::vector<job>& jobs, const episodic_memory& stored,
                const options& o, recall_kernels kernels) {
  recall_workspace ws; // one, as a memory service's plans have
  for (int n = 0; n < o.passes; ++n)
    for (job& j : jobs) {
      use_recall_kernels(j.with);
      double s = 0;
      for (const auto& [k, cue] : *j.of) {
        recall_result r;
        s += timed([&] { r = j.m->recall(cue, ws, o.params); });
        if (n == 0) { // the outcomes are the same in every pass
          j.t->add(stored.episodes()[k], r.active, 0);
          j.t->evaluations += r.evaluations;
          j.t->most_active += r.most_active;
        }
      }
      j.took.push_back(s);
    }
  use_recall_kernels(kernels);
  for (job& j : jobs) {
    j.t->event_driven = true;
    std::sort(j.took.begin(), j.took.end());
    j.t->seconds = j.took.front();
    if (o.passes > 1)
      j.t->median_seconds = j.took[j.took.size() / 2];
  }
}

// No recall that reads only T can return an episode exactly when some unit
// outside it is connected to every unit of it (a stored clique that is not
// maximal): the share of episodes without such a unit bounds every method
// from above.
double ceiling(const episodic_memory& m) {
  int maximal = 0;
  for (std::size_t k = 0; k < m.episodes().size(); ++k) {
    std::vector<int> e = m.episodes()[k];
    for (int c :
         m.storage().context_units > 0 ? m.context_of(k) : std::vector<int>{})
      e.push_back(neurons + c);
    bool outsider = false;
    for (int x = 0; x < m.units() && !outsider; ++x) {
      if (std::find(e.begin(), e.end(), x) != e.end())
        continue;
      outsider =
        std::all_of(e.begin(), e.end(), [&](int j) { return m.linked(x, j); });
    }
    maximal += !outsider;
  }
  return 100.0 * maximal / static_cast<double>(m.episodes().size());
}

// Plan requests: the goal of every 5th stored episode, its object in the
// scene; the plan is right when it is the best stored plan for that verb
// and object. One workspace for all, as a memory service has.
void plan_requests(const std::vector<std::vector<sheet_row>>& episodes,
                   const episodic_memory& mem, int P) {
  int plans = 0, right = 0, cues = 0;
  double plan_s = 0, worst = 0;
  plan_workspace ws;
  for (std::size_t k = 0; k < episodes.size(); k += 5) {
    const plan_query q = goal_query(episodes[k]);
    plan_result r;
    double s = timed([&] { r = make_plan(mem, q, {}, ws); });
    ++plans;
    plan_s += s;
    worst = std::max(worst, s);
    cues += r.cues;
    const std::vector<plan_step> best =
      best_stored_plan(episodes, q.goal_action, q.goal_object);
    bool same = r.found && r.steps.size() == best.size();
    for (std::size_t i = 0; same && i < best.size(); ++i)
      same = r.steps[i].action == best[i].action;
    right += same;
  }
  std::printf("| %3d | plan requests          | %4d | %6.1f %% right | "
              "%.1f cues | mean %.1f ms, max %.1f ms |\n",
              P, plans, 100.0 * right / plans,
              static_cast<double>(cues) / plans, 1e3 * plan_s / plans,
              1e3 * worst);
}

// The table's rows for P stored episodes.
void bench_size(int P, const options& o, recall_kernels kernels, bool both) {
  synthetic_world world(o.seed);
  auto episodes = world.episodes(P);
  episodic_memory mem(o.storage), sheet(storage_params{0, 0});
  double active = 0;
  for (auto& e : episodes) {
    mem.store(encode(e));
    sheet.store(encode(e));
    active += static_cast<double>(mem.episodes().back().size());
  }
  const Eigen::MatrixXf sheet_T = sheet.connectivity();
  tally two, one, two_sheet, one_sheet, dense_two, two_avx2, one_avx2;
  cue_list cues_two, cues_one;
  cues_of(mem, cues_two, cues_one);
  std::vector<job> jobs = {{&two, &mem, &cues_two, kernels, {}},
                           {&two_sheet, &sheet, &cues_two, kernels, {}},
                           {&one, &mem, &cues_one, kernels, {}},
                           {&one_sheet, &sheet, &cues_one, kernels, {}}};
  if (both) {
    jobs.push_back({&two_avx2, &mem, &cues_two, recall_kernels::avx2, {}});
    jobs.push_back({&one_avx2, &mem, &cues_one, recall_kernels::avx2, {}});
  }
  run_passes(jobs, mem, o, kernels);
  // The dense loop on the same 2-row cues (its 4 MB product evicts
  // everything else from the caches).
  for (const auto& [k, cue] : cues_two) {
    if (P > o.dense_max)
      break;
    std::vector<int> got;
    dense_two.add(mem.episodes()[k], got,
                  timed([&] { got = dense_recall(sheet_T, cue, o.params); }));
  }
  std::printf("| %3d | %-22s |      | %.1f units active, sheet's T %.1f %% "
              "ones; ceiling: sheet alone %.1f %%, with context %.1f %% |\n",
              P, "stored", active / P, 100 * mem.density(), ceiling(sheet),
              ceiling(mem));
  two.print("2-row, context", P);
  if (both)
    two_avx2.print("2-row, context, avx2", P);
  two_sheet.print("2-row, sheet alone", P);
  dense_two.print("2-row, dense original", P);
  one.print("1-row, context", P);
  if (both)
    one_avx2.print("1-row, context, avx2", P);
  one_sheet.print("1-row, sheet alone", P);
  plan_requests(episodes, mem, P);
}

// --shared-cores: the plan requests of plan_requests at P = 235 with 1 and
// with every core's recall thread, idle and beside 1 or 2 spinning threads,
// in turn (one round: the six once each), timed per plan request.
void shared_cores(const options& o) {
  constexpr int P = 235;
  synthetic_world world(o.seed);
  const auto episodes = world.episodes(P);
  episodic_memory mem(o.storage);
  for (const auto& e : episodes)
    mem.store(encode(e));
#ifdef _OPENMP
  const int cores = omp_get_max_threads();
#else
  const int cores = 1;
#endif
  struct variant {
    int threads;
    int busy; // spinning threads beside the plans
    std::vector<double> ms;
  };
  std::vector<variant> vs;
  for (int busy : {0, 1, 2})
    for (int threads : {1, cores})
      vs.push_back({threads, busy, {}});
  plan_workspace ws;
  for (int round = 0; round < o.rounds; ++round)
    for (variant& v : vs) {
      std::atomic<bool> stop{false};
      std::vector<std::thread> spinners;
      for (int i = 0; i < v.busy; ++i)
        spinners.emplace_back([&stop] {
          volatile unsigned long x = 0;
          while (!stop.load(std::memory_order_relaxed))
            x = x + 1;
        });
      planner_params p; // threads 0: OpenMP's count, set here
#ifdef _OPENMP
      omp_set_num_threads(v.threads);
#endif
      for (std::size_t k = 0; k < episodes.size(); k += 5) {
        const plan_query q = goal_query(episodes[k]);
        v.ms.push_back(1e3 * timed([&] { make_plan(mem, q, p, ws); }));
      }
      stop = true;
      for (auto& t : spinners)
        t.join();
    }
  std::printf(
    "plan requests at P = %d, %d rounds of %zu each, the variants "
    "in turn (%d cores)\n\n| recall threads | threads spinning "
    "beside | mean ms | median ms | max ms |\n|---|---|---|---|---|\n",
    P, o.rounds, vs[0].ms.size() / static_cast<std::size_t>(o.rounds), cores);
  for (variant& v : vs) {
    double sum = 0;
    for (double m : v.ms)
      sum += m;
    std::sort(v.ms.begin(), v.ms.end());
    std::printf("| %d | %d | %.1f | %.1f | %.1f |\n", v.threads, v.busy,
                sum / static_cast<double>(v.ms.size()), v.ms[v.ms.size() / 2],
                v.ms.back());
  }
}

} // namespace

int main(int argc, char** argv) {
  options o;
  if (!parse(argc, argv, o))
    return 2;
  // Without --kernels on a CPU with AVX-512: the AVX2 kernels side by side.
  const recall_kernels kernels = recall_kernels_in_use();
  const bool both = !o.chosen && kernels == recall_kernels::avx512;
  if (o.shared_cores) {
    shared_cores(o);
    return 0;
  }
  std::printf("recall: alpha %g beta %g dt %g lambda %g steps %d; context: %d "
              "units, %d per episode, alpha %g beta %g rest %g; seed %u; "
              "kernels %s%s\n\n",
              o.params.alpha, o.params.beta, o.params.dt, o.params.lambda,
              o.params.steps, o.storage.context_units,
              o.storage.context_per_episode, o.params.context_alpha,
              o.params.context_beta, o.params.context_rest, o.seed,
              to_string(kernels), both ? " (and avx2)" : "");
  std::printf("|   P | cue / method           |    n |   exact | miss  | false "
              "| ms/recall, best pass | median pass | evals | most active |\n"
              "|---|---|---|---|---|---|---|---|---|---|\n");
  for (int P : o.sizes) {
    if (o.plans_only) { // the same worlds, the plan requests alone
      synthetic_world world(o.seed);
      const auto episodes = world.episodes(P);
      episodic_memory mem(o.storage);
      for (const auto& e : episodes)
        mem.store(encode(e));
      plan_requests(episodes, mem, P);
      continue;
    }
    bench_size(P, o, kernels, both);
  }
}
