/// @file
/// Cost of tracing per message: request/response ping-pong between two
/// traced actors, with the trace sink off and on, side by side in one run;
/// and the raw cost of one record() into the sink. traced:1 records the
/// content too, traced:2 type, ids and times only (darwin.trace-content).
///
///   bash .ci/setup bench   (or build-bench/tests/bench/bench_trace)
///
/// The round trips move with the machine's speed by more than tracing
/// costs: compare them interleaved, e.g.
///   bench_trace --benchmark_filter=BM_round_trip --benchmark_repetitions=12
///     --benchmark_enable_random_interleaving=true
///     --benchmark_report_aggregates_only=true

#include <future>
#include <string>
#include <unistd.h>

#include <benchmark/benchmark.h>

#include <caf/actor_system.hpp>
#include <caf/event_based_actor.hpp>
#include <caf/mailbox_element.hpp>
#include <caf/scoped_actor.hpp>

#include "actors/node.hpp"
#include "actors/traced.hpp"
#include "messages/type_ids.hpp"

namespace {

using namespace darwin;

struct no_state {};

struct pinger_state {
  int remaining = 0;
  std::promise<void> done;
};

using echo_impl = traced_actor<no_state, caf::event_based_actor>;
using pinger_impl = traced_actor<pinger_state, caf::event_based_actor>;

void next(pinger_impl* self, caf::actor peer) {
  if (self->state.remaining-- == 0) {
    self->state.done.set_value();
    self->quit();
    return;
  }
  self->request(peer, std::chrono::seconds(10), int32_t{1})
    .then([self, peer](int32_t) { next(self, peer); });
}

std::string sink_path() {
  return "/tmp/darwin_bench_trace_" + std::to_string(::getpid()) + ".jsonl";
}

// Two messages are processed per round trip: the request and the response.
void BM_round_trip(benchmark::State& bench) {
  // 0: off, 1: on, 2: on without content (darwin.trace-content=false),
  // 3: on with the writer at the actors' priority (before it was lowered).
  const bool traced = bench.range(0) != 0;
  constexpr int round_trips = 20000;
  node_config cfg;
  cfg.set("scheduler.max-threads", 2);
  caf::actor_system sys{cfg};
  auto ctx = std::make_shared<node_context>();
  if (traced)
    ctx->sink = std::make_shared<io::trace_sink>(
      sink_path(), "bench", std::size_t{1} << 15,
      bench.range(0) == 3 ? 0 : io::trace_sink::default_nice);
  ctx->trace_content = bench.range(0) != 2;
  auto echo = sys.spawn<echo_impl>(
    ctx, std::string{"echo"}, echo_impl::init_fn{[](echo_impl*) {
      return caf::behavior{[](int32_t x) { return x; }};
    }});
  for (auto _ : bench) {
    std::future<void> done;
    sys.spawn<pinger_impl>(ctx, std::string{"pinger"},
                           pinger_impl::init_fn{[&](pinger_impl* self) {
                             self->state.remaining = round_trips;
                             done = self->state.done.get_future();
                             next(self, echo);
                             return caf::behavior{[](int32_t) {}};
                           }});
    // The spawn above runs the init on a worker; wait for it to start.
    while (!done.valid())
      std::this_thread::yield();
    done.wait();
  }
  bench.SetItemsProcessed(bench.iterations() * round_trips * 2);
  bench.counters["ns_per_msg"] = benchmark::Counter(
    static_cast<double>(bench.iterations()) * round_trips * 2,
    benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  caf::anon_send_exit(echo, caf::exit_reason::user_shutdown);
  if (ctx->sink) {
    ctx->sink->flush();
    bench.counters["dropped"] = static_cast<double>(ctx->sink->dropped());
  }
  std::remove(sink_path().c_str());
}
BENCHMARK(BM_round_trip)
  ->Arg(0)
  ->Arg(1)
  ->Arg(2)
  ->Arg(3)
  ->ArgName("traced")
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();

void BM_sink_record(benchmark::State& bench) {
  io::trace_sink sink{sink_path(), "bench"};
  for (auto _ : bench) {
    io::raw_trace_record r;
    r.time_ns = io::trace_sink::now_ns();
    r.sender_id = 1;
    r.receiver_id = 2;
    r.type = "darwin::pmp_request";
    r.kind = "request";
    r.requester_id = 1;
    r.request_number = 42;
    r.content = "pmp_request(reach, false, 0, 0, false, 0, \"\", ...)";
    sink.record(std::move(r));
  }
  sink.flush();
  std::remove(sink_path().c_str());
}
BENCHMARK(BM_sink_record);

// The hot path's own record: a plain record into the ring.
void BM_sink_record_plain(benchmark::State& bench) {
  io::trace_sink sink{sink_path(), "bench"};
  io::plain_trace_record r;
  r.sender_id = 1;
  r.receiver_id = 2;
  r.type = io::trace_interned("darwin::pmp_request");
  r.kind = "request";
  r.requester_id = 1;
  r.request_number = 42;
  for (auto _ : bench) {
    r.time_ns = io::trace_sink::now_ns();
    sink.record(r);
  }
  sink.flush();
  bench.counters["dropped"] = static_cast<double>(sink.dropped());
  std::remove(sink_path().c_str());
}
BENCHMARK(BM_sink_record_plain);

// What tracing costs the actor that processes a message: the hot path of
// traced<Base>::consume (trace_mailbox_element: clock, interned type,
// ids, the content if on, the ring), on a pmp_request (its content
// renders to ~200 characters). The ring holds every record of the run (no
// drops), so this is the producer's cost alone; the writer renders later on its
// own thread.
void BM_trace_message(benchmark::State& bench) {
  const bool content = bench.range(0) != 0;
  node_config cfg;
  caf::actor_system sys{cfg};
  caf::scoped_actor self{sys};
  io::trace_sink sink{sink_path(), "bench", 1 << 20};
  auto* me = caf::actor_cast<caf::abstract_actor*>(self->ctrl()->get());
  auto x = caf::make_mailbox_element(self->ctrl(), caf::make_message_id(), {},
                                     pmp_request{});
  trace_type_cache cache;
  for (auto _ : bench)
    trace_mailbox_element(sink, *static_cast<caf::local_actor*>(me), *x,
                          content, cache);
  bench.counters["dropped"] = static_cast<double>(sink.dropped());
  sink.flush();
  std::remove(sink_path().c_str());
}
BENCHMARK(BM_trace_message)
  ->Arg(1)
  ->Arg(0)
  ->ArgName("content")
  ->Iterations(500000);

} // namespace

BENCHMARK_MAIN();
