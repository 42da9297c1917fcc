#pragma once
/// @file
/// The joint servo model of the simulated arms (the controller simulator's
/// and the in-process cell's): a first-order lag on every joint.

#include <Eigen/Core>

#include "io/world/world.hpp"

namespace darwin::io {

/// A first-order servo on every joint (time constant tau): the arm lags
/// the commanded points; the lag is the tracking error. At the end of a
/// trajectory it settles on the last point.
struct servo_model {
  double tau_s = 0.015;      ///< joint servo time constant
  double settle_rad = 1e-8;  ///< settled when every joint is this close
  double max_settle_s = 1.0; ///< give up settling after this long
};

/// Follows commanded joint points on a world, with the servo lag.
class servo {
public:
  servo(world& w, servo_model m = {});
  /// Commands point (t, q); the arm moves towards it for t - t_prev.
  /// Throws world_error (the arm stays where it was) for a bad point.
  void command(double t, const Eigen::VectorXd& q);
  /// Lets the arm settle on the last command; returns the remaining error.
  double settle();
  /// Largest |commanded - actual| over any joint since the start, rad.
  double max_tracking_rad() const { return max_track_; }
  /// The time of the last command (settling included), s.
  double time() const { return t_; }
  void reset(double t0 = 0);

private:
  world& w_;
  servo_model m_;
  double t_ = 0;
  bool started_ = false;
  Eigen::VectorXd target_;
  double max_track_ = 0;
};

} // namespace darwin::io
