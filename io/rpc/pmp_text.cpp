#include "io/rpc/pmp_text.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "io/files/token.hpp"
#include "io/text/numbers.hpp"

namespace darwin::io {

namespace {

std::string upper(std::string s) {
  for (auto& c : s)
    c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// "(x y z)" or "x y z", commas allowed: three finite numbers.
bool parse_triple(const std::string& rest, double out[3]) {
  std::string s = rest;
  for (auto& c : s)
    if (c == '(' || c == ')' || c == ',')
      c = ' ';
  std::istringstream in{s};
  for (int i = 0; i < 3; ++i)
    if (!(in >> out[i]) || !std::isfinite(out[i]))
      return false;
  std::string extra;
  return !(in >> extra);
}

bool parse_int(const std::string& rest, int& out) {
  std::istringstream in{rest};
  std::string extra;
  return (in >> out) && !(in >> extra);
}

bool parse_double(const std::string& rest, double& out) {
  std::istringstream in{rest};
  std::string extra;
  return (in >> out) && std::isfinite(out) && !(in >> extra);
}

} // namespace

std::string format_answer(const pmp_answer& a) {
  std::string s = "221 ";
  s += a.success ? "1" : "0";
  char buf[64];
  for (double v : a.position_mm) {
    std::snprintf(buf, sizeof buf, " %.3f", v);
    s += buf;
  }
  for (double v : a.joints_deg) {
    std::snprintf(buf, sizeof buf, " %.3f", v);
    s += buf;
  }
  return s + " ok";
}

std::string pmp_text_session::handle(const std::string& raw) {
  std::string line = raw;
  while (!line.empty() && (line.back() == '\r' || line.back() == ' '))
    line.pop_back();
  auto start = line.find_first_not_of(" \t");
  if (start == std::string::npos)
    return "fail empty command";
  line = line.substr(start);
  auto sp = line.find_first_of(" \t(");
  auto word = upper(line.substr(0, sp));
  auto rest = sp == std::string::npos ? std::string{} : line.substr(sp);
  auto bad = [&](const char* what) {
    return "fail " + word + " needs " + what + ", got " + quoted(line);
  };
  if (word == "AUTH") {
    if (token_.empty())
      return "fail AUTH: this node executes nothing over the RPC (it has no "
             "darwin.pmp.rpc-token-file)";
    std::string given = rest;
    given.erase(0, given.find_first_not_of(" \t"));
    authenticated_ = same_token(given, token_);
    if (!authenticated_) {
      // A failed AUTH drops every right an earlier one gave: MSIM 1 too.
      cmd_.execute = false;
      ++wrong_tokens_;
      return "fail AUTH: wrong token (this connection may no longer "
             "execute: MSIM is 0)";
    }
    return "ok";
  }
  // The integer settings: which values each takes, and where it goes.
  struct int_setting {
    const char* word;
    std::vector<int> allowed;
    const char* expects;
    std::function<void(int)> set;
  };
  const int_setting ints[] = {
    {"CACT",
     {1, 19, 21},
     "a goal code: 1 reach, 19 initialise, 21 reach via a curve",
     [this](int v) { cmd_.goal_code = v; }},
    {"BCHA",
     {0, 1, 2},
     "a body chain 0, 1 or 2",
     [this](int v) { cmd_.body_chain = v; }},
    {"MSIM",
     {0, 1},
     "0 (simulate) or 1 (execute)",
     [this](int v) { cmd_.execute = v == 1; }},
    {"TRAJ",
     {0, 1},
     "a trajectory type 0 (straight) or 1 (via OBST)",
     [this](int v) { cmd_.trajectory_type = v; }},
  };
  for (auto& setting : ints) {
    if (word != setting.word)
      continue;
    int v = 0;
    if (!parse_int(rest, v)
        || std::find(setting.allowed.begin(), setting.allowed.end(), v)
             == setting.allowed.end())
      return bad(setting.expects);
    if (word == "MSIM" && v == 1 && !authenticated_)
      return token_.empty()
               ? "fail MSIM 1 executes on the robot: this node allows it "
                 "only with darwin.pmp.rpc-token-file and AUTH"
               : "fail MSIM 1 executes on the robot: send AUTH TOKEN first";
    setting.set(v);
    return "ok";
  }
  if (word == "WRIO") {
    double v = 0;
    if (!parse_double(rest, v))
      return bad("a wrist angle in degrees");
    cmd_.has_wrist = true;
    cmd_.wrist_deg = v;
  } else if (word == "MICG" || word == "OBST") {
    double v[3];
    if (!parse_triple(rest, v)) // a bad line leaves the old value alone
      return bad(word == "MICG" ? "a target (x y z) in mm"
                                : "a point (x y z) in mm");
    auto* dst = word == "MICG" ? cmd_.target_mm : cmd_.via_mm;
    std::copy(v, v + 3, dst);
    (word == "MICG" ? cmd_.has_target : cmd_.has_via) = true;
  } else if (word == "REA") {
    if (!rest.empty() && rest.find_first_not_of(" \t") != std::string::npos)
      return bad("no arguments");
    if (!cmd_.has_target && cmd_.goal_code != 19)
      return "fail REA needs a target first: MICG (x y z)";
    if (cmd_.trajectory_type == 1 && !cmd_.has_via)
      return "fail TRAJ 1 needs a via point first: OBST (x y z)";
    if (cmd_.execute && !authenticated_)
      return "fail REA with MSIM 1 executes on the robot: send AUTH TOKEN "
             "first";
    try {
      return format_answer(run_(cmd_));
    } catch (const std::exception& e) {
      return std::string{"fail "} + e.what();
    }
  } else {
    return "fail unknown command " + quoted(word)
           + " (CACT BCHA MSIM TRAJ WRIO MICG OBST REA AUTH)";
  }
  return "ok";
}

} // namespace darwin::io
