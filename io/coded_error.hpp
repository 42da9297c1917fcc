#pragma once
/// @file
/// An error that carries an errc name as its code ("connection_lost",
/// "hardware_failure", "not_found", ...), so that the actors map it to the
/// typed error once, whichever backend threw it.

#include <stdexcept>
#include <string>

namespace darwin::io {

class coded_error : public std::runtime_error {
public:
  coded_error(std::string code, const std::string& what)
    : std::runtime_error(what)
    , code_(std::move(code)) {}
  const std::string& code() const noexcept { return code_; }

private:
  std::string code_;
};

} // namespace darwin::io
