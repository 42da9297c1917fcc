// The directory's peers (actors/directory.cpp, actors/remote_front.hpp) on
// the deterministic scheduler: a peer's services are found by name before
// it joins, a peer with another message set or another name is refused at
// its hello, and a lost peer fails every request in flight at once, naming
// the node. The same between real processes: tests/processes/nodes_test.sh.

#include <memory>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <caf/typed_event_based_actor.hpp>

#include "actors/supervisor.hpp"
#include "fixture.hpp"

using namespace darwin;
using darwin::test::node_fixture;

namespace {

// An opc that keeps its answers until told (or answers at once): the
// stand-in of the peer's service, so that a request is surely in flight.
struct held {
  std::vector<caf::typed_response_promise<scene>> promises;
  bool hold = true;
};

opc_actor::behavior_type holding_opc(opc_actor::pointer self,
                                     std::shared_ptr<held> h) {
  return {
    [](ping_atom) {
      return service_info{"opc", "beta", 0, 0};
    },
    [self, h](scene_atom) -> caf::result<scene> {
      if (!h->hold)
        return scene{{}, 42, {}};
      auto rp = self->make_response_promise<scene>();
      h->promises.push_back(rp);
      return rp;
    },
    [](known_atom) { return scene{}; },
  };
}

// A node "alpha" hosting nothing of its own, with one peer "beta" (which
// dials it) hosting opc.
struct peer_fixture : node_fixture {
  peer_fixture()
    : node_fixture({}, {}, 3, false, [](node_context& c) {
      c.node = "alpha";
      peer_spec beta;
      beta.name = "beta";
      beta.host = "127.0.0.1";
      beta.port = 1;
      beta.services = {"opc"};
      beta.dial = false; // beta dials alpha: no middleman needed here
      c.peers = {beta};
    }) {}

  peer_hello hello_of(const caf::actor& opc, std::string node = "beta") {
    peer_hello h;
    h.node = std::move(node);
    h.digest = protocol_digest(sys);
    h.caf_node = "beta-caf-node";
    h.directory = opc; // any actor: alpha monitors it as beta's directory
    h.services = {"opc"};
    h.handles = {opc};
    return h;
  }

  std::string state_of_beta() {
    auto ps = ask<std::vector<peer_status>>(node.directory, peers_atom::value);
    REQUIRE(ps);
    REQUIRE(ps->size() == 1);
    return ps->front().state;
  }
};

std::string text_of(const caf::expected<scene>& x) {
  return x ? "a scene" : describe(x.error());
}

} // namespace

TEST_CASE("a peer's service is found by name before the peer joins, and a "
          "request to it waits for the peer, then names it",
          "[directory]") {
  peer_fixture f;
  CHECK(f.state_of_beta() == "waiting");
  auto opc = f.lookup<opc_actor>("opc");
  auto names =
    f.ask<std::vector<std::string>>(f.node.directory, lookup_atom::value);
  REQUIRE(names);
  CHECK(std::find(names->begin(), names->end(), "opc") != names->end());
  auto req = f.self->request(opc, std::chrono::seconds(30), scene_atom::value);
  f.run();
  REQUIRE(f.self->mailbox().empty()); // waiting for beta
  // Every timeout in order (the front's request timeout comes before the
  // test's own 30 s).
  for (int k = 0; k < 50 && f.sched.trigger_timeout(); ++k)
    f.run();
  caf::expected<scene> r = caf::sec::request_timeout;
  req.receive([&](scene& s) { r = std::move(s); },
              [&](caf::error& e) { r = std::move(e); });
  REQUIRE_FALSE(r);
  CHECK(is(r.error(), errc::unavailable));
  CHECK_THAT(describe(r.error()),
             Catch::Contains("opc is on node 'beta' (127.0.0.1:1), which has "
                             "not joined yet"));
}

TEST_CASE("a peer that joins serves through its front, and every request in "
          "flight fails at once, naming the node, when it is lost",
          "[directory]") {
  peer_fixture f;
  auto h = std::make_shared<held>();
  auto remote = f.sys.spawn(holding_opc, h);
  auto back =
    f.ask<peer_hello>(f.node.directory, hello_atom::value,
                      f.hello_of(caf::actor_cast<caf::actor>(remote)));
  REQUIRE(back);
  CHECK(back->node == "alpha");
  CHECK(back->digest == protocol_digest(f.sys));
  CHECK(f.state_of_beta() == "up");
  auto opc = f.lookup<opc_actor>("opc");
  // Two requests in flight, held by the peer's service.
  auto r1 = f.self->request(opc, std::chrono::seconds(30), scene_atom::value);
  auto r2 = f.self->request(opc, std::chrono::seconds(30), scene_atom::value);
  f.run();
  REQUIRE(h->promises.size() == 2);
  REQUIRE(f.self->mailbox().empty());
  // The peer dies: no timeout fires, yet both fail.
  caf::anon_send_exit(remote, caf::exit_reason::kill);
  f.run();
  REQUIRE_FALSE(f.self->mailbox().empty());
  for (auto* r : {&r1, &r2}) {
    caf::expected<scene> x = caf::sec::request_timeout;
    r->receive([&](scene& s) { x = std::move(s); },
               [&](caf::error& e) { x = std::move(e); });
    REQUIRE_FALSE(x);
    CHECK(is(x.error(), errc::unavailable));
    CHECK_THAT(text_of(x),
               Catch::Contains("node 'beta' (127.0.0.1:1), which hosts opc, "
                               "was lost while it handled this request"));
  }
  CHECK(f.state_of_beta() == "lost");
  // Back (a new generation of the node): the same front serves again.
  auto h2 = std::make_shared<held>();
  h2->hold = false;
  auto again = f.sys.spawn(holding_opc, h2);
  REQUIRE(f.ask<peer_hello>(f.node.directory, hello_atom::value,
                            f.hello_of(caf::actor_cast<caf::actor>(again))));
  auto s = f.ask<scene>(opc, scene_atom::value);
  REQUIRE(s);
  CHECK(s->stamp_ns == 42);
  auto ps =
    f.ask<std::vector<peer_status>>(f.node.directory, peers_atom::value);
  REQUIRE(ps);
  CHECK(ps->front().state == "up");
  CHECK(ps->front().losses == 1);
  caf::anon_send_exit(again, caf::exit_reason::kill);
  f.run();
}

TEST_CASE("a peer with another message set is refused at its hello, and so "
          "are its services at lookup",
          "[directory]") {
  peer_fixture f;
  auto h = std::make_shared<held>();
  auto remote = f.sys.spawn(holding_opc, h);
  auto hello = f.hello_of(caf::actor_cast<caf::actor>(remote));
  hello.digest = "0123456789abcdef";
  auto back = f.ask<peer_hello>(f.node.directory, hello_atom::value, hello);
  REQUIRE_FALSE(back);
  CHECK(is(back.error(), errc::not_supported));
  CHECK_THAT(describe(back.error()),
             Catch::Contains("node 'beta' runs another message set (digest "
                             "0123456789abcdef, node 'alpha' has "
                             + protocol_digest(f.sys) + ")"));
  CHECK(f.state_of_beta() == "refused");
  auto opc =
    f.ask<caf::actor>(f.node.directory, lookup_atom::value, std::string{"opc"});
  REQUIRE_FALSE(opc);
  CHECK(is(opc.error(), errc::not_supported));
  CHECK_THAT(describe(opc.error()),
             Catch::Contains("opc is on node 'beta', which this node "
                             "refused: node 'beta' runs another message set"));
  caf::anon_send_exit(remote, caf::exit_reason::kill);
  f.run();
}

TEST_CASE("a hello from a node the deployment does not have, or without the "
          "services placed on it, is refused with the reason",
          "[directory]") {
  peer_fixture f;
  auto h = std::make_shared<held>();
  auto remote = f.sys.spawn(holding_opc, h);
  auto stranger =
    f.ask<peer_hello>(f.node.directory, hello_atom::value,
                      f.hello_of(caf::actor_cast<caf::actor>(remote), "gamma"));
  REQUIRE_FALSE(stranger);
  CHECK_THAT(describe(stranger.error()),
             Catch::Contains("node 'gamma' is not a peer of node 'alpha' in "
                             "its deployment (peers: beta)"));
  auto partial = f.hello_of(caf::actor_cast<caf::actor>(remote));
  partial.services = {"vision"};
  auto back = f.ask<peer_hello>(f.node.directory, hello_atom::value, partial);
  REQUIRE_FALSE(back);
  CHECK_THAT(describe(back.error()),
             Catch::Contains("node 'beta' does not host opc, which the "
                             "deployment places there"));
  caf::anon_send_exit(remote, caf::exit_reason::kill);
  f.run();
}

TEST_CASE("every type of the message set is in its digest, which is the same "
          "in every process of one build",
          "[directory]") {
  peer_fixture f;
  const auto d = protocol_digest(f.sys);
  CHECK(d.size() == 16);
  CHECK(d.find_first_not_of("0123456789abcdef") == std::string::npos);
  CHECK(protocol_digest(f.sys) == d);
}
