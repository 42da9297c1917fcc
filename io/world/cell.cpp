#include "io/world/cell.hpp"

#include <limits>

#include "io/robot/posture.hpp"

namespace darwin::io {

Eigen::VectorXd cell::run(const timed_trajectory& tr, double* max_track_rad) {
  begin(tr);
  advance(std::numeric_limits<double>::infinity());
  if (max_track_rad != nullptr)
    *max_track_rad = max_tracking_rad();
  return joints();
}

const std::vector<std::pair<cell_engine, const char*>>& choices(cell_engine) {
  static const std::vector<std::pair<cell_engine, const char*>> c = {
    {cell_engine::kinematic, "kinematic"}, {cell_engine::mujoco, "mujoco"}};
  return c;
}

const char* name_of(cell_engine e) noexcept {
  return e == cell_engine::mujoco ? "mujoco" : "kinematic";
}

} // namespace darwin::io
