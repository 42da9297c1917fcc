/// @file
/// The node: the root supervisor over its services, and its directory
/// (services by name). The services are listed in actors/services.cpp,
/// the configuration is read in actors/node_config.cpp.

#include "actors/node.hpp"

#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <stdexcept>

#include <caf/actor_system.hpp>
#include <caf/typed_event_based_actor.hpp>

#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "actors/traced.hpp"
#include "messages/registry.hpp"
#include "messages/type_ids.hpp"

namespace darwin {

namespace {

// -- root supervisor
// ------------------------------------------------------------

struct root_state {
  std::map<std::string, child_report> children;
  std::map<std::string, caf::actor> fronts;
  /// Services whose front has not reported yet (it does once its first
  /// child runs): a report waits for them, so that it says what runs.
  std::set<std::string> unreported;
  std::vector<caf::typed_response_promise<node_report>> waiting;
  int64_t started_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                         std::chrono::system_clock::now().time_since_epoch())
                         .count();
};

using root_impl = traced_actor<root_state, supervisor_actor::base>;

node_report report_of(root_impl* self) {
  node_report r;
  r.node = self->context().node;
  for (auto& kv : self->state.children)
    r.children.push_back(kv.second);
  return r;
}

/// Hands a control message (restart, fault) to the front of service `name`.
template <class Atom>
caf::result<bool> to_front(root_impl* self, const std::string& name, Atom a) {
  auto i = self->state.fronts.find(name);
  if (i == self->state.fronts.end())
    return make_error(errc::not_found, "no service named '" + name
                                         + "' on node " + self->context().node);
  return self->delegate(caf::actor_cast<front_control>(i->second), a);
}

} // namespace

node_handles start_node(caf::actor_system& sys, node_context_ptr ctx,
                        const std::vector<std::string>& services,
                        const service_table& table) {
  for (auto& name : services)
    if (table.count(name) == 0)
      throw std::invalid_argument("unknown service '" + name + "'");
  // The services' own context: the caller's, with this node's directory.
  auto shared = std::make_shared<node_context>(*ctx);
  // Prepare every service first: a bad option or file fails here, before
  // any actor exists.
  auto launchers = std::make_shared<std::vector<service_launcher>>();
  for (auto& name : services)
    launchers->push_back(table.find(name)->second(shared));
  auto dir = spawn_directory(sys, ctx);
  // Before any service runs (the root spawns them), and never again.
  shared->directory = dir.address();
  ctx = shared;
  // The root's init runs when it is first scheduled, after start_node may
  // have returned: it owns what it needs.
  auto init = [dir, services, launchers](root_impl* self) {
    self->link_to(dir);
    self->set_exit_handler([self](caf::exit_msg& msg) {
      // Fronts never die on their own; anything else is a shutdown.
      self->quit(msg.reason);
    });
    supervisor_actor me = self;
    auto enter = [self, dir](std::string name, caf::actor who) {
      self
        ->request(dir, self->context().request_timeout, register_atom::value,
                  std::move(name), std::move(who))
        .then([](bool) {},
              [](caf::error&) {
                // The directory is linked to us: if it is gone, so are we.
              });
    };
    enter("supervisor", caf::actor_cast<caf::actor>(me));
    enter("directory", caf::actor_cast<caf::actor>(dir));
    for (std::size_t k = 0; k < services.size(); ++k) {
      const auto& name = services[k];
      self->state.children[name].name = name;
      self->state.unreported.insert(name);
      auto front = (*launchers)[k](self, me);
      self->state.fronts[name] = front;
      enter(name, front);
    }
    return supervisor_actor::behavior_type{
      [self](ping_atom) {
        return service_info{"supervisor", self->context().node, 0,
                            self->state.started_ns};
      },
      [self](report_atom) -> caf::result<node_report> {
        if (self->state.unreported.empty())
          return report_of(self);
        auto rp = self->make_response_promise<node_report>();
        self->state.waiting.push_back(rp);
        return rp;
      },
      [self](restart_atom, const std::string& name) -> caf::result<bool> {
        return to_front(self, name, restart_atom::value);
      },
      [self](fault_atom, const std::string& name) -> caf::result<bool> {
        if (!self->context().debug_faults)
          return make_error(errc::not_supported,
                            "fault injection is off on node "
                              + self->context().node
                              + " (darwin.debug.faults=true turns it on)");
        return to_front(self, name, fault_atom::value);
      },
      [self](child_report& r) {
        auto name = r.name;
        bool give_up =
          r.escalated
          && self->context().on_escalation == escalation_policy::shutdown;
        auto failure = r.last_failure;
        self->state.children[name] = std::move(r);
        auto& st = self->state;
        if (st.unreported.erase(name) > 0 && st.unreported.empty()) {
          for (auto& rp : st.waiting)
            rp.deliver(report_of(self));
          st.waiting.clear();
        }
        if (give_up)
          self->quit(
            make_error(errc::escalated, name + " gave up: " + failure));
      },
    };
  };
  auto root = sys.spawn<root_impl>(ctx, std::string{"supervisor"},
                                   root_impl::init_fn{init});
  return {root, dir, ctx};
}

} // namespace darwin
