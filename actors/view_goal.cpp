/// @file
/// The goal as the live view shows it, from the observer's progress
/// messages (actors/view.hpp: goal_view).

#include <algorithm>

#include "actors/view.hpp"

namespace darwin::view_detail {

using json = nlohmann::json;

void goal_view::on(const goal_progress& p) {
  auto event = [&](std::string e) {
    events.push_back(std::move(e));
    if (events.size() > 50)
      events.erase(events.begin());
  };
  if (p.kind == progress_kind::accepted) {
    *this = goal_view{};
    goal = p.goal;
    text = p.text;
    state = "running";
    return;
  }
  if (p.goal != goal) {
    // A goal begun before the view watched: follow it from here.
    *this = goal_view{};
    goal = p.goal;
    state = "running";
  }
  switch (p.kind) {
  case progress_kind::plan_received:
  case progress_kind::replanned:
    if (p.kind == progress_kind::replanned)
      ++replans;
    if (p.depth == 0)
      plan = {p.text};
    else
      plan.push_back(std::string(2 * std::size_t(p.depth), ' ') + p.text);
    event((p.kind == progress_kind::replanned ? "new plan " : "plan ")
          + p.text);
    break;
  case progress_kind::step_started:
    steps.push_back({p.text, "running", p.depth});
    break;
  case progress_kind::step_done: {
    auto it = std::find_if(steps.rbegin(), steps.rend(),
                           [](const step& s) { return s.state == "running"; });
    std::string body;
    for (auto u : p.body)
      body += (body.empty() ? " [body " : " ") + std::to_string(u);
    if (!body.empty())
      body += "]";
    if (it != steps.rend()) {
      it->state = p.ok ? "ok" : "failed";
      it->text = p.text + body;
    } else {
      steps.push_back({p.text + body, p.ok ? "ok" : "failed", p.depth});
    }
    state = "running";
    break;
  }
  case progress_kind::explored:
    ++explorations;
    event(p.text);
    break;
  case progress_kind::prompt:
    state = "asking";
    prompt = p.text;
    prompt_kind = p.prompt == darwin::prompt_kind::reward ? "reward" : "help";
    event("asks: " + p.text);
    return;
  case progress_kind::done:
  case progress_kind::failed:
    // A step the goal's end closes (the plan's last, `int`) ends with it.
    state = p.kind == progress_kind::done ? "done" : "failed";
    for (auto& s : steps)
      if (s.state == "running")
        s.state = p.kind == progress_kind::done ? "ok" : "failed";
    event(p.kind == progress_kind::done ? p.text : "failed: " + p.text);
    break;
  default:
    event(std::string(to_string(p.kind)) + ": " + p.text);
  }
  prompt.clear();
  prompt_kind.clear();
}

json goal_view::to_json() const {
  json j = {{"goal", goal},
            {"text", text},
            {"state", state},
            {"prompt", prompt},
            {"prompt_kind", prompt_kind},
            {"plan", plan},
            {"replans", replans},
            {"explorations", explorations},
            {"events", events}};
  json st = json::array();
  for (const auto& s : steps)
    st.push_back({{"text", s.text}, {"state", s.state}, {"depth", s.depth}});
  j["steps"] = std::move(st);
  return j;
}

} // namespace darwin::view_detail
