/// @file
/// A darwin-controller (docs/protocols.md) as a robot backend.

#include "io/robot/controller_client.hpp"
#include "io/robot/robot_backend.hpp"

namespace darwin::io {

namespace {

class controller_robot : public robot_backend {
public:
  controller_robot(const std::string& host, uint16_t port,
                   std::chrono::milliseconds timeout, std::string token,
                   std::string robot)
    : client_(host, port, timeout, std::move(token))
    , robot_(std::move(robot)) {}

  Eigen::VectorXd run(const timed_trajectory& tr,
                      double* max_track_rad) override {
    return checked([&] { return client_.run(tr.t, tr.q, max_track_rad); });
  }
  Eigen::VectorXd state() override {
    return checked([&] { return client_.state(); });
  }
  Eigen::VectorXd stop() override {
    return checked([&] { return client_.stop(); });
  }
  grip_result grip(bool close) override {
    return checked([&] { return client_.grip(close); });
  }
  gripper_reading grip_state() override {
    return checked([&] { return client_.grip_state(); });
  }
  std::string describe() const override {
    return "controller " + client_.address();
  }

private:
  // The controller's robot is compared with the cell's before the first
  // call, and again after a lost connection (another controller may answer).
  template <class F>
  auto checked(F f) -> decltype(f()) {
    try {
      if (!checked_) {
        auto robot = client_.robot();
        if (robot != robot_)
          throw controller_error(
            errc::invalid_argument,
            "controller " + client_.address() + " drives robot '" + robot
              + "', this cell's robot is '" + robot_ + "'");
        checked_ = true;
      }
      return f();
    } catch (const controller_error& e) {
      if (e.code() == errc::connection_lost)
        checked_ = false;
      throw;
    }
  }

  controller_client client_;
  std::string robot_;
  bool checked_ = false;
};

} // namespace

std::unique_ptr<robot_backend>
open_controller_robot(const std::string& host, uint16_t port,
                      std::chrono::milliseconds timeout, std::string token,
                      std::string robot) {
  return std::make_unique<controller_robot>(host, port, timeout,
                                            std::move(token), std::move(robot));
}

} // namespace darwin::io
