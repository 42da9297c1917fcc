#include "io/trace/trace_convert.hpp"

#include <algorithm>
#include <map>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include <nlohmann/json.hpp>

namespace darwin::io {

std::string display_name(const std::string& actor) {
  auto hash = actor.find('#');
  if (hash == std::string::npos)
    return actor;
  auto at = actor.find('@', hash);
  auto base = actor.substr(0, hash);
  if (at == std::string::npos)
    return base;
  return base + actor.substr(at);
}

namespace {

// The node an actor lives on: NAME#ID@NODE, where NAME may carry its own
// '@' (a remote front: "world@perception#13@cognition" lives on cognition).
std::string node_of(const std::string& actor, const std::string& fallback) {
  const auto hash = actor.rfind('#');
  const auto at = actor.find('@', hash == std::string::npos ? 0 : hash);
  return at == std::string::npos ? fallback : actor.substr(at + 1);
}

} // namespace

std::string to_perfetto(const std::vector<trace_record>& records) {
  using nlohmann::json;
  json events = json::array();
  std::map<std::string, int> pids;                 // node -> pid
  std::map<std::string, std::pair<int, int>> tids; // actor -> (pid, tid)
  auto pid_of = [&](const std::string& node) {
    auto i = pids.find(node);
    if (i != pids.end())
      return i->second;
    int pid = static_cast<int>(pids.size()) + 1;
    pids.emplace(node, pid);
    events.push_back({{"ph", "M"},
                      {"name", "process_name"},
                      {"pid", pid},
                      {"args", {{"name", "node " + node}}}});
    return pid;
  };
  auto tid_of = [&](const std::string& actor, const std::string& node) {
    auto i = tids.find(actor);
    if (i != tids.end())
      return i->second;
    int pid = pid_of(node_of(actor, node));
    int tid = static_cast<int>(tids.size()) + 1;
    tids.emplace(actor, std::make_pair(pid, tid));
    events.push_back({{"ph", "M"},
                      {"name", "thread_name"},
                      {"pid", pid},
                      {"tid", tid},
                      {"args", {{"name", actor}}}});
    return std::make_pair(pid, tid);
  };
  int64_t t0 = records.empty() ? 0 : records.front().time_ns;
  for (auto& r : records)
    t0 = std::min(t0, r.time_ns);
  std::unordered_map<std::string, int> flow_ids;
  for (auto& r : records) {
    auto [pid, tid] = tid_of(r.receiver, r.node);
    double ts_us = static_cast<double>(r.time_ns - t0) / 1000.0;
    json ev = {{"ph", "X"},
               {"name", r.type},
               {"cat", r.kind},
               {"pid", pid},
               {"tid", tid},
               {"ts", ts_us},
               {"dur", 1.0},
               {"args",
                {{"from", r.sender},
                 {"to", r.receiver},
                 {"request", r.request_id},
                 {"content", r.content}}}};
    events.push_back(ev);
    if (r.request_id.empty())
      continue;
    if (r.kind == "request") {
      int id = static_cast<int>(flow_ids.size()) + 1;
      flow_ids[r.request_id] = id;
      events.push_back({{"ph", "s"},
                        {"name", "request"},
                        {"cat", "flow"},
                        {"id", id},
                        {"pid", pid},
                        {"tid", tid},
                        {"ts", ts_us}});
    } else if (r.kind == "response") {
      auto i = flow_ids.find(r.request_id);
      if (i == flow_ids.end())
        continue;
      events.push_back({{"ph", "f"},
                        {"bp", "e"},
                        {"name", "request"},
                        {"cat", "flow"},
                        {"id", i->second},
                        {"pid", pid},
                        {"tid", tid},
                        {"ts", ts_us}});
    }
  }
  json doc = {{"traceEvents", events}, {"displayTimeUnit", "ms"}};
  return doc.dump(1, ' ', false, json::error_handler_t::replace);
}

namespace {

// Mermaid message text may not hold ';', '#' or newlines.
std::string mermaid_text(const std::string& s, std::size_t max_len = 60) {
  std::string out;
  for (char c : s) {
    if (out.size() >= max_len) {
      out += "...";
      break;
    }
    switch (c) {
    case ';':
      out += ',';
      break;
    case '#':
      out += "nr";
      break;
    case '\n':
    case '\r':
    case '\t':
      out += ' ';
      break;
    case '<':
      out += "#lt;";
      break;
    case '>':
      out += "#gt;";
      break;
    default:
      out += c;
    }
  }
  return out;
}

} // namespace

std::string to_mermaid(const std::vector<trace_record>& records,
                       std::size_t max_messages) {
  std::ostringstream os;
  os << "```mermaid\nsequenceDiagram\n";
  std::map<std::string, std::string> alias; // display name -> alias
  std::vector<std::string> order;
  auto alias_of = [&](const std::string& actor) {
    auto name = display_name(actor);
    auto i = alias.find(name);
    if (i != alias.end())
      return i->second;
    auto a = "a" + std::to_string(alias.size() + 1);
    alias.emplace(name, a);
    order.push_back(name);
    return a;
  };
  std::ostringstream body;
  std::size_t drawn = 0;
  auto t0 = records.empty() ? 0 : records.front().time_ns;
  for (auto& r : records) {
    if (drawn == max_messages)
      break;
    ++drawn;
    if (r.kind == "event") {
      auto to = alias_of(r.receiver);
      body << "    Note over " << to << ": " << mermaid_text(r.type) << " "
           << mermaid_text(r.content) << "\n";
      continue;
    }
    auto from = alias_of(r.sender);
    auto to = alias_of(r.receiver);
    const char* arrow = r.kind == "request"    ? "->>"
                        : r.kind == "response" ? "-->>"
                                               : "-)";
    double ms = static_cast<double>(r.time_ns - t0) / 1e6;
    std::ostringstream label;
    label.precision(3);
    label << std::fixed << ms << " ms ";
    // An atom's content starts with the atom itself: do not say it twice.
    if (r.content.rfind(r.type, 0) == 0)
      label << r.content;
    else
      label << r.type << " " << r.content;
    body << "    " << from << arrow << to << ": "
         << mermaid_text(label.str(), 80) << "\n";
  }
  for (auto& name : order)
    os << "    participant " << alias[name] << " as " << mermaid_text(name)
       << "\n";
  os << body.str();
  if (drawn < records.size() && !order.empty())
    os << "    Note over " << alias[order.front()] << ": "
       << (records.size() - drawn) << " more messages not drawn\n";
  os << "```\n";
  return os.str();
}

} // namespace darwin::io

namespace darwin::io {

std::vector<trace_record> goal_records(const std::vector<trace_record>& records,
                                       uint32_t goal) {
  const std::string id = "goal_progress(" + std::to_string(goal) + ", ";
  // The kind as the message's content names it ("goal_progress(1,
  // accepted, ..."); traces from before progress kinds were an enum quote
  // it.
  auto is_progress = [&](const trace_record& r, const std::string& kind) {
    return r.type == "darwin::goal_progress"
           && (r.content.rfind(id + kind + ", ", 0) == 0
               || r.content.rfind(id + "\"" + kind + "\"", 0) == 0);
  };
  // The goal's acceptance, the user_goal request before it, its end.
  std::size_t accepted = records.size(), end = records.size();
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (accepted == records.size() && is_progress(records[i], "accepted"))
      accepted = i;
    if (accepted < records.size()
        && (is_progress(records[i], "done")
            || is_progress(records[i], "failed"))) {
      end = i;
      break;
    }
  }
  if (accepted == records.size()) {
    std::string goals;
    for (const auto& r : records)
      if (r.type == "darwin::goal_progress"
          && (r.content.find(", accepted, ") != std::string::npos
              || r.content.find("\"accepted\"") != std::string::npos))
        goals += (goals.empty() ? "" : ", ")
                 + r.content.substr(14, r.content.find(',') - 14);
    throw std::invalid_argument(
      "the trace holds no goal " + std::to_string(goal)
      + (goals.empty() ? " (it holds no goal)"
                       : " (it holds goal " + goals + ")"));
  }
  std::size_t begin = accepted;
  while (begin > 0
         && !(records[begin].type == "darwin::user_goal"
              && records[begin].kind == "request"))
    --begin;
  // A console's request comes first; the front's forward follows it.
  while (begin > 0 && records[begin - 1].type == "darwin::user_goal")
    --begin;
  if (end == records.size())
    end = records.size() - 1; // the trace ends while the goal runs
  std::unordered_set<std::string> lookups;
  std::vector<trace_record> out;
  for (std::size_t i = begin; i <= end; ++i) {
    const auto& r = records[i];
    if (r.type == "'lookup'") {
      lookups.insert(r.request_id);
      continue;
    }
    if (r.kind == "response" && lookups.count(r.request_id) > 0)
      continue;
    out.push_back(r);
  }
  return out;
}

} // namespace darwin::io

namespace darwin::io {

namespace {

// Receipt times by request id: when the responder got the request, when
// the requester got the response.
struct receipts {
  std::unordered_map<std::string, int64_t> request, response;
};

receipts receipts_of(const std::vector<trace_record>& t) {
  receipts r;
  for (const auto& x : t) {
    if (x.request_id.empty())
      continue;
    if (x.kind == "request")
      r.request.emplace(x.request_id, x.time_ns);
    else if (x.kind == "response")
      r.response.emplace(x.request_id, x.time_ns);
  }
  return r;
}

std::string requester_of(const std::string& request_id) {
  return request_id.substr(0, request_id.find('/'));
}

// Bounds on d = offset(b) - offset(a): a request from a answered by b has
// b's receipt (+ d) before a's receipt of the answer; the other way round
// bounds d from below.
struct bounds {
  bool has_upper = false, has_lower = false;
  int64_t upper = 0, lower = 0;
  std::size_t pairs = 0;
};

bounds bound(const std::string& a, const receipts& ra, const std::string& b,
             const receipts& rb) {
  bounds out;
  for (const auto& [id, t_resp] : ra.response) {
    if (requester_of(id) != a)
      continue;
    auto got = rb.request.find(id);
    if (got == rb.request.end())
      continue;
    const int64_t u = t_resp - got->second;
    out.upper = out.has_upper ? std::min(out.upper, u) : u;
    out.has_upper = true;
    ++out.pairs;
  }
  for (const auto& [id, t_resp] : rb.response) {
    if (requester_of(id) != b)
      continue;
    auto got = ra.request.find(id);
    if (got == ra.request.end())
      continue;
    const int64_t l = got->second - t_resp;
    out.lower = out.has_lower ? std::max(out.lower, l) : l;
    out.has_lower = true;
    ++out.pairs;
  }
  return out;
}

int64_t pick(const bounds& b) {
  if (b.has_upper && b.has_lower)
    return b.lower <= b.upper ? (b.lower <= 0 && 0 <= b.upper
                                   ? 0
                                   : b.lower + (b.upper - b.lower) / 2)
                              : b.lower + (b.upper - b.lower) / 2;
  if (b.has_upper)
    return std::min<int64_t>(0, b.upper);
  if (b.has_lower)
    return std::max<int64_t>(0, b.lower);
  return 0;
}

} // namespace

std::vector<trace_record>
merge_traces(const std::vector<std::vector<trace_record>>& traces,
             std::vector<node_alignment>* alignment) {
  std::vector<std::string> nodes;
  std::vector<receipts> rs;
  for (const auto& t : traces) {
    if (t.empty())
      throw std::invalid_argument("a trace to merge holds no record");
    const auto& node = t.front().node;
    if (std::find(nodes.begin(), nodes.end(), node) != nodes.end())
      throw std::invalid_argument("two traces of node '" + node
                                  + "': merge one trace per node");
    nodes.push_back(node);
    rs.push_back(receipts_of(t));
  }
  // Align each node to the first already aligned node it exchanged
  // requests with (the first node is the reference).
  std::vector<node_alignment> align(traces.size());
  std::vector<bool> done(traces.size(), false);
  if (!traces.empty()) {
    align[0].node = nodes[0];
    done[0] = true;
  }
  for (bool progress = true; progress;) {
    progress = false;
    for (std::size_t b = 0; b < traces.size(); ++b) {
      if (done[b])
        continue;
      for (std::size_t a = 0; a < traces.size(); ++a) {
        if (!done[a])
          continue;
        const auto bd = bound(nodes[a], rs[a], nodes[b], rs[b]);
        if (bd.pairs == 0)
          continue;
        align[b] = {nodes[b], align[a].offset_ns + pick(bd), bd.pairs,
                    nodes[a]};
        done[b] = progress = true;
        break;
      }
    }
  }
  // A remote sender is "actor#ID@node" in its receiver's trace; its own
  // node's trace names it (as a receiver): use that name.
  std::unordered_map<std::string, std::string> names;
  for (const auto& t : traces)
    for (const auto& r : t)
      if (auto hash = r.receiver.find('#'); hash != std::string::npos)
        names.emplace(r.receiver.substr(hash), r.receiver);
  std::vector<trace_record> out;
  for (std::size_t k = 0; k < traces.size(); ++k) {
    if (!done[k])
      align[k] = {nodes[k], 0, 0, ""}; // no request with the others
    for (auto r : traces[k]) {
      r.time_ns += align[k].offset_ns;
      if (r.sender.rfind("actor#", 0) == 0)
        if (auto n = names.find(r.sender.substr(5)); n != names.end())
          r.sender = n->second;
      out.push_back(std::move(r));
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const trace_record& x, const trace_record& y) {
                     return x.time_ns < y.time_ns;
                   });
  if (alignment != nullptr)
    *alignment = std::move(align);
  return out;
}

} // namespace darwin::io
