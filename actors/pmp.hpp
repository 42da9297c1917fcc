#pragma once
/// @file
/// The PMP service's options (actors/pmp.cpp; its text RPC is started by
/// `darwin run`, actors/cli/run.cpp).

#include <cstdint>
#include <string>

#include "actors/options.hpp"

namespace darwin {

struct pmp_options {
  std::string robot = "icub"; ///< name or robot.json path
  std::string model;          ///< "": the robot's shipped model
  std::string rpc_host = "127.0.0.1";
  uint16_t rpc_port = 0; ///< 0: no text RPC
  /// The token the RPC asks before it executes on the robot (AUTH); empty:
  /// the RPC only simulates.
  std::string rpc_token_file;

  template <class F>
  void each(F&& f) {
    f(robot,
      {"pmp.robot",
       "robot of the PMP: a name in config/robots or the path of a "
       "robot.json. When the node also hosts cell services (world, vision, "
       "robot_io, grasp, align, observer) and the scene's robot is another, "
       "the node uses the PMP robot's own cell (\"cell\": {\"scene\", "
       "\"camera\"} in its robot.json; said in the log), or refuses to boot "
       "when the robot names none"});
    f(model,
      {"pmp.model", "body-schema model file (\"\": the robot's shipped one)"});
    f(rpc_host, {"pmp.rpc-host",
                 "address of the PMP text RPC (a non-loopback host is "
                 "refused without rpc-token-file, and warned about with it)"});
    f(rpc_port,
      option_meta{"pmp.rpc-port", "port of the PMP text RPC (0: off)"}.in(
        0, 65535));
    f(rpc_token_file,
      {"pmp.rpc-token-file",
       "token file (mode 600): the RPC executes on the robot (MSIM 1) only "
       "after AUTH with this token; empty: the RPC only simulates"});
  }
};

} // namespace darwin
