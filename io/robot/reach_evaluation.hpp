#pragma once
/// @file
/// How good a robot's PMP really is: seeded reaches through a body model
/// (the learnt network, or the URDF's for reference) judged on the URDF's
/// true kinematics - the share within 1 mm of the target, the true error,
/// the joints in their URDF limits, the time per reach - and a picture of
/// the true error over the workspace. `darwin pmp evaluate` and bench_pmp
/// run the same code.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/robot/robot_config.hpp"
#include "neural/pmp/pmp.hpp"

namespace darwin::io {

/// `n` targets in the task workspace: the URDF tips of seeded random
/// configurations inside the sample ranges (so each is reachable with the
/// joints in range).
std::vector<Eigen::Vector3d> reach_targets(const robot_config& robot, int n,
                                           uint64_t seed);

struct reach_outcome {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  bool model_success = false; ///< the PMP's own verdict (the model's frame)
  double true_error_m = 0;    ///< |URDF position of the final joints - target|
  bool in_limits = false;     ///< every final joint inside its URDF limits
  double seconds = 0;         ///< wall time of the reach
};

/// Reaches every target from the rest posture through `model` with the
/// robot's PMP parameters (one thread), judged on the URDF.
std::vector<reach_outcome> run_reaches(const robot_config& robot,
                                       neural::body_model& model,
                                       const std::vector<Eigen::Vector3d>& t);

struct reach_summary {
  std::size_t reaches = 0;
  double model_success_pct = 0; ///< the PMP said success
  double within_1mm_pct = 0;    ///< true error < 1 mm
  double in_limits_pct = 0;
  double good_pct = 0; ///< within 1 mm and in limits
  double mean_mm = 0, p95_mm = 0, max_mm = 0;
  double median_ms = 0, p95_ms = 0;
  /// Reaches the PMP called a success that missed by 1 mm or more.
  std::size_t false_successes = 0;
};

reach_summary summarise(const std::vector<reach_outcome>& outcomes);

/// A PNG: the task workspace from above (x-y), each reach a dot coloured
/// by its true error (0 to 2 mm and beyond), misses ringed. Returns false
/// if OpenCV cannot write `path`.
bool plot_reach_errors(const robot_config& robot,
                       const std::vector<reach_outcome>& outcomes,
                       const std::string& path);

} // namespace darwin::io
