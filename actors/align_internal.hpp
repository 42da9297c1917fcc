#pragma once
/// @file
/// align's state and its closed loop (actors/align_loop.cpp: move, measure,
/// correct, descend, release), shared with the service's handlers
/// (actors/align.cpp). Only those two files include it.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "actors/acting_common.hpp"
#include "actors/supervisor.hpp"

namespace darwin::align_internal {

using namespace acting;

struct align_params {
  double hover_m = 0.006; ///< fuse tip above the entry while aligning
  /// The fuse tip's height over the entry when released: in the cavity, so
  /// the hole holds it up (released above it, a fuse 0.6 mm off toppled
  /// over the rim in the physics cell).
  double release_m = -0.005;
  double aligned_m = 0.0005; ///< sideways offset (vision) counted aligned
  int max_iterations = 8;
  int held_frames = 3; ///< frames the held part's tip is measured in
};

using align_promise = joined_promise<align_report>;

struct align_state {
  service_info info;
  std::shared_ptr<const cell_bundle> bundle;
  align_params params;
  /// The alignment in progress ("OBJECT TARGET" and its callers), if any:
  /// the same request again joins it.
  std::string running_key;
  std::optional<align_promise> running;
  /// The last alignment that inserted its object, and its report: asked
  /// again while the gripper holds nothing, it is answered with that (a
  /// retry of an insertion that ended unseen).
  std::string inserted_key;
  align_report inserted;
};

using align_impl = traced_actor<align_state, align_actor::base>;

/// One alignment in progress.
struct align_job {
  align_promise rp;
  std::string object, target;
  std::string target_kind, object_kind;
  Eigen::Isometry3d target_pose = Eigen::Isometry3d::Identity();
  /// The OPC's target pose is a whole-face one: kept over the partial
  /// sightings of a target the arm hides in part.
  bool target_whole = false;
  int hole = -1;
  Eigen::Vector3d tcp = Eigen::Vector3d::Zero(); ///< forward model, now
  std::vector<double> joints;                    ///< the last reach's
  /// The fingers' closing yaw that lays the held part along the target's x
  /// (its holes' long side), as it was grasped across.
  double closing_yaw = 0;
  double tip_below_tcp = 0; ///< the held object's grasp height
  double grip_width_m = 0;  ///< the fingers' opening on it
  bool descended = false;
  align_report report;
};

using job_ptr = std::shared_ptr<align_job>;

// Measures the held object against its target through vision, then
// corrects, descends or releases; delivers the report on j->rp.
void align_measure(align_impl* self, const node_context_ptr& ctx, job_ptr j);
// Executes a correction of the tool point and measures again.
void align_move(align_impl* self, const node_context_ptr& ctx, job_ptr j,
                const Eigen::Vector3d& tcp);

} // namespace darwin::align_internal
