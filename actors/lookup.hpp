#pragma once
/// @file
/// How one actor reaches a service: `lookup<svc::pmp>(self, ...)` asks the
/// node's directory once and keeps the typed handle (a front, local or
/// remote, which stays valid across restarts and node losses); `ask<S>`
/// looks up, then requests. The one way actors find each other by name.

#include <string>
#include <utility>

#include <caf/actor_cast.hpp>

#include "actors/node_context.hpp"
#include "messages/atoms.hpp"
#include "messages/errc.hpp"
#include "messages/registry.hpp"
#include "messages/services.hpp"

namespace darwin {

/// Hands `on_handle` service S's typed handle: from `self`'s cache, or from
/// the directory (then kept). A failed lookup (no such service, a refused
/// peer's) goes to `on_error` as the directory said it, and is not kept.
template <class S, class Self, class OnHandle, class OnError>
void lookup(Self* self, OnHandle on_handle, OnError on_error) {
  using handle = typename S::handle;
  auto& found = self->found_services();
  if (auto i = found.find(S::name); i != found.end()) {
    if (auto h = caf::actor_cast<handle>(i->second))
      return on_handle(std::move(h));
    found.erase(i); // the node is shutting down: ask again
  }
  self
    ->request(caf::actor_cast<caf::actor>(self->context().directory),
              self->context().request_timeout, lookup_atom::value,
              std::string{S::name})
    .then(
      [self, on_handle](caf::actor& a) mutable {
        self->found_services()[S::name] = a.address();
        on_handle(caf::actor_cast<handle>(a));
      },
      [on_error](caf::error& e) mutable { on_error(e); });
}

/// How ask<S> requests: its time limit (zero: the node's request timeout),
/// and, when `missing` is set, how a failed lookup is said: `missing` with
/// "`why` (the directory's error)".
struct ask_options {
  caf::timespan timeout{0};
  errc missing = errc::none;
  std::string why;
};

/// Asks service S `msgs...`: its reply goes to `on_reply`, its error (or
/// the lookup's, see ask_options) to `on_error`.
template <class S, class Self, class OnReply, class OnError, class... Ts>
void ask(Self* self, ask_options o, OnReply on_reply, OnError on_error,
         Ts... msgs) {
  const auto timeout = o.timeout > caf::timespan{0}
                         ? o.timeout
                         : caf::timespan{self->context().request_timeout};
  lookup<S>(
    self,
    [self, timeout, on_reply, on_error, msgs...](typename S::handle h) mutable {
      self->request(h, timeout, msgs...).then(on_reply, on_error);
    },
    [o, on_error](caf::error& e) mutable {
      if (o.missing == errc::none)
        return on_error(e);
      caf::error said = make_error(o.missing, o.why + " (" + describe(e) + ")");
      on_error(said);
    });
}

/// An error handler that delivers to response promise `rp`.
template <class Promise>
auto deliver_to(Promise rp) {
  return [rp](caf::error& e) mutable { rp.deliver(std::move(e)); };
}

/// Asks service S on behalf of `rp`: the reply goes to `on_reply`; S's own
/// errors reach `rp` as they are; a service the directory does not find is
/// reported as `missing`: "`why` (the lookup's error)".
template <class S, class Self, class Promise, class OnReply, class... Ts>
void ask_service(Self* self, Promise rp, errc missing, std::string why,
                 OnReply on_reply, Ts... msgs) {
  ask<S>(self, ask_options{caf::timespan{0}, missing, std::move(why)},
         std::move(on_reply), deliver_to(rp), std::move(msgs)...);
}

} // namespace darwin
