/// @file
/// The live view (docs/view.md): a page and a Foxglove WebSocket on one
/// port (io/view/foxglove_server.hpp, its own thread), fed by this actor's
/// timers (the world's snapshot, vision's estimates as the OPC knows them,
/// the node's services, memory's count), by the observer's copies of every
/// goal's progress, and by the node's trace. The page's console is a
/// console of this node (actors/cli/console.hpp): what is typed there runs
/// as at the terminal.

#include "actors/view.hpp"

#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <mutex>

#include <caf/send.hpp>
#include <caf/typed_event_based_actor.hpp>

#include "actors/cli/console.hpp"
#include "actors/lookup.hpp"
#include "actors/service.hpp"
#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "actors/view_internal.hpp"
#include "io/files/token.hpp"
#include "io/log/log.hpp"
#include "io/rpc/line_server.hpp"

namespace darwin {

namespace {

using json = nlohmann::json;
using namespace view_detail;

// The root supervisor, as the directory knows it (for the console and the
// services' table).
struct root_tag {
  static constexpr const char* name = "supervisor";
  using handle = supervisor_actor;
};

struct view_state {
  service_info info;
  std::shared_ptr<io::foxglove_server> server;
  std::shared_ptr<view_consoles> consoles;
  view_channels ch;
  goal_view goal;
  std::vector<object_pose> seen;
  arm_geometry arm;
  bool snapshot_out = false;
  /// What the last scene sent showed, and when: an unchanged cell is sent
  /// again once a second (for pages that join), not at every period.
  std::string last_scene;
  /// Periods in a row the cell did not change: past 10, it is asked four
  /// times a second only (a goal's progress asks at the full rate again).
  uint32_t unchanged = 0;
  std::chrono::steady_clock::time_point last_sent;
  /// The node's services and its peers, as last heard.
  json services = json::object(), peers = json::array();
  node_context_ptr ctx;

  ~view_state() {
    if (ctx && ctx->sink)
      ctx->sink->set_tap({});
    if (consoles)
      consoles->stop();
  }
};

using view_impl = traced_actor<view_state, view_actor::base>;

void publish(view_impl* self, uint32_t channel, const json& j) {
  self->state.server->publish(channel, io::trace_sink::now_ns(), j.dump());
}

// What a scene shows, without its stamps.
std::string shown(const cell_snapshot& s,
                  const std::vector<object_pose>& seen) {
  std::string k;
  char b[48];
  auto num = [&](double x) {
    std::snprintf(b, sizeof b, "%.5f,", x);
    k += b;
  };
  for (double q : s.q)
    num(q);
  num(s.gripper_m);
  for (const auto& o : s.objects) {
    k += o.id + o.held_by;
    for (double x : {o.pose.p.x, o.pose.p.y, o.pose.p.z, o.pose.qw, o.pose.qz})
      num(x);
  }
  for (const auto& o : seen) {
    k += o.object_id;
    num(o.X_world_object.p.x);
    num(o.X_world_object.p.y);
  }
  return k;
}

void on_snapshot(view_impl* self, const cell_snapshot& s) {
  auto& st = self->state;
  const auto now = std::chrono::steady_clock::now();
  auto key = shown(s, st.seen);
  st.unchanged = key == st.last_scene ? st.unchanged + 1 : 0;
  if (key == st.last_scene && now - st.last_sent < std::chrono::seconds(1))
    return;
  st.last_scene = std::move(key);
  st.last_sent = now;
  const auto links = st.arm.capsules(s.robot, s.q);
  publish(self, st.ch.scene, scene_update(s, links, &st.seen));
  publish(self, st.ch.tf, frame_transforms(s));
}

void fast_tick(view_impl* self) {
  auto& st = self->state;
  const caf::timespan period = st.ctx->options<view_options>().period;
  const caf::timespan resting = std::chrono::milliseconds(250);
  self->delayed_send(self,
                     st.unchanged > 10 ? std::max(period, resting) : period,
                     period_atom::value);
  if (st.server->stats().clients == 0 || st.snapshot_out)
    return;
  st.snapshot_out = true;
  ask<svc::world>(
    self, ask_options{},
    [self](cell_snapshot& s) {
      self->state.snapshot_out = false;
      on_snapshot(self, s);
    },
    [self](caf::error&) { self->state.snapshot_out = false; },
    snapshot_atom::value);
}

void slow_tick(view_impl* self) {
  auto& st = self->state;
  self->delayed_send(self, st.ctx->options<view_options>().slow_period,
                     period_atom::value, true);
  // Watching again is harmless: a restarted observer learns of the view.
  lookup<svc::observer>(
    self,
    [self](svc::observer::handle o) {
      caf::anon_send(o, watch_atom::value, caf::actor_cast<caf::actor>(self));
    },
    [](caf::error&) {});
  if (!st.consoles->up())
    lookup<root_tag>(
      self,
      [self](supervisor_actor root) {
        auto dir = caf::actor_cast<directory_actor>(self->state.ctx->directory);
        self->state.consoles->start(self->system(),
                                    {root, dir, self->state.ctx});
      },
      [](caf::error&) {});
  if (st.server->stats().clients == 0)
    return;
  ask<svc::opc>(
    self, ask_options{},
    [self](scene& s) { self->state.seen = std::move(s.objects); },
    [self](caf::error&) { self->state.seen.clear(); }, known_atom::value);
  auto publish_services = [self] {
    auto j = self->state.services;
    j["peers"] = self->state.peers;
    publish(self, self->state.ch.services, j);
  };
  ask<root_tag>(
    self, ask_options{},
    [self, publish_services](node_report& r) {
      self->state.services = services_json(r);
      publish_services();
    },
    [](caf::error&) {}, report_atom::value);
  // The deployment's other nodes, as this node's directory sees them.
  if (!st.ctx->peers.empty())
    self
      ->request(caf::actor_cast<directory_actor>(st.ctx->directory),
                st.ctx->request_timeout, peers_atom::value)
      .then(
        [self, publish_services](std::vector<peer_status>& ps) {
          self->state.peers = peers_json(ps);
          publish_services();
        },
        [](caf::error&) {});
  ask<svc::memory>(
    self, ask_options{},
    [self](memory_stats& m) {
      publish(self, self->state.ch.memory,
              {{"episodes", m.episodes},
               {"detail",
                {{"dir", m.dir},
                 {"version", m.version},
                 {"connectivity_density", m.connectivity_density},
                 {"recalls", m.recalls}}}});
    },
    [](caf::error&) {}, stats_atom::value);
}

view_actor::behavior_type view_behavior(view_impl* self, node_context_ptr ctx) {
  auto& st = self->state;
  st.ctx = ctx;
  const auto& o = ctx->options<view_options>();
  st.server = std::make_shared<io::foxglove_server>(server_options(*ctx));
  st.ch = advertise_channels(*st.server);
  st.consoles = std::make_shared<view_consoles>(st.server, st.ch.console);
  add_console_service(*st.server, st.consoles);
  if (ctx->sink) {
    std::weak_ptr<io::foxglove_server> weak = st.server;
    const uint32_t trace = st.ch.trace;
    ctx->sink->set_tap([weak, trace](std::string_view lines) {
      if (auto s = weak.lock())
        publish_trace_lines(*s, trace, lines);
    });
  }
  const std::string at = o.host + ":" + std::to_string(st.server->port());
  log::info("live view on " + at + " (the page: http://" + at
            + "/, Foxglove: ws://" + at + ")");
  fast_tick(self);
  slow_tick(self);
  return {
    [self](ping_atom) { return self->state.info; },
    [self](const goal_progress& p) {
      auto& st = self->state;
      st.unchanged = 0;
      st.goal.on(p);
      publish(self, st.ch.goal, st.goal.to_json());
      publish(self, st.ch.log, log_of(p));
    },
    [self](period_atom) { fast_tick(self); },
    [self](period_atom, bool) { slow_tick(self); },
  };
}

service_launcher view_launcher(const node_context_ptr& ctx) {
  // Fails early, naming the problem: the address and the page.
  server_options(*ctx);
  auto behavior = [ctx](view_impl* self) { return view_behavior(self, ctx); };
  return make_service<view_actor, view_state>(svc::view::name, behavior)(ctx);
}

} // namespace

service_descriptor view_descriptor() {
  return describe_service<svc::view, view_options>(
    "the live view: the cell in 3D, the goal as it runs, memory, the "
    "services and the messages in a browser (http://127.0.0.1:8765/), and "
    "the same topics to Foxglove over its WebSocket protocol",
    view_launcher);
}

} // namespace darwin
