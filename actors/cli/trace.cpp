/// @file
/// `darwin trace`: a node's JSON-lines message trace as Chrome trace JSON
/// (Perfetto) or a Mermaid sequence diagram.

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "actors/cli/cli.hpp"
#include "io/files/atomic_file.hpp"
#include "io/trace/trace_convert.hpp"
#include "io/trace/trace_sink.hpp"

namespace darwin::cli {

namespace {

std::string shift_text(int64_t ns) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%+.3f ms", static_cast<double>(ns) / 1e6);
  return buf;
}

// `darwin trace merge A.jsonl B.jsonl ... --out M`: one timeline.
void add_trace_merge(CLI::App* trace, action& act) {
  struct options {
    std::vector<std::string> in;
    std::string out;
  };
  auto o = std::make_shared<options>();
  auto* m = trace->add_subcommand(
    "merge", "Merge the traces of a deployment's nodes into one timeline "
             "(clocks aligned from the requests between them); then 'darwin "
             "trace M --to perfetto OUT' shows one process per node.");
  m->add_option("FILES", o->in, "one trace per node, the reference first")
    ->required()
    ->expected(2, -1);
  m->add_option("-o,--out", o->out, "the merged trace (JSON lines)")
    ->required();
  m->callback([o, &act] {
    act = [o] {
      std::vector<std::vector<trace_record>> traces;
      for (const auto& f : o->in)
        traces.push_back(io::read_trace(f));
      std::vector<io::node_alignment> how;
      const auto merged = io::merge_traces(traces, &how);
      std::string text;
      for (const auto& r : merged) {
        io::append_json_line(text, r);
        text += '\n';
      }
      io::write_file_atomically(o->out, text);
      for (const auto& a : how)
        std::cout << "  " << a.node << ": "
                  << (a.reference.empty()
                        ? (a.pairs == 0 && &a != &how.front()
                             ? std::string{"no request with the others: "
                                           "its own clock"}
                             : std::string{"the reference clock"})
                        : shift_text(a.offset_ns) + " to " + a.reference
                            + "'s clock, from " + std::to_string(a.pairs)
                            + " request(s)")
                  << "\n";
      std::cout << "wrote " << o->out << " (" << merged.size() << " records of "
                << traces.size() << " nodes)\n";
      return 0;
    };
  });
}

} // namespace

void add_trace(CLI::App& app, action& act) {
  struct options {
    std::string in, format, out;
    uint32_t goal = 0;
  };
  auto o = std::make_shared<options>();
  auto* t = app.add_subcommand(
    "trace", "Convert a JSON-lines trace (darwin run --trace FILE) to Chrome "
             "trace JSON (open it in Perfetto) or a Mermaid sequence "
             "diagram (Markdown).");
  t->add_option("FILE", o->in, "the trace");
  t->add_option("--to", o->format, "perfetto or mermaid")
    ->check(CLI::IsMember({"perfetto", "mermaid"}));
  t->add_option("OUT", o->out, "the file to write (atomically)");
  t->add_option("--goal", o->goal,
                "only user goal N: from the user_goal request to its end, "
                "without the directory's lookups");
  add_trace_merge(t, act);
  t->callback([o, t, &act] {
    if (!t->get_subcommands().empty())
      return; // merge
    act = [o] {
      if (o->in.empty() || o->out.empty() || o->format.empty())
        throw usage_error("give FILE --to perfetto|mermaid OUT, or 'merge'");
      auto records = io::read_trace(o->in);
      if (o->goal != 0)
        records = io::goal_records(records, o->goal);
      io::write_file_atomically(o->out, o->format == "perfetto"
                                          ? io::to_perfetto(records)
                                          : io::to_mermaid(records));
      std::cout << "wrote " << o->out << " (" << records.size() << " records, "
                << o->format << ")\n";
      return 0;
    };
  });
}

} // namespace darwin::cli
