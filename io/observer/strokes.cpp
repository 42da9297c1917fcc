#include "io/observer/strokes.hpp"

#include <algorithm>
#include <cmath>

namespace darwin::io::observer {

std::optional<stroke> push_stroke(const seen_object& o,
                                  const goal_options& opt) {
  Eigen::Vector3d d = opt.push_direction;
  const Eigen::Vector2d at = o.at_m.head<2>();
  if (opt.reach_min_m != opt.reach_max_m
      && ((at.array() < opt.reach_min_m.array()).any()
          || (at.array() > opt.reach_max_m.array()).any())) {
    const Eigen::Vector2d to_centre =
      0.5 * (opt.reach_min_m + opt.reach_max_m) - at;
    d = Eigen::Vector3d(to_centre.x(), to_centre.y(), 0);
  }
  d.z() = 0;
  if (d.norm() < 1e-9)
    return std::nullopt;
  d.normalize();
  double behind = opt.push_behind_m, height = opt.push_height_m;
  if ((o.size_m.array() > 0).all()) {
    // Half the footprint's extent along d, and the clearance.
    const double cy = std::cos(o.yaw_rad), sy = std::sin(o.yaw_rad);
    const double along_x = cy * d.x() + sy * d.y(),
                 along_y = -sy * d.x() + cy * d.y();
    behind =
      0.5
        * (o.size_m.x() * std::abs(along_x) + o.size_m.y() * std::abs(along_y))
      + opt.push_clearance_m;
    height = std::max(opt.push_height_m, o.size_m.z() - opt.push_below_top_m);
  }
  stroke s;
  s.from_m = o.at_m - behind * d + Eigen::Vector3d(0, 0, height);
  s.to_m = s.from_m + opt.push_m * d;
  return s;
}

Eigen::Vector3d place_beside(const seen_object& o, const seen_object& t,
                             const goal_options& opt) {
  Eigen::Vector3d towards = o.at_m - t.at_m;
  towards.z() = 0;
  if (towards.norm() < 1e-9)
    towards = Eigen::Vector3d::UnitX();
  // Clear of both footprints (their half diagonals) whichever way it goes.
  const double clear = 0.5 * t.size_m.head<2>().norm()
                       + 0.5 * o.size_m.head<2>().norm()
                       + opt.place_clearance_m;
  return t.at_m
         + std::max(opt.place_from_target_m, clear) * towards.normalized();
}

} // namespace darwin::io::observer
