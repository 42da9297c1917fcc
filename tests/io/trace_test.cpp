#include <algorithm>
#include <cstdio>
#include <fstream>
#include <set>
#include <string>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "io/trace/trace_convert.hpp"
#include "io/trace/trace_sink.hpp"

using namespace darwin;

namespace {

std::string temp_path(const char* name) {
  return std::string{"/tmp/darwin_test_"} + std::to_string(::getpid()) + "_"
         + name;
}

io::raw_trace_record raw(uint64_t from, uint64_t to, std::string type,
                         const char* kind, uint64_t requester = 0,
                         uint64_t number = 0) {
  io::raw_trace_record r;
  r.time_ns = io::trace_sink::now_ns();
  r.sender_id = from;
  r.receiver_id = to;
  r.type = std::move(type);
  r.kind = kind;
  r.requester_id = requester;
  r.request_number = number;
  r.content = "x \"quoted\"\n";
  return r;
}

} // namespace

TEST_CASE("the trace sink writes every record with resolved names",
          "[io][trace]") {
  auto path = temp_path("sink.jsonl");
  {
    io::trace_sink sink{path, "cell"};
    sink.name_actor(1, "observer");
    sink.name_actor(2, "pmp");
    sink.record(raw(1, 2, "pmp_request", "request", 1, 7));
    sink.record(raw(2, 1, "pmp_reply", "response", 1, 7));
    sink.flush();
    CHECK(sink.recorded() == 2);
    CHECK(sink.dropped() == 0);
  }
  auto records = io::read_trace(path);
  REQUIRE(records.size() == 2);
  CHECK(records[0].sender == "observer#1@cell");
  CHECK(records[0].receiver == "pmp#2@cell");
  CHECK(records[1].kind == "response");
  CHECK(records[1].request_id == "cell/1/7");
  CHECK(records[0].request_id == "cell/1/7");
  CHECK(records[0].content == "x \"quoted\"\n"); // escaped and read back
  std::remove(path.c_str());
}

TEST_CASE("the trace sink drops beyond its capacity instead of growing",
          "[io][trace]") {
  auto path = temp_path("cap.jsonl");
  io::trace_sink sink{path, "cell", 0};
  sink.record(raw(1, 2, "t", "async"));
  CHECK(sink.dropped() == 1);
  std::remove(path.c_str());
}

TEST_CASE("a malformed trace line is refused with its line number",
          "[io][trace]") {
  auto path = temp_path("bad.jsonl");
  {
    std::ofstream f{path};
    f << io::to_json_line(trace_record{1, "n", "a", "b", "t", "async", "", ""})
      << "\n{not json\n";
  }
  CHECK_THROWS_WITH(io::read_trace(path), Catch::Contains(":2:"));
  CHECK_THROWS_WITH(io::read_trace(temp_path("missing.jsonl")),
                    Catch::Contains("cannot open"));
  std::remove(path.c_str());
}

TEST_CASE("perfetto output links each request to its response", "[io][trace]") {
  std::vector<trace_record> rs = {
    {1000, "cell", "observer#1@cell", "pmp#2@cell", "pmp_request", "request",
     "cell/1/7", "reach"},
    {5000, "cell", "pmp#2@cell", "observer#1@cell", "pmp_reply", "response",
     "cell/1/7", "ok"},
  };
  auto doc = nlohmann::json::parse(io::to_perfetto(rs));
  int slices = 0, starts = 0, finishes = 0, threads = 0;
  for (auto& ev : doc.at("traceEvents")) {
    auto ph = ev.at("ph").get<std::string>();
    slices += ph == "X";
    starts += ph == "s";
    finishes += ph == "f";
    threads += ph == "M" && ev.at("name") == "thread_name";
  }
  CHECK(slices == 2);
  CHECK(starts == 1);
  CHECK(finishes == 1);
  CHECK(threads == 2);
  // A remote front (NAME@PEER#ID@NODE) lives on NODE: one process per node.
  std::vector<trace_record> fronts = {
    {1000, "cognition", "observer#1@cognition", "world@perception#13@cognition",
     "grab_atom", "request", "cognition/1/1", ""},
    {2000, "perception", "world@cognition#4@perception", "world#2@perception",
     "grab_atom", "request", "perception/1/1", ""},
  };
  std::set<std::string> processes;
  const auto fronts_doc = nlohmann::json::parse(io::to_perfetto(fronts));
  for (auto& ev : fronts_doc.at("traceEvents"))
    if (ev.at("ph") == "M" && ev.at("name") == "process_name")
      processes.insert(ev.at("args").at("name").get<std::string>());
  CHECK(processes
        == std::set<std::string>{"node cognition", "node perception"});
}

TEST_CASE("mermaid output draws requests, responses and events",
          "[io][trace]") {
  std::vector<trace_record> rs = {
    {0, "cell", "observer#1@cell", "pmp#2@cell", "pmp_request", "request",
     "cell/1/7", "a;b"},
    {10, "cell", "pmp#2@cell", "observer#1@cell", "pmp_reply", "response",
     "cell/1/7", ""},
    {20, "cell", "pmp#2@cell", "pmp#2@cell", "restart", "event", "",
     "pmp generation 1"},
  };
  auto md = io::to_mermaid(rs);
  CHECK(md.find("sequenceDiagram") != std::string::npos);
  CHECK(md.find("participant a1 as observer@cell") != std::string::npos);
  CHECK(md.find("a1->>a2:") != std::string::npos);
  CHECK(md.find("a2-->>a1:") != std::string::npos);
  CHECK(md.find("Note over a2: restart") != std::string::npos);
  CHECK(md.find("a;b") == std::string::npos); // ';' ends a Mermaid line
  // '<' and '>' as Mermaid's entity codes (HTML's end the line at ';').
  rs[0].content = "std::vector<int>";
  md = io::to_mermaid(rs);
  CHECK(md.find("std::vector#lt;int#gt;") != std::string::npos);
  CHECK(md.find("&lt;") == std::string::npos);
  CHECK(io::display_name("pmp~1#12@cell") == "pmp~1@cell");
}

TEST_CASE("one goal's records: from its user goal to its end, without the "
          "lookups",
          "[io][trace]") {
  auto rec = [](std::string type, std::string kind, std::string id,
                std::string content) {
    return trace_record{0,
                        "n",
                        "a#1@n",
                        "b#2@n",
                        std::move(type),
                        std::move(kind),
                        std::move(id),
                        std::move(content)};
  };
  const std::vector<trace_record> all = {
    rec("'ping'", "request", "n/1/1", "'ping'"), // before the goal
    rec("'lookup'", "request", "n/1/2", "'lookup', \"observer\""),
    rec("@actor", "response", "n/1/2", "16@n"),
    rec("darwin::user_goal", "request", "n/1/3", "user_goal(\"asm\", ...)"),
    rec("darwin::user_goal", "request", "n/16/1", "user_goal(\"asm\", ...)"),
    rec("darwin::goal_progress", "async", "",
        "goal_progress(2, accepted, 0, true, \"asm comf\", [], none)"),
    rec("'lookup'", "request", "n/17/1", "'lookup', \"opc\""),
    rec("@actor", "response", "n/17/1", "21@n"),
    rec("'scene'", "request", "n/17/2", "'scene'"),
    rec("darwin::scene", "response", "n/17/2", "scene(...)"),
    rec("darwin::goal_progress", "async", "",
        "goal_progress(2, done, 0, true, \"asm comf done\", [], none)"),
    rec("'ping'", "request", "n/1/4", "'ping'"), // after it
  };
  const auto g = io::goal_records(all, 2);
  REQUIRE(g.size() == 6);
  CHECK(g.front().content == "user_goal(\"asm\", ...)");
  CHECK(g[3].type == "'scene'");
  CHECK_THAT(g.back().content, Catch::StartsWith("goal_progress(2, done, "));
  CHECK_THROWS_WITH(io::goal_records(all, 1),
                    "the trace holds no goal 1 (it holds goal 2)");
}

TEST_CASE("traces of several nodes merge into one timeline, clocks aligned "
          "from their requests and remote senders named",
          "[io][trace]") {
  // cognition asks action (request 7 of actor 3); each side records what it
  // received.
  auto rec = [](int64_t t, std::string node, std::string sender,
                std::string receiver, std::string kind, std::string id) {
    return trace_record{t,
                        std::move(node),
                        std::move(sender),
                        std::move(receiver),
                        "pmp_request",
                        std::move(kind),
                        std::move(id),
                        ""};
  };
  const int64_t ms = 1000000;
  std::vector<trace_record> cognition{
    rec(100 * ms, "cognition", "pmp#9@action", "observer~0#3@cognition",
        "response", "cognition/3/7"),
    rec(90 * ms, "cognition", "observer~0#3@cognition", "pmp#9@cognition",
        "async", "")};
  std::vector<trace_record> action{
    rec(99 * ms, "action", "actor#3@cognition", "pmp~0#9@action", "request",
        "cognition/3/7"),
    rec(101 * ms, "action", "pmp~0#9@action", "grasp~0#4@action", "request",
        "cognition/9/1"),
  };
  // Requests one way only bound the offset from above: the answer came
  // 1 ms after the request's receipt, so the clocks need no shift.
  std::vector<io::node_alignment> how;
  auto m = io::merge_traces({cognition, action}, &how);
  REQUIRE(m.size() == 4);
  CHECK(how[1].node == "action");
  CHECK(how[1].reference == "cognition");
  CHECK(how[1].pairs == 1);
  CHECK(how[1].offset_ns == 0);
  for (std::size_t k = 1; k < m.size(); ++k)
    CHECK(m[k - 1].time_ns <= m[k].time_ns);
  // The remote sender is named from its own node's trace.
  auto req = std::find_if(m.begin(), m.end(), [](const trace_record& r) {
    return r.kind == "request" && r.node == "action"
           && r.request_id == "cognition/3/7";
  });
  REQUIRE(req != m.end());
  CHECK(req->sender == "observer~0#3@cognition");
  // action's clock ahead: its receipt of the request (105 ms) would come
  // after cognition's receipt of the answer (100 ms).
  action[0].time_ns = 105 * ms;
  auto m2 = io::merge_traces({cognition, action}, &how);
  CHECK(how[1].offset_ns == -5 * ms); // the least shift that restores order
  CHECK(m2.size() == 4);
  CHECK_THROWS_WITH(io::merge_traces({cognition, cognition}),
                    Catch::Contains("two traces of node 'cognition'"));
}
