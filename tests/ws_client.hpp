#pragma once
/// @file
/// A Foxglove WebSocket client for the tests (Boost.Beast, blocking):
/// connects with the subprotocol, reads JSON ops and binary frames,
/// subscribes, calls services. A read that waits 20 s fails (a guard
/// against a hang, not a timing check).

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>
#include <sys/socket.h>
#include <sys/time.h>

namespace darwin::test {

class fox_client {
public:
  /// Connects to 127.0.0.1:port; `subprotocol` empty offers none.
  explicit fox_client(uint16_t port, std::string target = "/",
                      std::string subprotocol = "foxglove.websocket.v1")
    : ws_(ioc_) {
    namespace asio = boost::asio;
    using tcp = asio::ip::tcp;
    ws_.next_layer().connect(
      tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
    timeval tv{20, 0};
    ::setsockopt(ws_.next_layer().native_handle(), SOL_SOCKET, SO_RCVTIMEO, &tv,
                 sizeof tv);
    ws_.set_option(boost::beast::websocket::stream_base::decorator(
      [subprotocol](boost::beast::websocket::request_type& r) {
        if (!subprotocol.empty())
          r.set(boost::beast::http::field::sec_websocket_protocol, subprotocol);
      }));
    ws_.handshake(response_, "127.0.0.1:" + std::to_string(port), target);
  }

  /// The subprotocol the server chose.
  std::string chosen() const {
    return std::string(
      response_[boost::beast::http::field::sec_websocket_protocol]);
  }

  struct frame {
    bool text = false;
    std::string data;
    // Binary message data (opcode 1): its subscription, stamp and payload.
    uint8_t opcode() const { return text ? 0 : uint8_t(data[0]); }
    uint32_t u32(std::size_t at) const {
      uint32_t v = 0;
      for (int i = 3; i >= 0; --i)
        v = v << 8 | uint8_t(data[at + std::size_t(i)]);
      return v;
    }
    uint64_t u64(std::size_t at) const {
      uint64_t v = 0;
      for (int i = 7; i >= 0; --i)
        v = v << 8 | uint8_t(data[at + std::size_t(i)]);
      return v;
    }
    nlohmann::json json() const {
      if (text)
        return nlohmann::json::parse(data);
      if (opcode() == 1)
        return nlohmann::json::parse(data.substr(13));
      // A service call's response: opcode 3, ids, encoding, payload.
      return nlohmann::json::parse(data.substr(13 + u32(9)));
    }
  };

  frame read() {
    boost::beast::flat_buffer b;
    ws_.read(b);
    frame f;
    f.text = ws_.got_text();
    f.data = boost::beast::buffers_to_string(b.data());
    return f;
  }

  /// Reads until a JSON op `op` (at most `limit` frames).
  nlohmann::json until_op(const std::string& op, int limit = 1000) {
    for (int i = 0; i < limit; ++i) {
      auto f = read();
      if (f.text) {
        auto j = f.json();
        if (j.value("op", "") == op)
          return j;
      }
    }
    return {};
  }

  void send_text(const std::string& s) {
    ws_.text(true);
    ws_.write(boost::asio::buffer(s));
  }
  void send_binary(const std::string& s) {
    ws_.binary(true);
    ws_.write(boost::asio::buffer(s));
  }

  void subscribe(uint32_t id, uint32_t channel) {
    send_text(
      nlohmann::json{{"op", "subscribe"},
                     {"subscriptions", {{{"id", id}, {"channelId", channel}}}}}
        .dump());
  }

  static void put_u32(std::string& s, uint32_t v) {
    for (int i = 0; i < 4; ++i)
      s.push_back(char((v >> (8 * i)) & 0xff));
  }

  void call(uint32_t service, uint32_t call_id, const nlohmann::json& request,
            const std::string& encoding = "json") {
    std::string m(1, '\x02');
    put_u32(m, service);
    put_u32(m, call_id);
    put_u32(m, uint32_t(encoding.size()));
    m += encoding + request.dump();
    send_binary(m);
  }

  /// Channel ids by topic, from an advertise op.
  static std::map<std::string, uint32_t> topics(const nlohmann::json& ad) {
    std::map<std::string, uint32_t> out;
    for (const auto& c : ad["channels"])
      out[c["topic"]] = c["id"];
    return out;
  }

  void close() {
    boost::beast::error_code ignored;
    ws_.next_layer().close(ignored);
  }

private:
  boost::asio::io_context ioc_;
  boost::beast::websocket::stream<boost::asio::ip::tcp::socket> ws_;
  boost::beast::websocket::response_type response_;
};

} // namespace darwin::test
