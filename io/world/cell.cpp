#include "io/world/cell.hpp"

namespace darwin::io {

const std::vector<std::pair<cell_engine, const char*>>& choices(cell_engine) {
  static const std::vector<std::pair<cell_engine, const char*>> c = {
    {cell_engine::kinematic, "kinematic"}, {cell_engine::mujoco, "mujoco"}};
  return c;
}

const char* name_of(cell_engine e) noexcept {
  return e == cell_engine::mujoco ? "mujoco" : "kinematic";
}

} // namespace darwin::io
