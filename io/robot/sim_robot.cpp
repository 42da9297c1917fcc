/// @file
/// The in-process simulated cell as a robot backend.

#include "io/robot/robot_backend.hpp"
#include "io/world/world.hpp"

namespace darwin::io {

namespace {

class sim_robot : public robot_backend {
public:
  explicit sim_robot(cell& w)
    : w_(&w) {}

  Eigen::VectorXd run(const timed_trajectory& tr,
                      double* max_track_rad) override {
    // The cell's own servos (the kinematic cell's first-order lag is
    // `darwin controller-sim`'s; the MuJoCo cell's are its actuators).
    try {
      return w_->run(tr, max_track_rad);
    } catch (const world_error& e) {
      // The arm stops where it was when the bad point came.
      throw robot_error(errc::hardware_failure,
                        std::string("the simulated robot stopped: ")
                          + e.what());
    }
  }
  Eigen::VectorXd state() override { return w_->joints(); }
  // A whole trajectory runs per call: nothing is in flight to stop.
  Eigen::VectorXd stop() override { return w_->joints(); }
  grip_result grip(bool close) override {
    grip_result g;
    if (close) {
      g.reading = w_->close_gripper();
    } else {
      g.released = w_->open_gripper();
      g.reading = w_->gripper();
    }
    return g;
  }
  gripper_reading grip_state() override { return w_->gripper(); }
  std::string describe() const override {
    return std::string("the simulated cell (") + w_->robot().name + ", "
           + name_of(w_->engine()) + ")";
  }

private:
  cell* w_;
};

} // namespace

std::unique_ptr<robot_backend> open_sim_robot(cell& w) {
  return std::make_unique<sim_robot>(w);
}

} // namespace darwin::io
