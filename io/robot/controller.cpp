#include "io/robot/controller.hpp"

#include <cmath>
#include <iomanip>
#include <ostream>
#include <regex>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "io/files/token.hpp"
#include "io/rpc/line_client.hpp"
#include "io/text/numbers.hpp"
#include "io/units.hpp"

namespace darwin::io {

// -- servo --------------------------------------------------------------------

servo::servo(world& w, servo_model m)
  : w_(w)
  , m_(m) {}

void servo::reset(double t0) {
  t_ = t0;
  started_ = false;
  max_track_ = 0;
}

void servo::command(double t, const Eigen::VectorXd& q) {
  if (q.size() != w_.joints().size())
    throw world_error("a point has " + std::to_string(q.size())
                      + " joint values, the robot has "
                      + std::to_string(w_.joints().size()));
  if (!w_.robot().chain.within_limits(q))
    throw world_error("the commanded point leaves the URDF limits of "
                      + w_.robot().name);
  if (!started_) {
    started_ = true;
    t_ = t;
  }
  const double dt = std::max(0.0, t - t_);
  t_ = std::max(t_, t);
  target_ = q;
  // Exact first-order response over dt towards the new command.
  const double keep = m_.tau_s > 0 ? std::exp(-dt / m_.tau_s) : 0.0;
  Eigen::VectorXd next = q + (w_.joints() - q) * keep;
  w_.set_joints(next);
  max_track_ = std::max(max_track_, (q - next).cwiseAbs().maxCoeff());
}

double servo::settle() {
  if (!started_)
    return 0;
  const double step = 0.004;
  for (double waited = 0; waited < m_.max_settle_s; waited += step) {
    if ((target_ - w_.joints()).cwiseAbs().maxCoeff() <= m_.settle_rad)
      break;
    command(t_ + step, target_);
  }
  return (target_ - w_.joints()).cwiseAbs().maxCoeff();
}

// -- base64 -------------------------------------------------------------------

namespace {

constexpr char alphabet[] =
  "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

} // namespace

std::string base64_encode(const std::vector<uint8_t>& b) {
  std::string out;
  out.reserve((b.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < b.size(); i += 3) {
    uint32_t v = (uint32_t{b[i]} << 16) | (uint32_t{b[i + 1]} << 8) | b[i + 2];
    for (int k = 3; k >= 0; --k)
      out += alphabet[(v >> (6 * k)) & 63];
  }
  if (i < b.size()) {
    uint32_t v = uint32_t{b[i]} << 16;
    if (i + 1 < b.size())
      v |= uint32_t{b[i + 1]} << 8;
    out += alphabet[(v >> 18) & 63];
    out += alphabet[(v >> 12) & 63];
    out += i + 1 < b.size() ? alphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::vector<uint8_t> base64_decode(const std::string& s) {
  int rev[256];
  std::fill(std::begin(rev), std::end(rev), -1);
  for (int k = 0; k < 64; ++k)
    rev[static_cast<unsigned char>(alphabet[k])] = k;
  std::vector<uint8_t> out;
  out.reserve(s.size() / 4 * 3);
  uint32_t v = 0;
  int bits = 0;
  for (char ch : s) {
    if (ch == '=')
      break;
    int x = rev[static_cast<unsigned char>(ch)];
    if (x < 0)
      throw std::invalid_argument(std::string("base64: '") + ch
                                  + "' is not in the alphabet");
    v = (v << 6) | static_cast<uint32_t>(x);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<uint8_t>((v >> bits) & 0xff));
    }
  }
  return out;
}

std::pair<std::string, uint16_t> parse_endpoint(const std::string& text) {
  std::string t = text;
  if (t.rfind("tcp://", 0) == 0)
    t = t.substr(6);
  auto colon = t.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == t.size())
    throw std::invalid_argument("'" + text
                                + "' is not an endpoint (tcp://HOST:PORT)");
  try {
    std::size_t used = 0;
    int port = std::stoi(t.substr(colon + 1), &used);
    if (used != t.size() - colon - 1 || port <= 0 || port > 65535)
      throw std::invalid_argument("port");
    return {t.substr(0, colon), static_cast<uint16_t>(port)};
  } catch (const std::exception&) {
    throw std::invalid_argument("'" + text + "': the port must be 1-65535");
  }
}

// -- server -------------------------------------------------------------------

namespace {

std::string name_or_dash(const std::string& s) {
  return s.empty() ? "-" : s;
}

std::string undash(const std::string& s) {
  return s == "-" ? "" : s;
}

std::string state_line(const world& w, double track) {
  std::ostringstream o;
  o << std::setprecision(17) << "ok state";
  for (Eigen::Index i = 0; i < w.joints().size(); ++i)
    o << ' ' << w.joints()[i];
  o << ' ' << track;
  return o.str();
}

std::string grip_line(const gripper_reading& g) {
  std::ostringstream o;
  o << std::setprecision(17) << "ok grip " << g.opening_m << ' ' << g.current_a
    << ' ' << (g.holding ? 1 : 0) << ' ' << name_or_dash(g.object);
  return o.str();
}

const char* outcome_name(release_outcome::kind k) {
  switch (k) {
  case release_outcome::kind::dropped:
    return "dropped";
  case release_outcome::kind::inserted:
    return "inserted";
  default:
    return "nothing";
  }
}

std::string err(const std::string& code, const std::string& what) {
  return "err " + code + " " + what;
}

} // namespace

controller_session::controller_session(std::shared_ptr<sim_cell> cell,
                                       std::ostream* log)
  : c_(std::move(cell))
  , log_(log)
  , servo_(c_->cell, c_->servo)
  , id_(++c_->sessions) {}

controller_session::~controller_session() {
  if (expected_ >= 0 && log_ != nullptr)
    *log_ << "controller: connection lost during a trajectory after point "
          << done_ << " of " << expected_ << ": the arm stopped there"
          << std::endl;
  if (c_->lease_holder == id_)
    c_->lease_holder = 0;
}

namespace {

/// Reads exactly `n` joint values and nothing after them.
bool read_joints(std::istringstream& in, Eigen::Index n, Eigen::VectorXd& q,
                 bool last) {
  q.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    std::string tok;
    if (!(in >> tok))
      return false;
    auto v = to_double(tok);
    if (!v)
      return false;
    q[i] = *v;
  }
  std::string extra;
  return !last || !(in >> extra);
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t)
    .count();
}

} // namespace

std::string controller_session::may_move(const std::string& cmd) {
  if (!authenticated_)
    return err("unauthorized",
               cmd
                 + " moves the arm: it needs the controller's token "
                   "('hello TOKEN'); this connection may only read state");
  auto& c = *c_;
  if (c.lease_holder != id_) {
    const double idle = seconds_since(c.lease_seen);
    if (c.lease_holder != 0 && idle < c.policy.lease_timeout_s) {
      char why[200];
      std::snprintf(why, sizeof why,
                    "%s refused: motion control is held by client %llu (its "
                    "last command %.1f s ago; the lease ends when it "
                    "disconnects or after %.0f s idle)",
                    cmd.c_str(),
                    static_cast<unsigned long long>(c.lease_holder), idle,
                    c.policy.lease_timeout_s);
      return err("busy", why);
    }
    if (c.lease_holder != 0 && log_ != nullptr)
      *log_ << "controller: client " << c.lease_holder << " idle for " << idle
            << " s: motion control passes to client " << id_ << std::endl;
    c.lease_holder = id_;
  }
  c.lease_seen = std::chrono::steady_clock::now();
  return {};
}

std::string controller_session::hello(const std::string& token) {
  auto& w = c_->cell;
  std::string out = "ok darwin-controller 2 " + w.robot().name + " "
                    + std::to_string(w.joints().size());
  for (const auto& j : w.robot().chain.joints())
    out += " " + j.name;
  if (!token.empty()) {
    if (!same_token(token, c_->policy.token))
      return err("unauthorized", "wrong token: this connection may only "
                                 "read state");
    authenticated_ = true;
  }
  if (!authenticated_)
    return out + " read-only (no token: state and frames only)";
  if (c_->lease_holder != 0 && c_->lease_holder != id_
      && seconds_since(c_->lease_seen) < c_->policy.lease_timeout_s)
    return out + " read-only (motion control is held by client "
           + std::to_string(c_->lease_holder) + ")";
  c_->lease_holder = id_;
  c_->lease_seen = std::chrono::steady_clock::now();
  return out + " control";
}

std::string controller_session::points(std::istringstream& in) {
  if (expected_ < 0)
    return err("invalid_argument", "pts outside a trajectory: send traj N");
  const auto n = c_->cell.joints().size();
  std::string tok;
  auto refuse = [&](const std::string& code, const std::string& why) {
    expected_ = -1;
    check_.reset();
    return err(code, why);
  };
  while (in >> tok) {
    auto t = to_double(tok);
    Eigen::VectorXd q;
    if (!t || !read_joints(in, n, q, false))
      return refuse("invalid_argument",
                    "point " + std::to_string(done_ + 1) + " needs a time and "
                      + std::to_string(n) + " joint values (finite numbers)");
    if (done_ >= expected_)
      return refuse("invalid_argument", "more points than announced");
    try {
      check_->add(*t, q);
    } catch (const posture_error& e) {
      return refuse("invalid_argument",
                    std::string(e.what()) + "; the trajectory is refused");
    }
    try {
      servo_.command(*t, q);
    } catch (const world_error& e) {
      return refuse("hardware_failure", "stopped at point "
                                          + std::to_string(done_ + 1) + ": "
                                          + e.what());
    }
    ++done_;
  }
  return "ok " + std::to_string(done_);
}

std::string controller_session::move(std::istringstream& in) {
  auto& w = c_->cell;
  const auto n = w.joints().size();
  Eigen::VectorXd q;
  if (!read_joints(in, n, q, true))
    return err("invalid_argument", "move takes " + std::to_string(n)
                                     + " joint values (finite numbers)");
  // Timed within the limits (minimum jerk), then run like a trajectory.
  timed_trajectory traj;
  try {
    traj = time_path({w.joints(), q}, limits_of(w.robot().chain));
  } catch (const posture_error& e) {
    return err("invalid_argument", std::string("move refused: ") + e.what());
  }
  servo_.reset();
  try {
    for (std::size_t k = 0; k < traj.t.size(); ++k)
      servo_.command(traj.t[k], traj.q[k]);
  } catch (const world_error& e) {
    return err("hardware_failure", e.what());
  }
  servo_.settle();
  return state_line(w, servo_.max_tracking_rad());
}

std::string controller_session::load(std::istringstream& in) {
  std::string scene, seed_text, extra;
  if (!(in >> scene >> seed_text) || (in >> extra))
    return err("invalid_argument", "load takes a scene name and a seed");
  auto seed = to_integer(seed_text);
  if (!seed || *seed < 0 || *seed > 0xffffffffLL)
    return err("invalid_argument", "load's seed must be an integer from 0 to "
                                   "4294967295, not "
                                     + io::quoted(seed_text));
  static const std::regex name{"[A-Za-z0-9_-]{1,64}"};
  if (!c_->policy.allow_scene_paths && !std::regex_match(scene, name))
    return err("invalid_argument",
               "load takes a scene name from the configuration's scenes/ "
               "(e.g. fuse_box), not "
                 + io::quoted(scene)
                 + "; a controller started with --allow-scene-paths loads "
                   "files");
  try {
    c_->cell = load_scene(scene, static_cast<unsigned>(*seed));
  } catch (const std::exception& e) {
    return err("not_found", e.what());
  }
  c_->seq = 0;
  servo_.reset();
  expected_ = -1;
  return "ok load " + std::to_string(c_->cell.objects().size());
}

std::string controller_session::handle(const std::string& line) {
  std::istringstream in{line};
  std::string cmd;
  in >> cmd;
  auto& w = c_->cell;
  static const char* motion[] = {"traj", "pts", "end", "move", "stop", "load"};
  bool moves =
    std::find(std::begin(motion), std::end(motion), cmd) != std::end(motion);
  std::string grip_what;
  if (cmd == "grip") {
    in >> grip_what;
    moves = grip_what == "close" || grip_what == "open";
  }
  if (moves)
    if (auto no = may_move(cmd == "grip" ? "grip " + grip_what : cmd);
        !no.empty())
      return no;
  if (cmd == "hello") {
    std::string token;
    in >> token;
    return hello(token);
  }
  if (cmd == "state")
    return state_line(w, 0);
  if (cmd == "traj") {
    std::string k_text;
    in >> k_text;
    auto k = to_integer(k_text);
    if (!k || *k < 1 || *k > 10000000)
      return err("invalid_argument",
                 "traj takes the number of points (1-10000000)");
    expected_ = static_cast<int>(*k);
    done_ = 0;
    servo_.reset();
    check_ = std::make_unique<trajectory_check>(limits_of(w.robot().chain),
                                                w.joints());
    return "ok";
  }
  if (cmd == "pts")
    return points(in);
  if (cmd == "end") {
    if (expected_ < 0)
      return err("invalid_argument", "end outside a trajectory");
    if (done_ != expected_) {
      std::string why = "the trajectory ended after " + std::to_string(done_)
                        + " of " + std::to_string(expected_) + " points";
      expected_ = -1;
      return err("invalid_argument", why);
    }
    expected_ = -1;
    servo_.settle();
    return state_line(w, servo_.max_tracking_rad());
  }
  if (cmd == "move")
    return move(in);
  if (cmd == "stop") {
    expected_ = -1;
    return state_line(w, 0);
  }
  if (cmd == "grip") {
    if (grip_what == "close")
      return grip_line(w.close_gripper());
    if (grip_what == "open") {
      auto r = w.open_gripper();
      std::ostringstream o;
      o << std::setprecision(17) << grip_line(w.gripper()) << " release "
        << outcome_name(r.what) << ' ' << name_or_dash(r.object) << ' '
        << name_or_dash(r.holder) << ' ' << r.hole << ' ' << r.sideways_error_m
        << ' ' << r.height_m << ' ' << r.angle_rad / deg;
      return o.str();
    }
    if (grip_what == "stop")
      return grip_line(w.gripper());
    return err("invalid_argument", "grip takes close, open or stop");
  }
  if (cmd == "load")
    return load(in);
  if (cmd == "frame") {
    render_options o;
    o.seed = static_cast<unsigned>(++c_->seq);
    auto f = render(w, c_->cam, o);
    std::vector<uint8_t> colour, depth;
    cv::imencode(".png", f.colour, colour);
    cv::imencode(".png", f.depth, depth);
    return "ok frame " + std::to_string(c_->seq) + " " + base64_encode(colour)
           + " " + base64_encode(depth);
  }
  return err("invalid_argument",
             "unknown command " + io::quoted(cmd)
               + " (hello state traj pts end move stop grip load frame)");
}

// -- client -------------------------------------------------------------------

struct controller_client::impl {
  std::unique_ptr<line_client> line;
  std::string token;
  std::string robot;
  std::vector<std::string> joints;
  std::string mode;

  [[noreturn]] void lost(const line_error& e) {
    throw controller_error("connection_lost",
                           "controller " + line->address() + " " + e.what());
  }

  void connect() {
    try {
      line->connect();
    } catch (const line_error& e) {
      lost(e);
    }
    handshake();
  }

  // hello (with the token when there is one) on every new connection.
  void handshake() {
    const auto reply = exchange(token.empty() ? "hello" : "hello " + token);
    std::istringstream in{reply};
    std::string head, tag;
    int version = 0, n = 0;
    in >> head;
    if (head == "err") {
      line->close();
      std::string code, rest;
      in >> code;
      std::getline(in, rest);
      throw controller_error(code,
                             "controller " + line->address() + ":" + rest);
    }
    in >> tag >> version >> robot >> n;
    if (head != "ok" || tag != "darwin-controller" || version != 2 || n <= 0
        || n > 64) {
      line->close();
      throw controller_error("not_supported",
                             "controller " + line->address()
                               + " does not speak darwin-controller 2: '"
                               + reply.substr(0, 80) + "'");
    }
    joints.resize(static_cast<std::size_t>(n));
    for (auto& j : joints)
      in >> j;
    std::getline(in, mode);
    if (!mode.empty() && mode[0] == ' ')
      mode.erase(0, 1);
  }

  std::string call(const std::string& l) {
    if (!line->connected())
      connect();
    return exchange(l);
  }

  std::string exchange(const std::string& l) {
    try {
      return line->exchange(l);
    } catch (const line_error& e) {
      lost(e);
    }
  }
};

controller_client::controller_client(std::string host, uint16_t port,
                                     std::chrono::milliseconds timeout,
                                     std::string token)
  : impl_(std::make_unique<impl>()) {
  impl_->token = std::move(token);
  impl_->line = std::make_unique<line_client>(std::move(host), port, timeout);
  address_ = impl_->line->address();
}

controller_client::~controller_client() = default;

std::string controller_client::call(const std::string& line) {
  return impl_->call(line);
}

namespace {

// "ok ..." -> the stream after "ok"; "err CODE msg" -> controller_error.
std::istringstream expect_ok(const std::string& reply,
                             const std::string& what) {
  std::istringstream in{reply};
  std::string head;
  in >> head;
  if (head == "ok")
    return in;
  if (head == "err") {
    std::string code, rest;
    in >> code;
    std::getline(in, rest);
    if (!rest.empty() && rest[0] == ' ')
      rest.erase(0, 1);
    throw controller_error(code, "controller: " + rest);
  }
  throw controller_error("internal", "controller answered '" + what + "' with '"
                                       + reply.substr(0, 80) + "'");
}

Eigen::VectorXd read_state(std::istringstream& in, std::size_t n, double* track,
                           const std::string& reply) {
  std::string tag;
  in >> tag;
  Eigen::VectorXd q(static_cast<Eigen::Index>(n));
  double tr = 0;
  for (std::size_t i = 0; i < n; ++i)
    in >> q[static_cast<Eigen::Index>(i)];
  in >> tr;
  if (tag != "state" || in.fail())
    throw controller_error("internal", "controller: not a state: '"
                                         + reply.substr(0, 80) + "'");
  if (track != nullptr)
    *track = tr;
  return q;
}

// "grip WIDTH CURRENT HOLDING OBJECT" after "ok".
gripper_reading read_grip(std::istringstream& in, const std::string& reply) {
  gripper_reading g;
  std::string tag, object;
  int holding = 0;
  in >> tag >> g.opening_m >> g.current_a >> holding >> object;
  if (tag != "grip" || in.fail())
    throw controller_error("internal", "controller: not a gripper reply: '"
                                         + reply.substr(0, 80) + "'");
  g.holding = holding != 0;
  g.object = undash(object);
  return g;
}

} // namespace

std::string controller_client::robot() {
  joints();
  return impl_->robot;
}

std::vector<std::string> controller_client::joints() {
  if (!impl_->line->connected())
    impl_->connect();
  return impl_->joints;
}

std::string controller_client::mode() {
  if (!impl_->line->connected())
    impl_->connect();
  return impl_->mode;
}

Eigen::VectorXd controller_client::state(double* track) {
  const auto n = joints().size();
  auto reply = call("state");
  auto in = expect_ok(reply, "state");
  return read_state(in, n, track, reply);
}

Eigen::VectorXd controller_client::run(const std::vector<double>& t,
                                       const std::vector<Eigen::VectorXd>& q,
                                       double* max_track) {
  const auto n = joints().size();
  if (t.size() != q.size() || t.empty())
    throw controller_error("invalid_argument",
                           "a trajectory needs as many times as points");
  expect_ok(call("traj " + std::to_string(q.size())), "traj");
  constexpr std::size_t per_line = 64;
  for (std::size_t k = 0; k < q.size(); k += per_line) {
    std::ostringstream o;
    o << std::setprecision(17) << "pts";
    for (std::size_t i = k; i < std::min(q.size(), k + per_line); ++i) {
      if (static_cast<std::size_t>(q[i].size()) != n)
        throw controller_error("invalid_argument",
                               "point " + std::to_string(i + 1) + " has "
                                 + std::to_string(q[i].size()) + " joints");
      o << ' ' << t[i];
      for (Eigen::Index j = 0; j < q[i].size(); ++j)
        o << ' ' << q[i][j];
    }
    expect_ok(call(o.str()), "pts");
  }
  auto reply = call("end");
  auto in = expect_ok(reply, "end");
  return read_state(in, n, max_track, reply);
}

Eigen::VectorXd controller_client::stop() {
  const auto n = joints().size();
  auto reply = call("stop");
  auto in = expect_ok(reply, "stop");
  return read_state(in, n, nullptr, reply);
}

controller_gripper controller_client::grip(bool close) {
  auto reply = call(close ? "grip close" : "grip open");
  auto in = expect_ok(reply, "grip");
  controller_gripper g;
  g.reading = read_grip(in, reply);
  std::string rel;
  if (in >> rel && rel == "release") {
    std::string outcome, obj, holder;
    auto& r = g.released;
    double angle_deg = 0; // the protocol's unit
    in >> outcome >> obj >> holder >> r.hole >> r.sideways_error_m >> r.height_m
      >> angle_deg;
    r.angle_rad = angle_deg * deg;
    r.what = outcome == "inserted"  ? release_outcome::kind::inserted
             : outcome == "dropped" ? release_outcome::kind::dropped
                                    : release_outcome::kind::nothing;
    r.object = undash(obj);
    r.holder = undash(holder);
  }
  if (in.bad())
    throw controller_error("internal", "controller: not a gripper reply: '"
                                         + reply.substr(0, 80) + "'");
  return g;
}

gripper_reading controller_client::grip_state() {
  auto reply = call("grip stop");
  auto in = expect_ok(reply, "grip stop");
  return read_grip(in, reply);
}

int controller_client::load(const std::string& scene, unsigned seed) {
  auto reply = call("load " + scene + " " + std::to_string(seed));
  auto in = expect_ok(reply, "load");
  std::string tag;
  int k = -1;
  in >> tag >> k;
  impl_->joints.clear(); // the robot may have changed
  return k;
}

rgbd_frame controller_client::frame(uint64_t* seq) {
  auto reply = call("frame");
  auto in = expect_ok(reply, "frame");
  std::string tag, colour, depth;
  uint64_t s = 0;
  in >> tag >> s >> colour >> depth;
  rgbd_frame f;
  try {
    f.colour = cv::imdecode(base64_decode(colour), cv::IMREAD_COLOR);
    f.depth = cv::imdecode(base64_decode(depth), cv::IMREAD_UNCHANGED);
  } catch (const std::exception& e) {
    throw controller_error("corrupt_data",
                           std::string("controller frame: ") + e.what());
  }
  if (tag != "frame" || f.colour.empty() || f.depth.empty()
      || f.depth.type() != CV_16UC1)
    throw controller_error("corrupt_data",
                           "controller frame: not a colour and a 16-bit "
                           "depth PNG");
  if (seq != nullptr)
    *seq = s;
  return f;
}

} // namespace darwin::io
