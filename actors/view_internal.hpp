#pragma once
/// @file
/// The live view's parts besides its actor (actors/view_parts.cpp): the
/// server's options from the node's, the channels, the page's console and
/// the arm's shapes.

#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include <caf/actor.hpp>
#include <caf/fwd.hpp>

#include "actors/node.hpp"
#include "actors/node_context.hpp"
#include "actors/view.hpp"
#include "io/robot/robot_config.hpp"
#include "io/view/foxglove_server.hpp"

namespace darwin::view_detail {

/// The server's settings from the node's view options: throws
/// std::runtime_error naming the problem (a non-loopback host, a token
/// file that is not private, a page directory that is not there).
io::view_server_options server_options(const node_context& ctx);

/// The page and its libraries as the server mounts them: from `assets`
/// ("": the sources' io/view/web, else the installed share/darwin/view);
/// throws std::runtime_error when the page is not there.
std::vector<io::view_mount> page_mounts(const std::string& assets);

/// The topics (docs/view.md).
struct view_channels {
  uint32_t scene = 0, tf = 0, goal = 0, log = 0, services = 0, memory = 0,
           console = 0, trace = 0;
};
view_channels advertise_channels(io::foxglove_server& s);

/// A goal's progress line as a foxglove.Log (what the console says).
nlohmann::json log_of(const goal_progress& p);

/// Each traced message (a JSON line of the node's trace) on `channel`.
void publish_trace_lines(io::foxglove_server& s, uint32_t channel,
                         std::string_view lines);

/// The page's console: two consoles of the node (a stop runs on the second
/// while a goal holds the first), each line answered when its command
/// ended, with what it wrote; what they write also goes to every page
/// (channel /darwin/console). Thread-safe: the server's thread runs lines.
class view_consoles {
public:
  view_consoles(std::shared_ptr<io::foxglove_server> server, uint32_t channel);
  /// Spawns the consoles (once).
  void start(caf::actor_system& sys, const node_handles& node);
  bool up() const;
  /// Stops the consoles.
  void stop();
  /// Runs one line; `reply` gets {"ok", "text"} when its command ended.
  void run(const std::string& line, io::view_reply reply);

private:
  struct link {
    std::mutex m;
    std::deque<io::view_reply> waiting;
    std::string text;
  };
  caf::actor spawn(caf::actor_system& sys, const node_handles& node,
                   std::shared_ptr<link> l);

  std::weak_ptr<io::foxglove_server> server_;
  uint32_t channel_;
  mutable std::mutex m_;
  caf::actor main_, side_;
  std::shared_ptr<link> main_link_, side_link_;
};

/// The /console service (darwin.ConsoleLine -> darwin.ConsoleReply).
void add_console_service(io::foxglove_server& s,
                         std::shared_ptr<view_consoles> consoles);

/// The arm's capsules at joints q, as the physics cell builds them (the
/// robot's configuration loaded once by name).
class arm_geometry {
public:
  std::vector<capsule> capsules(const std::string& robot,
                                const std::vector<double>& q);

private:
  std::string name_;
  std::shared_ptr<io::robot_config> robot_;
  std::vector<double> radius_;
};

} // namespace darwin::view_detail
