#pragma once
/// @file
/// An error that carries an errc (connection_lost, hardware_failure,
/// not_found, ...), so that the actors carry it on as the same typed
/// error, whichever backend threw it.

#include <stdexcept>
#include <string>

#include "io/errc.hpp"

namespace darwin::io {

class coded_error : public std::runtime_error {
public:
  coded_error(errc code, const std::string& what)
    : std::runtime_error(what)
    , code_(code) {}
  errc code() const noexcept { return code_; }

private:
  errc code_;
};

} // namespace darwin::io
