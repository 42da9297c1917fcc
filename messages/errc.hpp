#pragma once
/// @file
/// darwin's error codes (io/errc.hpp), carried across actor boundaries as
/// caf::error with the category atom "darwin" and a context string.

#include <cstdint>
#include <string>

#include <caf/atom.hpp>
#include <caf/error.hpp>
#include <caf/make_message.hpp>

#include "io/errc.hpp"

namespace darwin {

/// The error category atom for darwin::errc.
constexpr caf::atom_value errc_category = caf::atom("darwin");

/// Builds a caf::error from a code alone.
caf::error make_error(errc x);

/// Builds a caf::error carrying a human-readable context.
caf::error make_error(errc x, std::string context);

/// True if `e` carries darwin error code `x`.
bool is(const caf::error& e, errc x);

} // namespace darwin
