/// @file
/// The `darwin` executable: a dispatcher over the subcommands in
/// actors/cli/ (one CLI11 application; `darwin --help` lists them).

#include <algorithm>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "actors/cli/cli.hpp"
#include "io/log/log.hpp"
#include "io/robot/robot_config.hpp"
#include "io/text/words.hpp"

namespace darwin::cli {

namespace {

/// The full name of a parsed (sub)command: "darwin memory list".
std::string path_of(const CLI::App* a) {
  std::string out;
  for (; a != nullptr; a = a->get_parent())
    out = a->get_name() + (out.empty() ? "" : " " + out);
  return out;
}

/// The deepest subcommand the command line chose.
CLI::App* chosen(CLI::App& app) {
  CLI::App* a = &app;
  while (!a->get_subcommands().empty())
    a = a->get_subcommands().front();
  return a;
}

int usage(const CLI::App& a, const std::string& msg) {
  std::cerr << path_of(&a) << ": " << msg << " (try '" << path_of(&a)
            << " --help')\n";
  return 2;
}

} // namespace

/// "unknown option '--bogus' (did you mean '--seed'?)", or the valid ones.
std::string unknown_option(const CLI::App& a, const std::string& arg) {
  const auto name = arg.substr(0, arg.find('='));
  std::string best;
  std::size_t best_d = std::string::npos;
  std::string all;
  for (const auto* o : a.get_options()) {
    for (const auto& l : o->get_lnames()) {
      const auto d = io::typo_distance(name, "--" + l);
      if (d < best_d) {
        best_d = d;
        best = "--" + l;
      }
      all += (all.empty() ? "" : ", ") + ("--" + l);
    }
  }
  std::string msg = "unknown option '" + name + "'";
  if (!best.empty()
      && best_d <= std::max<std::size_t>(1, (name.size() - 2) / 3))
    return msg + " (did you mean '" + best + "'?)";
  // A shortened option: the one long option it begins.
  std::string begun;
  int begins = 0;
  for (const auto* o : a.get_options())
    for (const auto& l : o->get_lnames())
      if (name.size() > 3 && ("--" + l).rfind(name, 0) == 0) {
        begun = "--" + l;
        ++begins;
      }
  if (begins == 1)
    return msg + " (did you mean '" + begun + "'?)";
  return msg + (all.empty() ? "" : " (options: " + all + ")");
}

/// "unexpected argument 'lst' (did you mean 'list'?)", or the commands of
/// `a` when it has some.
std::string unexpected_argument(const CLI::App& a, const std::string& arg) {
  std::vector<std::string> commands;
  std::string all;
  for (const auto* sub : a.get_subcommands({})) {
    commands.push_back(sub->get_name());
    all += (all.empty() ? "" : ", ") + sub->get_name();
  }
  std::string msg = "unexpected argument '" + arg + "'";
  if (commands.empty())
    return msg;
  const auto near = io::closest_word(arg, commands);
  if (!near.empty())
    return msg + " (did you mean '" + near + "'?)";
  return msg + " (commands: " + all + ")";
}

int dispatch(int argc, char** argv) {
  CLI::App app{"darwin: the DARWIN cognitive architecture for assembly "
               "robots, as supervised CAF actors.",
               "darwin"};
  app.set_version_flag("--version", [] {
    return std::string{"darwin " DARWIN_VERSION "\nconfig: "}
           + io::config_directory();
  });
  app.require_subcommand(1);
  app.allow_extras(); // checked below, so that the closest flag is named
  action act;
  add_run(app, act);
  add_launch(app, act);
  add_certs(app, act);
  add_rpc(app, act);
  add_console(app, act);
  add_trace(app, act);
  add_body_schema(app, act);
  add_memory(app, act);
  add_world(app, act);
  add_calibrate(app, act);
  add_controller_sim(app, act);
  add_pmp(app, act);
  add_robot(app, act);
  add_options(app, act);
  add_view(app, act);
  // Every command takes the log's options (io/log/log.hpp).
  log::options log_opts;
  std::string log_level = "info";
  std::function<void(CLI::App*)> add_log_flags = [&](CLI::App* a) {
    a->add_option("--log-level", log_level,
                  "diagnostics at or above this level go to stderr (and "
                  "--log-file): trace, debug, info, warn, error, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))
      ->capture_default_str()
      ->group("Logging");
    a->add_option("--log-file", log_opts.file,
                  "also append the diagnostics to this file")
      ->group("Logging");
    for (auto* sub : a->get_subcommands({}))
      add_log_flags(sub);
  };
  for (auto* sub : app.get_subcommands({}))
    add_log_flags(sub);

  // The original's words: `darwin help`, `darwin memory help`.
  std::vector<std::string> args(argv + 1, argv + argc);
  for (std::size_t i = 0; i < args.size() && i < 2; ++i)
    if (args[i] == "help") {
      args[i] = "--help";
      break;
    }
  if (args.empty()) {
    std::cerr << app.help();
    return 2;
  }
  std::reverse(args.begin(), args.end()); // CLI11 takes them last first
  // Arguments nobody took, innermost command first (also when a required
  // option is missing: the typo is the likelier cause).
  auto leftovers = [&app]() -> int {
    for (CLI::App* a = chosen(app); a != nullptr; a = a->get_parent()) {
      if ((a->get_name() == "run" || a->get_name() == "launch")
          && a->get_parent() == &app)
        continue; // they hand the node options on (checked there)
      for (const auto& x : a->remaining())
        return usage(*a, x.rfind("-", 0) == 0 && x.size() > 1
                           ? unknown_option(*a, x)
                           : unexpected_argument(*a, x));
    }
    return 0;
  };
  try {
    app.parse(args);
  } catch (const CLI::Success& e) {
    return app.exit(e); // --help, --version
  } catch (const CLI::ParseError& e) {
    if (int rc = leftovers())
      return rc;
    return usage(*chosen(app), e.what());
  }
  if (int rc = leftovers())
    return rc;
  if (!act)
    return usage(*chosen(app), "a command is required");
  try {
    log_opts.threshold = log::parse_level(log_level);
    log::setup(log_opts);
    struct flush_log {
      ~flush_log() { log::flush(); }
    } flush_at_end;
    return act();
  } catch (const usage_error& e) {
    return usage(*chosen(app), e.what());
  } catch (const std::exception& e) {
    std::cerr << path_of(chosen(app)) << ": " << e.what() << "\n";
    return 1;
  }
}

} // namespace darwin::cli

int main(int argc, char** argv) {
  return darwin::cli::dispatch(argc, argv);
}
