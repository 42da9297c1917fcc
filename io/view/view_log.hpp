#pragma once
/// @file
/// The live view's recording and its replay: `darwin.view.record=FILE`
/// writes every message the view publishes as a JSON line (its time,
/// topic, schema and data); `darwin view --replay FILE` plays it into the
/// same page, with a timeline to scrub (docs/view.md).

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "io/view/foxglove_server.hpp"

namespace darwin::io {

struct view_log_entry {
  int64_t stamp_ns = 0;
  std::string topic;
  std::string schema;
  delivery mode = delivery::newest;
  std::string json; ///< the message as published
};

/// Reads a recording; throws std::runtime_error naming the file and the
/// line of a malformed entry, or an empty recording.
std::vector<view_log_entry> read_view_log(const std::string& path);

/// One entry as its JSON line (no newline).
std::string view_log_line(const view_log_entry& e);

/// Plays a recording into `server`: advertises its topics, a
/// `/darwin/replay` channel (darwin.Replay: start_ns, end_ns, now_ns,
/// playing, speed) and a `/replay` service ({"seek": NS}, {"play": true},
/// {"speed": X}), then publishes each entry at its recorded pace on a
/// thread of its own. A seek sends each state topic's newest entry up to
/// that time (what the page showed then) and plays on from there.
class view_replay {
public:
  view_replay(foxglove_server& server, std::vector<view_log_entry> entries,
              const std::map<std::string, std::string>& schemas,
              double speed = 1.0);
  ~view_replay();

  view_replay(const view_replay&) = delete;
  view_replay& operator=(const view_replay&) = delete;

  void seek(int64_t stamp_ns);
  void play(bool on);
  void speed(double x);
  int64_t start_ns() const noexcept;
  int64_t end_ns() const noexcept;
  /// The recording's time reached.
  int64_t now_ns() const;
  bool playing() const;
  /// Entries published so far (counting a seek's states).
  uint64_t published() const noexcept { return published_; }

private:
  void run();
  /// The recording's clock restarted at `t` (clamped) now, with `change`
  /// made under the lock.
  void retime(int64_t t, const std::function<void()>& change);
  void publish(const view_log_entry& e);
  void publish_state();

  foxglove_server& server_;
  std::vector<view_log_entry> entries_;
  std::map<std::string, uint32_t> channels_;
  uint32_t state_channel_ = 0;

  mutable std::mutex m_;
  std::condition_variable cv_;
  std::size_t next_ = 0; ///< the next entry to publish
  int64_t at_ns_ = 0;    ///< the recording's time at `since_`
  std::chrono::steady_clock::time_point since_;
  bool playing_ = true, stop_ = false, moved_ = false;
  double speed_ = 1;
  std::atomic<uint64_t> published_{0};
  std::thread thread_;
};

} // namespace darwin::io
