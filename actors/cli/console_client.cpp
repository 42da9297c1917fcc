/// @file
/// `darwin console --connect HOST:PORT`: the console of a node that
/// listens (darwin.console.port), from another terminal or machine: the
/// same commands, the goal's story and the observer's prompts.

#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "actors/cli/cli.hpp"
#include "actors/cli/console_commands.hpp"
#include "actors/cli/line_input.hpp"
#include "actors/cli/remote_console.hpp"
#include "io/files/token.hpp"
#include "io/rpc/line_client.hpp"
#include "io/text/numbers.hpp"

namespace darwin::cli {

namespace {

struct console_options {
  std::string connect = "127.0.0.1:10600";
  std::string token_file;
  std::string script;
};

// "HOST:PORT" or "[V6]:PORT".
std::pair<std::string, uint16_t> address_of(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0)
    throw usage_error("--connect wants HOST:PORT, not " + io::quoted(text));
  std::string host = text.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  long long port = 0;
  try {
    port =
      io::parse_integer(text.substr(colon + 1), "--connect's port", 1, 65535);
  } catch (const std::invalid_argument& e) {
    throw usage_error(e.what());
  }
  return {host, static_cast<uint16_t>(port)};
}

int run_client(const console_options& o) {
  const auto [host, port] = address_of(o.connect);
  io::line_client client{host, port, std::chrono::milliseconds(0)};
  // Prints what the node sends up to the end of a reply: ok or failed.
  auto reply = [&client] {
    for (;;) {
      auto l = client.read_line();
      if (!l.empty() && l[0] == end_of_reply)
        return l.find("ok") != std::string::npos;
      std::cout << io::visible(l) << "\n" << std::flush;
    }
  };
  std::ifstream script;
  if (!o.script.empty()) {
    script.open(o.script);
    if (!script)
      throw std::runtime_error("cannot open script '" + o.script + "'");
  }
  std::vector<std::size_t> failed;
  try {
    client.connect();
    reply(); // the greeting
    if (!o.token_file.empty()) {
      client.send("AUTH " + io::read_token(o.token_file));
      if (!reply())
        return 1;
    }
    std::istream& in = o.script.empty() ? std::cin : script;
    line_input input{in, o.script.empty() && stdin_is_terminal(),
                     "darwin@" + o.connect + "> "};
    std::size_t number = 0;
    for (std::string line; input.next(line);) {
      ++number;
      const auto l = split_line(line);
      if (!input.terminal()) {
        if (l.comment || l.words.empty())
          continue;
        if (!o.script.empty())
          std::cout << "> " << io::visible(line) << "\n";
      }
      client.send(line);
      if (!reply())
        failed.push_back(number);
      if (!l.words.empty() && find_command(l.words[0]) != nullptr
          && find_command(l.words[0])->word == "quit")
        break;
    }
  } catch (const io::line_error& e) {
    std::cerr << "darwin console: the node at " << client.address() << " "
              << e.what() << "\n";
    return 1;
  }
  if (!failed.empty() && !(o.script.empty() && stdin_is_terminal())) {
    std::cerr << "darwin console: " << failed_lines_text(failed) << "\n";
    return 1;
  }
  return 0;
}

} // namespace

void add_console(CLI::App& app, action& act) {
  auto o = std::make_shared<console_options>();
  auto* c = app.add_subcommand(
    "console", "The console of a running node that listens "
               "(darwin.console.port): the same commands and prompts as "
               "'darwin run', over TCP.");
  c->add_option("--connect", o->connect, "the node's HOST:PORT")
    ->capture_default_str();
  c->add_option("--token-file", o->token_file,
                "send AUTH with the token in FILE first (a node whose "
                "darwin.console.token-file is set asks for it)");
  c->add_option("--script", o->script,
                "send the commands in FILE instead of stdin; exits 1 when one "
                "failed (a line expected to fail starts with '!')");
  c->callback([o, &act] { act = [o] { return run_client(*o); }; });
}

} // namespace darwin::cli
