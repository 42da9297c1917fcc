#pragma once
/// @file
/// Learning a "tool down" postural synergy from the robot's own reaches
/// (docs/body_schema_and_pmp.md, "Tool-down synergies"): linear couplings
/// q[j] = offset + sum gain * q[k] of some joints (a wrist) on the others
/// that keep one axis of the tool vertical wherever the PMP reaches in the
/// task workspace. The TX90 family has an exact one written by hand
/// (q5 = 180 deg - q2 - q3); an arm like the iCub's, whose forearm turns
/// with the shoulder, gets one fitted here. The fit alternates reaches
/// through the given body model (the learnt network in `darwin body-schema
/// synergy`) with the wrist angles that would make the axis vertical at the
/// reached posture (Gauss-Newton on the URDF's orientation, the way the
/// forward model learns positions from the URDF), then a ridge regression
/// of those angles on the other joints. No CAF.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/robot/robot_config.hpp"
#include "neural/pmp/pmp.hpp"

namespace darwin::io {

struct synergy_options {
  /// The coupled joints (0-based); empty: the last three (a wrist).
  std::vector<int> joints;
  /// The axis the tool keeps, in the base frame.
  Eigen::Vector3d world_axis = Eigen::Vector3d::UnitZ();
  int grid = 5;        ///< targets per side of the task box (grid^3)
  int rounds = 6;      ///< reach / solve / regress rounds
  double ridge = 1e-2; ///< lambda on the gains (rad^2 per sample set)
};

/// How well a synergy keeps the axis over the grid: the tilt of the tool's
/// axis from `world_axis` at the postures the PMP reached (URDF), and how
/// many of the grid's targets it reached without breaking a coupling.
struct synergy_quality {
  int targets = 0;
  int reached = 0;
  double median_deg = 0, p95_deg = 0, max_deg = 0;
};

struct synergy_fit {
  std::vector<neural::joint_coupling> couplings;
  /// The tool's axis in the tip frame: the one vertical at the reach to the
  /// centre of the task box from the rest posture, without couplings.
  Eigen::Vector3d tool_axis = Eigen::Vector3d::UnitZ();
  synergy_quality before;              ///< no couplings
  std::vector<synergy_quality> rounds; ///< after each round's fit
  int best_round = -1;                 ///< the couplings kept
};

/// Fits the couplings for `robot` with reaches on `model`. Throws
/// std::invalid_argument for joints out of range or a grid below 2, and
/// std::runtime_error when no reach gives a posture to fit.
synergy_fit fit_tool_synergy(const robot_config& robot,
                             neural::body_model& model,
                             const synergy_options& opt = {});

/// The tool's axis (tip frame) a fit keeps along `world_axis`: the one
/// along it at the uncoupled reach from the rest posture to the centre of
/// the task box.
Eigen::Vector3d reference_tool_axis(
  const robot_config& robot, neural::body_model& model,
  const Eigen::Vector3d& world_axis = Eigen::Vector3d::UnitZ());

/// The quality of `couplings` (empty: none) for `tool_axis` on the grid.
synergy_quality
measure_tool_synergy(const robot_config& robot, neural::body_model& model,
                     const std::vector<neural::joint_coupling>& couplings,
                     const Eigen::Vector3d& tool_axis,
                     const synergy_options& opt = {});

/// The couplings as robot.json's "tool_down" array (joint names, offset in
/// degrees, gains).
std::string couplings_json(const robot_config& robot,
                           const std::vector<neural::joint_coupling>& c);

/// The exact kinematics as a PMP body model (the reference the benchmarks
/// and tests compare the network with).
class urdf_body_model : public neural::body_model {
public:
  explicit urdf_body_model(const serial_chain& c)
    : chain_(c) {}
  int dof() const override { return static_cast<int>(chain_.dof()); }
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& q,
                Eigen::Ref<Eigen::Vector3d> x,
                Eigen::Ref<Eigen::MatrixXd> J) override;

private:
  const serial_chain& chain_;
};

} // namespace darwin::io
