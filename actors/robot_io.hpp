#pragma once
/// @file
/// Robot I/O's options (actors/robot_io.cpp).

#include <string>

#include "actors/options.hpp"

namespace darwin {

struct robot_options {
  /// "world" or tcp://HOST:PORT of a controller.
  std::string controller = "world";
  /// The controller's token (motion control); empty: io::default_token_path.
  std::string token_file;

  template <class F>
  void each(F&& f) {
    f(controller,
      {"robot.controller", "robot_io's robot: \"world\" (the world service) or "
                           "tcp://HOST:PORT of a controller speaking the "
                           "darwin-controller line protocol"});
    f(token_file,
      {"robot.token-file", "the controller's token for motion control (\"\": "
                           "$DARWIN_TOKEN_FILE, else ~/.config/darwin/"
                           "controller.token, which 'darwin controller-sim' "
                           "creates)"});
  }
};

} // namespace darwin
