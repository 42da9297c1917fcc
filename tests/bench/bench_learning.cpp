/// @file
/// The learning benchmark (issue: cumulative learning; docs/observer.md,
/// Learning): a seeded curriculum of goals (rea fuse, rea stan, grsp fuse,
/// push fuse, asm comf) over perturbed fuse-box scenes with faults (the
/// goal's object missing; the fuse just beyond the grasp's reach; grasps
/// that slip), starting from the reach-only memory, on a whole node (every
/// service of the cell, the observer, memory and the hubs, in a process of
/// its own). The user is a scripted oracle: at the observer's prompt it
/// fixes the scene (puts the missing object back, moves the fuse back into
/// reach) and types 1; a goal memory knows nothing of (asm comf at first)
/// it teaches once, as NewAsm would, and runs again. Three runs side by
/// side, on the same curriculum:
///   learning  - goals that explored store their experience;
///   baseline  - storing off (darwin.observer.learn=false);
///   restarted - as learning, with the node's process stopped after half
///               the goals and started again on the same memory directory.
/// Per block of goals: goals completed (an asm only when the simulator says
/// the fuse went in), exploration calls (no relevant memory after a
/// failure), help requests (prompts, asked by memory or by exploring),
/// episodes stored, and the plan request's time (mean of 5 requests for asm
/// comf on the block's memory, through the memory actor). Then, per
/// failure kind (the body state a failed step wrote), how later failures of
/// that kind were answered once one had been resolved: by memory's plan or
/// by exploring. A kind is the goal's verb and that body state (memory
/// answers a goal from the memories of its own verb).
///
///   build-bench/tests/bench/bench_learning [--goals N] [--block B]
///     [--seed S] [--slip PERCENT] [--explore propose|help]
///     [--csv FILE] [--plot FILE.png]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sys/wait.h>

#include <caf/actor_system.hpp>
#include <caf/scoped_actor.hpp>
#include <caf/send.hpp>

#include "actors/memory.hpp"
#include "actors/node.hpp"
#include "actors/observer.hpp"
#include "actors/pmp.hpp"
#include "actors/world.hpp"
#include "io/hubs/vocabulary_file.hpp"
#include "io/observer/teaching.hpp"
#include "io/world/world.hpp"
#include "messages/errc.hpp"
#include "messages/registry.hpp"
#include "neural/memory/sheet.hpp"

using namespace darwin;

namespace {

// -- the curriculum -----------------------------------------------------------

enum class fault { none, missing, out_of_reach };

struct goal_spec {
  std::string verb, noun;
  uint32_t scene = 1; ///< the fuse_box perturbation seed
  fault f = fault::none;
  double x = 0, y = 0; ///< out_of_reach: where the fuse is put, m
};

// The object a goal's fault acts on.
std::string faulty_id(const goal_spec& g) {
  return g.noun == "stan" ? "stan#1" : "fuse#1";
}

std::vector<goal_spec> curriculum(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const std::pair<const char*, const char*> goals[] = {{"rea", "fuse"},
                                                       {"rea", "stan"},
                                                       {"grsp", "fuse"},
                                                       {"push", "fuse"},
                                                       {"asm", "comf"}};
  const double share[] = {0.2, 0.15, 0.25, 0.15, 0.25};
  std::vector<goal_spec> out;
  for (int i = 0; i < n; ++i) {
    double r = u(rng), acc = 0;
    std::size_t k = 0;
    for (; k + 1 < std::size(share); ++k)
      if (r < (acc += share[k]))
        break;
    goal_spec g{goals[k].first, goals[k].second};
    g.scene = static_cast<uint32_t>(1 + rng() % 1000);
    const bool grasps = g.verb == "grsp" || g.verb == "asm";
    const double f = u(rng);
    if (f < 0.25)
      g.f = fault::missing;
    else if (grasps && f < 0.45) {
      g.f = fault::out_of_reach;
      g.x = 0.955 + 0.02 * u(rng); // the task box ends at 0.95 m
      g.y = -0.05 + 0.25 * u(rng);
    }
    out.push_back(g);
  }
  return out;
}

// -- one goal on a node -------------------------------------------------------

struct failure_event {
  std::string kind;   ///< the body state's name ("search_fail")
  std::string answer; ///< "memory" (a new plan), "explore", "end"
};

struct goal_result {
  bool done = false, completed = false, taught = false;
  int explorations = 0, prompts = 0, stored = 0;
  std::vector<failure_event> failures;
  std::string why; ///< why it failed
};

struct node_run {
  caf::actor_system& sys;
  node_handles node;
  caf::scoped_actor self;
  std::map<std::vector<uint16_t>, std::string> body_names;
  int teach_count = 0;

  node_run(caf::actor_system& s, const node_context_ptr& ctx)
    : sys(s)
    , node(start_node(s, ctx,
                      {"world", "vision", "opc", "pmp", "robot_io", "grasp",
                       "align", "memory", "hubs", "observer"}))
    , self(s) {
    const auto v = io::load_vocabulary(io::default_vocabulary_path());
    for (const auto& b : v.body)
      body_names[{b.units.begin(), b.units.end()}] = b.name;
  }
  ~node_run() {
    self->monitor(node.root);
    caf::anon_send_exit(node.root, caf::exit_reason::user_shutdown);
    self->receive([](caf::down_msg&) {},
                  caf::after(std::chrono::seconds(30)) >> [] {});
  }

  template <class Handle>
  Handle find(const std::string& name) {
    for (int i = 0; i < 1000; ++i) {
      caf::actor a;
      self
        ->request(node.directory, std::chrono::seconds(5), lookup_atom::value,
                  name)
        .receive([&](caf::actor& x) { a = x; }, [](caf::error&) {});
      if (a)
        return caf::actor_cast<Handle>(a);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    throw std::runtime_error("service " + name + " did not start");
  }

  template <class T, class Handle, class... Ts>
  T ask(const Handle& h, Ts&&... xs) {
    T out{};
    std::string err;
    self->request(h, std::chrono::seconds(60), std::forward<Ts>(xs)...)
      .receive([&](T& x) { out = std::move(x); },
               [&](caf::error& e) { err = describe(e); });
    if (!err.empty())
      throw std::runtime_error(err);
    return out;
  }

  void world_put(const io::world_object& o) {
    const auto& t = o.pose;
    const double yaw = std::atan2(t.linear()(1, 0), t.linear()(0, 0));
    ask<std::string>(find<world_actor>("world"), put_atom::value, o.kind,
                     t.translation().x(), t.translation().y(), yaw);
  }

  // Loads the goal's scene and puts its fault in.
  void set_scene(const goal_spec& g) {
    auto world = find<world_actor>("world");
    ask<uint32_t>(world, load_atom::value, std::string{"fuse_box"}, g.scene);
    if (g.f == fault::missing)
      ask<std::string>(world, remove_atom::value, faulty_id(g));
    if (g.f == fault::out_of_reach) {
      ask<std::string>(world, remove_atom::value, std::string{"fuse#1"});
      ask<std::string>(world, put_atom::value, std::string{"fuse"}, g.x, g.y,
                       0.0);
    }
  }

  // The oracle at the prompt: it fixes what it broke, once.
  void fix(const goal_spec& g, bool& fixed) {
    if (fixed || g.f == fault::none)
      return;
    fixed = true;
    auto world = find<world_actor>("world");
    const auto truth = io::load_scene("fuse_box", g.scene);
    const auto& o = truth.object(faulty_id(g));
    if (g.f == fault::out_of_reach) {
      // Wherever it is now (a push may have moved it): take it away.
      try {
        ask<std::string>(world, remove_atom::value, std::string{"fuse#1"});
      } catch (const std::exception&) {
        // in the gripper, or gone: put the scene's one back regardless
      }
    }
    world_put(o);
  }

  // NewAsm, typed by the oracle: the fuse-box memory's taught plan.
  void teach() {
    io::observer::teaching_dialog d(
      io::load_vocabulary(io::default_vocabulary_path()));
    for (const char* line :
         {"asm", "comf", "pnp fuse stan", "ali fuse stan", "end", "3"}) {
      const auto why = d.feed(line);
      if (!why.empty())
        throw std::runtime_error("teaching: " + why);
    }
    episode e;
    for (int n : neural::memory::encode(d.rows()))
      e.active.push_back(static_cast<uint16_t>(n));
    e.note = "taught: " + d.summary();
    e.key = "bench/teach/" + std::to_string(++teach_count);
    ask<uint32_t>(find<memory_actor>("memory"), store_atom::value, e);
  }

  goal_result run(const goal_spec& g, bool may_teach) {
    goal_result out;
    set_scene(g);
    auto observer = find<observer_actor>("observer");
    uint32_t id = 0;
    std::string err;
    self
      ->request(observer, std::chrono::seconds(30), user_goal{g.verb, {g.noun}},
                caf::actor_cast<caf::actor>(self))
      .receive([&](goal_accepted& a) { id = a.goal; },
               [&](caf::error& e) { err = describe(e); });
    if (!err.empty())
      throw std::runtime_error("goal " + g.verb + " " + g.noun + ": " + err);
    bool fixed = false, planned = false, ended = false, inserted = false;
    std::string pending; // a failed step's body state, not answered yet
    while (!ended) {
      bool timed_out = false;
      self->receive(
        [&](goal_progress& p) {
          if (p.goal != id)
            return;
          if (std::getenv("BENCH_LEARNING_TRACE") != nullptr)
            std::fprintf(stderr, "      %s %s%s\n", to_string(p.kind),
                         p.ok ? "" : "(failed) ", p.text.c_str());
          if (!pending.empty() && p.kind != progress_kind::step_done) {
            const std::string a = p.kind == progress_kind::replanned ? "memory"
                                  : p.kind == progress_kind::explored
                                    ? "explore"
                                    : "end";
            out.failures.push_back({pending, a});
            pending.clear();
          }
          if (p.kind == progress_kind::plan_received)
            planned = true;
          else if (p.kind == progress_kind::explored)
            ++out.explorations;
          else if (p.kind == progress_kind::step_done && !p.ok) {
            // The kind: the goal's verb and the body state (memory answers
            // a goal from memories of its own verb).
            auto n = body_names.find(p.body);
            pending = g.verb + "/" + (n == body_names.end() ? "?" : n->second);
          } else if (p.kind == progress_kind::step_done
                     && p.text.find("simulator: inserted") != std::string::npos)
            inserted = true;
          else if (p.kind == progress_kind::prompt) {
            ++out.prompts;
            fix(g, fixed);
            self->send(observer, user_answer{id, answer_kind::fixed, 0, {}});
          } else if (p.kind == progress_kind::learnt && p.ok
                     && p.text.find("stored the experience")
                          != std::string::npos)
            ++out.stored;
          else if (p.kind == progress_kind::done
                   || p.kind == progress_kind::failed) {
            out.done = p.kind == progress_kind::done;
            if (!out.done)
              out.why = p.text;
            ended = true;
          }
        },
        caf::after(std::chrono::seconds(120)) >> [&] { timed_out = true; });
      if (timed_out)
        throw std::runtime_error("goal " + g.verb + " " + g.noun
                                 + ": no progress for 120 s");
    }
    out.completed = out.done && (g.verb != "asm" || inserted);
    if (!planned && !out.done && may_teach) {
      // Memory had no plan at all: the oracle teaches it, and it runs again.
      teach();
      auto again = run(g, false);
      again.taught = true;
      again.explorations += out.explorations;
      again.prompts += out.prompts;
      return again;
    }
    return out;
  }

  double plan_time_ms() {
    auto memory = find<memory_actor>("memory");
    const auto v = io::load_vocabulary(io::default_vocabulary_path());
    plan_request q;
    q.goal_action = 9; // asm
    for (const auto& n : v.nouns)
      if (n.word == "comf")
        q.goal_object.assign(n.hub.begin(), n.hub.end());
    for (const auto& n : v.nouns)
      if (n.word == "fuse" || n.word == "stan")
        q.scene.emplace_back(n.hub.begin(), n.hub.end());
    double total = 0;
    for (int i = 0; i < 5; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      ask<plan>(memory, q);
      total += std::chrono::duration<double, std::milli>(
                 std::chrono::steady_clock::now() - t0)
                 .count();
    }
    return total / 5;
  }
};

// -- a part of a run, in its own process
// ---------------------------------------

struct part_args {
  int from = 0, to = 0, block = 20;
  uint32_t seed = 1, slip = 15;
  bool learn = true, verbose = false;
  std::string explore = "propose", dir, out;
  int goals = 200;
};

// Writes one line per goal: index, completed, explorations, prompts, stored,
// taught, then each failure as kind:answer; and per block end the plan
// time ("plan BLOCK MS").
int run_part(const part_args& a) {
  node_config cfg;
  cfg.set("scheduler.max-threads", 2);
  cfg.set("logger.verbosity", caf::atom("quiet"));
  caf::actor_system sys{cfg};
  auto ctx = std::make_shared<node_context>();
  ctx->node = "bench";
  ctx->options<pmp_options>().robot = "tx90l";
  ctx->options<world_options>().scene = "fuse_box";
  ctx->options<world_options>().seed = 1;
  ctx->options<world_options>().grasp_slip_percent = a.slip;
  ctx->options<world_options>().fault_seed = a.seed;
  ctx->request_timeout = std::chrono::seconds(30);
  ctx->options<memory_options>().initial = "reach_only";
  ctx->options<memory_options>().dir = a.dir;
  if (!choice_named(a.explore, ctx->options<observer_options>().explore))
    throw std::invalid_argument("--explore: one of help, quit, propose, "
                                "random, not '"
                                + a.explore + "'");
  ctx->options<observer_options>().explore_seed = a.seed;
  ctx->options<observer_options>().learn = a.learn;
  node_run n{sys, ctx};
  const auto goals = curriculum(a.goals, a.seed);
  std::ofstream out(a.out, std::ios::app);
  for (int i = a.from; i < a.to; ++i) {
    const auto r = n.run(goals[static_cast<std::size_t>(i)], true);
    out << "goal " << i << ' ' << r.completed << ' ' << r.explorations << ' '
        << r.prompts << ' ' << r.stored << ' ' << r.taught;
    for (const auto& f : r.failures)
      out << ' ' << f.kind << ':' << f.answer;
    out << '\n';
    if (a.verbose) {
      const auto& g = goals[static_cast<std::size_t>(i)];
      std::fprintf(stderr,
                   "%3d %s %s scene %u fault %d: %s%s expl %d help %d "
                   "stored %d%s",
                   i, g.verb.c_str(), g.noun.c_str(), g.scene,
                   static_cast<int>(g.f), r.completed ? "completed" : "NOT",
                   r.taught ? " (taught)" : "", r.explorations, r.prompts,
                   r.stored, r.why.empty() ? "" : (" - " + r.why).c_str());
      for (const auto& f : r.failures)
        std::fprintf(stderr, " [%s:%s]", f.kind.c_str(), f.answer.c_str());
      std::fprintf(stderr, "\n");
    }
    if ((i + 1) % a.block == 0)
      out << "plan " << (i / a.block) << ' ' << n.plan_time_ms() << '\n';
    out.flush();
  }
  return 0;
}

// Runs `self --part ...` and waits for it.
void spawn_part(const part_args& a) {
  const std::string self = "/proc/self/exe";
  std::vector<std::string> args = {"bench_learning",
                                   "--part",
                                   std::to_string(a.from),
                                   std::to_string(a.to),
                                   "--goals",
                                   std::to_string(a.goals),
                                   "--block",
                                   std::to_string(a.block),
                                   "--seed",
                                   std::to_string(a.seed),
                                   "--slip",
                                   std::to_string(a.slip),
                                   "--explore",
                                   a.explore,
                                   "--learn",
                                   a.learn ? "1" : "0",
                                   "--dir",
                                   a.dir,
                                   "--out",
                                   a.out};
  if (a.verbose)
    args.push_back("--verbose");
  char exe[4096] = {0};
  if (readlink(self.c_str(), exe, sizeof exe - 1) <= 0)
    throw std::runtime_error("cannot find this program");
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (auto& s : args)
      argv.push_back(s.data());
    argv.push_back(nullptr);
    execv(exe, argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("a part of the run failed (status "
                             + std::to_string(status) + ")");
}

// -- results ------------------------------------------------------------------

struct run_result {
  std::string name;
  std::vector<goal_result> goals;
  std::map<int, double> plan_ms; // per block
};

run_result read_run(const std::string& name, const std::string& file) {
  run_result r{name, {}, {}};
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "plan") {
      int b = 0;
      double ms = 0;
      s >> b >> ms;
      r.plan_ms[b] = ms;
      continue;
    }
    int i = 0;
    goal_result g;
    s >> i >> g.completed >> g.explorations >> g.prompts >> g.stored
      >> g.taught;
    std::string f;
    while (s >> f) {
      const auto c = f.rfind(':');
      g.failures.push_back({f.substr(0, c), f.substr(c + 1)});
    }
    r.goals.push_back(g);
  }
  return r;
}

struct block_row {
  int completed = 0, explorations = 0, prompts = 0, stored = 0;
};

std::vector<block_row> blocks_of(const run_result& r, int block) {
  std::vector<block_row> out((r.goals.size() + block - 1) / block);
  for (std::size_t i = 0; i < r.goals.size(); ++i) {
    auto& b = out[i / static_cast<std::size_t>(block)];
    const auto& g = r.goals[i];
    b.completed += g.completed;
    b.explorations += g.explorations;
    b.prompts += g.prompts;
    b.stored += g.stored;
  }
  return out;
}

// Per failure kind, after the first one learnt (answered by exploring in a
// goal that was completed and stored its experience): later ones answered
// by memory / by exploring / ending the goal. (A failure answered by
// memory before any was learnt - another memory's plan tried again - is
// not counted: nothing was learnt from it.)
struct kind_row {
  int first_learnt = -1;
  int later = 0, memory = 0, explore = 0, end = 0, total = 0;
};

std::map<std::string, kind_row> kinds_of(const run_result& r) {
  std::map<std::string, kind_row> out;
  for (std::size_t i = 0; i < r.goals.size(); ++i) {
    const auto& g = r.goals[i];
    std::set<std::string> explored_here;
    for (const auto& f : g.failures) {
      auto& k = out[f.kind];
      ++k.total;
      if (k.first_learnt >= 0 && static_cast<int>(i) > k.first_learnt) {
        ++k.later;
        k.memory += f.answer == "memory";
        k.explore += f.answer == "explore";
        k.end += f.answer == "end";
      }
      if (f.answer == "explore")
        explored_here.insert(f.kind);
    }
    if (g.completed && g.stored > 0)
      for (const auto& s : explored_here)
        if (out[s].first_learnt < 0)
          out[s].first_learnt = static_cast<int>(i);
  }
  return out;
}

void plot(const std::string& file, const std::vector<run_result>& runs,
          int block) {
  const int w = 900, h = 500, left = 70, right = 20, top = 40, bottom = 60;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<std::vector<block_row>> bs;
  int max_y = 1;
  std::size_t n = 0;
  for (const auto& r : runs) {
    bs.push_back(blocks_of(r, block));
    n = std::max(n, bs.back().size());
    for (const auto& b : bs.back())
      max_y = std::max({max_y, b.explorations, b.prompts});
  }
  max_y = (max_y + 4) / 5 * 5;
  auto px = [&](double i) {
    return left
           + static_cast<int>(i * (w - left - right)
                              / std::max<double>(1, n - 1));
  };
  auto py = [&](double v) {
    return h - bottom - static_cast<int>(v * (h - top - bottom) / max_y);
  };
  const cv::Scalar grey(200, 200, 200), black(0, 0, 0);
  for (int v = 0; v <= max_y; v += std::max(1, max_y / 5)) {
    cv::line(img, {left, py(v)}, {w - right, py(v)}, grey, 1);
    cv::putText(img, std::to_string(v), {left - 35, py(v) + 5},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  }
  for (std::size_t i = 0; i < n; ++i)
    cv::putText(img, std::to_string((i + 1) * block),
                {px(i) - 12, h - bottom + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                black, 1, cv::LINE_AA);
  cv::putText(img, "goals", {w / 2 - 20, h - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              black, 1, cv::LINE_AA);
  cv::putText(img,
              "exploration calls (solid) and help requests (dashed) per block "
              "of "
                + std::to_string(block) + " goals",
              {left, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1, cv::LINE_AA);
  const cv::Scalar colours[] = {{200, 80, 20}, {30, 30, 200}, {40, 160, 40}};
  for (std::size_t r = 0; r < bs.size(); ++r) {
    const auto c = colours[r % 3];
    if (runs[r].name == "restarted") {
      // Circles on the learning run's line: the same counts show as one.
      for (std::size_t i = 0; i < bs[r].size(); ++i)
        cv::circle(img, {px(i), py(bs[r][i].explorations)}, 6, c, 2,
                   cv::LINE_AA);
      cv::putText(img, "restarted (circles)",
                  {w - right - 180, top + 20 + 20 * static_cast<int>(r)},
                  cv::FONT_HERSHEY_SIMPLEX, 0.5, c, 1, cv::LINE_AA);
      continue;
    }
    for (std::size_t i = 0; i + 1 < bs[r].size(); ++i) {
      cv::line(img, {px(i), py(bs[r][i].explorations)},
               {px(i + 1), py(bs[r][i + 1].explorations)}, c, 2, cv::LINE_AA);
      // dashed: help requests
      const cv::Point a{px(i), py(bs[r][i].prompts)},
        b{px(i + 1), py(bs[r][i + 1].prompts)};
      for (int k = 0; k < 10; k += 2)
        cv::line(img, a + (b - a) * k / 10, a + (b - a) * (k + 1) / 10, c, 1,
                 cv::LINE_AA);
    }
    cv::putText(img, runs[r].name,
                {w - right - 130, top + 20 + 20 * static_cast<int>(r)},
                cv::FONT_HERSHEY_SIMPLEX, 0.5, c, 1, cv::LINE_AA);
  }
  if (!cv::imwrite(file, img))
    throw std::runtime_error("cannot write " + file);
}

int run(int argc, char** argv) {
  part_args a;
  bool part = false;
  std::string csv, png;
  for (int i = 1; i < argc; ++i) {
    auto next = [&](const char* what) -> std::string {
      if (i + 1 >= argc)
        throw std::runtime_error(std::string(what) + " needs a value");
      return argv[++i];
    };
    const std::string o = argv[i];
    if (o == "--part") {
      part = true;
      a.from = std::stoi(next("--part"));
      a.to = std::stoi(next("--part"));
    } else if (o == "--goals")
      a.goals = std::stoi(next("--goals"));
    else if (o == "--block")
      a.block = std::stoi(next("--block"));
    else if (o == "--seed")
      a.seed = static_cast<uint32_t>(std::stoul(next("--seed")));
    else if (o == "--slip")
      a.slip = static_cast<uint32_t>(std::stoul(next("--slip")));
    else if (o == "--explore")
      a.explore = next("--explore");
    else if (o == "--learn")
      a.learn = next("--learn") == "1";
    else if (o == "--dir")
      a.dir = next("--dir");
    else if (o == "--out")
      a.out = next("--out");
    else if (o == "--verbose")
      a.verbose = true;
    else if (o == "--csv")
      csv = next("--csv");
    else if (o == "--plot")
      png = next("--plot");
    else
      throw std::runtime_error("unknown option '" + o
                               + "' (--goals N --block B --seed S --slip P "
                                 "--explore propose|help --csv F --plot F)");
  }
  if (part)
    return run_part(a);
  char tmpl[] = "/tmp/bench_learning.XXXXXX";
  if (mkdtemp(tmpl) == nullptr)
    throw std::runtime_error("cannot make a temporary directory");
  const std::string tmp = tmpl;
  struct arm {
    const char* name;
    bool learn;
    bool restart;
  };
  const arm arms[] = {{"learning", true, false},
                      {"baseline", false, false},
                      {"restarted", true, true}};
  std::vector<run_result> runs;
  for (const auto& m : arms) {
    part_args p = a;
    p.learn = m.learn;
    p.dir = tmp + "/" + m.name + ".memory";
    p.out = tmp + "/" + m.name + ".txt";
    const auto t0 = std::chrono::steady_clock::now();
    if (m.restart) {
      p.from = 0;
      p.to = a.goals / 2;
      spawn_part(p);
      p.from = p.to;
      p.to = a.goals;
      spawn_part(p);
    } else {
      p.from = 0;
      p.to = a.goals;
      spawn_part(p);
    }
    runs.push_back(read_run(m.name, p.out));
    std::fprintf(
      stderr, "%s: %zu goals in %.0f s\n", m.name, runs.back().goals.size(),
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
        .count());
  }
  // The table.
  std::printf("learning benchmark: %d goals (seed %u), blocks of %d, fuse_box "
              "scenes, grasp slip %u %%, exploration '%s', from the "
              "reach-only memory\n\n",
              a.goals, a.seed, a.block, a.slip, a.explore.c_str());
  std::printf("| block | run | completed | exploration calls | help requests | "
              "episodes stored | plan request (ms) |\n|---|---|---|---|---|---|"
              "---|\n");
  std::vector<std::vector<block_row>> bs;
  for (const auto& r : runs)
    bs.push_back(blocks_of(r, a.block));
  std::ofstream out_csv;
  if (!csv.empty()) {
    out_csv.open(csv);
    out_csv << "block,run,completed,explorations,help,stored,plan_ms\n";
  }
  for (std::size_t b = 0; b < bs[0].size(); ++b)
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const auto& x = bs[r][b];
      const double ms = runs[r].plan_ms.count(static_cast<int>(b))
                          ? runs[r].plan_ms.at(static_cast<int>(b))
                          : 0.0;
      std::printf("| %zu | %s | %d | %d | %d | %d | %.1f |\n", b + 1,
                  runs[r].name.c_str(), x.completed, x.explorations, x.prompts,
                  x.stored, ms);
      if (out_csv)
        out_csv << b + 1 << ',' << runs[r].name << ',' << x.completed << ','
                << x.explorations << ',' << x.prompts << ',' << x.stored << ','
                << ms << '\n';
    }
  std::printf("\nper failure kind (the goal's verb and the body state a "
              "failed step wrote), after the first one learnt (explored, the "
              "goal completed and stored):\n\n| run | kind | failures | "
              "first learnt at goal | later | by memory | by exploring | "
              "goal ended |\n|---|---|---|---|---|---|---|---|\n");
  for (const auto& r : runs)
    for (const auto& [kind, k] : kinds_of(r))
      std::printf("| %s | %s | %d | %d | %d | %d (%.0f %%) | %d | %d |\n",
                  r.name.c_str(), kind.c_str(), k.total, k.first_learnt + 1,
                  k.later, k.memory, k.later ? 100.0 * k.memory / k.later : 0.0,
                  k.explore, k.end);
  // All kinds together: later failures answered by memory.
  for (const auto& r : runs) {
    int later = 0, memory = 0;
    for (const auto& [kind, k] : kinds_of(r)) {
      later += k.later;
      memory += k.memory;
    }
    if (later == 0)
      std::printf("%s: no failure kind was learnt\n", r.name.c_str());
    else
      std::printf("%s: %d of %d later failures (%.1f %%) answered by "
                  "memory's plan, without an exploration call\n",
                  r.name.c_str(), memory, later, 100.0 * memory / later);
  }
  // The bars' figures.
  const auto first = [&](std::size_t r) { return bs[r].front().explorations; };
  const auto last = [&](std::size_t r) { return bs[r].back().explorations; };
  std::printf("\nexploration calls, last block / first block: learning %d / %d,"
              " baseline %d / %d, restarted %d / %d\n",
              last(0), first(0), last(1), first(1), last(2), first(2));
  for (std::size_t r = 0; r < runs.size(); ++r) {
    int a = 0, b = 0;
    for (std::size_t i = 0; i < bs[r].size(); ++i)
      (2 * i < bs[r].size() ? a : b) += bs[r][i].explorations;
    std::printf("%s: exploration calls in the first half %d, in the second "
                "half %d\n",
                runs[r].name.c_str(), a, b);
  }
  int same = 0;
  for (std::size_t i = 0; i < runs[0].goals.size() && i < runs[2].goals.size();
       ++i) {
    const auto &x = runs[0].goals[i], &y = runs[2].goals[i];
    same += x.completed == y.completed && x.explorations == y.explorations
            && x.prompts == y.prompts && x.stored == y.stored;
  }
  std::printf(
    "restarted vs learning: the same counts (completed, explorations, "
    "help, stored) in %d of %zu goals\n",
    same, runs[0].goals.size());
  if (!png.empty()) {
    plot(png, runs, a.block);
    std::printf("learning curve: %s\n", png.c_str());
  }
  std::system(("rm -rf '" + tmp + "'").c_str());
  return 0;
}

} // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_learning: %s\n", e.what());
    return 1;
  }
}
