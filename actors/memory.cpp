/// @file
/// The episodic-memory service (manual 7.1-7.2): plan requests in, plans or
/// "no relevant memory" out; episodes stored online and acknowledged only
/// once the new version is on disk. A thin handler over neural/memory and
/// io/memory; the memory directory is the state that survives restarts.

#include "actors/memory.hpp"

#include <csignal>

#include <caf/typed_event_based_actor.hpp>

#include "actors/plan_messages.hpp"
#include "actors/service.hpp"
#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "io/log/log.hpp"
#include "io/memory/memory_store.hpp"
#include "neural/memory/planner.hpp"

namespace darwin {

namespace {

namespace mm = neural::memory;

struct memory_state {
  service_info info;
  std::unique_ptr<io::memory_store> store;
  mm::episodic_memory mem;
  std::vector<std::string> notes;
  std::vector<std::string> keys; ///< each episode's idempotency key
  int version = 0;
  uint64_t recalls = 0;
  mm::planner_params params;
  mm::plan_workspace workspace;  // the plans' recall buffers, kept
  bool kill_after_store = false; ///< darwin.debug.kill-after-store
};

using memory_impl = traced_actor<memory_state, memory_actor::base>;

std::vector<int> ints(const std::vector<uint16_t>& v) {
  return {v.begin(), v.end()};
}

// A request's neurons must fit the sheet and the hubs.
std::string check(const plan_request& r) {
  if (r.goal_action >= mm::actions)
    return "goal action " + std::to_string(r.goal_action)
           + " is not an action slot 0-11";
  auto hub = [](const std::vector<uint16_t>& v) {
    for (auto j : v)
      if (j >= mm::payload_cols)
        return false;
    return true;
  };
  if (!hub(r.goal_object) || !hub(r.body))
    return "hub neurons must be 0-41";
  for (auto& s : r.scene)
    if (!hub(s))
      return "scene object neurons must be 0-41";
  for (auto& e : r.already_sent)
    for (auto n : e.active)
      if (n >= mm::neurons)
        return "already-sent episode neuron " + std::to_string(n)
               + " is not on the sheet";
  return {};
}

memory_actor::behavior_type memory_behavior(memory_impl* self) {
  return {
    [self](ping_atom) { return self->state.info; },
    [self](const plan_request& req) -> caf::result<plan> {
      auto& st = self->state;
      if (auto err = check(req); !err.empty())
        return make_error(errc::invalid_argument, err);
      const auto q = query_of(req);
      auto r = mm::make_plan(st.mem, q, st.params, st.workspace);
      st.recalls += static_cast<uint64_t>(r.cues);
      return plan_of(r);
    },
    [self](store_atom, const episode& e) -> caf::result<uint32_t> {
      auto& st = self->state;
      // A retried store: the episode is already there.
      if (!e.key.empty())
        for (std::size_t k = 0; k < st.keys.size(); ++k)
          if (st.keys[k] == e.key)
            return static_cast<uint32_t>(k);
      auto active = ints(e.active);
      std::sort(active.begin(), active.end());
      active.erase(std::unique(active.begin(), active.end()), active.end());
      try {
        if (active.empty())
          throw mm::sheet_error("the episode is empty");
        auto rows = mm::decode(active);
        if (mm::plan_steps(rows).empty())
          throw mm::sheet_error("the episode has no action before its "
                                "reward row");
      } catch (const mm::sheet_error& err) {
        return make_error(errc::invalid_argument,
                          std::string("cannot store the episode: ")
                            + err.what());
      }
      auto snap = io::snapshot_of(st.mem, st.notes, st.keys);
      snap.episodes.push_back({active, e.note, e.key});
      const auto id = static_cast<uint32_t>(snap.episodes.size() - 1);
      int v = 0;
      try {
        v = st.store->save(snap, "stored episode " + std::to_string(id)
                                   + (e.note.empty() ? "" : ": " + e.note));
      } catch (const std::exception& err) {
        return make_error(errc::persist_failed,
                          std::string("memory unchanged: ") + err.what());
      }
      if (st.kill_after_store) { // a fault, for tests
        log::error("memory: persisted episode " + std::to_string(id)
                   + " (version " + std::to_string(v)
                   + "); darwin.debug.kill-after-store kills this process "
                     "before the acknowledgement");
        std::raise(SIGKILL);
      }
      st.mem.store(std::move(active));
      st.notes.push_back(e.note);
      st.keys.push_back(e.key);
      st.version = v;
      return id;
    },
    [self](stats_atom) {
      auto& st = self->state;
      memory_stats s;
      s.dir = st.store->dir();
      s.episodes = static_cast<uint32_t>(st.mem.episodes().size());
      s.version = static_cast<uint32_t>(st.version);
      s.connectivity_density = st.mem.density();
      s.recalls = st.recalls;
      s.recall_kernels =
        neural::memory::to_string(neural::memory::recall_kernels_in_use());
      return s;
    },
  };
}

service_launcher memory_launcher(const node_context_ptr& ctx) {
  // Seed and load once before any actor runs: a damaged memory is a clear
  // start-up error naming the file.
  const auto& o = ctx->options<memory_options>();
  io::seed_memory(o.dir, o.initial);
  if (o.recall_kernels != recall_kernel_choice::automatic) // process-wide;
    neural::memory::use_recall_kernels( // checked with the configuration
      neural::memory::recall_kernels_named(name_of_choice(o.recall_kernels)));
  io::memory_store probe(o.dir);
  probe.load(probe.current());
  auto behavior = [ctx, o](memory_impl* self) {
    auto& st = self->state;
    // Every generation reads the version in use: what was acknowledged
    // before a crash is there.
    st.store = std::make_unique<io::memory_store>(o.dir);
    st.version = st.store->current();
    auto snap = st.store->load(st.version);
    st.mem = io::memory_of(snap, {static_cast<int>(o.context_units),
                                  static_cast<int>(o.context_per_episode)});
    for (auto& e : snap.episodes) {
      st.notes.push_back(e.note);
      st.keys.push_back(e.key);
    }
    st.params.recall.steps = static_cast<int>(o.recall_steps);
    st.params.threads = static_cast<int>(o.recall_threads);
    st.kill_after_store = o.kill_after_store;
    return memory_behavior(self);
  };
  return make_service<memory_actor, memory_state>(svc::memory::name,
                                                  behavior)(ctx);
}

} // namespace

std::string memory_options::check() const {
  if (dir.empty())
    return "darwin.memory.dir must not be empty";
  if (context_per_episode > context_units
      || (context_units > 0 && context_per_episode == 0))
    return "darwin.memory.context-per-episode must be 1 to "
           "darwin.memory.context-units (0 when there are none)";
  if (recall_kernels == recall_kernel_choice::automatic)
    return {};
  const auto k =
    neural::memory::recall_kernels_named(name_of_choice(recall_kernels));
  if (!neural::memory::has_recall_kernels(k))
    return "darwin.memory.recall-kernels " + name_of_choice(recall_kernels)
           + " are not available in this build on this CPU (best: "
           + neural::memory::to_string(neural::memory::best_recall_kernels())
           + ")";
  return {};
}

service_descriptor memory_descriptor() {
  return describe_service<svc::memory, memory_options>(
    "the episodic memory: stores episodes, recalls them from partial cues, "
    "synthesises plans; every store persisted (versioned) before it is "
    "acknowledged",
    memory_launcher);
}

} // namespace darwin
