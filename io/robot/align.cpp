#include "io/robot/align.hpp"

#include <cmath>
#include <stdexcept>

#include "io/text/numbers.hpp"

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

std::string kind_of(const std::string& id) {
  return id.substr(0, id.find('#'));
}

align_target parse_align_target(const std::string& spec, int max_hole) {
  align_target t;
  const auto slash = spec.find('/');
  t.id = spec.substr(0, slash);
  t.kind = kind_of(t.id);
  if (t.id.empty() || t.kind.empty())
    throw std::invalid_argument("align target " + quoted(spec)
                                + " names no object (e.g. stan#1 or "
                                  "stan#1/0)");
  if (slash != std::string::npos)
    t.hole = static_cast<int>(
      parse_integer(spec.substr(slash + 1),
                    "the hole after / in " + quoted(spec), 0, max_hole));
  return t;
}

std::vector<bool> free_holes(const std::vector<Eigen::Vector3d>& entries,
                             const std::vector<Eigen::Vector3d>& others) {
  std::vector<bool> out(entries.size(), true);
  for (std::size_t k = 0; k < entries.size(); ++k)
    for (const auto& o : others)
      if (o.z() < entries[k].z() + 0.005
          && (o.head<2>() - entries[k].head<2>()).norm() < 0.004)
        out[k] = false;
  return out;
}

} // namespace darwin::io
