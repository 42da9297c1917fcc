#pragma once
/// @file
/// Posture control (the manual's PostureControl, issue: acting): turns the
/// PMP's joint path into a timed trajectory the robot can follow. One
/// minimum-jerk time scaling over the whole path gives a smooth start and
/// stop; its duration is the shortest that keeps every joint within its
/// URDF velocity limit and the acceleration limit; a context speed s (the
/// manual: the object id sets the speed) slows the whole trajectory down by
/// 1/s (velocities times s, accelerations times s^2). A joint-limit guard
/// refuses a path that leaves the URDF limits; an emergency stop decelerates at
/// the acceleration limit.

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/robot/kinematics.hpp"

namespace darwin::io {

class posture_error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

struct posture_limits {
  Eigen::VectorXd lower, upper; ///< rad
  Eigen::VectorXd velocity;     ///< rad/s
  Eigen::VectorXd acceleration; ///< rad/s^2
  std::vector<std::string> names;
};

/// The URDF's position and velocity limits; accelerations reach the
/// velocity limit in `ramp_s` (URDF has no acceleration limits). Throws
/// posture_error for a joint without a velocity limit.
posture_limits limits_of(const serial_chain& chain, double ramp_s = 0.3);

struct posture_options {
  double speed = 1.0; ///< share of the limits (context: object, task), 0-1
  double dt = 0.004;  ///< controller period, s
};

struct timed_trajectory {
  std::vector<double> t;           ///< s, from 0
  std::vector<Eigen::VectorXd> q;  ///< rad
  std::vector<Eigen::VectorXd> qd; ///< rad/s
  double duration_s = 0;
  /// The joint (name) whose limit set the duration, and which limit.
  std::string limited_by;
};

/// Times `path` (>= 2 configurations); throws posture_error naming the
/// joint and the point for a configuration outside the limits, and for a
/// speed outside (0, 1].
timed_trajectory time_path(const std::vector<Eigen::VectorXd>& path,
                           const posture_limits& lim,
                           const posture_options& o = {});

/// From (q, qd), decelerate every joint at its full acceleration limit
/// until it rests; the period of `o`.
timed_trajectory emergency_stop(const Eigen::VectorXd& q,
                                const Eigen::VectorXd& qd,
                                const posture_limits& lim,
                                const posture_options& o = {});

/// What a controller checks of a trajectory as its points arrive, before
/// any of them moves the arm: finite times, strictly increasing, from 0 up
/// to `max_duration_s`; the first point where the arm is (within what the
/// velocity limit allows in one `period_s`); every point within the
/// position limits; every segment within the velocity limits and every pair
/// of segments within the acceleration limits (finite differences), each
/// with `tolerance` (a share) for the sampling.
class trajectory_check {
public:
  trajectory_check(posture_limits lim, Eigen::VectorXd start,
                   double tolerance = 0.02, double period_s = 0.004,
                   double max_duration_s = 3600);

  /// Takes point (t, q); throws posture_error naming the point (counted
  /// from 1), the joint and the limit it breaks.
  void add(double t, const Eigen::VectorXd& q);

  int points() const noexcept { return k_; }

private:
  posture_limits lim_;
  Eigen::VectorXd start_;
  double tol_, period_, max_t_;
  int k_ = 0;
  double t_prev_ = 0, t_prev2_ = 0;
  Eigen::VectorXd q_prev_, v_prev_;
};

} // namespace darwin::io
