#pragma once
/// @file
/// What line_server and stream_server do with a connection over their
/// limit (io::max_connections): tell it why, close it once that is sent.
/// Internal to io/rpc (it includes Boost.Asio).

#include <memory>
#include <string>

#include <boost/asio.hpp>

namespace darwin::io::detail {

inline void refuse(boost::asio::ip::tcp::socket s, std::string why) {
  using tcp = boost::asio::ip::tcp;
  auto sock = std::make_shared<tcp::socket>(std::move(s));
  auto text = std::make_shared<std::string>(std::move(why));
  boost::asio::async_write(
    *sock, boost::asio::buffer(*text),
    [sock, text](boost::system::error_code, std::size_t) {
      boost::system::error_code ignored;
      sock->shutdown(tcp::socket::shutdown_both, ignored);
      sock->close(ignored);
    });
}

} // namespace darwin::io::detail
