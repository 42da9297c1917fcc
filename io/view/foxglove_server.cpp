#include "io/view/foxglove_server.hpp"

#include <array>
#include <atomic>
#include <cstring>
#include <deque>
#include <fstream>
#include <future>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "io/files/token.hpp"
#include "io/view/view_log.hpp"

namespace darwin::io {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using json = nlohmann::json;

namespace {

constexpr const char* subprotocol = "foxglove.websocket.v1";
// A client's control message or HTTP request larger than this is refused.
constexpr std::size_t max_request = 1 << 20;

using payload_ptr = std::shared_ptr<const std::string>;

struct stamped {
  int64_t stamp_ns = 0;
  payload_ptr payload;
};

void put_u32(std::string& s, uint32_t v) {
  for (int i = 0; i < 4; ++i)
    s.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

uint32_t get_u32(const unsigned char* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16
         | uint32_t(p[3]) << 24;
}

// The token of "...?a=b&token=T" ("" when none).
std::string query_token(std::string_view target) {
  const auto q = target.find('?');
  if (q == std::string_view::npos)
    return "";
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const auto amp = rest.find('&');
    const std::string_view kv = rest.substr(0, amp);
    if (kv.substr(0, 6) == "token=")
      return std::string(kv.substr(6));
    if (amp == std::string_view::npos)
      break;
    rest = rest.substr(amp + 1);
  }
  return "";
}

} // namespace

std::string content_type_of(const std::string& path) {
  static const std::map<std::string, std::string> types = {
    {".html", "text/html; charset=utf-8"},
    {".js", "text/javascript; charset=utf-8"},
    {".mjs", "text/javascript; charset=utf-8"},
    {".css", "text/css; charset=utf-8"},
    {".json", "application/json"},
    {".jsonl", "application/jsonl"},
    {".png", "image/png"},
    {".svg", "image/svg+xml"},
    {".txt", "text/plain; charset=utf-8"},
  };
  const auto dot = path.rfind('.');
  if (dot != std::string::npos) {
    auto it = types.find(path.substr(dot));
    if (it != types.end())
      return it->second;
  }
  return "application/octet-stream";
}

struct channel_rec {
  view_channel c;
  std::deque<stamped> pending; ///< published, not yet handed to sessions
};

class ws_session;

struct foxglove_server::impl : std::enable_shared_from_this<impl> {
  view_server_options o;
  asio::io_context ioc;
  tcp::acceptor acceptor{ioc};
  std::thread thread;
  uint16_t port = 0;
  std::ofstream record;   // the server's thread only
  bool recording = false; // set before the thread starts
  /// Every published message waits here for the recording (mtx), also
  /// those a newer state overtook; bounded: past it the oldest go.
  std::deque<view_log_entry> to_record;
  static constexpr std::size_t record_limit = 1 << 16;

  mutable std::mutex mtx; // channels, services, drain_posted
  std::map<uint32_t, channel_rec> channels;
  std::map<uint32_t, view_service> services;
  uint32_t next_channel = 1, next_service = 1;
  bool drain_posted = false;

  // On the server's thread only.
  std::vector<std::weak_ptr<ws_session>> sessions;

  std::atomic<uint64_t> published{0}, sent{0}, replaced{0}, dropped{0},
    http_requests{0};
  std::atomic<std::size_t> waiting{0}, clients{0};

  void accept();
  void drain();
  template <class F>
  void each_session(F&& f);
  static json advert_of(uint32_t id, const view_channel& c);
  static json service_of(uint32_t id, const view_service& s);
};

namespace {

using impl_t = foxglove_server::impl;

} // namespace

/// One WebSocket client: its subscriptions and what waits for its socket.
class ws_session : public std::enable_shared_from_this<ws_session> {
public:
  ws_session(impl_t& server, tcp::socket s)
    : server_(server)
    , ws_(std::move(s)) {
    ws_.read_message_max(max_request);
  }

  ~ws_session() { server_.waiting -= held_; }

  void accept(http::request<http::string_body> req) {
    ws_.set_option(
      websocket::stream_base::decorator([](websocket::response_type& r) {
        r.set(http::field::sec_websocket_protocol, subprotocol);
        r.set(http::field::server, "darwin view");
      }));
    auto self = shared_from_this();
    ws_.async_accept(req, [self](beast::error_code ec) {
      if (ec)
        return;
      self->server_.sessions.push_back(self);
      ++self->server_.clients;
      self->open_ = true;
      self->greet();
      self->read();
    });
  }

  bool open() const noexcept { return open_; }
  bool subscribes(uint32_t channel) const { return by_channel_.count(channel); }

  void text(std::string s) {
    control_.push_back(std::move(s));
    pump();
  }

  void binary(std::string s) {
    replies_.push_back(std::move(s));
    pump();
  }

  // A message of `channel` for this client, if it subscribes to it.
  void offer(uint32_t channel, delivery mode, const stamped& m) {
    auto it = by_channel_.find(channel);
    if (it == by_channel_.end())
      return;
    auto& q = data_[it->second];
    if (mode == delivery::newest) {
      if (!q.empty()) {
        server_.replaced += q.size();
        forget(q.size());
        q.clear();
      }
    } else if (q.size() >= server_.o.queue_limit) {
      q.pop_front();
      forget(1);
      ++server_.dropped;
    }
    q.push_back(m);
    ++held_;
    ++server_.waiting;
    pump();
  }

  void close() {
    if (!open_)
      return;
    open_ = false;
    --server_.clients;
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).shutdown(tcp::socket::shutdown_both, ignored);
    beast::get_lowest_layer(ws_).close(ignored);
  }

private:
  void forget(std::size_t n) {
    held_ -= n;
    server_.waiting -= n;
  }

  void greet() {
    json info = {
      {"op", "serverInfo"},
      {"name", server_.o.name},
      {"capabilities", json::array({"services"})},
      {"supportedEncodings", json::array({"json"})},
      {"metadata", json::object()},
      {"sessionId", std::to_string(reinterpret_cast<uintptr_t>(&server_))}};
    text(info.dump());
    json channels = json::array(), services = json::array();
    {
      std::lock_guard<std::mutex> g(server_.mtx);
      for (const auto& [id, c] : server_.channels)
        channels.push_back(impl_t::advert_of(id, c.c));
      for (const auto& [id, s] : server_.services)
        services.push_back(impl_t::service_of(id, s));
    }
    text(json{{"op", "advertise"}, {"channels", channels}}.dump());
    if (!services.empty())
      text(json{{"op", "advertiseServices"}, {"services", services}}.dump());
  }

  void status(int level, const std::string& m) {
    text(json{{"op", "status"}, {"level", level}, {"message", m}}.dump());
  }

  void read() {
    auto self = shared_from_this();
    ws_.async_read(buf_, [self](beast::error_code ec, std::size_t) {
      if (ec) {
        self->close();
        return;
      }
      const auto data = self->buf_.data();
      std::string msg(static_cast<const char*>(data.data()), data.size());
      self->buf_.consume(self->buf_.size());
      if (self->ws_.got_text())
        self->on_text(msg);
      else
        self->on_binary(msg);
      if (self->open_)
        self->read();
    });
  }

  void on_text(const std::string& msg) {
    json j = json::parse(msg, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("op")
        || !j["op"].is_string()) {
      status(2, "not a JSON object with an \"op\": " + msg.substr(0, 80));
      return;
    }
    const std::string op = j["op"];
    if (op == "subscribe") {
      for (const auto& s : j.value("subscriptions", json::array())) {
        if (!s.is_object() || !s.contains("id") || !s.contains("channelId")
            || !s["id"].is_number_unsigned()
            || !s["channelId"].is_number_unsigned()) {
          status(2, "subscribe: each subscription needs an id and a channelId");
          continue;
        }
        const uint32_t id = s["id"], ch = s["channelId"];
        bool known;
        {
          std::lock_guard<std::mutex> g(server_.mtx);
          known = server_.channels.count(ch) > 0;
        }
        if (!known)
          status(2, "subscribe: no channel " + std::to_string(ch));
        else if (subs_.count(id))
          status(2, "subscribe: subscription id " + std::to_string(id)
                      + " is in use");
        else if (by_channel_.count(ch))
          status(1, "subscribe: channel " + std::to_string(ch)
                      + " is subscribed already");
        else {
          subs_[id] = ch;
          by_channel_[ch] = id;
        }
      }
    } else if (op == "unsubscribe") {
      for (const auto& s : j.value("subscriptionIds", json::array())) {
        if (!s.is_number_unsigned())
          continue;
        const uint32_t id = s;
        auto it = subs_.find(id);
        if (it == subs_.end())
          continue;
        by_channel_.erase(it->second);
        subs_.erase(it);
        auto d = data_.find(id);
        if (d != data_.end()) {
          forget(d->second.size());
          data_.erase(d);
        }
      }
    } else {
      status(1, "op \"" + op + "\" is not supported by this server");
    }
  }

  void on_binary(const std::string& msg) {
    const auto* p = reinterpret_cast<const unsigned char*>(msg.data());
    if (msg.size() < 13 || p[0] != 0x02) {
      status(2, "binary message: only service calls (opcode 2) are taken");
      return;
    }
    const uint32_t service = get_u32(p + 1), call = get_u32(p + 5),
                   elen = get_u32(p + 9);
    if (13 + std::size_t(elen) > msg.size()) {
      fail(service, call, "service call: its encoding overruns the message");
      return;
    }
    const std::string encoding = msg.substr(13, elen);
    const std::string request = msg.substr(13 + elen);
    view_service_handler h;
    {
      std::lock_guard<std::mutex> g(server_.mtx);
      auto it = server_.services.find(service);
      if (it != server_.services.end())
        h = it->second.handler;
    }
    if (!h) {
      fail(service, call, "no service " + std::to_string(service));
      return;
    }
    if (encoding != "json") {
      fail(service, call,
           "service call: encoding \"" + encoding
             + "\"; this server takes json");
      return;
    }
    std::weak_ptr<ws_session> weak = shared_from_this();
    auto& ioc = server_.ioc;
    h(request, [weak, &ioc, service, call](bool ok, std::string response) {
      asio::post(ioc, [weak, ok, service, call, r = std::move(response)] {
        auto s = weak.lock();
        if (!s || !s->open_)
          return;
        if (!ok) {
          s->fail(service, call, r);
          return;
        }
        std::string out(1, '\x03');
        put_u32(out, service);
        put_u32(out, call);
        put_u32(out, 4);
        out += "json";
        out += r;
        s->binary(std::move(out));
      });
    });
  }

  void fail(uint32_t service, uint32_t call, const std::string& why) {
    text(json{{"op", "serviceCallFailure"},
              {"serviceId", service},
              {"callId", call},
              {"message", why}}
           .dump());
  }

  // Writes the next frame when none is on the way: control first, then
  // service replies, then the subscriptions' data in turn.
  void pump() {
    if (writing_ || !open_)
      return;
    for (auto* q : {&control_, &replies_})
      if (!q->empty()) {
        out_text_ = std::move(q->front());
        q->pop_front();
        ws_.text(q == &control_); // replies are binary frames
        write(asio::buffer(out_text_), false);
        return;
      }
    if (data_.empty())
      return;
    auto it = data_.upper_bound(turn_);
    for (std::size_t n = 0; n <= data_.size(); ++n) {
      if (it == data_.end())
        it = data_.begin();
      if (!it->second.empty())
        break;
      ++it;
    }
    if (it == data_.end() || it->second.empty())
      return;
    turn_ = it->first;
    stamped m = std::move(it->second.front());
    it->second.pop_front();
    // Still waiting (counted in held_) until its write is done.
    header_[0] = 0x01;
    for (int i = 0; i < 4; ++i)
      header_[1 + i] =
        static_cast<unsigned char>((it->first >> (8 * i)) & 0xff);
    const auto t = static_cast<uint64_t>(m.stamp_ns);
    for (int i = 0; i < 8; ++i)
      header_[5 + i] = static_cast<unsigned char>((t >> (8 * i)) & 0xff);
    out_payload_ = std::move(m.payload);
    ws_.binary(true);
    const std::array<asio::const_buffer, 2> bufs = {
      asio::buffer(header_), asio::buffer(*out_payload_)};
    write(bufs, true);
  }

  template <class Buffers>
  void write(const Buffers& b, bool data) {
    writing_ = true;
    auto self = shared_from_this();
    ws_.async_write(b, [self, data](beast::error_code ec, std::size_t) {
      self->writing_ = false;
      self->out_payload_.reset();
      if (ec) {
        self->close();
        return;
      }
      if (data) {
        self->forget(1);
        ++self->server_.sent;
      }
      self->pump();
    });
  }

  impl_t& server_;
  websocket::stream<tcp::socket> ws_;
  beast::flat_buffer buf_;
  bool open_ = false, writing_ = false;
  std::map<uint32_t, uint32_t> subs_;            ///< subscription -> channel
  std::map<uint32_t, uint32_t> by_channel_;      ///< channel -> subscription
  std::map<uint32_t, std::deque<stamped>> data_; ///< by subscription
  std::deque<std::string> control_, replies_;
  std::size_t held_ = 0;
  uint32_t turn_ = 0;
  std::array<unsigned char, 13> header_{};
  std::string out_text_;
  payload_ptr out_payload_;
};

namespace {

/// One HTTP connection: files, or the upgrade to a WebSocket session.
class http_session : public std::enable_shared_from_this<http_session> {
public:
  http_session(impl_t& server, tcp::socket s)
    : server_(server)
    , stream_(std::move(s)) {}

  void read() {
    parser_.emplace();
    parser_->body_limit(max_request);
    auto self = shared_from_this();
    http::async_read(stream_, buf_, *parser_,
                     [self](beast::error_code ec, std::size_t) {
                       if (ec)
                         return;
                       self->handle(parser_release(*self));
                     });
  }

private:
  static http::request<http::string_body> parser_release(http_session& s) {
    return s.parser_->release();
  }

  void handle(http::request<http::string_body> req) {
    ++server_.http_requests;
    const std::string target(req.target());
    if (!server_.o.token.empty()
        && !same_token(query_token(target), server_.o.token)) {
      reply(req, http::status::unauthorized, "text/plain; charset=utf-8",
            "this view needs its token: open the address with ?token=... "
            "(darwin.view.token-file)\n");
      return;
    }
    if (websocket::is_upgrade(req)) {
      const std::string offered(req[http::field::sec_websocket_protocol]);
      if (offered.find(subprotocol) == std::string::npos) {
        reply(req, http::status::bad_request, "text/plain; charset=utf-8",
              std::string("the WebSocket needs the subprotocol ") + subprotocol
                + "\n");
        return;
      }
      auto ws = std::make_shared<ws_session>(server_, stream_.release_socket());
      ws->accept(std::move(req));
      return;
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      reply(req, http::status::method_not_allowed, "text/plain; charset=utf-8",
            "only GET and HEAD\n");
      return;
    }
    std::string path = target.substr(0, target.find('?'));
    for (const auto& r : server_.o.routes)
      if (r.path == path) {
        std::string body;
        try {
          body = r.body();
        } catch (const std::exception& e) {
          reply(req, http::status::internal_server_error,
                "text/plain; charset=utf-8", std::string(e.what()) + "\n");
          return;
        }
        reply(req, http::status::ok, content_type_of(path), std::move(body));
        return;
      }
    if (path.find("..") != std::string::npos) {
      reply(req, http::status::bad_request, "text/plain; charset=utf-8",
            "no '..' in paths\n");
      return;
    }
    const view_mount* best = nullptr;
    for (const auto& m : server_.o.mounts)
      if (path.compare(0, m.prefix.size(), m.prefix) == 0
          && (!best || m.prefix.size() > best->prefix.size()))
        best = &m;
    if (path.back() == '/')
      path += "index.html";
    std::string body;
    bool found = false;
    if (best) {
      const std::string file =
        best->directory + "/" + path.substr(best->prefix.size());
      std::ifstream in(file, std::ios::binary);
      if (in) {
        std::ostringstream s;
        s << in.rdbuf();
        body = s.str();
        found = true;
      }
    }
    if (!found) {
      reply(req, http::status::not_found, "text/plain; charset=utf-8",
            "no " + path + " here\n");
      return;
    }
    reply(req, http::status::ok, content_type_of(path), std::move(body));
  }

  void reply(const http::request<http::string_body>& req, http::status st,
             const std::string& type, std::string body) {
    auto res =
      std::make_shared<http::response<http::string_body>>(st, req.version());
    res->set(http::field::server, "darwin view");
    res->set(http::field::content_type, type);
    res->set(http::field::cache_control, "no-cache");
    res->keep_alive(req.keep_alive());
    const bool head = req.method() == http::verb::head;
    res->body() = std::move(body);
    res->prepare_payload();
    if (head)
      res->body().clear();
    auto self = shared_from_this();
    http::async_write(
      stream_, *res, [self, res](beast::error_code ec, std::size_t) {
        if (ec)
          return;
        if (res->keep_alive())
          self->read();
        else {
          beast::error_code ignored;
          self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
        }
      });
  }

  impl_t& server_;
  beast::tcp_stream stream_;
  beast::flat_buffer buf_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

} // namespace

json impl_t::advert_of(uint32_t id, const view_channel& c) {
  return {{"id", id},           {"topic", c.topic},
          {"encoding", "json"}, {"schemaName", c.schema_name},
          {"schema", c.schema}, {"schemaEncoding", "jsonschema"}};
}

json impl_t::service_of(uint32_t id, const view_service& s) {
  return {{"id", id},
          {"name", s.name},
          {"type", s.type},
          {"requestSchema", s.request_schema},
          {"responseSchema", s.response_schema}};
}

template <class F>
void impl_t::each_session(F&& f) {
  std::vector<std::weak_ptr<ws_session>> alive;
  for (auto& w : sessions)
    if (auto s = w.lock(); s && s->open()) {
      f(*s);
      alive.push_back(w);
    }
  sessions = std::move(alive);
}

void impl_t::accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket s) {
    if (ec == asio::error::operation_aborted)
      return;
    if (!ec)
      std::make_shared<http_session>(*this, std::move(s))->read();
    accept();
  });
}

void impl_t::drain() {
  std::vector<std::tuple<uint32_t, delivery, stamped>> out;
  std::string lines;
  {
    std::lock_guard<std::mutex> g(mtx);
    drain_posted = false;
    for (auto& [id, c] : channels) {
      for (auto& m : c.pending)
        out.emplace_back(id, c.c.mode, std::move(m));
      c.pending.clear();
    }
    for (const auto& e : to_record)
      lines += view_log_line(e) + "\n";
    to_record.clear();
  }
  if (!lines.empty()) {
    record << lines;
    record.flush();
  }
  each_session([&](ws_session& s) {
    for (const auto& [id, mode, m] : out)
      s.offer(id, mode, m);
  });
}

foxglove_server::foxglove_server(view_server_options o)
  : impl_(std::make_shared<impl>()) {
  impl_->o = std::move(o);
  auto& acc = impl_->acceptor;
  try {
    tcp::endpoint ep(asio::ip::make_address(impl_->o.host), impl_->o.port);
    acc.open(ep.protocol());
    acc.set_option(asio::socket_base::reuse_address(true));
    acc.bind(ep);
    acc.listen();
    impl_->port = acc.local_endpoint().port();
  } catch (const std::exception& e) {
    throw std::runtime_error("the view cannot listen on " + impl_->o.host + ":"
                             + std::to_string(impl_->o.port) + ": " + e.what());
  }
  if (!impl_->o.record_path.empty()) {
    impl_->record.open(impl_->o.record_path, std::ios::trunc);
    if (!impl_->record)
      throw std::runtime_error("the view cannot write its recording "
                               + impl_->o.record_path);
    impl_->recording = true;
  }
  impl_->accept();
  impl_->thread = std::thread([i = impl_.get()] { i->ioc.run(); });
}

foxglove_server::~foxglove_server() {
  asio::post(impl_->ioc, [i = impl_.get()] {
    beast::error_code ignored;
    i->acceptor.close(ignored);
    i->each_session([](ws_session& s) { s.close(); });
    i->ioc.stop();
  });
  impl_->thread.join();
}

uint32_t foxglove_server::advertise(view_channel c) {
  uint32_t id;
  json advert;
  {
    std::lock_guard<std::mutex> g(impl_->mtx);
    id = impl_->next_channel++;
    advert = impl::advert_of(id, c);
    impl_->channels[id].c = std::move(c);
  }
  asio::post(impl_->ioc, [i = impl_.get(), a = advert.dump()] {
    const std::string msg = "{\"op\":\"advertise\",\"channels\":[" + a + "]}";
    i->each_session([&](ws_session& s) { s.text(msg); });
  });
  return id;
}

uint32_t foxglove_server::add_service(view_service s) {
  uint32_t id;
  json advert;
  {
    std::lock_guard<std::mutex> g(impl_->mtx);
    id = impl_->next_service++;
    advert = impl::service_of(id, s);
    impl_->services[id] = std::move(s);
  }
  asio::post(impl_->ioc, [i = impl_.get(), a = advert.dump()] {
    const std::string msg =
      "{\"op\":\"advertiseServices\",\"services\":[" + a + "]}";
    i->each_session([&](ws_session& s) { s.text(msg); });
  });
  return id;
}

void foxglove_server::publish(uint32_t channel, int64_t stamp_ns,
                              std::string text) {
  auto payload = std::make_shared<const std::string>(std::move(text));
  bool post = false;
  {
    std::lock_guard<std::mutex> g(impl_->mtx);
    auto it = impl_->channels.find(channel);
    if (it == impl_->channels.end())
      return;
    ++impl_->published;
    auto& q = it->second.pending;
    if (it->second.c.mode == delivery::newest) {
      impl_->replaced += q.size();
      q.clear();
    } else if (q.size() >= impl_->o.queue_limit) {
      q.pop_front();
      ++impl_->dropped;
    }
    if (impl_->recording) {
      if (impl_->to_record.size() >= impl::record_limit)
        impl_->to_record.pop_front();
      impl_->to_record.push_back({stamp_ns, it->second.c.topic,
                                  it->second.c.schema_name, it->second.c.mode,
                                  *payload});
    }
    q.push_back({stamp_ns, std::move(payload)});
    if (!impl_->drain_posted)
      post = impl_->drain_posted = true;
  }
  if (post)
    asio::post(impl_->ioc, [i = impl_.get()] { i->drain(); });
}

void foxglove_server::status(int level, std::string message) {
  const std::string msg =
    json{{"op", "status"}, {"level", level}, {"message", message}}.dump();
  asio::post(impl_->ioc, [i = impl_.get(), msg] {
    i->each_session([&](ws_session& s) { s.text(msg); });
  });
}

std::size_t foxglove_server::subscribers(uint32_t channel) const {
  // Read on the server's thread: the sessions are its own.
  auto p = std::make_shared<std::promise<std::size_t>>();
  auto f = p->get_future();
  asio::post(impl_->ioc, [i = impl_.get(), channel, p] {
    std::size_t n = 0;
    i->each_session([&](ws_session& s) { n += s.subscribes(channel); });
    p->set_value(n);
  });
  if (f.wait_for(std::chrono::seconds(5)) != std::future_status::ready)
    return 0;
  return f.get();
}

uint16_t foxglove_server::port() const noexcept {
  return impl_->port;
}

view_server_stats foxglove_server::stats() const {
  view_server_stats s;
  s.clients = impl_->clients;
  s.published = impl_->published;
  s.sent = impl_->sent;
  s.replaced = impl_->replaced;
  s.dropped = impl_->dropped;
  s.waiting = impl_->waiting;
  s.http_requests = impl_->http_requests;
  return s;
}

} // namespace darwin::io
