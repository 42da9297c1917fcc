#include "io/robot/align.hpp"

#include <cmath>

namespace darwin::io {

align_offset measure_alignment(const Eigen::Vector3d& entry,
                               const Eigen::Vector3d& axis,
                               const Eigen::Vector3d& tip) {
  const Eigen::Vector3d d = entry - tip;
  align_offset o;
  o.height_m = -d.dot(axis);
  o.side = d + o.height_m * axis;
  return o;
}

bool is_aligned(const align_offset& o, double wanted_height_m,
                const align_tolerance& t) {
  return o.side.norm() <= t.sideways_m
         && std::abs(o.height_m - wanted_height_m) <= t.height_m;
}

Eigen::Vector3d next_tool_goal(const Eigen::Vector3d& tcp,
                               const align_offset& o,
                               const Eigen::Vector3d& axis, double height_m) {
  return tcp + o.side + (height_m - o.height_m) * axis;
}

} // namespace darwin::io
