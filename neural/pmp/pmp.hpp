#pragma once
/// @file
/// The Passive Motion Paradigm (manual 6.4, docs/body_schema_and_pmp.md): a
/// virtual target moves along a time base generator from the start to the goal
/// (optionally through a via point); a force field pulls the end effector
/// towards it; the Jacobian transpose of the body model turns the force into
/// joint torques; an admittance turns torques into joint motion. A comfort
/// field pulls the joints towards a rest posture inside the task's null space,
/// joint limits are never crossed, and a terminal hold lets the last
/// millimetres settle.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace darwin::neural {

/// The time base generator (terminal attractor): xi(z) = 6z^5 - 15z^4 +
/// 10z^3 with z = (t - t0) / T, and Gamma(t) = xi'(z) / (T (alpha - xi(z)))
/// inside [t0, t0 + T), 0 outside. x' = Gamma (x_T - x) is solved exactly by
/// x(t) = x0 + (x_T - x0) xi(z) / alpha.
struct time_base {
  double t0 = 0;
  double T = 1;
  double alpha = 1.00001;

  static double xi(double z);
  static double dxi(double z);
  double gamma(double t) const;
  /// z of time t, clamped to [0, 1].
  double z(double t) const;
  /// Exact incremental update of x' = Gamma (x_T - x) from t to t + dt:
  /// the fraction of the remaining distance still left after the step.
  double remaining_factor(double t, double dt) const;
};

/// A joint set by the others instead of by the force field (a postural
/// synergy): q[joint] = offset + sum of gain * q[k] over the terms. The PMP
/// differentiates through it (the chain rule on the body model's Jacobian),
/// so the reach stays a relaxation through the learnt network; a mismatch at
/// the start fades out along the time base generator, so the arm does not
/// jump. The "tool down" set of the TX90 family (q4 = 0, q5 = 180 deg - q2 -
/// q3) keeps the flange pointing at the table for grasping and inserting.
struct joint_coupling {
  int joint = -1;
  double offset = 0; ///< rad
  std::vector<std::pair<int, double>> terms;
};

/// Gains and timing of the relaxation (per robot, from config/robots).
struct pmp_params {
  int steps = 1000;           ///< points of the trajectory
  double duration_s = 5;      ///< T of the time base generator
  double k_force = 0.6;       ///< fraction of the task error removed per step
  double damping = 1e-4;      ///< lambda^2 of the task-space stiffness, m^2
  Eigen::VectorXd admittance; ///< per joint, empty: all ones
  double k_comfort = 0.02;    ///< comfort field gain per step (null space)
  int hold_steps = 300;       ///< terminal hold iterations at most
  double hold_tolerance_m = 2e-5; ///< hold stops below this task error
  double success_m = 1e-3;        ///< success threshold (default 1 mm)
  double via_overlap = 0.25;      ///< second TBG starts this fraction early
  int wrist_joint = -1;           ///< joint set by the wrist orientation
  double limit_margin = 1e-3;     ///< rad kept from each joint limit
  /// true: the task-space stiffness adapts to the configuration,
  /// K = k_force (J A J^T + damping I)^-1, so every direction relaxes at the
  /// same rate; false: the original fixed stiffness K = k_fixed I, whose
  /// plain J^T loop lags in badly conditioned directions.
  bool adaptive_stiffness = true;
  double k_fixed = 0.5; ///< fixed stiffness, 1/m^2 units of A
  /// During the trajectory the Jacobian is refreshed every this many steps
  /// (it changes little in 1/1000 of a reach and costs most of a network
  /// evaluation); always every step in the hold.
  int jacobian_every = 4;
  /// The couplings that keep the tool pointing down (empty: this robot
  /// cannot be asked to).
  std::vector<joint_coupling> tool_down;
};

/// Checks couplings against a robot of `dof` joints: joints in range, no
/// coupled joint on the right-hand side of another, none set twice. Returns
/// "" or what is wrong.
std::string check_couplings(const std::vector<joint_coupling>& c, int dof);

/// A reach to solve.
struct pmp_goal_spec {
  Eigen::Vector3d target; ///< model frame, model units (m)
  bool has_via = false;
  Eigen::Vector3d via = Eigen::Vector3d::Zero();
  bool has_wrist = false;
  double wrist = 0;       ///< rad, for params.wrist_joint
  bool tool_down = false; ///< apply params.tool_down
};

struct pmp_result {
  bool success = false;
  Eigen::Vector3d predicted;               ///< the model's final tip position
  double error = 0;                        ///< |predicted - target|
  Eigen::VectorXd q;                       ///< final joints
  std::vector<Eigen::VectorXd> trajectory; ///< one per step, then the final
  int hold_iterations = 0;
  /// With couplings: the largest |q - coupled value| at the end (a coupled
  /// joint held at its range limit breaks its coupling), rad. Success needs
  /// it below 1e-3.
  double coupling_error = 0;
  int broken_coupling = -1; ///< the joint whose coupling broke, or -1
};

/// The body model the PMP runs on: position f(q) and its 3 x n Jacobian.
/// The neural model is the default; the exact URDF model is the benchmark's
/// reference.
class body_model {
public:
  virtual ~body_model() = default;
  virtual int dof() const = 0;
  /// Evaluates f(q) into x and df/dq into J (3 x dof).
  virtual void evaluate(const Eigen::Ref<const Eigen::VectorXd>& q,
                        Eigen::Ref<Eigen::Vector3d> x,
                        Eigen::Ref<Eigen::MatrixXd> J) = 0;
  /// Evaluates f(q) only; the default also computes the Jacobian.
  virtual void position(const Eigen::Ref<const Eigen::VectorXd>& q,
                        Eigen::Ref<Eigen::Vector3d> x);
};

/// Runs the PMP from `q0` on `model`, with joints kept in [lower, upper]
/// (the range where the model is trusted) and the comfort field towards
/// `rest`. Throws std::invalid_argument on size mismatches.
pmp_result run_pmp(body_model& model, const pmp_params& params,
                   const Eigen::Ref<const Eigen::VectorXd>& q0,
                   const Eigen::Ref<const Eigen::VectorXd>& rest,
                   const Eigen::Ref<const Eigen::VectorXd>& lower,
                   const Eigen::Ref<const Eigen::VectorXd>& upper,
                   const pmp_goal_spec& goal, bool keep_trajectory = true);

/// The waypoints of a push (manual 6.4: the stroke runs from OBST to MICG):
/// over the start by `clearance_m`, the start, the end, over the end.
std::vector<Eigen::Vector3d> push_stroke(const Eigen::Vector3d& start,
                                         const Eigen::Vector3d& end,
                                         double clearance_m = 0.06);

/// Reaches `goal` (its target replaced by each waypoint in turn) one after
/// the other from `q0`, joined into one trajectory: the result's q and
/// predicted are the last reach's, its error the largest, success that of
/// all. Stops at the first reach that fails or breaks a coupling; its index
/// goes to `stopped_at` (else -1).
pmp_result run_pmp_through(body_model& model, const pmp_params& params,
                           const Eigen::Ref<const Eigen::VectorXd>& q0,
                           const Eigen::Ref<const Eigen::VectorXd>& rest,
                           const Eigen::Ref<const Eigen::VectorXd>& lower,
                           const Eigen::Ref<const Eigen::VectorXd>& upper,
                           pmp_goal_spec goal,
                           const std::vector<Eigen::Vector3d>& waypoints,
                           int* stopped_at = nullptr);

class mlp;

/// The neural body model: an mlp with 3 outputs.
class mlp_body_model : public body_model {
public:
  explicit mlp_body_model(const mlp& net);
  int dof() const override;
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& q,
                Eigen::Ref<Eigen::Vector3d> x,
                Eigen::Ref<Eigen::MatrixXd> J) override;
  void position(const Eigen::Ref<const Eigen::VectorXd>& q,
                Eigen::Ref<Eigen::Vector3d> x) override;

private:
  const mlp& net_;
  struct impl;
  std::shared_ptr<impl> impl_;
};

} // namespace darwin::neural
