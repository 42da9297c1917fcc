#pragma once
/// @file
/// The live view's server (Boost.Beast, one thread of its own): HTTP for
/// the page and its assets, and on the same port a WebSocket speaking the
/// Foxglove WebSocket protocol (`foxglove.websocket.v1`): JSON control
/// messages (serverInfo, advertise, subscribe, advertiseServices, ...) and
/// binary frames (message data: opcode 1, subscription id, timestamp,
/// payload; service call responses: opcode 3). Foxglove and darwin's own
/// page (io/view/web/) both open it. docs/view.md lists the topics.
///
/// Publishing never waits for a client: a message goes into its channel's
/// slot (the newest wins: poses, states) or its bounded queue (the oldest
/// is dropped past the limit: logs, progress, trace), and the server's
/// thread passes it on to each subscriber at the pace that subscriber's
/// socket takes, with the same rule per subscription.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace darwin::io {

/// How a channel's messages wait for a slow client.
enum class delivery {
  newest, ///< only the newest waits (a state: a newer one replaces it)
  queue,  ///< up to the server's queue limit wait; beyond, the oldest go
};

/// One topic (Foxglove's channel): JSON messages of a JSON-schema'd type.
struct view_channel {
  std::string topic;       ///< "/scene"
  std::string schema_name; ///< "foxglove.SceneUpdate"
  std::string schema;      ///< its JSON schema (text)
  delivery mode = delivery::newest;
};

/// What a service call gets and how it answers (from any thread, once):
/// ok with the response's JSON, or failed with the reason.
using view_reply = std::function<void(bool ok, std::string response)>;
using view_service_handler =
  std::function<void(const std::string& request, view_reply reply)>;

/// A service the clients call (Foxglove's services): JSON request and
/// response.
struct view_service {
  std::string name; ///< "/goal"
  std::string type; ///< "darwin.Goal"
  std::string request_schema, response_schema;
  view_service_handler handler; ///< runs on the server's thread
};

/// A directory served under a URL prefix ("/lib/three/" -> .../build).
struct view_mount {
  std::string prefix;
  std::string directory;
};

/// A page made when asked (GET of exactly `path`), on the server's thread:
/// its body (the content type from the path's extension); a throw is
/// answered 500 with its message.
struct view_route {
  std::string path;
  std::function<std::string()> body;
};

struct view_server_options {
  std::string host = "127.0.0.1";
  uint16_t port = 0; ///< 0: a port the kernel chooses (port() says which)
  std::string name = "darwin";
  std::vector<view_mount> mounts; ///< "/" -> the page's directory, ...
  std::vector<view_route> routes;
  /// What a subscription may hold back for a slow client (queue channels)
  /// and what the server holds for a channel nobody took yet.
  std::size_t queue_limit = 256;
  /// When set, every HTTP request and the WebSocket need `?token=...`.
  std::string token;
  /// When set, every published message is also written there (a JSON line
  /// each, io/view/view_log.hpp), on the server's thread.
  std::string record_path;
};

/// What the server did, for tests and the cost benchmark.
struct view_server_stats {
  std::size_t clients = 0;
  uint64_t published = 0;  ///< messages given to publish()
  uint64_t sent = 0;       ///< message frames written to clients
  uint64_t replaced = 0;   ///< newest-wins: overtaken before being sent
  uint64_t dropped = 0;    ///< queues: dropped at their limit
  std::size_t waiting = 0; ///< frames held for clients right now
  uint64_t http_requests = 0;
};

class foxglove_server {
public:
  /// Binds and serves on a background thread. Throws std::runtime_error
  /// naming the address when it cannot bind.
  explicit foxglove_server(view_server_options o);
  /// Closes every connection and joins the thread.
  ~foxglove_server();

  foxglove_server(const foxglove_server&) = delete;
  foxglove_server& operator=(const foxglove_server&) = delete;

  /// A new channel (advertised to the clients already connected too);
  /// returns its id. Thread-safe.
  uint32_t advertise(view_channel c);
  /// A new service; returns its id. Thread-safe.
  uint32_t add_service(view_service s);

  /// Hands one message (JSON text) to a channel's subscribers; never
  /// blocks on a client. Thread-safe; an unknown channel is ignored.
  void publish(uint32_t channel, int64_t stamp_ns, std::string json);

  /// Sends a status line (0 info, 1 warning, 2 error) to every client.
  void status(int level, std::string message);

  /// A channel's subscribers right now.
  std::size_t subscribers(uint32_t channel) const;

  uint16_t port() const noexcept;
  view_server_stats stats() const;

  struct impl; ///< the server's thread and connections (the .cpp's)

private:
  std::shared_ptr<impl> impl_;
};

/// The content type of a file by its extension ("text/html", ...).
std::string content_type_of(const std::string& path);

} // namespace darwin::io
