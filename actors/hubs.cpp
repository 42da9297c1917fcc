/// @file
/// The hubs service: word encoding now; SOMs, object/action/body hubs and
/// retro-activation join it with the episodic-memory issue. A thin handler
/// over neural/hubs.

#include <caf/typed_event_based_actor.hpp>

#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "neural/hubs/word_encoding.hpp"

namespace darwin {

namespace {

struct hubs_state {
  neural::word_encoder encoder;
  service_info info;
};

using hubs_impl = traced_actor<hubs_state, hubs_actor::base>;

hubs_actor::behavior_type hubs_behavior(hubs_impl* self) {
  return {
    [self](ping_atom) { return self->state.info; },
    [self](encode_atom, const std::string& word) -> caf::result<word_code> {
      try {
        word_code out;
        out.word = word;
        out.size = static_cast<uint32_t>(self->state.encoder.size());
        for (auto i : self->state.encoder.active_units(word))
          out.active.push_back(static_cast<uint16_t>(i));
        return out;
      } catch (const neural::unencodable_word& e) {
        return make_error(errc::unknown_word, e.what());
      }
    },
  };
}

} // namespace

service_factory hubs_service() {
  return make_service<hubs_actor, hubs_state>("hubs", hubs_behavior);
}

} // namespace darwin
