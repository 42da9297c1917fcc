#include "io/rpc/line_server.hpp"

#include <iostream>
#include <stdexcept>

#include <boost/asio.hpp>

#include "io/rpc/line_client.hpp"
#include "io/rpc/refuse.hpp"

namespace darwin::io {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

namespace {

// Lines longer than this are refused (a client sending garbage without
// newlines must not grow our memory).
constexpr std::size_t max_line = 64 * 1024;

class session : public std::enable_shared_from_this<session> {
public:
  session(tcp::socket s, line_handler h, std::shared_ptr<int> live,
          const std::string& refusal)
    : socket_(std::move(s))
    , handler_(std::move(h))
    , buf_(max_line)
    , live_(std::move(live))
    , refusal_(refusal) {
    ++*live_;
  }
  ~session() { --*live_; }

  void start() { read(); }

private:
  void read() {
    auto self = shared_from_this();
    asio::async_read_until(
      socket_, buf_, '\n', [self](boost::system::error_code ec, std::size_t n) {
        if (ec == asio::error::not_found) {
          // A line over max_line: drop what came and read on to its end;
          // the connection stays.
          self->buf_.consume(self->buf_.size());
          self->too_long_ = true;
          self->read();
          return;
        }
        if (ec)
          return; // closed
        std::string line{asio::buffers_begin(self->buf_.data()),
                         asio::buffers_begin(self->buf_.data()) + n - 1};
        self->buf_.consume(n);
        line_reply reply{""};
        if (self->too_long_) {
          self->too_long_ = false;
          reply = self->refusal_ + " line too long (over "
                  + std::to_string(max_line) + " bytes); ignored";
        } else {
          try {
            reply = self->handler_(line);
          } catch (const std::exception& e) {
            reply = self->refusal_ + " " + e.what();
          }
        }
        self->reply_ = reply.text + "\n";
        const bool close = reply.close;
        asio::async_write(
          self->socket_, asio::buffer(self->reply_),
          [self, close](boost::system::error_code ec2, std::size_t) {
            if (ec2)
              return;
            if (close) {
              boost::system::error_code ignored;
              self->socket_.shutdown(tcp::socket::shutdown_both, ignored);
              self->socket_.close(ignored);
              return;
            }
            self->read();
          });
      });
  }

  tcp::socket socket_;
  line_handler handler_;
  asio::streambuf buf_;
  std::string reply_;
  bool too_long_ = false;     ///< the line being read is dropped
  std::shared_ptr<int> live_; ///< the server's count of open sessions
  std::string refusal_;       ///< the protocol's word for an error
};

} // namespace

struct line_server::impl {
  asio::io_context io;
  tcp::acceptor acceptor{io};
  session_factory factory;
  std::string refusal;
  std::thread thread;
  asio::steady_timer retry{io};
  std::shared_ptr<int> live = std::make_shared<int>(0);

  void accept() {
    acceptor.async_accept([this](boost::system::error_code ec, tcp::socket s) {
      if (ec == asio::error::operation_aborted)
        return; // the server is stopping
      if (ec) {
        // Out of descriptors (EMFILE) and the like pass: try again soon,
        // never give up listening.
        retry.expires_after(std::chrono::milliseconds(50));
        retry.async_wait([this](boost::system::error_code e) {
          if (!e)
            accept();
        });
        return;
      }
      if (*live >= static_cast<int>(max_connections)) {
        // Descriptors are the node's: a client holding many connections
        // must not starve its files and other listeners.
        detail::refuse(std::move(s),
                       refusal + " too many connections ("
                         + std::to_string(max_connections)
                         + " at once): close one and try again\n");
      } else {
        std::make_shared<session>(std::move(s), factory(), live, refusal)
          ->start();
      }
      accept();
    });
  }
};

line_server::line_server(const std::string& host, uint16_t port,
                         session_factory f, std::string refusal)
  : impl_(std::make_unique<impl>()) {
  impl_->factory = std::move(f);
  impl_->refusal = std::move(refusal);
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

line_server::~line_server() {
  impl_->io.stop();
  impl_->thread.join();
}

uint16_t line_server::port() const noexcept {
  return impl_->acceptor.local_endpoint().port();
}

std::string listen_address(const std::string& host) {
  return host == "localhost" ? "127.0.0.1" : host;
}

bool is_loopback(const std::string& host) {
  if (host == "localhost")
    return true;
  boost::system::error_code ec;
  auto a = asio::ip::make_address(host, ec);
  return !ec && a.is_loopback();
}

int run_line_client(const std::string& host, uint16_t port, std::istream& in,
                    std::ostream& out, bool echo,
                    const std::vector<std::string>& preamble) {
  line_client client{host, port, std::chrono::milliseconds(0)};
  try {
    client.connect();
  } catch (const line_error& e) {
    std::cerr << "darwin rpc: cannot connect to " << client.address() << ": "
              << e.what() << "\n";
    return 1;
  }
  // One exchange; false (with a message) when the connection went away.
  auto exchange = [&](const std::string& line, std::string& reply) {
    try {
      reply = client.exchange(line);
      return true;
    } catch (const line_error& e) {
      std::cerr << "darwin rpc: connection to " << client.address() << " "
                << e.what() << "\n";
      return false;
    }
  };
  std::string reply;
  for (const auto& line : preamble) {
    if (!exchange(line, reply))
      return 1;
    if (reply.rfind("fail", 0) == 0) {
      std::cerr << "darwin rpc: " << reply << "\n";
      return 1;
    }
  }
  for (std::string line; std::getline(in, line);) {
    if (line.empty())
      continue;
    if (echo)
      out << "> " << line << "\n";
    if (!exchange(line, reply))
      return 1;
    out << reply << std::endl;
  }
  return 0;
}

} // namespace darwin::io
