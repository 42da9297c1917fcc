#include "io/robot/grasp_plan.hpp"

#include <cmath>

namespace darwin::io {

std::vector<grasp_step> plan_grasp(const std::string& id,
                                   const Eigen::Vector3d& at_m,
                                   const grasp_options& o,
                                   std::optional<double> yaw_rad) {
  using k = grasp_step::kind;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  std::optional<double> across;
  if (yaw_rad)
    across = *yaw_rad + M_PI / 2;
  return {{k::open, {}, "", {}},
          {k::move, at_m + o.approach_m * up, "over " + id, {}},
          {k::move, at_m, "down to " + id, across},
          {k::close, {}, "empty grasp of " + id, {}},
          {k::move, at_m + o.lift_m * up, "lifting " + id, across},
          {k::check, {}, id + " was lost while lifting", {}}};
}

double closing_yaw(const robot_config& r, const Eigen::VectorXd& q) {
  const Eigen::Vector3d y = r.chain.forward(q).linear().col(1);
  return std::atan2(y.y(), y.x());
}

std::optional<double> wrist_for_closing(const robot_config& r,
                                        const Eigen::VectorXd& q, double yaw) {
  const int w = r.pmp.wrist_joint;
  if (w < 0 || w >= q.size())
    return std::nullopt;
  if (std::abs(r.chain.forward(q).linear().col(2).z()) < 0.95)
    return std::nullopt;
  // The closing yaw moves with the wrist at a slope of +-1.
  Eigen::VectorXd d = q;
  d[w] += 0.1;
  const double now = closing_yaw(r, q);
  const double slope = std::remainder(closing_yaw(r, d) - now, 2 * M_PI) / 0.1;
  const double turn = std::remainder(yaw - now, M_PI) / slope;
  // Within the range the body schema was sampled in (the PMP refuses a
  // wrist angle outside it).
  const double lower = r.sample_lower.size() == q.size()
                         ? r.sample_lower[w]
                         : r.chain.joints()[w].lower;
  const double upper = r.sample_upper.size() == q.size()
                         ? r.sample_upper[w]
                         : r.chain.joints()[w].upper;
  std::optional<double> best;
  for (double t : {turn, turn + M_PI, turn - M_PI}) {
    const double v = q[w] + t;
    if (v < lower || v > upper)
      continue;
    if (!best || std::abs(v - q[w]) < std::abs(*best - q[w]))
      best = v;
  }
  return best;
}

} // namespace darwin::io
