#include "messages/errc.hpp"

namespace darwin {

const char* to_string(errc x) {
  switch (x) {
  case errc::none:
    return "none";
  case errc::invalid_argument:
    return "invalid_argument";
  case errc::unknown_word:
    return "unknown_word";
  case errc::not_found:
    return "not_found";
  case errc::unavailable:
    return "unavailable";
  case errc::timeout:
    return "timeout";
  case errc::unreachable_target:
    return "unreachable_target";
  case errc::not_converged:
    return "not_converged";
  case errc::hardware_failure:
    return "hardware_failure";
  case errc::connection_lost:
    return "connection_lost";
  case errc::corrupt_data:
    return "corrupt_data";
  case errc::escalated:
    return "escalated";
  case errc::not_supported:
    return "not_supported";
  case errc::no_relevant_memory:
    return "no_relevant_memory";
  case errc::persist_failed:
    return "persist_failed";
  case errc::grasp_failed:
    return "grasp_failed";
  case errc::internal:
    return "internal";
  case errc::unauthorized:
    return "unauthorized";
  case errc::busy:
    return "busy";
  }
  return "unknown";
}

caf::error make_error(errc x) {
  return caf::error{static_cast<uint8_t>(x), errc_category};
}

caf::error make_error(errc x, std::string context) {
  return caf::error{static_cast<uint8_t>(x), errc_category,
                    caf::make_message(std::move(context))};
}

bool is(const caf::error& e, errc x) {
  return e.category() == errc_category && e.code() == static_cast<uint8_t>(x);
}

} // namespace darwin
