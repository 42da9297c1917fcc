#pragma once
/// @file
/// The geometry of the closed-loop alignment (manual 7.3.2, docs/acting.md):
/// from what vision sees (a hole's entry and axis, the held fuse's tip) and
/// where the forward model says the tool point is, the offset to correct
/// and the next tool goal. No CAF, no vision, no robot: the align service
/// runs this in its loop.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace darwin::io {

/// The held object's tip against a hole, as vision measured both.
struct align_offset {
  Eigen::Vector3d side = Eigen::Vector3d::Zero(); ///< tip -> axis, in the
                                                  ///< hole's plane, m
  double height_m = 0; ///< tip above the entry, along the hole's axis
};

struct align_tolerance {
  double sideways_m = 0.0005; ///< |side| counted aligned
  double height_m = 0.0015;   ///< |height - wanted| counted aligned
};

/// The offset of `tip` from the hole whose entry and (unit, outward) axis
/// are given.
align_offset measure_alignment(const Eigen::Vector3d& entry,
                               const Eigen::Vector3d& axis,
                               const Eigen::Vector3d& tip);

/// Aligned at the wanted height above the entry.
bool is_aligned(const align_offset& o, double wanted_height_m,
                const align_tolerance& t = {});

/// The next tool goal: the tool point the forward model reports, moved by
/// the measured offset so the tip ends on the axis, `height_m` above the
/// entry. With an exact model and a rigid grasp the next measurement is
/// zero sideways at that height.
Eigen::Vector3d next_tool_goal(const Eigen::Vector3d& tcp,
                               const align_offset& o,
                               const Eigen::Vector3d& axis, double height_m);

/// What an `insert OBJECT TARGET` names as its target: "stan#1" (the first
/// free hole) or "stan#1/2" (hole 2, counted from 0).
struct align_target {
  std::string id;   ///< "stan#1"
  std::string kind; ///< "stan"
  int hole = -1;    ///< -1: the first free one
};

/// Reads a target spec; throws std::invalid_argument naming the spec when
/// the id is empty or the hole is not an integer from 0 to `max_hole`.
align_target parse_align_target(const std::string& spec, int max_hole = 999);

/// The kind of an object id: "fuse" of "fuse#1" (the id itself without #).
std::string kind_of(const std::string& id);

/// Which of a target's holes are free: hole k is taken when one of
/// `others` (positions of the other objects seen, world frame) sits on its
/// entry: within 4 mm sideways and no higher than 5 mm above it.
std::vector<bool> free_holes(const std::vector<Eigen::Vector3d>& entries,
                             const std::vector<Eigen::Vector3d>& others);

} // namespace darwin::io
