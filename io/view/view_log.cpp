#include "io/view/view_log.hpp"

#include <algorithm>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace darwin::io {

using json = nlohmann::json;

std::string view_log_line(const view_log_entry& e) {
  // The data stays as it was published (parsed back when read).
  return "{\"t\":" + std::to_string(e.stamp_ns) + ",\"topic\":"
         + json(e.topic).dump() + ",\"schema\":" + json(e.schema).dump()
         + ",\"queue\":" + (e.mode == delivery::queue ? "true" : "false")
         + ",\"data\":" + e.json + "}";
}

std::vector<view_log_entry> read_view_log(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("cannot read the view recording " + path);
  std::vector<view_log_entry> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty())
      continue;
    const json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("t")
        || !j["t"].is_number_integer() || !j.contains("topic")
        || !j["topic"].is_string() || !j.contains("data"))
      throw std::runtime_error(path + ":" + std::to_string(n)
                               + ": not a view recording's line (t, topic, "
                                 "schema, data)");
    view_log_entry e;
    e.stamp_ns = j["t"];
    e.topic = j["topic"];
    e.schema = j.value("schema", "");
    e.mode = j.value("queue", false) ? delivery::queue : delivery::newest;
    e.json = j["data"].dump();
    out.push_back(std::move(e));
  }
  if (out.empty())
    throw std::runtime_error("the view recording " + path + " is empty");
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.stamp_ns < b.stamp_ns;
  });
  return out;
}

namespace {

constexpr const char* replay_schema =
  R"({"title":"darwin.Replay","type":"object","properties":{"start_ns":{"type":"integer"},"end_ns":{"type":"integer"},"now_ns":{"type":"integer"},"playing":{"type":"boolean"},"speed":{"type":"number"}}})";

} // namespace

view_replay::view_replay(foxglove_server& server,
                         std::vector<view_log_entry> entries,
                         const std::map<std::string, std::string>& schemas,
                         double speed)
  : server_(server)
  , entries_(std::move(entries))
  , speed_(speed > 0 ? speed : 1) {
  if (entries_.empty())
    throw std::runtime_error("a replay needs a recording with entries");
  for (const auto& e : entries_)
    if (!channels_.count(e.topic)) {
      auto s = schemas.find(e.schema);
      channels_[e.topic] = server_.advertise(
        {e.topic, e.schema, s == schemas.end() ? "{}" : s->second, e.mode});
    }
  state_channel_ =
    server_.advertise({"/darwin/replay", "darwin.Replay", replay_schema});
  server_.add_service(
    {"/replay", "darwin.ReplayControl", "{}", replay_schema,
     [this](const std::string& request, view_reply reply) {
       const json j = json::parse(request, nullptr, false);
       if (j.is_discarded() || !j.is_object()) {
         reply(false, "a replay call is {\"seek\": NS}, {\"play\": true} or "
                      "{\"speed\": X}");
         return;
       }
       if (j.contains("seek") && j["seek"].is_number())
         this->seek(j["seek"].get<int64_t>());
       if (j.contains("play") && j["play"].is_boolean())
         this->play(j["play"]);
       if (j.contains("speed") && j["speed"].is_number())
         this->speed(j["speed"]);
       reply(true, json{{"now_ns", now_ns()}, {"playing", playing()}}.dump());
     }});
  at_ns_ = entries_.front().stamp_ns;
  since_ = std::chrono::steady_clock::now();
  thread_ = std::thread([this] { run(); });
}

view_replay::~view_replay() {
  {
    std::lock_guard<std::mutex> g(m_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

int64_t view_replay::start_ns() const noexcept {
  return entries_.front().stamp_ns;
}
int64_t view_replay::end_ns() const noexcept {
  return entries_.back().stamp_ns;
}

int64_t view_replay::now_ns() const {
  std::lock_guard<std::mutex> g(m_);
  if (!playing_)
    return at_ns_;
  const auto dt = std::chrono::steady_clock::now() - since_;
  const auto t =
    at_ns_
    + static_cast<int64_t>(std::chrono::duration<double, std::nano>(dt).count()
                           * speed_);
  return std::min(t, end_ns());
}

bool view_replay::playing() const {
  std::lock_guard<std::mutex> g(m_);
  return playing_;
}

void view_replay::retime(int64_t t, const std::function<void()>& change) {
  {
    std::lock_guard<std::mutex> g(m_);
    at_ns_ = std::clamp(t, start_ns(), end_ns());
    since_ = std::chrono::steady_clock::now();
    change();
  }
  cv_.notify_all();
}

void view_replay::seek(int64_t t) {
  retime(t, [this] { moved_ = true; });
}

void view_replay::play(bool on) {
  retime(now_ns(), [this, on] { playing_ = on; });
}

void view_replay::speed(double x) {
  retime(now_ns(), [this, x] { speed_ = std::clamp(x, 0.05, 50.0); });
}

void view_replay::publish(const view_log_entry& e) {
  server_.publish(channels_.at(e.topic), e.stamp_ns, e.json);
  ++published_;
}

void view_replay::publish_state() {
  json s = {{"start_ns", start_ns()},
            {"end_ns", end_ns()},
            {"now_ns", now_ns()},
            {"playing", playing()}};
  {
    std::lock_guard<std::mutex> g(m_);
    s["speed"] = speed_;
  }
  server_.publish(state_channel_, s["now_ns"].get<int64_t>(), s.dump());
}

void view_replay::run() {
  auto last_state = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  for (;;) {
    int64_t t;
    {
      std::unique_lock<std::mutex> g(m_);
      if (stop_)
        return;
      if (moved_) {
        // What the page showed at the new time: each state topic's newest
        // entry up to it; the recording plays on from there.
        moved_ = false;
        const int64_t to = at_ns_;
        next_ = static_cast<std::size_t>(
          std::upper_bound(
            entries_.begin(), entries_.end(), to,
            [](int64_t v, const view_log_entry& e) { return v < e.stamp_ns; })
          - entries_.begin());
        std::map<std::string, const view_log_entry*> newest;
        for (std::size_t i = 0; i < next_; ++i)
          if (entries_[i].mode == delivery::newest)
            newest[entries_[i].topic] = &entries_[i];
        g.unlock();
        for (const auto& [topic, e] : newest)
          publish(*e);
        continue;
      }
    }
    t = now_ns();
    std::size_t from, to;
    {
      std::lock_guard<std::mutex> g(m_);
      from = next_;
      while (next_ < entries_.size() && entries_[next_].stamp_ns <= t)
        ++next_;
      to = next_;
    }
    for (std::size_t i = from; i < to; ++i)
      publish(entries_[i]);
    const auto now = std::chrono::steady_clock::now();
    if (now - last_state > std::chrono::milliseconds(200)) {
      last_state = now;
      publish_state();
    }
    std::unique_lock<std::mutex> g(m_);
    cv_.wait_for(g, std::chrono::milliseconds(10),
                 [this] { return stop_ || moved_; });
  }
}

} // namespace darwin::io
