#include "io/robot/servo.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace darwin::io {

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

} // namespace darwin::io
