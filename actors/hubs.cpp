/// @file
/// The hubs service (manual 7.3.1): word encoding, verbs to the action hub,
/// nouns through the word map and retro-activation to the object hub, and
/// body-hub states to explorative actions. A thin handler over
/// neural/hubs; the maps are learnt from the vocabulary once (seeded, a
/// few milliseconds) and kept in the memory directory (hubs.json).

#include "neural/hubs/hubs.hpp"

#include <filesystem>

#include <caf/typed_event_based_actor.hpp>

#include "actors/hubs.hpp"
#include "actors/memory.hpp"
#include "actors/service.hpp"
#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "io/hubs/hub_maps.hpp"
#include "io/hubs/vocabulary_file.hpp"
#include "neural/hubs/word_encoding.hpp"

namespace darwin {

namespace {

struct hubs_state {
  neural::word_encoder encoder;
  std::shared_ptr<const neural::hubs> hubs;
  service_info info;
};

using hubs_impl = traced_actor<hubs_state, hubs_actor::base>;

std::vector<uint16_t> u16(const std::vector<int>& v) {
  return {v.begin(), v.end()};
}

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
    [self](verb_atom, const std::string& word) -> caf::result<hub_code> {
      const auto& h = *self->state.hubs;
      try {
        const int slot = h.verb(word);
        hub_code out{hub_kind::action, word, {static_cast<uint16_t>(slot)}, 0};
        for (const auto& v : h.words().verbs)
          if (v.action == slot)
            out.word = v.word;
        auto a = h.action_hub(word);
        std::sort(a.data(), a.data() + a.size());
        out.margin = a[a.size() - 1] - a[a.size() - 2];
        return out;
      } catch (const std::invalid_argument& e) {
        return make_error(errc::unknown_word, e.what());
      }
    },
    [self](noun_atom, const std::string& word) -> caf::result<hub_code> {
      try {
        auto m = self->state.hubs->noun(word);
        return hub_code{hub_kind::object, m.word, u16(m.hub), m.margin};
      } catch (const std::invalid_argument& e) {
        return make_error(errc::unknown_word, e.what());
      }
    },
    [self](explore_atom, const hub_code& body) -> caf::result<hub_code> {
      try {
        std::vector<int> b(body.units.begin(), body.units.end());
        auto acts = self->state.hubs->explorative_actions(b);
        return hub_code{hub_kind::action, "", u16(acts), 0};
      } catch (const std::invalid_argument& e) {
        return make_error(errc::invalid_argument, e.what());
      }
    },
  };
}

service_launcher hubs_launcher(const node_context_ptr& ctx) {
  // Learn once, before any actor runs: a bad vocabulary is a clear
  // start-up error naming the file.
  const auto path = ctx->options<hubs_options>().vocabulary_path();
  const auto& memory_dir = ctx->options<memory_options>().dir;
  // The maps live beside the memory they give codes to: learnt once per
  // vocabulary, then reloaded.
  std::filesystem::create_directories(memory_dir);
  std::shared_ptr<const neural::hubs> shared =
    std::make_shared<neural::hubs>(io::load_or_learn_hubs(
      memory_dir + "/hubs.json", io::load_vocabulary(path)));
  auto behavior = [shared](hubs_impl* self) {
    self->state.hubs = shared;
    return hubs_behavior(self);
  };
  return make_service<hubs_actor, hubs_state>(svc::hubs::name, behavior)(ctx);
}

} // namespace

std::string hubs_options::vocabulary_path() const {
  return vocabulary.empty() ? io::default_vocabulary_path() : vocabulary;
}

service_descriptor hubs_descriptor() {
  return describe_service<svc::hubs, hubs_options>(
    "word encoding, the action, word and object hubs' maps and "
    "retro-activation (manual 7.3.1); the maps are kept beside the memory",
    hubs_launcher);
}

} // namespace darwin
