#include "io/robot/controller_session.hpp"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <regex>

#include <opencv2/imgcodecs.hpp>

#include "io/files/token.hpp"
#include "io/text/base64.hpp"
#include "io/text/numbers.hpp"
#include "io/units.hpp"

namespace darwin::io {

namespace {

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

std::string err(errc code, const std::string& what) {
  return std::string{"err "} + to_string(code) + " " + what;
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
    return err(errc::unauthorized,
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
      return err(errc::busy, why);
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
    if (!same_token(token, c_->policy.token)) {
      // A wrong token drops every right an earlier hello gave: motion
      // control, and a trajectory being sent.
      authenticated_ = false;
      ++wrong_tokens_;
      expected_ = -1;
      if (c_->lease_holder == id_)
        c_->lease_holder = 0;
      return err(errc::unauthorized, "wrong token: this connection may only "
                                     "read state");
    }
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
    return err(errc::invalid_argument, "pts outside a trajectory: send traj N");
  const auto n = c_->cell.joints().size();
  std::string tok;
  auto refuse = [&](errc code, const std::string& why) {
    expected_ = -1;
    check_.reset();
    return err(code, why);
  };
  while (in >> tok) {
    auto t = to_double(tok);
    Eigen::VectorXd q;
    if (!t || !read_joints(in, n, q, false))
      return refuse(errc::invalid_argument,
                    "point " + std::to_string(done_ + 1) + " needs a time and "
                      + std::to_string(n) + " joint values (finite numbers)");
    if (done_ >= expected_)
      return refuse(errc::invalid_argument, "more points than announced");
    try {
      check_->add(*t, q);
    } catch (const posture_error& e) {
      return refuse(errc::invalid_argument,
                    std::string(e.what()) + "; the trajectory is refused");
    }
    try {
      servo_.command(*t, q);
    } catch (const world_error& e) {
      return refuse(errc::hardware_failure, "stopped at point "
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
    return err(errc::invalid_argument, "move takes " + std::to_string(n)
                                         + " joint values (finite numbers)");
  // Timed within the limits (minimum jerk), then run like a trajectory.
  timed_trajectory traj;
  try {
    traj = time_path({w.joints(), q}, limits_of(w.robot().chain));
  } catch (const posture_error& e) {
    return err(errc::invalid_argument,
               std::string("move refused: ") + e.what());
  }
  // One limit check, before the arm moves: the path's points are the
  // servo's. A point past a limit by rounding alone (a move to the limit
  // itself) is put on it; any other refuses the move with the arm still.
  const auto& chain = w.robot().chain;
  for (std::size_t k = 0; k < traj.t.size(); ++k) {
    for (std::size_t i = 0; i < n; ++i) {
      auto& v = traj.q[k][static_cast<Eigen::Index>(i)];
      const auto& j = chain.joints()[i];
      if (v < j.lower && v > j.lower - 1e-9)
        v = j.lower;
      if (v > j.upper && v < j.upper + 1e-9)
        v = j.upper;
    }
    if (!chain.within_limits(traj.q[k]))
      return err(errc::invalid_argument,
                 "move refused: its path leaves the URDF limits at point "
                   + std::to_string(k + 1) + " of "
                   + std::to_string(traj.t.size()) + "; the arm did not move");
  }
  servo_.reset();
  try {
    for (std::size_t k = 0; k < traj.t.size(); ++k)
      servo_.command(traj.t[k], traj.q[k]);
  } catch (const world_error& e) {
    return err(errc::hardware_failure, e.what());
  }
  servo_.settle();
  return state_line(w, servo_.max_tracking_rad());
}

namespace {
/// The largest scene file `load` reads by path (the shipped ones are a
/// few kB).
constexpr std::uintmax_t max_scene_bytes = 1024 * 1024;
} // namespace

std::string controller_session::load(std::istringstream& in) {
  std::string scene, seed_text, extra;
  if (!(in >> scene >> seed_text) || (in >> extra))
    return err(errc::invalid_argument, "load takes a scene name and a seed");
  auto seed = to_integer(seed_text);
  if (!seed || *seed < 0 || *seed > 0xffffffffLL)
    return err(errc::invalid_argument,
               "load's seed must be an integer from 0 to "
               "4294967295, not "
                 + io::quoted(seed_text));
  static const std::regex name{"[A-Za-z0-9_-]{1,64}"};
  if (!c_->policy.allow_scene_paths && !std::regex_match(scene, name))
    return err(errc::invalid_argument,
               "load takes a scene name from the configuration's scenes/ "
               "(e.g. fuse_box), not "
                 + io::quoted(scene)
                 + "; a controller started with --allow-scene-paths loads "
                   "files");
  const bool by_name = std::regex_match(scene, name);
  if (!by_name) {
    // A path (--allow-scene-paths): a regular file of a scene's size,
    // never a FIFO or a device that blocks or grows the reader, and never
    // its contents in the answer (a parser's message quotes them).
    std::error_code ec;
    const std::filesystem::path file{scene};
    if (!std::filesystem::is_regular_file(file, ec))
      return err(errc::not_found,
                 "scene file " + io::quoted(scene)
                   + " is not a regular file (or cannot be read)");
    const auto bytes = std::filesystem::file_size(file, ec);
    if (ec || bytes > max_scene_bytes)
      return err(errc::invalid_argument,
                 "scene file " + io::quoted(scene) + " is over "
                   + std::to_string(max_scene_bytes / 1024)
                   + " KiB: not a scene");
  }
  try {
    c_->cell = load_scene(scene, static_cast<unsigned>(*seed));
  } catch (const std::exception& e) {
    if (!by_name)
      return err(errc::invalid_argument,
                 "scene file " + io::quoted(scene)
                   + " is not a scene darwin reads (its contents are not "
                     "shown to clients: check it where it lies)");
    return err(errc::not_found, e.what());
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
      return err(errc::invalid_argument,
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
      return err(errc::invalid_argument, "end outside a trajectory");
    if (done_ != expected_) {
      std::string why = "the trajectory ended after " + std::to_string(done_)
                        + " of " + std::to_string(expected_) + " points";
      expected_ = -1;
      return err(errc::invalid_argument, why);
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
    return err(errc::invalid_argument, "grip takes close, open or stop");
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
  return err(errc::invalid_argument,
             "unknown command " + io::quoted(cmd)
               + " (hello state traj pts end move stop grip load frame)");
}

} // namespace darwin::io
