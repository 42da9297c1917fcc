#include "io/rpc/stream_server.hpp"

#include <algorithm>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include <boost/asio.hpp>

#include "io/rpc/line_server.hpp"
#include "io/rpc/refuse.hpp"

namespace darwin::io {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

namespace {

// Lines longer than this are dropped (a client sending garbage without
// newlines must not grow our memory).
constexpr std::size_t max_line = 64 * 1024;

// Open while the server serves: writers post to its io_context only then.
struct gate {
  std::mutex m;
  bool open = true;
};

class connection : public std::enable_shared_from_this<connection> {
public:
  explicit connection(tcp::socket s)
    : socket_(std::move(s))
    , buf_(max_line) {}

  void start(stream_session s) {
    session_ = std::move(s);
    read();
  }

  // On the server's thread only.
  void push(std::string text) {
    if (closed_)
      return;
    queued_ += text.size();
    if (queued_ > stream_limits::drop_at) {
      // Text that is written at any time (a goal's story) to a client that
      // reads nothing: the connection goes, the node's memory stays.
      if (session_.on_error)
        session_.on_error("the client reads nothing: over "
                          + std::to_string(stream_limits::drop_at >> 20)
                          + " MiB waiting; connection closed");
      finish();
      return;
    }
    out_.push_back(std::move(text));
    if (out_.size() == 1)
      write_next();
  }

  std::size_t queued() const noexcept { return queued_; }

  void close_after_writes() {
    closing_ = true;
    if (out_.empty())
      finish();
  }

  void finish() {
    if (closed_)
      return;
    closed_ = true;
    boost::system::error_code ignored;
    socket_.shutdown(tcp::socket::shutdown_both, ignored);
    socket_.close(ignored);
    out_.clear();
    if (session_.on_close)
      session_.on_close();
  }

private:
  void read() {
    auto self = shared_from_this();
    asio::async_read_until(
      socket_, buf_, '\n', [self](boost::system::error_code ec, std::size_t n) {
        if (ec == asio::error::not_found) {
          // Over max_line: drop what came, skip to the line's end.
          self->buf_.consume(self->buf_.size());
          self->too_long_ = true;
          self->read();
          return;
        }
        if (ec) {
          self->finish();
          return;
        }
        std::string line{asio::buffers_begin(self->buf_.data()),
                         asio::buffers_begin(self->buf_.data())
                           + static_cast<std::ptrdiff_t>(n - 1)};
        self->buf_.consume(n);
        if (!line.empty() && line.back() == '\r')
          line.pop_back();
        if (self->too_long_) {
          self->too_long_ = false;
          if (self->session_.on_error)
            self->session_.on_error("line too long (over "
                                    + std::to_string(max_line)
                                    + " bytes); ignored");
        } else if (self->session_.on_line) {
          self->session_.on_line(line);
        }
        if (self->closed_)
          return;
        // A client that sends and does not read: its lines wait in the
        // socket until its replies are taken (backpressure, not memory).
        if (self->queued_ > stream_limits::pause_reading_at)
          self->paused_ = true;
        else
          self->read();
      });
  }

  void write_next() {
    auto self = shared_from_this();
    asio::async_write(socket_, asio::buffer(out_.front()),
                      [self](boost::system::error_code ec, std::size_t) {
                        if (ec) {
                          self->finish();
                          return;
                        }
                        if (self->closed_)
                          return;
                        self->queued_ -= self->out_.front().size();
                        self->out_.pop_front();
                        if (self->paused_
                            && self->queued_
                                 <= stream_limits::resume_reading_at) {
                          self->paused_ = false;
                          self->read();
                        }
                        if (!self->out_.empty())
                          self->write_next();
                        else if (self->closing_)
                          self->finish();
                      });
  }

  tcp::socket socket_;
  asio::streambuf buf_;
  stream_session session_;
  std::deque<std::string> out_;
  std::size_t queued_ = 0; ///< bytes in out_
  bool paused_ = false;    ///< not reading until out_ drains
  bool too_long_ = false;
  bool closing_ = false;
  bool closed_ = false;
};

class writer : public stream_writer {
public:
  writer(std::shared_ptr<gate> g, asio::io_context& io,
         std::weak_ptr<connection> c)
    : gate_(std::move(g))
    , io_(io)
    , conn_(std::move(c)) {}

  void write(std::string text) override {
    std::lock_guard<std::mutex> lock{gate_->m};
    if (!gate_->open)
      return;
    asio::post(io_, [c = conn_, t = std::move(text)]() mutable {
      if (auto p = c.lock())
        p->push(std::move(t));
    });
  }

  void close() override {
    std::lock_guard<std::mutex> lock{gate_->m};
    if (!gate_->open)
      return;
    asio::post(io_, [c = conn_] {
      if (auto p = c.lock())
        p->close_after_writes();
    });
  }

private:
  std::shared_ptr<gate> gate_;
  asio::io_context& io_;
  std::weak_ptr<connection> conn_;
};

} // namespace

struct stream_server::impl {
  asio::io_context io;
  tcp::acceptor acceptor{io};
  stream_factory factory;
  std::thread thread;
  asio::steady_timer retry{io};
  std::shared_ptr<gate> open = std::make_shared<gate>();
  std::vector<std::weak_ptr<connection>> connections;

  void accept() {
    acceptor.async_accept([this](boost::system::error_code ec, tcp::socket s) {
      if (ec == asio::error::operation_aborted)
        return; // the server is stopping
      if (ec) {
        // Out of descriptors (EMFILE) and the like pass: try again soon.
        retry.expires_after(std::chrono::milliseconds(50));
        retry.async_wait([this](boost::system::error_code e) {
          if (!e)
            accept();
        });
        return;
      }
      connections.erase(
        std::remove_if(connections.begin(), connections.end(),
                       [](const auto& x) { return x.expired(); }),
        connections.end());
      if (connections.size() >= max_connections) {
        detail::refuse(std::move(s),
                       "error: too many connections ("
                         + std::to_string(max_connections)
                         + " at once): close one and try again\n");
        accept();
        return;
      }
      auto c = std::make_shared<connection>(std::move(s));
      auto w = std::make_shared<writer>(open, io, c);
      connections.push_back(c);
      c->start(factory(w));
      accept();
    });
  }
};

stream_server::stream_server(const std::string& host, uint16_t port,
                             stream_factory f)
  : impl_(std::make_unique<impl>()) {
  impl_->factory = std::move(f);
  try {
    tcp::endpoint ep{asio::ip::make_address(listen_address(host)), port};
    impl_->acceptor.open(ep.protocol());
    impl_->acceptor.set_option(tcp::acceptor::reuse_address(true));
    impl_->acceptor.bind(ep);
    impl_->acceptor.listen();
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot listen on " + host + ":"
                             + std::to_string(port) + ": " + e.what());
  }
  impl_->accept();
  impl_->thread = std::thread{[this] { impl_->io.run(); }};
}

stream_server::~stream_server() {
  {
    std::lock_guard<std::mutex> lock{impl_->open->m};
    impl_->open->open = false;
  }
  asio::post(impl_->io, [this] {
    boost::system::error_code ignored;
    impl_->acceptor.close(ignored);
    impl_->retry.cancel();
    for (auto& w : impl_->connections)
      if (auto c = w.lock())
        c->finish();
    impl_->io.stop();
  });
  impl_->thread.join();
}

uint16_t stream_server::port() const noexcept {
  return impl_->acceptor.local_endpoint().port();
}

} // namespace darwin::io
