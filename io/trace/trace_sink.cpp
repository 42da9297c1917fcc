#include "io/trace/trace_sink.hpp"

#include <chrono>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace darwin::io {

int64_t trace_sink::now_ns() {
  using namespace std::chrono;
  return duration_cast<nanoseconds>(system_clock::now().time_since_epoch())
    .count();
}

trace_sink::trace_sink(const std::string& path, std::string node,
                       std::size_t capacity)
  : path_(path)
  , node_(std::move(node))
  , capacity_(capacity) {
  out_.open(path, std::ios::out | std::ios::trunc);
  if (!out_)
    throw std::runtime_error("cannot open trace file '" + path
                             + "' for writing");
  buf_.reserve(1024);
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

std::string trace_sink::node_name(const std::string& caf_node) {
  if (caf_node.empty())
    return node_;
  std::lock_guard<std::mutex> guard{names_mtx_};
  auto i = nodes_.find(caf_node);
  return i != nodes_.end() ? i->second : caf_node;
}

void trace_sink::record(raw_trace_record&& r) {
  recorded_.fetch_add(1, std::memory_order_relaxed);
  bool wake = false;
  {
    std::lock_guard<std::mutex> guard{mtx_};
    if (buf_.size() >= capacity_) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    buf_.push_back(std::move(r));
    ++enqueued_;
    wake = buf_.size() == 4096;
  }
  if (wake)
    cv_.notify_one();
}

void trace_sink::flush() {
  std::unique_lock<std::mutex> guard{mtx_};
  auto target = enqueued_;
  cv_.notify_one();
  flushed_cv_.wait(guard, [&] { return written_ >= target || stop_; });
}

std::string trace_sink::render_actor(uint64_t id, const std::string& node) {
  if (id == 0)
    return "anonymous";
  std::string s;
  if (node.empty()) {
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

void trace_sink::write_batch(std::vector<raw_trace_record>& batch) {
  trace_record r;
  std::string text;
  for (auto& x : batch) {
    r.time_ns = x.time_ns;
    r.node = node_;
    r.sender = render_actor(x.sender_id, x.sender_node);
    r.receiver = render_actor(x.receiver_id, std::string{});
    r.type = std::move(x.type);
    r.kind = x.kind;
    r.request_id.clear();
    if (x.request_number != 0) {
      r.request_id = node_name(x.requester_node);
      r.request_id += '/';
      r.request_id += std::to_string(x.requester_id);
      r.request_id += '/';
      r.request_id += std::to_string(x.request_number);
    }
    r.content = std::move(x.content);
    append_json_line(text, r);
    text += '\n';
  }
  out_.write(text.data(), static_cast<std::streamsize>(text.size()));
  out_.flush();
}

void trace_sink::run() {
  using namespace std::chrono_literals;
  std::vector<raw_trace_record> batch;
  std::unique_lock<std::mutex> guard{mtx_};
  for (;;) {
    cv_.wait_for(guard, 100ms, [&] { return stop_ || !buf_.empty(); });
    batch.swap(buf_);
    auto upto = enqueued_;
    bool stopping = stop_;
    guard.unlock();
    write_batch(batch);
    batch.clear();
    guard.lock();
    written_ = upto;
    flushed_cv_.notify_all();
    if (stopping && buf_.empty())
      return;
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
