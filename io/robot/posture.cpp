#include "io/robot/posture.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace darwin::io {

posture_limits limits_of(const serial_chain& chain, double ramp_s) {
  posture_limits l;
  const auto n = static_cast<Eigen::Index>(chain.dof());
  l.lower = chain.lower_limits();
  l.upper = chain.upper_limits();
  l.velocity.resize(n);
  l.acceleration.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& j = chain.joints()[static_cast<std::size_t>(i)];
    if (j.velocity <= 0)
      throw posture_error("joint " + j.name
                          + " has no velocity limit in the URDF");
    l.velocity[i] = j.velocity;
    l.acceleration[i] = j.velocity / ramp_s;
    l.names.push_back(j.name);
  }
  return l;
}

namespace {

// Minimum-jerk scaling s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5: peak ds/dtau
// 1.875 at tau = 0.5, peak |d2s/dtau2| 5.7735 at tau = 0.5 -+ 0.2887.
double s_of(double x) {
  return x * x * x * (10 - 15 * x + 6 * x * x);
}
double ds_of(double x) {
  return 30 * x * x * (1 - 2 * x + x * x);
}

} // namespace

timed_trajectory time_path(const std::vector<Eigen::VectorXd>& path,
                           const posture_limits& lim,
                           const posture_options& o) {
  if (path.size() < 2)
    throw posture_error("a trajectory needs at least 2 configurations");
  if (!(o.speed > 0 && o.speed <= 1))
    throw posture_error("speed must be in (0, 1], not "
                        + std::to_string(o.speed));
  const auto n = lim.velocity.size();
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (path[k].size() != n)
      throw posture_error("configuration " + std::to_string(k) + " has "
                          + std::to_string(path[k].size()) + " joints, not "
                          + std::to_string(n));
    for (Eigen::Index i = 0; i < n; ++i)
      if (path[k][i] < lim.lower[i] - 1e-9 || path[k][i] > lim.upper[i] + 1e-9)
        throw posture_error(
          "joint-limit guard: " + lim.names[static_cast<std::size_t>(i)] + " = "
          + std::to_string(path[k][i]) + " rad at point " + std::to_string(k)
          + " is outside [" + std::to_string(lim.lower[i]) + ", "
          + std::to_string(lim.upper[i]) + "]");
  }
  // The path by its points' index u in [0, 1]: dq/du and d2q/du2 by finite
  // differences bound the joint rates for a given duration T.
  const double m = static_cast<double>(path.size() - 1);
  Eigen::VectorXd d1 = Eigen::VectorXd::Zero(n), d2 = Eigen::VectorXd::Zero(n);
  for (std::size_t k = 0; k + 1 < path.size(); ++k)
    d1 = d1.cwiseMax(((path[k + 1] - path[k]) * m).cwiseAbs());
  for (std::size_t k = 1; k + 1 < path.size(); ++k)
    d2 = d2.cwiseMax(
      ((path[k + 1] - 2 * path[k] + path[k - 1]) * m * m).cwiseAbs());
  // qd = q'(u) s'(tau) / T <= v; qdd <= (q'' s'^2 + q' s'') / T^2 <= a.
  double T = 1e-3;
  timed_trajectory out;
  for (Eigen::Index i = 0; i < n; ++i) {
    // Slowing a trajectory down by `speed` scales its velocities by speed
    // and its accelerations by speed^2: the duration scales by 1 / speed.
    const double v = lim.velocity[i] * o.speed,
                 a = lim.acceleration[i] * o.speed * o.speed;
    const double tv = d1[i] * 1.875 / v;
    const double ta = std::sqrt((d2[i] * 1.875 * 1.875 + d1[i] * 5.7735) / a);
    const auto& name = lim.names[static_cast<std::size_t>(i)];
    if (tv > T) {
      T = tv;
      out.limited_by = name + " velocity";
    }
    if (ta > T) {
      T = ta;
      out.limited_by = name + " acceleration";
    }
  }
  const int steps = std::max(1, static_cast<int>(std::ceil(T / o.dt)));
  T = steps * o.dt;
  out.duration_s = T;
  for (int k = 0; k <= steps; ++k) {
    const double tau = static_cast<double>(k) / steps;
    const double u = s_of(tau) * m;
    const auto i = std::min(static_cast<std::size_t>(u), path.size() - 2);
    const double f = u - static_cast<double>(i);
    out.t.push_back(k * o.dt);
    out.q.push_back(path[i] + f * (path[i + 1] - path[i]));
    out.qd.push_back((path[i + 1] - path[i]) * m * ds_of(tau) / T);
  }
  return out;
}

timed_trajectory emergency_stop(const Eigen::VectorXd& q0,
                                const Eigen::VectorXd& qd0,
                                const posture_limits& lim,
                                const posture_options& o) {
  timed_trajectory out;
  Eigen::VectorXd q = q0, qd = qd0;
  const Eigen::VectorXd a = lim.acceleration;
  out.t.push_back(0);
  out.q.push_back(q);
  out.qd.push_back(qd);
  for (int k = 1; qd.cwiseAbs().maxCoeff() > 0 && k < 100000; ++k) {
    for (Eigen::Index i = 0; i < q.size(); ++i) {
      const double step = a[i] * o.dt;
      const double next =
        std::abs(qd[i]) <= step ? 0.0 : qd[i] - std::copysign(step, qd[i]);
      q[i] += 0.5 * (qd[i] + next) * o.dt;
      qd[i] = next;
    }
    out.t.push_back(k * o.dt);
    out.q.push_back(q);
    out.qd.push_back(qd);
  }
  out.duration_s = out.t.back();
  out.limited_by = "emergency stop";
  return out;
}

trajectory_check::trajectory_check(posture_limits lim, Eigen::VectorXd start,
                                   double tolerance, double period_s,
                                   double max_duration_s)
  : lim_(std::move(lim))
  , start_(std::move(start))
  , tol_(tolerance)
  , period_(period_s)
  , max_t_(max_duration_s) {}

void trajectory_check::add(double t, const Eigen::VectorXd& q) {
  const int k = k_ + 1;
  const auto n = lim_.lower.size();
  auto fail = [&](const std::string& what) {
    throw posture_error("point " + std::to_string(k) + ": " + what);
  };
  auto num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return std::string{b};
  };
  if (q.size() != n)
    fail("has " + std::to_string(q.size()) + " joint values, the robot has "
         + std::to_string(n));
  if (!std::isfinite(t))
    fail("time " + num(t) + " is not a finite number");
  if (t < 0 || t > max_t_)
    fail("time " + num(t) + " s is outside 0-" + num(max_t_) + " s");
  if (k > 1 && !(t > t_prev_))
    fail("time " + num(t) + " s does not come after point "
         + std::to_string(k - 1) + "'s " + num(t_prev_) + " s");
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& name = lim_.names[static_cast<std::size_t>(i)];
    if (!std::isfinite(q[i]))
      fail(name + " value " + num(q[i]) + " is not a finite number");
    if (q[i] < lim_.lower[i] || q[i] > lim_.upper[i])
      fail(name + " at " + num(q[i]) + " rad is outside its limits ["
           + num(lim_.lower[i]) + ", " + num(lim_.upper[i]) + "] rad");
  }
  const double slack = 1 + tol_;
  if (k == 1) {
    for (Eigen::Index i = 0; i < n; ++i)
      if (std::abs(q[i] - start_[i]) > lim_.velocity[i] * period_ * slack)
        fail("the trajectory starts " + num(q[i] - start_[i]) + " rad from "
             + lim_.names[static_cast<std::size_t>(i)]
             + "'s position: it must start where the arm is");
  } else {
    const double dt = t - t_prev_;
    const Eigen::VectorXd v = (q - q_prev_) / dt;
    for (Eigen::Index i = 0; i < n; ++i)
      if (std::abs(v[i]) > lim_.velocity[i] * slack)
        fail(lim_.names[static_cast<std::size_t>(i)] + " velocity " + num(v[i])
             + " rad/s over its limit " + num(lim_.velocity[i]) + " rad/s");
    if (k > 2) {
      const Eigen::VectorXd a = (v - v_prev_) / (0.5 * (t - t_prev2_));
      for (Eigen::Index i = 0; i < n; ++i)
        if (std::abs(a[i]) > lim_.acceleration[i] * slack)
          fail(lim_.names[static_cast<std::size_t>(i)] + " acceleration "
               + num(a[i]) + " rad/s^2 over its limit "
               + num(lim_.acceleration[i]) + " rad/s^2");
    }
    v_prev_ = v;
  }
  t_prev2_ = t_prev_;
  t_prev_ = t;
  q_prev_ = q;
  k_ = k;
}

} // namespace darwin::io
