/// @file
/// `darwin options`: the services and node options of this build, from
/// their descriptors (actors/services.cpp); `--markdown` prints the table
/// of docs/running.md, `--write FILE` puts it there.

#include <fstream>
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "actors/cli/cli.hpp"
#include "actors/node.hpp"
#include "actors/option_table.hpp"
#include "io/files/atomic_file.hpp"

namespace darwin::cli {

namespace {

int print_text() {
  std::cout << "services (darwin.actors):\n";
  for (const auto& d : service_descriptors())
    std::cout << "  " << d.name << ": " << d.summary << "\n";
  std::cout << "\noptions (--darwin.KEY=VALUE, or KEY=VALUE in a "
               "deployment's [darwin] section):\n";
  for (const auto& r : option_rows(node_option_blocks()))
    std::cout << "  darwin." << r.key << " = " << r.default_text << "  ("
              << describe_value(r) << ")\n      " << r.help << "\n";
  return 0;
}

int write_doc(const std::string& path) {
  std::ifstream in{path};
  if (!in)
    throw std::runtime_error("cannot read '" + path + "'");
  std::stringstream text;
  text << in.rdbuf();
  const auto doc = text.str();
  const auto old = generated_part(doc);
  if (old.empty())
    throw std::runtime_error("'" + path + "' has no generated options part ("
                             + options_begin_mark + " ... " + options_end_mark
                             + ")");
  auto out = doc;
  out.replace(doc.find(old), old.size(), node_options_markdown());
  if (out == doc) {
    std::cout << path << ": up to date\n";
    return 0;
  }
  io::write_file_atomically(path, out);
  std::cout << path << ": options table written\n";
  return 0;
}

} // namespace

void add_options(CLI::App& app, action& act) {
  auto* cmd = app.add_subcommand(
    "options", "the services and node options of this build, with their "
               "defaults, ranges and choices");
  auto markdown = std::make_shared<bool>(false);
  auto write = std::make_shared<std::string>();
  cmd->add_flag("--markdown", *markdown,
                "print the Markdown table of docs/running.md");
  cmd->add_option("--write", *write,
                  "put the table into FILE's generated part (docs/running.md)");
  cmd->callback([&act, markdown, write] {
    act = [markdown, write] {
      if (!write->empty())
        return write_doc(*write);
      if (*markdown) {
        std::cout << node_options_markdown();
        return 0;
      }
      return print_text();
    };
  });
}

} // namespace darwin::cli
