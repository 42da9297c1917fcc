#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include "io/robot/align.hpp"

using namespace darwin;

TEST_CASE("the alignment offset is measured in the hole's plane",
          "[io][align]") {
  // A hole tilted by 10 degrees about x, its entry at (0.7, -0.1, 0.04).
  const Eigen::Vector3d entry{0.7, -0.1, 0.04};
  const Eigen::Vector3d axis =
    Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitX())
    * Eigen::Vector3d::UnitZ();
  // A tip 6 mm up the axis and 2 mm off it, along the plane's x.
  const Eigen::Vector3d tip =
    entry + 0.006 * axis + 0.002 * Eigen::Vector3d::UnitX();
  const auto o = io::measure_alignment(entry, axis, tip);
  CHECK(o.height_m == Approx(0.006));
  CHECK((o.side - Eigen::Vector3d{-0.002, 0, 0}).norm() < 1e-12);
  CHECK(o.side.dot(axis) == Approx(0).margin(1e-12));
  CHECK_FALSE(io::is_aligned(o, 0.006));
  // Within 0.5 mm sideways and 1.5 mm in height: aligned.
  const auto near = io::measure_alignment(
    entry, axis, entry + 0.007 * axis + 0.0004 * Eigen::Vector3d::UnitX());
  CHECK(io::is_aligned(near, 0.006));
  CHECK_FALSE(io::is_aligned(near, 0.002)); // 5 mm too high for release
}

TEST_CASE("the next tool goal puts the tip on the axis at the wanted height",
          "[io][align]") {
  const Eigen::Vector3d entry{0.65, 0.05, 0.04};
  const Eigen::Vector3d axis =
    Eigen::AngleAxisd(4 * M_PI / 180, Eigen::Vector3d{1, 1, 0}.normalized())
    * Eigen::Vector3d::UnitZ();
  // A rigid grasp: the tip sits a fixed offset from the tool point.
  const Eigen::Vector3d grasp{0.0011, -0.0007, -0.012};
  Eigen::Vector3d tcp{0.655, 0.047, 0.07};
  for (double wanted : {0.006, 0.002}) {
    const auto o = io::measure_alignment(entry, axis, tcp + grasp);
    tcp = io::next_tool_goal(tcp, o, axis, wanted);
    const auto after = io::measure_alignment(entry, axis, tcp + grasp);
    CHECK(after.side.norm() < 1e-12);
    CHECK(after.height_m == Approx(wanted));
    CHECK(io::is_aligned(after, wanted));
  }
}
