#pragma once
/// @file
/// How one service asks another: find it by name in the node's directory,
/// send the request, hand the reply on; every failure reaches the caller's
/// response promise as a clear error, never a hang.

#include <string>

#include <caf/actor_cast.hpp>

#include "actors/node_context.hpp"
#include "messages/atoms.hpp"
#include "messages/errc.hpp"
#include "messages/registry.hpp"

namespace darwin {

/// Asks service `name` `msgs...` and calls `on_reply` with its answer. The
/// service's own errors go to `rp` as they are; a service the directory
/// does not find is reported as `missing`: "`why` (the lookup's error)".
template <class Handle, class Self, class Promise, class OnReply, class... Ts>
void ask_service(Self* self, const node_context_ptr& ctx,
                 const std::string& name, Promise rp, errc missing,
                 std::string why, OnReply on_reply, Ts... msgs) {
  self
    ->request(caf::actor_cast<caf::actor>(*ctx->directory),
              ctx->request_timeout, lookup_atom::value, name)
    .then(
      [self, ctx, rp, on_reply, msgs...](caf::actor a) mutable {
        self->request(caf::actor_cast<Handle>(a), ctx->request_timeout, msgs...)
          .then(on_reply,
                [rp](caf::error& e) mutable { rp.deliver(std::move(e)); });
      },
      [rp, missing, why](caf::error& e) mutable {
        rp.deliver(make_error(missing, why + " (" + describe(e) + ")"));
      });
}

} // namespace darwin
