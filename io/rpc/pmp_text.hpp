#pragma once
/// @file
/// The PMP's text RPC in the original vocabulary (manual 6.3-6.4,
/// docs/protocols.md), one command per line:
///
///   CACT <1|19|21>   goal code: 1 reach, 19 initialise, 21 reach via a curve
///   BCHA <0|1|2>     body chain: 0 right arm (+torso), 1 left, 2 both
///   MSIM <0|1>       0 simulate only, 1 also execute
///   TRAJ <n>         trajectory type: 0 straight, 1 through the OBST point
///   WRIO <deg>       wrist orientation
///   MICG (x y z)     target in mm, robot base frame
///   OBST (x y z)     via point (obstacle avoidance) in mm
///   REA              run it: "221 <success 0|1> <x> <y> <z> <joints deg> ok"
///   AUTH <token>     present the node's RPC token (darwin.pmp.rpc-token-file)
///
/// Execution moves the arm: MSIM 1 needs AUTH with the node's token first
/// (a node without a token file only simulates over the RPC).
/// Setters answer "ok"; anything else answers "fail <reason>" and the
/// session goes on. Commands are case-insensitive.

#include <functional>
#include <string>
#include <vector>

namespace darwin::io {

/// The request a session has built so far (plain data, no CAF).
struct pmp_command {
  int goal_code = 1;
  int body_chain = 0;
  bool execute = false;
  int trajectory_type = 0;
  bool has_wrist = false;
  double wrist_deg = 0;
  bool has_target = false;
  double target_mm[3] = {0, 0, 0};
  bool has_via = false;
  double via_mm[3] = {0, 0, 0};
};

/// What the PMP answered to REA.
struct pmp_answer {
  bool success = false;
  double position_mm[3] = {0, 0, 0};
  std::vector<double> joints_deg;
};

/// One session of the protocol: feed it lines, send back what it returns.
class pmp_text_session {
public:
  /// Runs a complete request; returns the answer or throws
  /// std::runtime_error whose message becomes "fail <message>".
  using runner = std::function<pmp_answer(const pmp_command&)>;

  /// `token`: what AUTH must present before MSIM 1 (empty: no execution).
  explicit pmp_text_session(runner run, std::string token = {})
    : run_(std::move(run))
    , token_(std::move(token)) {}

  /// Handles one line (without its newline) and returns the reply line.
  std::string handle(const std::string& line);

  const pmp_command& command() const noexcept { return cmd_; }
  /// Wrong AUTH lines so far: the server closes the connection at the
  /// third (io::max_wrong_tokens).
  int wrong_tokens() const noexcept { return wrong_tokens_; }

private:
  runner run_;
  std::string token_;
  bool authenticated_ = false;
  int wrong_tokens_ = 0;
  pmp_command cmd_;
};

/// Formats an answer as the original did: "221 1 x y z j1 ... ok".
std::string format_answer(const pmp_answer& a);

} // namespace darwin::io
