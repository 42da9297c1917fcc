#include "io/observer/goal.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "io/observer/strokes.hpp"
#include "io/text/words.hpp"
#include "neural/memory/schemas.hpp"

namespace darwin::io::observer {

namespace act = neural::memory::act;
using io::lower;

namespace {

// The primitive whose body states an action writes ("" for none).
const char* primitive_of(int action) {
  switch (action) {
  case act::search:
    return "search";
  case act::reach:
    return "reach";
  case act::grasp:
    return "grasp";
  case act::push:
    return "push";
  case act::pick_place:
    return "pick_place";
  case act::align_insert:
    return "align";
  case act::observe:
    return "observe";
  case act::seek_help:
    return "help";
  default:
    return "";
  }
}

constexpr const char* primitives[] = {"search",     "reach", "grasp",   "push",
                                      "pick_place", "align", "observe", "help"};

} // namespace

const char* to_string(command::kind k) {
  switch (k) {
  case command::kind::look:
    return "look";
  case command::kind::look_from_rest:
    return "look_from_rest";
  case command::kind::ask_plan:
    return "ask_plan";
  case command::kind::reach:
    return "reach";
  case command::kind::grasp:
    return "grasp";
  case command::kind::release:
    return "release";
  case command::kind::push:
    return "push";
  case command::kind::close_hand:
    return "close_hand";
  case command::kind::align:
    return "align";
  case command::kind::ask_user:
    return "ask_user";
  case command::kind::propose:
    return "propose";
  }
  return "?";
}

const char* to_string(report::kind k) {
  switch (k) {
  case report::kind::accepted:
    return "accepted";
  case report::kind::plan_received:
    return "plan_received";
  case report::kind::step_started:
    return "step_started";
  case report::kind::step_done:
    return "step_done";
  case report::kind::replanned:
    return "replanned";
  case report::kind::explored:
    return "explored";
  case report::kind::resumed:
    return "resumed";
  case report::kind::prompt:
    return "prompt";
  case report::kind::done:
    return "done";
  case report::kind::failed:
    return "failed";
  }
  return "?";
}

const char* to_string(state s) {
  switch (s) {
  case state::idle:
    return "idle";
  case state::looking:
    return "looking";
  case state::planning:
    return "planning";
  case state::running:
    return "running";
  case state::replanning:
    return "replanning";
  case state::done:
    return "done";
  case state::failed:
    return "failed";
  }
  return "?";
}

goal::goal(neural::vocabulary v, goal_options o)
  : v_(std::move(v))
  , o_(std::move(o)) {
  for (const char* p : primitives)
    for (const char* end : {"_ok", "_fail"})
      body_state(std::string(p) + end); // throws naming a missing one
}

const std::vector<int>& goal::body_state(const std::string& name) const {
  for (const auto& b : v_.body)
    if (b.name == name)
      return b.units;
  throw std::invalid_argument("the vocabulary has no body state '" + name
                              + "' (config/hubs/vocabulary.json, \"body\")");
}

command goal::start(const std::string& verb,
                    const std::vector<std::string>& nouns) {
  if (state_ != state::idle)
    throw std::invalid_argument(std::string("a goal is already ")
                                + to_string(state_));
  const auto v =
    std::find_if(v_.verbs.begin(), v_.verbs.end(),
                 [&](const auto& x) { return lower(x.word) == lower(verb); });
  if (v == v_.verbs.end()) {
    std::string known;
    for (const auto& x : v_.verbs)
      known += (known.empty() ? "" : ", ") + x.word;
    throw std::invalid_argument("unknown verb '" + verb + "' (" + known + ")");
  }
  if (nouns.size() != 1)
    throw std::invalid_argument("a goal is a verb and one noun ('" + v->word
                                + " comf'), not " + std::to_string(nouns.size())
                                + " nouns");
  const auto n =
    std::find_if(v_.nouns.begin(), v_.nouns.end(), [&](const auto& x) {
      return lower(x.word) == lower(nouns[0]);
    });
  if (n == v_.nouns.end()) {
    std::string known;
    for (const auto& x : v_.nouns)
      known += (known.empty() ? "" : ", ") + x.word;
    throw std::invalid_argument("unknown noun '" + nouns[0] + "' (" + known
                                + ")");
  }
  frame f;
  f.action = v->action;
  f.object = n->hub;
  f.noun = n->word;
  frames_ = {f};
  state_ = state::looking;
  say(report::kind::accepted, v->word + " " + n->word);
  waiting_ = command::kind::look;
  last_ = look_command();
  return last_;
}

command goal::look_command() {
  command c;
  c.what = command::kind::look;
  c.text = "refresh the PlaceMap";
  return c;
}

void goal::expect(bool ok, const char* what) const {
  if (!ok)
    throw std::logic_error(std::string("observer: ") + what + " while "
                           + to_string(state_) + ", waiting for "
                           + to_string(waiting_));
}

std::optional<command> goal::on_scene(std::vector<seen_object> objects) {
  expect(!finished() && waiting_ == command::kind::look, "a scene");
  seen_ = std::move(objects);
  if (state_ == state::looking) {
    if (resuming_) { // the step runs again from its start
      resuming_ = false;
      state_ = state::running;
      return begin_step();
    }
    state_ = state::planning;
    return ask_plan({});
  }
  // A step's look: fin finds its object, obs always sees.
  if (bound_noun_.empty() || bound(bound_noun_) != nullptr)
    return finish_step(outcome::success());
  // The arm may hide it: once, out of the camera's way and look again.
  if (!looked_from_rest_) {
    looked_from_rest_ = true;
    command c;
    c.what = command::kind::look_from_rest;
    c.text = bound_noun_
             + " not seen: the arm to its rest posture, then "
               "look again";
    last_ = c;
    return c;
  }
  return finish_step(
    outcome::failure(errc::not_found, bound_noun_ + " is not in the scene"));
}

command goal::ask_plan(const std::vector<int>& body) {
  const frame& f = frames_.back();
  command c;
  c.what = command::kind::ask_plan;
  c.query.goal_action = f.action;
  c.query.goal_object = f.object;
  std::set<std::string> kinds;
  for (const auto& s : seen_)
    if (kinds.insert(lower(s.kind)).second)
      for (const auto& n : v_.nouns)
        if (lower(n.word) == lower(s.kind))
          c.query.scene.push_back(n.hub);
  c.query.body = body;
  c.query.already_sent = f.sent;
  c.text = body.empty() ? "a plan" : "a plan after the failure";
  waiting_ = command::kind::ask_plan;
  last_ = c;
  return c;
}

std::optional<command> goal::on_plan(const plan_result& p) {
  expect(!finished() && waiting_ == command::kind::ask_plan, "a plan");
  frame& f = frames_.back();
  const bool after_failure = state_ == state::replanning;
  if (!p.found && !after_failure && o_.primitive_goals
      && is_primitive(f.action)) {
    // No memory of this goal, but its verb is one primitive: run it on the
    // goal's object (the manual's single known verbs, section 5.2).
    plan_result own;
    own.found = true;
    own.why = "no memory of this goal; its verb's own primitive";
    own.steps = {{f.action, false, {f.object}, false},
                 {act::terminate, false, {}, false}};
    return on_plan(own);
  }
  if (!p.found)
    return explore(after_failure
                     ? "no relevant memory after " + last_failure_ + " ("
                         + p.why + ")"
                     : "no relevant memory for '" + verb_word(f.action) + " "
                         + f.noun + "' (" + p.why + ")");
  // The user's goal whose effect holds already is done at once: nothing
  // to do, nothing to ask, nothing learnt.
  if (!after_failure && frames_.size() == 1) {
    if (const auto why = already_done(p); !why.empty()) {
      state_ = state::done;
      say(report::kind::done,
          verb_word(f.action) + " " + f.noun + " already done: " + why);
      return std::nullopt;
    }
  }
  f.plan = p;
  f.step = 0;
  f.sent.insert(f.sent.end(), p.sources.begin(), p.sources.end());
  std::string steps;
  for (const auto& s : p.steps)
    steps += (steps.empty() ? "" : ", ") + step_text(s);
  say(after_failure ? report::kind::replanned : report::kind::plan_received,
      steps + " ("
        + (p.reward >= 0 ? "reward " + std::to_string(p.reward) + "; "
                         : std::string())
        + p.why + ")");
  state_ = state::running;
  return begin_step();
}

std::optional<command> goal::begin_step() {
  looked_from_rest_ = false;
  frame& f = frames_.back();
  if (f.step >= f.plan.steps.size())
    return frame_done();
  const plan_step& s = f.plan.steps[f.step];
  say(report::kind::step_started, step_text(s));
  if (s.action == act::terminate && !s.sub_goal) {
    trace_.push_back({s.action, {}, {}, true});
    return frame_done();
  }
  if (s.sub_goal) {
    if (static_cast<int>(frames_.size()) > o_.max_depth)
      return finish_step(outcome::failure(errc::not_supported,
                                          "sub-goals nested deeper than "
                                            + std::to_string(o_.max_depth)));
    frame sub;
    sub.action = s.action;
    sub.object = s.objects.empty() ? f.object : s.objects[0];
    sub.noun = s.objects.empty() ? f.noun : noun_of(s.objects[0]);
    frames_.push_back(sub);
    state_ = state::planning;
    return ask_plan({});
  }
  if (auto failed = build_primitives(s))
    return finish_step(*failed);
  prim_ = 0;
  return issue();
}

command goal::issue() {
  const command& c = prims_[prim_];
  waiting_ = c.what;
  if (c.what == command::kind::ask_user)
    say(report::kind::prompt, c.text);
  last_ = c;
  return c;
}

std::optional<outcome> goal::build_primitives(const plan_step& s) {
  const frame& f = frames_.back();
  prims_.clear();
  check_scene_ = false;
  bound_noun_.clear();
  std::vector<std::string> nouns;
  for (const auto& o : s.objects)
    nouns.push_back(noun_of(o));
  if (nouns.empty())
    nouns.push_back(f.noun); // the basic schemas act on the goal's object
  // The objects the verb acts on, bound to the PlaceMap: the first (the
  // object) and, for pnp and ali, the second (the target).
  const std::size_t wanted =
    s.action == act::reach || s.action == act::grasp || s.action == act::push
      ? 1
    : s.action == act::pick_place || s.action == act::align_insert ? 2
                                                                   : 0;
  if (nouns.size() < wanted)
    return outcome::failure(errc::invalid_argument,
                            verb_word(s.action)
                              + " needs an object and a "
                                "target");
  const seen_object* bound_to[2] = {nullptr, nullptr};
  for (std::size_t i = 0; i < wanted; ++i)
    if (!(bound_to[i] = bound(nouns[i])))
      return outcome::failure(
        errc::not_found,
        (nouns[i].empty() ? std::string("an object") : nouns[i])
          + " is not in the PlaceMap (what the OPC saw)");
  const seen_object* o = bound_to[0];
  const seen_object* t = bound_to[1];
  using k = command::kind;
  switch (s.action) {
  case act::search:
  case act::observe:
    check_scene_ = true;
    bound_noun_ = s.action == act::search ? nouns[0] : std::string();
    prims_.push_back(command{k::look, {}, {}, {}, {}, {}, "look"});
    return std::nullopt;
  case act::reach: {
    command c{k::reach, o->id, {}, {}, {}, {}, "over " + o->id};
    c.to_m = o->at_m + Eigen::Vector3d(0, 0, o_.approach_m);
    prims_.push_back(c);
    return std::nullopt;
  }
  case act::grasp: {
    // A plan that grasps what the hand holds already (memory's plans may
    // repeat a grasp that once slipped): done, without letting go of it.
    if (holding_ && held_ == o->id)
      return outcome::success(o->id + " is in the gripper already");
    prims_.push_back(
      command{k::grasp, o->id, {}, {}, {}, {}, "grasp " + o->id});
    return std::nullopt;
  }
  case act::push: {
    const auto s = push_stroke(*o, o_);
    if (!s)
      return outcome::failure(errc::invalid_argument,
                              "the push direction is zero");
    command c{k::push, o->id, {}, {}, {}, {}, "push " + o->id};
    c.from_m = s->from_m;
    c.to_m = s->to_m;
    if (!holding_)
      prims_.push_back(
        command{k::close_hand, o->id, {}, {}, {}, {}, "close the hand"});
    prims_.push_back(c);
    return std::nullopt;
  }
  case act::pick_place: {
    const Eigen::Vector3d place = place_beside(*o, *t, o_);
    prims_.push_back(
      command{k::grasp, o->id, {}, {}, {}, {}, "grasp " + o->id});
    command carry{
      k::reach, o->id, t->id, {}, {}, {}, "carry " + o->id + " by " + t->id};
    carry.to_m = place + Eigen::Vector3d(0, 0, o_.carry_m);
    prims_.push_back(carry);
    // Set down, not dropped: a part let go in the air falls over.
    if (o->grasp_m.z() > 0) {
      command lower{k::reach,
                    o->id,
                    t->id,
                    {},
                    {},
                    {},
                    "set " + o->id + " down by " + t->id};
      lower.to_m =
        place + Eigen::Vector3d(0, 0, o->grasp_m.z() + o_.set_down_m);
      prims_.push_back(lower);
    }
    prims_.push_back(
      command{k::release, o->id, t->id, {}, {}, {}, "put " + o->id + " down"});
    return std::nullopt;
  }
  case act::align_insert: {
    if (!holding_)
      prims_.push_back(
        command{k::grasp, o->id, {}, {}, {}, {}, "grasp " + o->id});
    command c{k::align, o->id, t->id, {}, {}, {}, {}};
    c.text = "insert " + o->id + " into " + t->id;
    prims_.push_back(c);
    return std::nullopt;
  }
  case act::seek_help: {
    const std::string why = s.exploration && !last_failure_.empty()
                              ? ": " + last_failure_
                              : std::string{};
    command c{k::ask_user, {}, {}, {}, {}, {}, {}};
    c.text = "I cannot go on with '" + verb_word(f.action) + " " + f.noun + "'"
             + why + ". Fix the scene and type 1, or 0 to give up.";
    prims_.push_back(c);
    return std::nullopt;
  }
  default:
    return outcome::failure(errc::not_supported,
                            "no executor for '" + verb_word(s.action) + "'");
  }
}

std::optional<command> goal::on_primitive(const outcome& o) {
  expect(!finished() && state_ == state::running
           && waiting_ != command::kind::look
           && waiting_ != command::kind::ask_plan,
         "a primitive's outcome");
  if (!o.ok)
    return finish_step(o);
  const command::kind k = prims_[prim_].what;
  if (k == command::kind::grasp) {
    holding_ = true;
    held_ = prims_[prim_].object;
  }
  if (k == command::kind::release || k == command::kind::align) {
    holding_ = false;
    held_.clear();
  }
  if (++prim_ < prims_.size())
    return issue();
  return finish_step(o); // the last primitive's account is the step's
}

std::string goal::body_state_after(int action, const outcome& o) {
  const std::string p = primitive_of(action);
  if (o.ok || action == act::seek_help)
    return p + (o.ok ? "_ok" : "_fail");
  // A step that failed in one of its parts leaves that part's body state,
  // whatever the verb: its object was not where the PlaceMap is (a grasp,
  // a push, a pick-and-place of an object not seen) - a failed search;
  // the arm could not reach it (a grasp of an object beyond the task
  // workspace) - a failed reach, from which the body->action map proposes
  // a push. So what memory learns after one verb's failure serves the
  // others that meet it.
  if (o.code == errc::not_found)
    return "search_fail";
  if (o.code == errc::unreachable_target)
    return "reach_fail";
  return p + "_fail";
}

std::optional<command> goal::finish_step(const outcome& o) {
  frame& f = frames_.back();
  const plan_step& s = f.plan.steps[f.step];
  check_scene_ = false;
  const std::string p = primitive_of(s.action);
  std::vector<int> body;
  if (!p.empty())
    body = body_state(body_state_after(s.action, o));
  trace_.push_back(
    {s.action,
     s.objects.empty() ? std::vector<std::vector<int>>{f.object} : s.objects,
     body, o.ok, s.objects.empty(), s.exploration});
  say(report::kind::step_done,
      step_text(s)
        + (o.ok ? ": ok" + (o.why.empty() ? "" : " (" + o.why + ")")
                : ": failed (" + std::string{to_string(o.code)} + ": " + o.why
                    + ")"),
      o.ok, body);
  if (o.ok) {
    // An exploration that was the failed step itself (grasp again) did
    // what that step was for: it does not run a third time.
    if (s.exploration && f.step + 1 < f.plan.steps.size()
        && f.plan.steps[f.step + 1].action == s.action
        && f.plan.steps[f.step + 1].objects == s.objects)
      ++f.step;
    ++f.step;
    if (s.action == act::seek_help || s.exploration) {
      // The user fixed the scene, or an exploration changed it: look again
      // before the next step (the failed one, again) binds its objects.
      state_ = state::looking;
      resuming_ = true;
      last_ = look_command();
      waiting_ = last_.what;
      return last_;
    }
    return begin_step();
  }
  if (s.action == act::seek_help)
    return fail("the user gave up (" + o.why + ")");
  last_failure_ =
    step_text(s) + " failed (" + to_string(o.code) + ": " + o.why + ")";
  failed_body_ = body;
  if (f.replans >= o_.max_replans)
    return fail(step_text(s) + " failed after " + std::to_string(f.replans)
                + " new plans (" + o.why + ")");
  ++f.replans;
  state_ = state::replanning;
  return ask_plan(body);
}

std::optional<command> goal::frame_done() {
  if (frames_.size() == 1) {
    state_ = state::done;
    say(report::kind::done,
        verb_word(frames_[0].action) + " " + frames_[0].noun + " done");
    return std::nullopt;
  }
  frames_.pop_back();
  frame& parent = frames_.back();
  say(report::kind::step_done,
      step_text(parent.plan.steps[parent.step]) + ": ok");
  ++parent.step;
  return begin_step();
}

const std::vector<std::pair<explore_policy, const char*>>&
choices(explore_policy) {
  static const std::vector<std::pair<explore_policy, const char*>> c = {
    {explore_policy::help, "help"},
    {explore_policy::quit, "quit"},
    {explore_policy::propose, "propose"},
    {explore_policy::random, "random"}};
  return c;
}

std::optional<command> goal::explore(const std::string& why) {
  // Only after a failed step (a goal memory knows nothing of is taught,
  // not explored), within the goal's budget.
  if (o_.explore == explore_policy::quit || state_ != state::replanning
      || explorations_ >= o_.max_explorations)
    return fail(why);
  ++explorations_;
  if (o_.explore == explore_policy::help)
    return explore_with(act::seek_help, why);
  // Ask the body->action map what is worth trying from the failed state.
  explore_why_ = why;
  command c;
  c.what = command::kind::propose;
  c.query.body = failed_body_;
  c.text = "explorative actions";
  waiting_ = c.what;
  last_ = c;
  return c;
}

std::optional<command> goal::on_proposals(const std::vector<int>& actions) {
  expect(!finished() && waiting_ == command::kind::propose,
         "the body->action map's proposals");
  // What can run here: help, and the verbs with an executor (not int).
  std::vector<int> options;
  for (int a : actions)
    if (a == act::seek_help
        || (a != act::terminate && (is_primitive(a) || a == act::observe)))
      if (std::find(options.begin(), options.end(), a) == options.end())
        options.push_back(a);
  const std::string why = explore_why_;
  if (o_.explore == explore_policy::random) {
    // Quitting is one of the choices; help always another.
    if (std::find(options.begin(), options.end(), act::seek_help)
        == options.end())
      options.push_back(act::seek_help);
    const auto n = static_cast<uint32_t>(options.size() + 1);
    // A hash of (seed, draw): the same seed, the same choices.
    uint32_t x = o_.explore_seed * 2654435761u + 40503u * ++explore_draws_;
    x ^= x >> 15;
    x *= 2246822519u;
    x ^= x >> 13;
    const uint32_t pick = x % n;
    if (pick == n - 1)
      return fail(why + "; the exploration chose to quit (random, seed "
                  + std::to_string(o_.explore_seed) + ")");
    return explore_with(options[pick], why);
  }
  // "propose": the first not tried yet, help last.
  for (int a : options)
    if (a != act::seek_help
        && std::find(tried_.begin(), tried_.end(), a) == tried_.end()) {
      tried_.push_back(a);
      return explore_with(a, why);
    }
  return explore_with(act::seek_help, why);
}

std::optional<command> goal::explore_with(int action, const std::string& why) {
  // The explorative step goes in before the failed one, which then runs
  // again; on the failed step's objects (a push or a grasp acts on them).
  frame& f = frames_.back();
  const plan_step& failed = f.plan.steps[f.step];
  plan_step x{action, false, {}, true};
  if (action != act::seek_help && action != act::observe)
    x.objects = failed.objects;
  f.plan.steps.insert(f.plan.steps.begin() + static_cast<long>(f.step), x);
  const std::string what = action == act::seek_help
                             ? std::string("asking for help")
                             : "trying " + step_text(f.plan.steps[f.step]);
  std::string note =
    action == act::seek_help ? std::string("seek help") : verb_word(action);
  if (action != act::seek_help && action != act::observe) {
    if (x.objects.empty())
      note += " " + f.noun;
    for (const auto& o : x.objects)
      note += " " + noun_of(o);
  }
  explored_.push_back(note);
  say(report::kind::explored, what + ", then "
                                + step_text(f.plan.steps[f.step + 1])
                                + " again (" + why + ")");
  state_ = state::running;
  return begin_step();
}

std::optional<command> goal::fail(const std::string& why) {
  state_ = state::failed;
  reason_ = why;
  say(report::kind::failed, why, false);
  return std::nullopt;
}

std::optional<command> goal::on_lost(const std::string& why) {
  if (finished() || state_ == state::idle)
    return std::nullopt;
  if (resumes_ >= o_.max_resumes)
    return fail("lost a service " + std::to_string(resumes_ + 1) + " times ("
                + why + ")");
  ++resumes_;
  say(report::kind::resumed, why, false);
  if (state_ == state::running) { // look again, then the step from its start
    resuming_ = true;
    state_ = state::looking;
    last_ = look_command();
  }
  waiting_ = last_.what; // else the same request again
  return last_;
}

void goal::on_deadline() {
  if (!finished() && state_ != state::idle)
    fail("the goal's deadline passed");
}

bool goal::on_interrupt() {
  if (finished() || state_ == state::idle)
    return false;
  fail(interrupted_reason);
  return true;
}

std::vector<report> goal::take_reports() {
  std::vector<report> out;
  out.swap(reports_);
  return out;
}

std::optional<experience> goal::learnt(std::string* why_not) const {
  auto none = [&](const char* why) -> std::optional<experience> {
    if (why_not)
      *why_not = why;
    return std::nullopt;
  };
  if (!finished() || frames_.empty())
    return none("the goal has not ended");
  if (!o_.learn)
    return none("learning is off");
  const bool failed = state_ == state::failed;
  if (failed && !o_.store_failures)
    return none("the goal failed, and failures are not stored");
  if (!failed && explorations_ == 0)
    return none("done without exploring: memory knew every step");
  auto x = form_experience(trace_, frames_[0].action, frames_[0].object, failed,
                           why_not);
  if (x) {
    // What it tried, in order ("explored: fin fuse, seek help; rea fuse").
    std::string tried;
    for (const auto& e : explored_)
      tried += (tried.empty() ? "" : ", ") + e;
    x->note = (failed ? "failed: " : "explored: " + tried + "; ")
              + verb_word(frames_[0].action) + " " + frames_[0].noun;
  }
  return x;
}

std::vector<neural::memory::sheet_row> goal::present_rows() const {
  using neural::memory::row_kind;
  std::vector<neural::memory::sheet_row> rows;
  for (const auto& e : trace_) {
    rows.push_back({row_kind::action, {e.action}});
    for (const auto& o : e.objects)
      if (e.action != act::terminate)
        rows.push_back({row_kind::object_arg, o});
    if (!e.body.empty())
      rows.push_back({row_kind::body_state, e.body});
  }
  return rows;
}

bool goal::is_primitive(int action) {
  switch (action) {
  case act::reach:
  case act::grasp:
  case act::push:
  case act::search:
  case act::observe:
    return true;
  default:
    return false;
  }
}

std::string goal::noun_of(const std::vector<int>& code) const {
  for (const auto& n : v_.nouns) {
    std::size_t shared = 0;
    for (int j : code)
      shared += std::count(n.hub.begin(), n.hub.end(), j) > 0;
    if (2 * shared > code.size())
      return n.word;
  }
  return {};
}

std::string goal::already_done(const plan_result& p) const {
  const plan_step* last = nullptr;
  for (const auto& s : p.steps)
    if (s.action != act::terminate && !s.sub_goal)
      last = &s;
  if (last == nullptr || last->objects.empty())
    return {};
  const std::string noun = noun_of(last->objects[0]);
  if (last->action == act::grasp) {
    const auto* held = holding_ ? bound_id(held_) : nullptr;
    if (held != nullptr && lower(held->kind) == lower(noun))
      return held_ + " is in the gripper";
    return {};
  }
  if (last->action != act::align_insert || last->objects.size() < 2)
    return {};
  const std::string target = noun_of(last->objects[1]);
  // A part whose frame (its bottom's centre) sits below a hole's entry,
  // on its axis within the hole's clearance.
  for (const auto& part : seen_) {
    if (lower(part.kind) != lower(noun))
      continue;
    for (const auto& t : seen_) {
      if (lower(t.kind) != lower(target))
        continue;
      for (std::size_t k = 0; k < t.holes_m.size(); ++k) {
        const Eigen::Vector3d d = part.at_m - t.holes_m[k];
        if (d.head<2>().norm() <= o_.inserted_within_m
            && d.z() < -o_.inserted_within_m)
          return part.id + " is in hole " + std::to_string(k) + " of " + t.id;
      }
    }
  }
  return {};
}

const seen_object* goal::bound_id(const std::string& id) const {
  for (const auto& s : seen_)
    if (s.id == id)
      return &s;
  return nullptr;
}

const seen_object* goal::bound(const std::string& noun) const {
  if (noun.empty())
    return nullptr;
  for (const auto& s : seen_)
    if (lower(s.kind) == lower(noun))
      return &s;
  return nullptr;
}

std::string goal::verb_word(int action) const {
  for (const auto& x : v_.verbs)
    if (x.action == action)
      return x.word;
  return std::to_string(action);
}

std::string goal::step_text(const plan_step& s) const {
  std::string t = verb_word(s.action);
  for (const auto& o : s.objects) {
    const std::string n = noun_of(o);
    t += " " + (n.empty() ? std::string("?") : n);
  }
  return s.exploration ? "[" + t + "]" : t;
}

void goal::say(report::kind k, std::string text, bool ok,
               std::vector<int> body) {
  reports_.push_back({k, static_cast<int>(frames_.size()) - 1, ok,
                      std::move(text), std::move(body)});
}

} // namespace darwin::io::observer
