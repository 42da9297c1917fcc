#pragma once
/// @file
/// A buffered, thread-safe sink of trace records written as JSON lines.
/// Recording only appends to an in-memory buffer under a short lock; a
/// background thread resolves actor names and writes to the file, so the
/// actors' hot path never touches the disk.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "messages/trace_record.hpp"

namespace darwin::io {

/// A raw record as captured on the hot path; names are resolved later.
struct raw_trace_record {
  int64_t time_ns = 0;
  uint64_t sender_id = 0;  ///< 0: anonymous sender
  std::string sender_node; ///< "" for the local node
  uint64_t receiver_id = 0;
  std::string type;
  const char* kind = "async"; ///< "async", "request", "response", "event"
  /// For requests and responses: the requester's id and node ("" local)
  /// and the request number; joined as "node/id/number" when written.
  uint64_t requester_id = 0;
  std::string requester_node;
  uint64_t request_number = 0;
  std::string content;
};

/// Writes trace records to a JSON-lines file.
class trace_sink {
public:
  /// Opens (truncates) `path`; throws std::runtime_error naming the path if
  /// it cannot be opened. `capacity` bounds the unflushed buffer: records
  /// beyond it are counted as dropped rather than growing without bound.
  trace_sink(const std::string& path, std::string node,
             std::size_t capacity = 1 << 20);
  ~trace_sink();

  trace_sink(const trace_sink&) = delete;
  trace_sink& operator=(const trace_sink&) = delete;

  /// Names an actor id for rendering ("pmp#12").
  void name_actor(uint64_t id, std::string name);

  /// Names a peer node: records whose sender or requester is on CAF node
  /// `caf_node` (caf::to_string of its node id) are written with `name`,
  /// the darwin name that node uses for itself, so that both sides of a
  /// request across nodes carry the same ids.
  void name_node(std::string caf_node, std::string name);

  /// Hot path: appends one record.
  void record(raw_trace_record&& r);

  /// Blocks until everything recorded so far is on disk.
  void flush();

  const std::string& node() const noexcept { return node_; }
  uint64_t recorded() const noexcept { return recorded_.load(); }
  uint64_t dropped() const noexcept { return dropped_.load(); }

  /// The current time in ns since the epoch (system clock).
  static int64_t now_ns();

private:
  void run();
  void write_batch(std::vector<raw_trace_record>& batch);
  std::string render_actor(uint64_t id, const std::string& node);
  std::string node_name(const std::string& caf_node);

  std::string path_;
  std::string node_;
  std::size_t capacity_;
  std::ofstream out_;

  std::mutex mtx_;
  std::condition_variable cv_;
  std::condition_variable flushed_cv_;
  std::vector<raw_trace_record> buf_;
  uint64_t enqueued_ = 0;
  uint64_t written_ = 0;
  bool stop_ = false;

  std::mutex names_mtx_;
  std::unordered_map<uint64_t, std::string> names_;
  std::unordered_map<std::string, std::string> nodes_;

  std::atomic<uint64_t> recorded_{0};
  std::atomic<uint64_t> dropped_{0};
  std::thread worker_;
};

/// Reads a JSON-lines trace; throws std::runtime_error with the file name
/// and line number on a malformed line.
std::vector<trace_record> read_trace(const std::string& path);

/// Renders one record as a JSON line (no trailing newline).
std::string to_json_line(const trace_record& r);

/// Appends one record as a JSON line (no trailing newline) to `out`.
void append_json_line(std::string& out, const trace_record& r);

} // namespace darwin::io
