/// @file
/// Plans between neural/memory and the messages.

#include "actors/plan_messages.hpp"

#include <cstdint>
#include <vector>

namespace darwin {

namespace {

std::vector<int> ints(const std::vector<uint16_t>& v) {
  return {v.begin(), v.end()};
}

std::vector<uint16_t> units(const std::vector<int>& v) {
  return {v.begin(), v.end()};
}

} // namespace

plan_request request_of(const neural::memory::plan_query& q) {
  plan_request req;
  req.goal_action = static_cast<uint8_t>(q.goal_action);
  req.goal_object = units(q.goal_object);
  for (const auto& s : q.scene)
    req.scene.push_back(units(s));
  req.body = units(q.body);
  for (const auto& s : q.already_sent)
    req.already_sent.push_back({0, units(s), {}, {}});
  return req;
}

neural::memory::plan_query query_of(const plan_request& r) {
  neural::memory::plan_query q;
  q.goal_action = r.goal_action;
  q.goal_object = ints(r.goal_object);
  for (const auto& s : r.scene)
    q.scene.push_back(ints(s));
  q.body = ints(r.body);
  for (const auto& e : r.already_sent)
    q.already_sent.push_back(ints(e.active));
  return q;
}

plan plan_of(const neural::memory::plan_result& r) {
  plan out;
  out.found = r.found;
  out.reward = r.reward;
  out.why = r.why;
  out.cues = static_cast<uint32_t>(r.cues);
  out.recalls = static_cast<uint32_t>(r.recalls);
  for (const auto& s : r.steps) {
    plan_step ps;
    ps.action = static_cast<uint8_t>(s.action);
    ps.sub_goal = s.sub_goal;
    ps.exploration = s.exploration;
    for (const auto& o : s.objects)
      ps.objects.push_back(units(o));
    out.steps.push_back(std::move(ps));
  }
  for (const auto& src : r.sources)
    out.sources.push_back({0, units(src), "recalled", {}});
  return out;
}

neural::memory::plan_result result_of(const plan& p) {
  neural::memory::plan_result r;
  r.found = p.found;
  r.reward = p.reward;
  r.why = p.why;
  r.cues = static_cast<int>(p.cues);
  r.recalls = static_cast<int>(p.recalls);
  for (const auto& s : p.sources)
    r.sources.push_back(ints(s.active));
  for (const auto& s : p.steps) {
    neural::memory::plan_step x;
    x.action = s.action;
    x.sub_goal = s.sub_goal;
    x.exploration = s.exploration;
    for (const auto& o : s.objects)
      x.objects.push_back(ints(o));
    r.steps.push_back(std::move(x));
  }
  return r;
}

} // namespace darwin
