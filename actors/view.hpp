#pragma once
/// @file
/// The live view's options (actors/view.cpp) and what it publishes, built
/// from the services' messages (actors/view_scene.cpp): the cell as a
/// Foxglove SceneUpdate and FrameTransforms, the goal as it runs, the
/// node's services. docs/view.md lists the topics.

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "actors/options.hpp"
#include "messages/messages.hpp"

namespace darwin {

struct view_options {
  std::string host = "127.0.0.1";
  /// Foxglove's default port: its "Open connection" finds it at once.
  uint16_t port = 8765;
  bool any_port = false;
  /// When set, the page and the WebSocket need ?token=... (the file's).
  std::string token_file;
  /// How often the cell is sent while a client is connected.
  option_duration period = std::chrono::milliseconds(33);
  /// How often the estimates, the services and memory's count are asked.
  option_duration slow_period = std::chrono::milliseconds(500);
  /// The page's directory ("": io/view/web of the sources, else the
  /// installed share/darwin/view).
  std::string assets;
  /// The traced messages the page's list keeps.
  uint32_t trace_lines = 200;
  /// Every message the view publishes, also written here (JSON lines):
  /// `darwin view --replay FILE` plays it in the page.
  std::string record;

  template <class F>
  void each(F&& f) {
    f(host, {"view.host", "address of the live view (loopback only: reach "
                          "it from another machine through an SSH tunnel)"});
    f(port, option_meta{"view.port", "port of the live view's page and its "
                                     "Foxglove WebSocket (http://HOST:PORT/)"}
              .in(1, 65535));
    f(any_port,
      {"view.any-port", "listen on a port the kernel chooses, said in the log "
                        "('live view on HOST:PORT'); view.port is then "
                        "ignored"});
    f(token_file, {"view.token-file", "token file (mode 600): the page and "
                                      "the WebSocket need ?token=TOKEN"});
    f(period, {"view.period", "how often the cell's state is sent to the "
                              "page while one is connected"});
    f(slow_period, {"view.slow-period",
                    "how often vision's estimates, the node's services and "
                    "memory's episodes are sent"});
    f(assets, {"view.assets", "the page's directory (default: the sources' "
                              "io/view/web, else the installed one)"});
    f(trace_lines,
      option_meta{"view.trace-lines", "traced messages the page's list keeps"}
        .in(1, 100000));
    f(record, {"view.record", "write every message the view publishes to "
                              "this file (JSON lines), for 'darwin view "
                              "--replay FILE'"});
  }
};

namespace view_detail {

/// A ROS-style time ({sec, nsec}) of ns since the epoch.
nlohmann::json stamp_json(int64_t ns);

/// The cell as a foxglove.SceneUpdate: the table, the objects (the truth),
/// the arm's links as the physics builds them, the gripper, the camera's
/// frustum and, when given, vision's estimates (wire boxes, "seen/ID").
/// `links` are the arm's capsules (from, to, radius; base frame).
struct capsule {
  vec3 from, to;
  double radius = 0.02;
};
nlohmann::json scene_update(const cell_snapshot& s,
                            const std::vector<capsule>& links,
                            const std::vector<object_pose>* seen);

/// The frames: base -> tool, camera, each object (foxglove.FrameTransforms).
nlohmann::json frame_transforms(const cell_snapshot& s);

/// The goal as it runs: its text, plan, steps with their states, prompt,
/// the last events; updated by each progress message.
struct goal_view {
  uint32_t goal = 0;
  std::string text, state = "idle"; ///< idle, running, asking, done, failed
  std::string prompt;               ///< the question while asking
  std::string prompt_kind;          ///< "help" or "reward"
  std::vector<std::string> plan;    ///< the last plan's lines
  struct step {
    std::string text, state; ///< running, ok, failed
    int32_t depth = 0;
  };
  std::vector<step> steps;
  std::vector<std::string> events; ///< "replanned ...", the newest last
  uint32_t replans = 0, explorations = 0;

  void on(const goal_progress& p);
  nlohmann::json to_json() const;
};

/// The node's services (the page's table).
nlohmann::json services_json(const node_report& r);
/// The deployment's other nodes: each one's link state and services.
nlohmann::json peers_json(const std::vector<peer_status>& peers);

/// The topics' schemas (JSON Schema text), by schema name.
const std::map<std::string, std::string>& schemas();

} // namespace view_detail

} // namespace darwin
