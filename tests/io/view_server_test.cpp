// The live view's server alone: the Foxglove WebSocket protocol, its
// bounded delivery to a client that does not read, service calls, and the
// page over HTTP (io/view/foxglove_server.hpp).

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <catch2/catch.hpp>

#include "io/view/foxglove_server.hpp"
#include "io/view/view_log.hpp"
#include "ws_client.hpp"

using namespace darwin;
using darwin::test::fox_client;
using json = nlohmann::json;

namespace {

// A page directory of one file.
std::string page_dir() {
  const auto dir = std::filesystem::temp_directory_path()
                   / ("darwin_view_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "index.html") << "<html>darwin</html>";
  return dir.string();
}

io::view_server_options options() {
  io::view_server_options o;
  o.mounts.push_back({"/", page_dir()});
  o.queue_limit = 16;
  return o;
}

// The whole reply to one HTTP GET of `target`.
std::string http_get(uint16_t port, const std::string& target) {
  namespace asio = boost::asio;
  asio::io_context ioc;
  asio::ip::tcp::socket s(ioc);
  s.connect({asio::ip::make_address("127.0.0.1"), port});
  const std::string req = "GET " + target
                          + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: "
                            "close\r\n\r\n";
  asio::write(s, asio::buffer(req));
  std::string out;
  boost::system::error_code ec;
  char buf[4096];
  for (;;) {
    const auto n = s.read_some(asio::buffer(buf), ec);
    out.append(buf, n);
    if (ec)
      break;
  }
  return out;
}

// Waits (a bounded number of looks) until `done` holds.
template <class F>
bool eventually(F done) {
  for (int i = 0; i < 2000; ++i) {
    if (done())
      return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

} // namespace

TEST_CASE("a view client hears serverInfo and the channels, and each message "
          "of its subscription with its id and stamp",
          "[view]") {
  io::foxglove_server server(options());
  const auto scene = server.advertise(
    {"/scene", "foxglove.SceneUpdate", "{\"type\":\"object\"}"});
  fox_client c(server.port());
  CHECK(c.chosen() == "foxglove.websocket.v1");
  auto info = c.read().json();
  CHECK(info["op"] == "serverInfo");
  // Counted before anything is published (the view polls only for
  // clients).
  CHECK(server.stats().clients == 1);
  CHECK(info["supportedEncodings"] == json::array({"json"}));
  auto ad = c.read().json();
  REQUIRE(ad["op"] == "advertise");
  REQUIRE(ad["channels"].size() == 1);
  CHECK(ad["channels"][0]["topic"] == "/scene");
  CHECK(ad["channels"][0]["schemaName"] == "foxglove.SceneUpdate");
  CHECK(ad["channels"][0]["schemaEncoding"] == "jsonschema");
  c.subscribe(7, scene);
  REQUIRE(eventually([&] { return server.subscribers(scene) == 1; }));
  server.publish(scene, 123456789012, "{\"entities\":[]}");
  auto f = c.read();
  REQUIRE_FALSE(f.text);
  CHECK(f.opcode() == 1);
  CHECK(f.u32(1) == 7);
  CHECK(f.u64(5) == 123456789012u);
  CHECK(f.json() == json{{"entities", json::array()}});

  // A channel advertised later reaches the connected client too.
  server.advertise({"/log", "foxglove.Log", "{}", io::delivery::queue});
  auto later = c.until_op("advertise");
  REQUIRE(later["channels"].size() == 1);
  CHECK(later["channels"][0]["topic"] == "/log");

  // Bad control messages are answered with a status, the session stays.
  c.send_text("not json");
  CHECK(
    c.until_op("status")["message"].get<std::string>().find("not a JSON object")
    != std::string::npos);
  c.send_text(
    R"({"op":"subscribe","subscriptions":[{"id":8,"channelId":99}]})");
  CHECK(c.until_op("status")["message"] == "subscribe: no channel 99");
  c.send_text(R"({"op":"unsubscribe","subscriptionIds":[7]})");
  REQUIRE(eventually([&] { return server.subscribers(scene) == 0; }));
  c.close();
  CHECK(eventually([&] { return server.stats().clients == 0; }));
}

TEST_CASE("a view client that does not read holds back at most the newest "
          "state and a bounded queue, and publishing never waits for it",
          "[view]") {
  io::foxglove_server server(options());
  const auto state = server.advertise({"/scene", "s", "{}"});
  const auto log = server.advertise({"/log", "l", "{}", io::delivery::queue});
  fox_client c(server.port());
  c.until_op("advertise");
  c.subscribe(1, state);
  c.subscribe(2, log);
  REQUIRE(eventually([&] {
    return server.subscribers(state) == 1 && server.subscribers(log) == 1;
  }));
  // 3000 messages of 20 kB each on both channels (120 MB): far more than
  // the sockets' buffers hold.
  const std::string big(20000, 'x');
  const std::string payload = "\"" + big + "\"";
  for (int i = 0; i < 3000; ++i) {
    server.publish(state, i, payload);
    server.publish(log, i, payload);
  }
  // Every message is sent, overtaken (newest wins) or dropped (the queue's
  // limit), or waits (also the one being written); what waits is bounded
  // by one state, the queue and that one.
  REQUIRE(eventually([&] {
    auto s = server.stats();
    return s.sent + s.replaced + s.dropped + s.waiting == s.published;
  }));
  const auto s = server.stats();
  CHECK(s.published == 6000);
  CHECK(s.waiting <= 1 + 16 + 1); // and the frame being written
  CHECK(s.replaced > 0);
  CHECK(s.dropped > 0);
  CHECK(s.sent < 3000);
  // The client still gets valid frames when it reads.
  auto f = c.read();
  CHECK(f.opcode() == 1);
}

TEST_CASE("a view service call is answered with its ids, and an unknown "
          "service or encoding fails by name",
          "[view]") {
  io::foxglove_server server(options());
  server.add_service({"/echo", "darwin.Echo", "{}", "{}",
                      [](const std::string& req, io::view_reply reply) {
                        auto j = json::parse(req);
                        if (j.value("fail", false))
                          reply(false, "asked to fail");
                        else
                          reply(true, json{{"echo", j["line"]}}.dump());
                      }});
  fox_client c(server.port());
  auto sv = c.until_op("advertiseServices");
  REQUIRE(sv["services"].size() == 1);
  const uint32_t id = sv["services"][0]["id"];
  CHECK(sv["services"][0]["name"] == "/echo");
  c.call(id, 41, {{"line", "asm comf"}});
  auto f = c.read();
  REQUIRE(f.opcode() == 3);
  CHECK(f.u32(1) == id);
  CHECK(f.u32(5) == 41);
  CHECK(f.json() == json{{"echo", "asm comf"}});
  c.call(id, 42, {{"fail", true}});
  auto failure = c.until_op("serviceCallFailure");
  CHECK(failure["callId"] == 42);
  CHECK(failure["message"] == "asked to fail");
  c.call(99, 43, json::object());
  CHECK(c.until_op("serviceCallFailure")["message"] == "no service 99");
  c.call(id, 44, json::object(), "cbor");
  CHECK(c.until_op("serviceCallFailure")["message"]
        == "service call: encoding \"cbor\"; this server takes json");
}

TEST_CASE("the view serves its page over HTTP, refuses '..' and says what it "
          "does not have",
          "[view]") {
  io::foxglove_server server(options());
  const auto page = http_get(server.port(), "/");
  CHECK(page.rfind("HTTP/1.1 200", 0) == 0);
  CHECK(page.find("text/html") != std::string::npos);
  CHECK(page.find("<html>darwin</html>") != std::string::npos);
  CHECK(http_get(server.port(), "/missing.js").find("no /missing.js here")
        != std::string::npos);
  CHECK(http_get(server.port(), "/../etc/passwd").rfind("HTTP/1.1 400", 0)
        == 0);
  CHECK(io::content_type_of("a/view.js") == "text/javascript; charset=utf-8");
  CHECK(io::content_type_of("x.bin") == "application/octet-stream");
  // A WebSocket without Foxglove's subprotocol is refused.
  CHECK_THROWS(fox_client(server.port(), "/", ""));
  CHECK(server.stats().http_requests >= 3);
}

TEST_CASE("the view makes a routed page when asked, and says why it could "
          "not",
          "[view]") {
  auto o = options();
  int asked = 0;
  o.routes.push_back({"/trace/perfetto.json", [&asked] {
                        ++asked;
                        return std::string("{\"traceEvents\":[]}");
                      }});
  o.routes.push_back({"/broken.json", []() -> std::string {
                        throw std::runtime_error("the trace is unreadable");
                      }});
  io::foxglove_server server(o);
  const auto ok = http_get(server.port(), "/trace/perfetto.json");
  CHECK(ok.rfind("HTTP/1.1 200", 0) == 0);
  CHECK(ok.find("application/json") != std::string::npos);
  CHECK(ok.find("{\"traceEvents\":[]}") != std::string::npos);
  CHECK(asked == 1);
  const auto bad = http_get(server.port(), "/broken.json");
  CHECK(bad.rfind("HTTP/1.1 500", 0) == 0);
  CHECK(bad.find("the trace is unreadable") != std::string::npos);
}

TEST_CASE("with a token the view's page and WebSocket need it", "[view]") {
  auto o = options();
  o.token = "0123456789abcdef";
  io::foxglove_server server(o);
  CHECK(http_get(server.port(), "/").rfind("HTTP/1.1 401", 0) == 0);
  CHECK(
    http_get(server.port(), "/?token=0123456789abcdef").rfind("HTTP/1.1 200", 0)
    == 0);
  CHECK_THROWS(fox_client(server.port(), "/?token=wrong"));
  fox_client ok(server.port(), "/?token=0123456789abcdef");
  CHECK(ok.read().json()["op"] == "serverInfo");
}

TEST_CASE("a view that cannot bind says where", "[view]") {
  io::foxglove_server first(options());
  auto o = options();
  o.port = first.port();
  o.host = "127.0.0.1";
  try {
    io::foxglove_server second(o);
    FAIL("bound a port in use");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()).find("the view cannot listen on 127.0.0.1:"
                                     + std::to_string(first.port()))
          != std::string::npos);
  }
}

TEST_CASE("the view records what it publishes, and a replay plays it back: a "
          "seek sends the state of that time",
          "[view]") {
  const std::string rec = page_dir() + "/view.jsonl";
  {
    auto o = options();
    o.record_path = rec;
    io::foxglove_server server(o);
    const auto scene =
      server.advertise({"/scene", "foxglove.SceneUpdate", "{}"});
    const auto log =
      server.advertise({"/log", "foxglove.Log", "{}", io::delivery::queue});
    for (int i = 0; i < 3; ++i) {
      server.publish(scene, 1000000000LL * (i + 1), json{{"n", i}}.dump());
      server.publish(log, 1000000000LL * (i + 1) + 1,
                     json{{"message", i}}.dump());
      // One drain each: the recording keeps them all, newest-wins or not.
      REQUIRE(
        eventually([&] { return server.stats().published == 2u * (i + 1); }));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  const auto entries = io::read_view_log(rec);
  REQUIRE(entries.size() == 6);
  CHECK(entries[0].topic == "/scene");
  CHECK(entries[0].schema == "foxglove.SceneUpdate");
  CHECK(entries[1].mode == io::delivery::queue);
  CHECK(json::parse(entries[4].json) == json{{"n", 2}});

  io::foxglove_server server(options());
  io::view_replay replay(server, entries, {{"foxglove.SceneUpdate", "{}"}}, 1);
  replay.play(false);
  CHECK(replay.start_ns() == 1000000000LL);
  CHECK(replay.end_ns() == 3000000001LL);
  fox_client c(server.port());
  auto topics = fox_client::topics(c.until_op("advertise"));
  REQUIRE(topics.count("/scene") == 1);
  REQUIRE(topics.count("/darwin/replay") == 1);
  auto services = c.until_op("advertiseServices");
  CHECK(services["services"][0]["name"] == "/replay");
  c.subscribe(1, topics["/scene"]);
  c.subscribe(2, topics["/darwin/replay"]);
  REQUIRE(
    eventually([&] { return server.subscribers(topics["/scene"]) == 1; }));
  // Through the service, as the page's timeline does.
  c.call(services["services"][0]["id"], 5, {{"seek", 2500000000LL}});
  json got;
  bool replied = false;
  for (int i = 0; i < 200 && (got.is_null() || !replied); ++i) {
    auto f = c.read();
    if (f.opcode() == 3) {
      replied = true;
      CHECK(f.json()["now_ns"] == 2500000000LL);
      CHECK(f.json()["playing"] == false);
    } else if (f.opcode() == 1 && f.u32(1) == 1) {
      got = f.json();
    }
  }
  CHECK(got == json{{"n", 1}}); // the scene of 2.5 s: the one of 2 s
  CHECK(replay.now_ns() == 2500000000LL);

  // A broken recording names its line.
  std::ofstream(rec) << io::view_log_line(entries[0])
                     << "\n{\"t\": \"soon\"}\n";
  CHECK_THROWS_WITH(io::read_view_log(rec),
                    Catch::Contains(rec + ":2: not a view recording's line"));
}
