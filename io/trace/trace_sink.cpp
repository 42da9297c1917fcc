#include "io/trace/trace_sink.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <unistd.h>
#include <unordered_set>

#include <nlohmann/json.hpp>
#include <sys/resource.h>

namespace darwin::io {

int64_t trace_sink::now_ns() {
  using namespace std::chrono;
  return duration_cast<nanoseconds>(system_clock::now().time_since_epoch())
    .count();
}

const std::string* trace_interned(std::string_view s) {
  // Never freed: records on any thread may point here until the process
  // ends, whichever sink they go to. A process interns a few dozen names.
  static std::mutex mtx;
  static auto* table = new std::unordered_set<std::string>;
  std::lock_guard<std::mutex> guard{mtx};
  return &*table->emplace(s).first;
}

trace_sink::trace_sink(const std::string& path, std::string node,
                       std::size_t capacity, int writer_nice)
  : path_(path)
  , node_(std::move(node))
  , writer_nice_(writer_nice) {
  out_.open(path, std::ios::out | std::ios::trunc);
  if (!out_)
    throw std::runtime_error("cannot open trace file '" + path
                             + "' for writing");
  if (capacity > 0) {
    std::size_t n = 1;
    while (n < capacity)
      n <<= 1;
    ring_.reset(new slot[n]);
    for (std::size_t i = 0; i < n; ++i)
      ring_[i].seq.store(i, std::memory_order_relaxed);
    mask_ = n - 1;
  }
  worker_ = std::thread{[this] { run(); }};
}

trace_sink::~trace_sink() {
  {
    std::lock_guard<std::mutex> guard{mtx_};
    stop_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

void trace_sink::name_actor(uint64_t id, std::string name) {
  std::lock_guard<std::mutex> guard{names_mtx_};
  names_[id] = std::move(name);
}

void trace_sink::name_node(std::string caf_node, std::string name) {
  std::lock_guard<std::mutex> guard{names_mtx_};
  nodes_[std::move(caf_node)] = std::move(name);
}

std::string trace_sink::node_name(const std::string* caf_node) {
  if (caf_node == nullptr || caf_node->empty())
    return node_;
  std::lock_guard<std::mutex> guard{names_mtx_};
  auto i = nodes_.find(*caf_node);
  return i != nodes_.end() ? i->second : *caf_node;
}

// A bounded many-producer queue (one sequence number per slot): a producer
// claims a slot by moving head_, fills it and publishes it with the slot's
// sequence; the writer takes slots in order. A full ring drops.
void trace_sink::record(const plain_trace_record& r) noexcept {
  if (!ring_) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  uint64_t pos = head_.load(std::memory_order_relaxed);
  slot* s = nullptr;
  for (;;) {
    s = &ring_[pos & mask_];
    const uint64_t seq = s->seq.load(std::memory_order_acquire);
    const auto diff = static_cast<int64_t>(seq) - static_cast<int64_t>(pos);
    if (diff == 0) {
      if (head_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed))
        break;
    } else if (diff < 0) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return;
    } else {
      pos = head_.load(std::memory_order_relaxed);
    }
  }
  // Only what is used: the content buffer is mostly empty.
  auto& d = s->r;
  d.time_ns = r.time_ns;
  d.sender_id = r.sender_id;
  d.receiver_id = r.receiver_id;
  d.requester_id = r.requester_id;
  d.request_number = r.request_number;
  d.type = r.type;
  d.sender_node = r.sender_node;
  d.requester_node = r.requester_node;
  d.kind = r.kind;
  d.content_size = r.content_size;
  std::memcpy(d.content, r.content, r.content_size);
  s->seq.store(pos + 1, std::memory_order_release);
}

void trace_sink::record(raw_trace_record&& r) {
  plain_trace_record p;
  p.time_ns = r.time_ns;
  p.sender_id = r.sender_id;
  p.receiver_id = r.receiver_id;
  p.requester_id = r.requester_id;
  p.request_number = r.request_number;
  p.type = trace_interned(r.type);
  p.sender_node =
    r.sender_node.empty() ? nullptr : trace_interned(r.sender_node);
  p.requester_node =
    r.requester_node.empty() ? nullptr : trace_interned(r.requester_node);
  p.kind = r.kind;
  p.content_size = static_cast<uint16_t>(
    std::min(r.content.size(), plain_trace_record::content_capacity));
  std::memcpy(p.content, r.content.data(), p.content_size);
  record(p);
}

void trace_sink::flush() {
  const uint64_t target = head_.load(std::memory_order_acquire);
  std::unique_lock<std::mutex> guard{mtx_};
  flush_wanted_ = true;
  cv_.notify_one();
  flushed_cv_.wait(guard, [&] {
    return tail_.load(std::memory_order_acquire) >= target || stop_;
  });
}

std::string trace_sink::render_actor(uint64_t id, const std::string* node) {
  if (id == 0)
    return "anonymous";
  std::string s;
  if (node == nullptr) {
    std::lock_guard<std::mutex> guard{names_mtx_};
    auto i = names_.find(id);
    s = i != names_.end() ? i->second : "actor";
  } else {
    s = "actor";
  }
  s += '#';
  s += std::to_string(id);
  s += '@';
  s += node_name(node);
  return s;
}

void trace_sink::render(std::string& text, const plain_trace_record& x) {
  trace_record r;
  r.time_ns = x.time_ns;
  r.node = node_;
  r.sender = render_actor(x.sender_id, x.sender_node);
  r.receiver = render_actor(x.receiver_id, nullptr);
  r.type = x.type != nullptr ? *x.type : "?";
  r.kind = x.kind;
  if (x.request_number != 0) {
    r.request_id = node_name(x.requester_node);
    r.request_id += '/';
    r.request_id += std::to_string(x.requester_id);
    r.request_id += '/';
    r.request_id += std::to_string(x.request_number);
  }
  r.content.assign(x.content, x.content_size);
  append_json_line(text, r);
  text += '\n';
}

// Takes what producers have published, in order; true if it took any.
bool trace_sink::drain(std::string& text) {
  if (!ring_)
    return false;
  uint64_t pos = tail_.load(std::memory_order_relaxed);
  bool any = false;
  for (;;) {
    slot& s = ring_[pos & mask_];
    if (s.seq.load(std::memory_order_acquire) != pos + 1)
      break;
    render(text, s.r);
    s.seq.store(pos + mask_ + 1, std::memory_order_release);
    ++pos;
    any = true;
    if (text.size() > (1u << 20))
      break;
  }
  if (any) {
    out_.write(text.data(), static_cast<std::streamsize>(text.size()));
    out_.flush();
    {
      std::lock_guard<std::mutex> g{tap_mtx_};
      if (tap_)
        tap_(text);
    }
    text.clear();
    tail_.store(pos, std::memory_order_release);
  }
  return any;
}

void trace_sink::set_tap(tap_fn tap) {
  std::lock_guard<std::mutex> g{tap_mtx_};
  tap_ = std::move(tap);
}

void trace_sink::run() {
  using namespace std::chrono_literals;
  // The writer yields to the actors: on a busy machine the actors' threads
  // run first and the ring takes up the difference (bench_trace: the
  // writer at the actors' priority cost a traced round trip 0.3 us more).
  // Failure leaves it at the normal priority.
  if (writer_nice_ != 0)
    setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), writer_nice_);
  std::string text;
  for (;;) {
    while (drain(text)) {
    }
    std::unique_lock<std::mutex> guard{mtx_};
    flushed_cv_.notify_all();
    if (stop_) {
      guard.unlock();
      while (drain(text)) {
      }
      guard.lock();
      flushed_cv_.notify_all();
      return;
    }
    // Producers never signal (that would cost them a lock): poll.
    cv_.wait_for(guard, 2ms, [&] { return stop_ || flush_wanted_; });
    flush_wanted_ = false;
  }
}

namespace {

// JSON string escaping for the writer thread: building a nlohmann::json
// object per record cost about 2 us, several times the rest of the path.
// Reading uses nlohmann (read_trace), and a test checks both agree.
void append_json_string(std::string& out, const std::string& s) {
  static constexpr char hex[] = "0123456789abcdef";
  out += '"';
  for (unsigned char c : s) {
    switch (c) {
    case '"':
      out += "\\\"";
      break;
    case '\\':
      out += "\\\\";
      break;
    case '\n':
      out += "\\n";
      break;
    case '\r':
      out += "\\r";
      break;
    case '\t':
      out += "\\t";
      break;
    default:
      if (c < 0x20) {
        out += "\\u00";
        out += hex[c >> 4];
        out += hex[c & 0xf];
      } else {
        out += static_cast<char>(c);
      }
    }
  }
  out += '"';
}

} // namespace

void append_json_line(std::string& out, const trace_record& r) {
  out += "{\"t\":";
  out += std::to_string(r.time_ns);
  const std::pair<const char*, const std::string*> fields[] = {
    {"node", &r.node},      {"from", &r.sender}, {"to", &r.receiver},
    {"type", &r.type},      {"kind", &r.kind},   {"id", &r.request_id},
    {"content", &r.content}};
  for (auto& [key, value] : fields) {
    out += ",\"";
    out += key;
    out += "\":";
    append_json_string(out, *value);
  }
  out += '}';
}

std::string to_json_line(const trace_record& r) {
  std::string out;
  append_json_line(out, r);
  return out;
}

std::vector<trace_record> read_trace(const std::string& path) {
  std::ifstream in{path};
  if (!in)
    throw std::runtime_error("cannot open trace file '" + path + "'");
  std::vector<trace_record> out;
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos)
      continue;
    try {
      auto j = nlohmann::json::parse(line);
      trace_record r;
      r.time_ns = j.at("t").get<int64_t>();
      r.node = j.at("node").get<std::string>();
      r.sender = j.at("from").get<std::string>();
      r.receiver = j.at("to").get<std::string>();
      r.type = j.at("type").get<std::string>();
      r.kind = j.value("kind", std::string{"async"});
      r.request_id = j.value("id", std::string{});
      r.content = j.value("content", std::string{});
      out.push_back(std::move(r));
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(path + ":" + std::to_string(lineno)
                               + ": not a trace record: " + e.what());
    }
  }
  return out;
}

} // namespace darwin::io
