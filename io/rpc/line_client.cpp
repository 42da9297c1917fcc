#include "io/rpc/line_client.hpp"

#include <boost/asio.hpp>

namespace darwin::io {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

struct line_client::impl {
  std::string host;
  uint16_t port = 0;
  std::chrono::milliseconds timeout{};
  asio::io_context io;
  std::unique_ptr<tcp::socket> socket;
  asio::streambuf buf;

  [[noreturn]] void lost(const std::string& why) {
    socket.reset();
    buf.consume(buf.size());
    throw line_error(why);
  }

  // Runs the pending asynchronous work until done or the deadline.
  void run_until(bool& done) {
    io.restart();
    if (timeout.count() == 0) {
      while (!done && io.run_one() > 0) {
      }
      return;
    }
    io.run_for(timeout);
    if (!done) {
      socket->close();
      io.restart();
      io.run_for(std::chrono::milliseconds(100)); // let handlers cancel
      lost("did not answer within " + std::to_string(timeout.count()) + " ms");
    }
  }
};

line_client::line_client(std::string host, uint16_t port,
                         std::chrono::milliseconds timeout)
  : p_(std::make_unique<impl>()) {
  p_->host = std::move(host);
  p_->port = port;
  p_->timeout = timeout;
  address_ = p_->host + ":" + std::to_string(port);
}

line_client::~line_client() = default;

bool line_client::connected() const {
  return p_->socket != nullptr;
}

void line_client::close() {
  p_->socket.reset();
  p_->buf.consume(p_->buf.size());
}

void line_client::connect() {
  auto& p = *p_;
  p.socket = std::make_unique<tcp::socket>(p.io);
  p.buf.consume(p.buf.size());
  tcp::resolver resolver{p.io};
  boost::system::error_code rec;
  auto eps = resolver.resolve(p.host, std::to_string(p.port), rec);
  if (rec)
    p.lost("cannot be resolved: " + rec.message());
  boost::system::error_code ec = asio::error::would_block;
  bool done = false;
  asio::async_connect(*p.socket, eps,
                      [&](boost::system::error_code e, const tcp::endpoint&) {
                        ec = e;
                        done = true;
                      });
  p.run_until(done);
  if (ec)
    p.lost("refused the connection: " + ec.message());
}

std::string line_client::exchange(const std::string& line) {
  send(line);
  return read_line();
}

void line_client::send(const std::string& line) {
  auto& p = *p_;
  if (!p.socket)
    throw line_error("is not connected");
  const std::string out = line + "\n";
  boost::system::error_code ec;
  bool wrote = false;
  asio::async_write(*p.socket, asio::buffer(out),
                    [&](boost::system::error_code e, std::size_t) {
                      ec = e;
                      wrote = true;
                    });
  p.run_until(wrote);
  if (ec)
    p.lost("went away: " + ec.message());
}

std::string line_client::read_line() {
  auto& p = *p_;
  if (!p.socket)
    throw line_error("is not connected");
  boost::system::error_code ec;
  bool read = false;
  std::size_t n = 0;
  asio::async_read_until(*p.socket, p.buf, '\n',
                         [&](boost::system::error_code e, std::size_t k) {
                           ec = e;
                           n = k;
                           read = true;
                         });
  p.run_until(read);
  if (ec)
    p.lost("went away: " + ec.message());
  std::string reply{asio::buffers_begin(p.buf.data()),
                    asio::buffers_begin(p.buf.data())
                      + static_cast<std::ptrdiff_t>(n - 1)};
  p.buf.consume(n);
  return reply;
}

} // namespace darwin::io
