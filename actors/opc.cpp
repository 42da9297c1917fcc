/// @file
/// The object property collector: what and where per object, with
/// appeared / moved / vanished / reappeared events, from what vision sees
/// (matching in io/vision/match_objects.hpp).

#include <map>

#include <caf/typed_event_based_actor.hpp>

#include "actors/lookup.hpp"
#include "actors/service.hpp"
#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "io/trace/trace_sink.hpp"
#include "io/vision/match_objects.hpp"

namespace darwin {

namespace {

struct opc_state {
  service_info info;
  std::vector<object_pose> known;
  std::vector<io::sighting> lost; ///< vanished, not seen since
  std::map<std::string, int> counters;
};

using opc_impl = traced_actor<opc_state, opc_actor::base>;

io::sighting sighting_of(const object_pose& o) {
  const auto& p = o.X_world_object.p;
  return {o.object_id, o.object_class, Eigen::Vector3d{p.x, p.y, p.z}};
}

// A partial sighting (the arm over part of the stand) of an object known
// from a whole one nearby: the whole one's pose is kept (an occluded face's
// pose can be centimetres off; an object that moved further is seen anew).
constexpr double keep_whole_within_m = 0.015;

void keep_whole_poses(const opc_state& st, std::vector<object_pose>& seen) {
  for (auto& o : seen) {
    if (o.whole)
      continue;
    const Eigen::Vector3d p = sighting_of(o).position_m;
    for (const auto& k : st.known)
      if (k.whole && k.object_class == o.object_class
          && (sighting_of(k).position_m - p).norm() < keep_whole_within_m) {
        o.X_world_object = k.X_world_object;
        o.confidence = k.confidence;
        o.whole = true;
        break;
      }
  }
}

scene update(opc_state& st, std::vector<object_pose> seen) {
  keep_whole_poses(st, seen);
  std::vector<io::sighting> known, now;
  for (const auto& o : st.known)
    known.push_back(sighting_of(o));
  for (const auto& o : seen)
    now.push_back(sighting_of(o));
  auto m = io::match_objects(known, now, st.counters, {}, &st.lost);
  for (std::size_t i = 0; i < seen.size(); ++i)
    seen[i].object_id = m.ids[i];
  scene out;
  out.stamp_ns = io::trace_sink::now_ns();
  out.events = std::move(m.events);
  st.known = seen;
  out.objects = std::move(seen);
  return out;
}

opc_actor::behavior_type opc_behavior(opc_impl* self, node_context_ptr ctx) {
  return {
    [self](ping_atom) { return self->state.info; },
    [self, ctx](scene_atom) -> caf::result<scene> {
      auto rp = self->make_response_promise<scene>();
      ask_service<svc::vision>(
        self, rp, errc::unavailable, "the OPC needs the vision service",
        [self, rp](std::vector<object_pose>& seen) mutable {
          auto s = update(self->state, std::move(seen));
          for (const auto& e : s.events)
            trace_event(self->context(), *self, "opc", e);
          rp.deliver(std::move(s));
        },
        detect_atom::value);
      return rp;
    },
    [self](known_atom) {
      scene s;
      s.objects = self->state.known;
      s.stamp_ns = io::trace_sink::now_ns();
      return s;
    },
  };
}

service_launcher opc_launcher(const node_context_ptr& ctx) {
  auto behavior = [ctx](opc_impl* self) { return opc_behavior(self, ctx); };
  return make_service<opc_actor, opc_state>(svc::opc::name, behavior)(ctx);
}

} // namespace

service_descriptor opc_descriptor() {
  return describe_service<svc::opc>(
    "the object property collector: what and where each object is, with "
    "appeared, moved and vanished events",
    opc_launcher);
}

} // namespace darwin
