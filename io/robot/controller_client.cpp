#include "io/robot/controller_client.hpp"

#include <iomanip>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "io/rpc/line_client.hpp"
#include "io/text/base64.hpp"
#include "io/text/numbers.hpp"

namespace darwin::io {

namespace {

/// The code a controller's `err CODE ...` line names; a name this build
/// does not know (a newer controller) is a hardware failure, said so in
/// the text the caller adds.
errc code_named(const std::string& name) {
  errc c = errc::hardware_failure;
  errc_named(name, c);
  return c;
}

} // namespace

struct controller_client::impl {
  std::unique_ptr<line_client> line;
  std::string token;
  std::string robot;
  std::vector<std::string> joints;
  std::string mode;

  [[noreturn]] void lost(const line_error& e) {
    throw controller_error(errc::connection_lost,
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
      throw controller_error(code_named(code),
                             "controller " + line->address() + ":" + rest);
    }
    in >> tag >> version >> robot >> n;
    if (head != "ok" || tag != "darwin-controller" || version != 2 || n <= 0
        || n > 64) {
      line->close();
      throw controller_error(errc::not_supported,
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
    throw controller_error(code_named(code), "controller: " + rest);
  }
  throw controller_error(errc::internal, "controller answered '" + what
                                           + "' with '" + reply.substr(0, 80)
                                           + "'");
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
    throw controller_error(errc::internal, "controller: not a state: '"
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
    throw controller_error(errc::internal, "controller: not a gripper reply: '"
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
    throw controller_error(errc::invalid_argument,
                           "a trajectory needs as many times as points");
  expect_ok(call("traj " + std::to_string(q.size())), "traj");
  constexpr std::size_t per_line = 64;
  for (std::size_t k = 0; k < q.size(); k += per_line) {
    std::ostringstream o;
    o << std::setprecision(17) << "pts";
    for (std::size_t i = k; i < std::min(q.size(), k + per_line); ++i) {
      if (static_cast<std::size_t>(q[i].size()) != n)
        throw controller_error(errc::invalid_argument,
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

grip_result controller_client::grip(bool close) {
  auto reply = call(close ? "grip close" : "grip open");
  auto in = expect_ok(reply, "grip");
  grip_result g;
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
    throw controller_error(errc::internal, "controller: not a gripper reply: '"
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
    throw controller_error(errc::corrupt_data,
                           std::string("controller frame: ") + e.what());
  }
  if (tag != "frame" || f.colour.empty() || f.depth.empty()
      || f.depth.type() != CV_16UC1)
    throw controller_error(errc::corrupt_data,
                           "controller frame: not a colour and a 16-bit "
                           "depth PNG");
  if (seq != nullptr)
    *seq = s;
  return f;
}

} // namespace darwin::io
