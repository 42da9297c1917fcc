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
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <unordered_map>
#include <vector>

#include "messages/trace_record.hpp"

namespace darwin::io {

/// A record as an event (a restart, a peer joining) or a test gives it;
/// record() copies it into the ring (content cut to the ring's capacity).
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

/// A string kept for the life of the process: the type names and CAF node
/// ids a plain record points to (a few dozen per process).
const std::string* trace_interned(std::string_view s);

/// What the hot path fills: no allocation, strings by interned pointer.
struct plain_trace_record {
  static constexpr std::size_t content_capacity = 164;
  int64_t time_ns = 0;
  uint64_t sender_id = 0;
  uint64_t receiver_id = 0;
  uint64_t requester_id = 0;
  uint64_t request_number = 0;
  const std::string* type = nullptr;        ///< trace_interned
  const std::string* sender_node = nullptr; ///< CAF's node id; null: local
  const std::string* requester_node = nullptr;
  const char* kind = "async";
  uint16_t content_size = 0;
  char content[content_capacity];
};

/// Writes trace records to a JSON-lines file. Recording puts a plain record
/// into a fixed ring (lock-free, many producers); a background thread
/// drains it, resolves names and writes, so the actors' hot path never
/// allocates, locks or touches the disk. A full ring drops (counted).
class trace_sink {
public:
  /// The writer thread's nice value: the lowest share of a busy core, so
  /// that it never takes a core from the actors (bench_trace).
  static constexpr int default_nice = 19;

  /// Opens (truncates) `path`; throws std::runtime_error naming the path if
  /// it cannot be opened. `capacity` (rounded up to a power of two; 0: none)
  /// bounds the records not yet written: beyond it they are dropped. The
  /// writer thread runs at `writer_nice` (0: the actors' own priority).
  trace_sink(const std::string& path, std::string node,
             std::size_t capacity = 1 << 15, int writer_nice = default_nice);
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

  /// Hot path: copies one record into the ring.
  void record(const plain_trace_record& r) noexcept;

  /// Appends one record (interns its strings; for events and tests).
  void record(raw_trace_record&& r);

  /// Blocks until everything recorded so far is on disk.
  void flush();

  /// Also hands each written batch of JSON lines (newline-terminated) to
  /// `tap`, on the writer's thread (the live view's message list); an
  /// empty function removes it. The tap must not block.
  using tap_fn = std::function<void(std::string_view lines)>;
  void set_tap(tap_fn tap);

  const std::string& node() const noexcept { return node_; }
  uint64_t recorded() const noexcept {
    return head_.load(std::memory_order_relaxed) + dropped();
  }
  uint64_t dropped() const noexcept {
    return dropped_.load(std::memory_order_relaxed);
  }

  /// The current time in ns since the epoch (system clock).
  static int64_t now_ns();

private:
  struct alignas(64) slot {
    std::atomic<uint64_t> seq{0};
    plain_trace_record r;
  };

  void run();
  bool drain(std::string& text);
  void render(std::string& text, const plain_trace_record& x);
  std::string render_actor(uint64_t id, const std::string* node);
  std::string node_name(const std::string* caf_node);

  std::string path_;
  std::string node_;
  int writer_nice_ = default_nice;
  std::ofstream out_;

  std::unique_ptr<slot[]> ring_;
  std::size_t mask_ = 0;
  std::atomic<uint64_t> head_{0}; ///< next slot to claim (producers)
  std::atomic<uint64_t> tail_{0}; ///< next slot to write (the writer)
  std::atomic<uint64_t> dropped_{0};

  std::mutex mtx_;
  std::condition_variable cv_;
  std::condition_variable flushed_cv_;
  bool stop_ = false;
  bool flush_wanted_ = false;

  std::mutex tap_mtx_;
  tap_fn tap_;

  std::mutex names_mtx_;
  std::unordered_map<uint64_t, std::string> names_;
  std::unordered_map<std::string, std::string> nodes_;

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
