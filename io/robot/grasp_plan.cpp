#include "io/robot/grasp_plan.hpp"

namespace darwin::io {

std::vector<grasp_step> plan_grasp(const std::string& id,
                                   const Eigen::Vector3d& at_m,
                                   const grasp_options& o) {
  using k = grasp_step::kind;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  return {{k::open, {}, ""},
          {k::move, at_m + o.approach_m * up, "over " + id},
          {k::move, at_m, "down to " + id},
          {k::close, {}, "empty grasp of " + id},
          {k::move, at_m + o.lift_m * up, "lifting " + id},
          {k::check, {}, id + " was lost while lifting"}};
}

} // namespace darwin::io
