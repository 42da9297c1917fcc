#pragma once
/// @file
/// traced<Base>: an actor implementation that records every message it
/// processes into the node's trace sink before handling it. With tracing
/// off the cost is one branch per message.

#include <functional>
#include <map>
#include <string>
#include <utility>

#include <caf/actor_addr.hpp>
#include <caf/actor_config.hpp>
#include <caf/mailbox_element.hpp>
#include <caf/stateful_actor.hpp>

#include "actors/node_context.hpp"

namespace darwin {

/// The names of the message types an actor received last, so that the
/// hot path finds them without a hash lookup (an actor handles a few).
struct trace_type_cache {
  static constexpr std::size_t size = 4;
  uint64_t keys[size] = {};
  const std::string* names[size] = {};
  std::size_t next = 0;
};

/// Captures one mailbox element for the sink (defined in traced.cpp);
/// its content too if `content` (darwin.trace-content).
void trace_mailbox_element(io::trace_sink& sink, const caf::local_actor& self,
                           const caf::mailbox_element& x, bool content,
                           trace_type_cache& cache);

/// Records a supervisor event (restart, escalation) on `self`'s track.
void trace_event(const node_context& ctx, const caf::local_actor& self,
                 std::string what, std::string detail);

/// A stateful actor over `Base` (event_based_actor or a typed one) whose
/// behavior comes from a function and whose messages are traced.
template <class State, class Base>
class traced_actor : public caf::stateful_actor<State, Base> {
public:
  using super = caf::stateful_actor<State, Base>;
  using behavior_type = typename Base::behavior_type;
  using init_fn = std::function<behavior_type(traced_actor*)>;

  traced_actor(caf::actor_config& cfg, node_context_ptr ctx, std::string name,
               init_fn init)
    : super(cfg)
    , ctx_(std::move(ctx))
    , name_(std::move(name))
    , init_(std::move(init)) {
    // nop
  }

  /// The name under which this actor shows in traces and errors.
  const char* actor_name() const noexcept { return name_.c_str(); }

  const node_context& context() const noexcept { return *ctx_; }
  const node_context_ptr& context_ptr() const noexcept { return ctx_; }

  /// The services this actor found by name (actors/lookup.hpp): fronts,
  /// stable for the node's life, so each is looked up once. Weak: two
  /// services that know each other must not keep each other alive.
  std::map<std::string, caf::actor_addr>& found_services() noexcept {
    return found_;
  }

  behavior_type make_behavior() override {
    if (ctx_->sink)
      ctx_->sink->name_actor(this->id(), name_);
    return init_(this);
  }

  caf::invoke_message_result consume(caf::mailbox_element& x) override {
    if (ctx_->sink)
      trace_mailbox_element(*ctx_->sink, *this, x, ctx_->trace_content, types_);
    return super::consume(x);
  }

private:
  node_context_ptr ctx_;
  trace_type_cache types_;
  std::map<std::string, caf::actor_addr> found_;
  std::string name_;
  init_fn init_;
};

} // namespace darwin
