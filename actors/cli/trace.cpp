/// @file
/// `darwin trace`: a node's JSON-lines message trace as Chrome trace JSON
/// (Perfetto) or a Mermaid sequence diagram.

#include <iostream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "actors/cli/cli.hpp"
#include "io/files/atomic_file.hpp"
#include "io/trace/trace_convert.hpp"
#include "io/trace/trace_sink.hpp"

namespace darwin::cli {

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
  t->add_option("FILE", o->in, "the trace")->required();
  t->add_option("--to", o->format, "perfetto or mermaid")
    ->required()
    ->check(CLI::IsMember({"perfetto", "mermaid"}));
  t->add_option("OUT", o->out, "the file to write (atomically)")->required();
  t->add_option("--goal", o->goal,
                "only user goal N: from the user_goal request to its end, "
                "without the directory's lookups");
  t->callback([o, &act] {
    act = [o] {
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
