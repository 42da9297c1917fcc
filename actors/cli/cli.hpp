#pragma once
/// @file
/// The `darwin` command line: one CLI11 application, a subcommand per file
/// in actors/cli/. Each `add_*` function registers its subcommand(s) on the
/// application and sets `action` to what runs once the whole command line
/// has been parsed and checked.
///
/// Exit codes: 0 success, 1 a runtime error (a file, a socket, the work
/// itself failed), 2 a usage error (an unknown flag, a malformed number, a
/// missing option).

#include <functional>
#include <stdexcept>
#include <string>

namespace CLI {
class App;
}

namespace darwin::cli {

/// What a parsed command line runs; returns the exit code.
using action = std::function<int()>;

/// Thrown by a command for a usage error CLI11 cannot check itself (e.g.
/// "--scene or --frames"); the dispatcher prints it and exits with 2.
struct usage_error : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

void add_run(CLI::App& app, action& act);
/// `darwin launch` (actors/cli/launch.cpp).
void add_launch(CLI::App& app, action& act);
/// `darwin certs` (actors/cli/certs.cpp).
void add_certs(CLI::App& app, action& act);
void add_rpc(CLI::App& app, action& act);
void add_console(CLI::App& app, action& act);
void add_trace(CLI::App& app, action& act);
void add_body_schema(CLI::App& app, action& act);
/// `darwin body-schema synergy` (actors/cli/synergy.cpp), on the
/// body-schema subcommand.
void add_synergy(CLI::App* body_schema, action& act);
void add_memory(CLI::App& app, action& act);
void add_world(CLI::App& app, action& act);
void add_calibrate(CLI::App& app, action& act);
void add_controller_sim(CLI::App& app, action& act);
/// `darwin pmp evaluate` (actors/cli/pmp_evaluate.cpp).
void add_pmp(CLI::App& app, action& act);
/// `darwin robot init` (actors/cli/robot_init.cpp).
void add_robot(CLI::App& app, action& act);
/// `darwin view --replay` (actors/cli/view.cpp).
void add_view(CLI::App& app, action& act);
/// `darwin options` (actors/cli/options.cpp).
void add_options(CLI::App& app, action& act);

/// "unknown option '--bogus' (did you mean '--seed'?)": the closest of
/// command `a`'s options, or all of them when none is close.
std::string unknown_option(const CLI::App& a, const std::string& arg);

/// Parses argv and runs the chosen command; returns the exit code.
int dispatch(int argc, char** argv);

} // namespace darwin::cli
