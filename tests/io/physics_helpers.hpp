#pragma once
// Test-only helpers for the physics cell (tests/io/physics_test.cpp,
// tests/bench/bench_physics.cpp): a tool-down solver on the URDF (the
// product moves the arm through the PMP) and smooth joint moves.

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "io/robot/posture.hpp"
#include "io/world/cell.hpp"
#include "io/world/world.hpp"

namespace darwin::test::physics {

// The couplings' joints follow their free joints.
inline Eigen::VectorXd coupled(const io::robot_config& r, Eigen::VectorXd q) {
  for (const auto& c : r.pmp.tool_down) {
    double v = c.offset;
    for (const auto& [j, g] : c.terms)
      v += g * q[j];
    q[c.joint] = v;
  }
  return q;
}

// The direction the fingers close along (the flange's y) in the base
// frame's xy plane, rad.
inline double closing_angle(const io::robot_config& r,
                            const Eigen::VectorXd& q) {
  const Eigen::Vector3d y = r.chain.forward(q).linear().col(1);
  return std::atan2(y.y(), y.x());
}

// A tool-down posture putting the tool point at `p` (Gauss-Newton on the
// URDF with a numeric Jacobian over the free joints), the fingers closing
// along `closing` (mod pi) by the wrist joint.
inline Eigen::VectorXd tool_down_at(const io::cell& w, const Eigen::Vector3d& p,
                                    Eigen::VectorXd q, double closing) {
  const auto& r = w.robot();
  const double L = w.hand().finger_length_m;
  auto tool = [&](const Eigen::VectorXd& x) {
    const Eigen::Isometry3d f = r.chain.forward(coupled(r, x));
    return Eigen::Vector3d(f.translation() + L * f.linear().col(2));
  };
  std::vector<int> free;
  for (int j = 0; j < q.size(); ++j) {
    bool c = false;
    for (const auto& k : r.pmp.tool_down)
      c = c || k.joint == j;
    if (!c && j != r.pmp.wrist_joint)
      free.push_back(j);
  }
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector3d e = p - tool(q);
    if (e.norm() < 1e-9)
      break;
    Eigen::MatrixXd J(3, static_cast<Eigen::Index>(free.size()));
    for (std::size_t k = 0; k < free.size(); ++k) {
      Eigen::VectorXd d = q;
      d[free[k]] += 1e-6;
      J.col(static_cast<Eigen::Index>(k)) = (tool(d) - tool(q)) / 1e-6;
    }
    const Eigen::VectorXd dq = J.completeOrthogonalDecomposition().solve(e);
    for (std::size_t k = 0; k < free.size(); ++k)
      q[free[k]] += dq[static_cast<Eigen::Index>(k)];
  }
  q = coupled(r, q);
  const int wj = r.pmp.wrist_joint;
  for (int it = 0; it < 3 && wj >= 0; ++it) {
    Eigen::VectorXd d = q;
    d[wj] += 0.1;
    const double a0 = closing_angle(r, q);
    const double slope =
      std::remainder(closing_angle(r, d) - a0, 2 * M_PI) / 0.1;
    // The gripper is symmetric: the nearest of the two turns.
    const double turn = std::remainder(closing - a0, M_PI);
    q[wj] += turn / slope;
  }
  return q;
}

// A straight joint-space move of `seconds`, 100 points.
inline io::timed_trajectory move(const Eigen::VectorXd& from,
                                 const Eigen::VectorXd& to, double seconds) {
  io::timed_trajectory tr;
  for (int k = 0; k <= 100; ++k) {
    const double s = k / 100.0;
    // Smooth in time: zero velocity at both ends.
    const double a = s * s * (3 - 2 * s);
    tr.t.push_back(s * seconds);
    tr.q.push_back(from + a * (to - from));
    tr.qd.push_back((to - from) * (6 * s * (1 - s)) / seconds);
  }
  tr.duration_s = seconds;
  return tr;
}

inline void go(io::cell& c, const Eigen::Vector3d& p, double closing,
               double seconds = 1.0) {
  const Eigen::VectorXd q0 = c.joints();
  c.run(move(q0, tool_down_at(c, p, q0, closing), seconds), nullptr);
}

inline double yaw_of(const Eigen::Isometry3d& x) {
  return std::atan2(x.linear()(1, 0), x.linear()(0, 0));
}

inline Eigen::Vector3d grasp_point(const io::cell& c, const std::string& id) {
  const auto& o = c.object(id);
  return o.pose * c.model(o.kind).grasp;
}

// Down to `id`'s grasp point, the fingers turned across its thin side (its
// y), from 6 cm above; returns that closing yaw. The fingers stay open.
inline double down_across(io::cell& c, const std::string& id) {
  const Eigen::Vector3d g = grasp_point(c, id);
  const double across = yaw_of(c.object(id).pose) + M_PI / 2;
  go(c, g + Eigen::Vector3d{0, 0, 0.06}, across);
  go(c, g, across, 0.6);
  return across;
}

} // namespace darwin::test::physics
