#include "io/observer/teaching.hpp"

#include <sstream>
#include <stdexcept>

#include "io/text/numbers.hpp"
#include "io/text/words.hpp"
#include "neural/memory/schemas.hpp"

namespace darwin::io::observer {

namespace {

namespace mm = neural::memory;

std::vector<std::string> words_of(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> w;
  for (std::string x; in >> x;)
    w.push_back(x);
  return w;
}

// How many nouns an instruction with `action` takes: the primitives on one
// object may leave it to the goal's; pick-and-place, align and stack name
// the object and the target; help none; a verb without a primitive is a
// sub-goal on one object.
struct arity {
  std::size_t min = 1, max = 1;
  bool sub_goal = false;
};

arity arity_of(int action) {
  switch (action) {
  case mm::act::reach:
  case mm::act::grasp:
  case mm::act::search:
  case mm::act::push:
  case mm::act::observe:
    return {0, 1, false};
  case mm::act::pick_place:
  case mm::act::align_insert:
  case mm::act::stack:
    return {2, 2, false};
  case mm::act::seek_help:
    return {0, 0, false};
  default:
    return {1, 1, true};
  }
}

// "unknown verb 'pnq' (did you mean 'pnp'?); the verbs are rea, ..."
std::string unknown_word(const std::string& what, const std::string& w,
                         const std::vector<std::string>& all) {
  std::string list;
  for (const auto& x : all)
    list += (list.empty() ? "" : ", ") + x;
  const auto near = closest_word(w, all);
  return "unknown " + what + " '" + w + "'"
         + (near.empty() ? "" : " (did you mean '" + near + "'?)") + "; the "
         + what + "s are " + list;
}

std::string nouns_wanted(const arity& a) {
  if (a.max == 0)
    return "no noun";
  if (a.min == 0)
    return "one noun or none (then the goal's)";
  return a.min == 1 ? "one noun" : std::to_string(a.min) + " nouns";
}

} // namespace

teaching_dialog::teaching_dialog(neural::vocabulary v)
  : v_(std::move(v)) {
  bool has_int = false;
  for (const auto& x : v_.verbs)
    has_int = has_int || x.action == mm::act::terminate;
  if (!has_int)
    throw std::invalid_argument(
      "teaching needs the verb of action slot 6 (int) in the vocabulary");
}

std::string teaching_dialog::prompt() const {
  switch (stage_) {
  case stage::goal_verb:
    return "NewAsm: the goal to teach (a verb and a noun, e.g. asm comf; "
           "cancel to stop):";
  case stage::goal_noun:
    return "the object of '" + verb_ + "' (a noun, e.g. comf):";
  case stage::instruction:
    return "instruction " + std::to_string(steps_.size() + 1)
           + " (a verb and its nouns, e.g. pnp fuse stan; end when done):";
  case stage::reward:
    return "the reward (a whole number from 0 to "
           + std::to_string(mm::failure_reward - 1)
           + ", lower is better, e.g. 3):";
  case stage::done:
    return "taught: " + summary();
  case stage::cancelled:
    return "teaching cancelled: nothing taught";
  }
  return {};
}

const neural::vocabulary::verb*
teaching_dialog::find_verb(const std::string& w) const {
  for (const auto& x : v_.verbs)
    if (same_word(x.word, w))
      return &x;
  return nullptr;
}

const neural::vocabulary::noun*
teaching_dialog::find_noun(const std::string& w) const {
  for (const auto& x : v_.nouns)
    if (same_word(x.word, w))
      return &x;
  return nullptr;
}

std::string teaching_dialog::unknown_verb(const std::string& w) const {
  std::vector<std::string> all;
  for (const auto& x : v_.verbs)
    all.push_back(x.word);
  return unknown_word("verb", w, all);
}

std::string teaching_dialog::unknown_noun(const std::string& w) const {
  std::vector<std::string> all;
  for (const auto& x : v_.nouns)
    all.push_back(x.word);
  return unknown_word("noun", w, all);
}

int teaching_dialog::rows_used() const {
  int n = 0;
  for (const auto& s : steps_)
    n += 1 + static_cast<int>(s.nouns.size());
  return n;
}

std::string teaching_dialog::take_goal(const std::vector<std::string>& w) {
  if (stage_ == stage::goal_verb) {
    const auto* v = find_verb(w[0]);
    if (v == nullptr)
      return unknown_verb(w[0]);
    if (v->action == mm::act::terminate || v->action == mm::act::seek_help)
      return "'" + w[0]
             + "' cannot be a goal; a goal is a verb and a noun "
               "(e.g. asm comf)";
    if (w.size() > 2)
      return "a goal is a verb and one noun (e.g. asm comf), not "
             + std::to_string(w.size() - 1) + " nouns";
    verb_ = v->word;
    action_ = v->action;
    if (w.size() == 1) {
      stage_ = stage::goal_noun;
      return {};
    }
  } else if (w.size() != 1) {
    return "type one noun, the object of '" + verb_ + "'";
  }
  const auto& word = w.back();
  const auto* n = find_noun(word);
  if (n == nullptr)
    return unknown_noun(word);
  noun_ = n->word;
  object_ = n->hub;
  stage_ = stage::instruction;
  return {};
}

std::string
teaching_dialog::take_instruction(const std::vector<std::string>& w) {
  if (same_word(w[0], "end")) {
    if (w.size() > 1)
      return "'end' takes nothing after it";
    if (steps_.empty())
      return "teach at least one instruction before 'end'";
    stage_ = stage::reward;
    return {};
  }
  const auto* v = find_verb(w[0]);
  if (v == nullptr)
    return unknown_verb(w[0]);
  if (v->action == mm::act::terminate)
    return "type 'end' when the plan is complete ('" + w[0]
           + "' is written after the last instruction)";
  const auto a = arity_of(v->action);
  const std::size_t n = w.size() - 1;
  if (n < a.min || n > a.max)
    return "'" + v->word + "' takes " + nouns_wanted(a) + ", not "
           + std::to_string(n);
  instruction s;
  s.action = v->action;
  s.sub_goal = a.sub_goal;
  for (std::size_t i = 1; i < w.size(); ++i) {
    const auto* x = find_noun(w[i]);
    if (x == nullptr)
      return unknown_noun(w[i]);
    s.nouns.push_back(x->word);
  }
  const int need = 1 + static_cast<int>(s.nouns.size());
  if (rows_used() + need > instruction_rows)
    return "the sheet holds no more: this instruction needs "
           + std::to_string(need) + " row(s), "
           + std::to_string(instruction_rows - rows_used()) + " are left of "
           + std::to_string(instruction_rows) + "; type end";
  steps_.push_back(std::move(s));
  return {};
}

std::string teaching_dialog::feed(const std::string& line) {
  if (stage_ == stage::done || stage_ == stage::cancelled)
    return "the dialog has ended";
  const auto w = words_of(line);
  if (w.empty())
    return "empty line: " + prompt();
  if (w.size() == 1 && same_word(w[0], "cancel")) {
    stage_ = stage::cancelled;
    return {};
  }
  switch (stage_) {
  case stage::goal_verb:
  case stage::goal_noun:
    return take_goal(w);
  case stage::instruction:
    return take_instruction(w);
  case stage::reward: {
    if (w.size() != 1)
      return "type one whole number, the reward";
    const auto r = to_integer(w[0]);
    if (!r || *r < 0 || *r >= mm::failure_reward)
      return "the reward must be a whole number from 0 to "
             + std::to_string(mm::failure_reward - 1) + " ("
             + std::to_string(mm::failure_reward)
             + " marks a failed goal), not '" + w[0] + "'";
    reward_ = static_cast<int>(*r);
    stage_ = stage::done;
    return {};
  }
  default:
    return {};
  }
}

std::vector<neural::memory::sheet_row> teaching_dialog::rows() const {
  if (!finished())
    throw std::logic_error("teaching_dialog::rows before the dialog ended");
  std::vector<mm::sheet_row> out;
  for (const auto& s : steps_) {
    out.push_back(
      {s.sub_goal ? mm::row_kind::sub_goal : mm::row_kind::action, {s.action}});
    for (const auto& n : s.nouns)
      out.push_back({mm::row_kind::object_arg, find_noun(n)->hub});
  }
  out.push_back({mm::row_kind::action, {mm::act::terminate}});
  out.push_back({mm::row_kind::user_reward, {reward_}});
  out.push_back({mm::row_kind::root_goal, {action_}});
  out.push_back({mm::row_kind::goal_object, object_});
  return out;
}

std::string teaching_dialog::summary() const {
  std::string s = verb_ + " " + noun_ + ":";
  bool first = true;
  for (const auto& x : steps_) {
    std::string word;
    for (const auto& v : v_.verbs)
      if (v.action == x.action)
        word = v.word;
    s += (first ? " " : ", ") + word;
    for (const auto& n : x.nouns)
      s += " " + n;
    first = false;
  }
  return s + "; reward " + std::to_string(reward_);
}

} // namespace darwin::io::observer
