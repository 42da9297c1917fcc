#include "neural/pmp/pmp.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

#include "neural/mlp/mlp.hpp"

namespace darwin::neural {

// -- time base generator
// --------------------------------------------------------

double time_base::xi(double z) {
  z = std::clamp(z, 0.0, 1.0);
  return z * z * z * (10.0 + z * (-15.0 + 6.0 * z));
}

double time_base::dxi(double z) {
  if (z <= 0.0 || z >= 1.0)
    return 0.0;
  return 30.0 * z * z * (1.0 - z) * (1.0 - z);
}

double time_base::z(double t) const {
  return std::clamp((t - t0) / T, 0.0, 1.0);
}

double time_base::gamma(double t) const {
  if (t < t0 || t >= t0 + T)
    return 0.0;
  double zz = (t - t0) / T;
  return dxi(zz) / (T * (alpha - xi(zz)));
}

double time_base::remaining_factor(double t, double dt) const {
  // x_T - x(t) = (x_T - x0) (alpha - xi(z(t))) / alpha up to the window.
  double before = alpha - xi(z(t));
  double after = alpha - xi(z(t + dt));
  return after / before;
}

// -- relaxation
// -------------------------------------------------------------------

namespace {

struct relaxer {
  body_model& model;
  const pmp_params& p;
  Eigen::VectorXd lo, hi, rest, A;
  int n;
  Eigen::VectorXd q, dq, c, A_active, tmp;
  Eigen::Vector3d x;
  Eigen::MatrixXd J, JA;
  Eigen::Matrix3d M;
  double comfort = 1.0; ///< scale of the comfort field (0 in the hold)
  const std::vector<joint_coupling>* couplings = nullptr;
  std::vector<double> mismatch; ///< per coupling, at the start
  double blend = 1.0;           ///< share of the start mismatch still kept

  double coupled(const joint_coupling& c) const {
    double v = c.offset;
    for (auto [k, a] : c.terms)
      v += a * q[k];
    return v;
  }

  void start_couplings() {
    if (couplings == nullptr)
      return;
    for (const auto& c : *couplings) {
      mismatch.push_back(q[c.joint] - coupled(c));
      A[c.joint] = 0; // moved by the coupling only
    }
  }

  void couple() {
    if (couplings == nullptr)
      return;
    for (std::size_t i = 0; i < couplings->size(); ++i) {
      const auto& c = (*couplings)[i];
      q[c.joint] =
        std::clamp(coupled(c) + blend * mismatch[i], lo[c.joint], hi[c.joint]);
    }
  }

  // The Jacobian of x(q(u)) with the coupled joints expressed through the
  // free ones.
  void chain_rule() {
    if (couplings == nullptr)
      return;
    for (const auto& c : *couplings) {
      for (auto [k, a] : c.terms)
        J.col(k) += a * J.col(c.joint);
      J.col(c.joint).setZero();
    }
  }

  relaxer(body_model& m, const pmp_params& params, int dof)
    : model(m)
    , p(params)
    , n(dof)
    , J(3, dof)
    , JA(3, dof) {}

  int jacobian_every = 1;
  int since_jacobian = 0;

  void evaluate() {
    if (++since_jacobian >= jacobian_every) {
      model.evaluate(q, x, J);
      chain_rule();
      since_jacobian = 0;
    } else {
      model.position(q, x);
    }
  }

  // One iteration towards the virtual target xd.
  void step(const Eigen::Vector3d& xd) {
    Eigen::Vector3d e = xd - x;
    A_active = A;
    for (int pass = 0; pass < 2; ++pass) {
      JA = J * A_active.asDiagonal();
      M = JA * J.transpose();
      M.diagonal().array() += p.damping;
      Eigen::LDLT<Eigen::Matrix3d> solver{M};
      Eigen::Vector3d F = p.adaptive_stiffness
                            ? Eigen::Vector3d{p.k_force * solver.solve(e)}
                            : Eigen::Vector3d{p.k_fixed * e};
      dq.noalias() = JA.transpose() * F; // A J^T F
      // Comfort field in the null space of the task: it never pulls the
      // end effector off its target.
      c = comfort * p.k_comfort * (rest - q);
      c.array() *= A_active.array(); // A c
      Eigen::Vector3d Jc = J * c;
      Eigen::Vector3d back = solver.solve(Jc);
      dq += c;
      dq.noalias() -= JA.transpose() * back;
      // Joints that would cross a limit stop there and take no part in
      // the next pass: the others take over the task.
      bool locked = false;
      for (int i = 0; i < n; ++i) {
        if (A_active[i] == 0)
          continue;
        double v = q[i] + dq[i];
        if (v < lo[i] || v > hi[i]) {
          A_active[i] = 0;
          locked = true;
        }
      }
      if (!locked)
        break;
    }
    q += dq;
    q = q.cwiseMax(lo).cwiseMin(hi);
    couple();
    evaluate();
  }
};

} // namespace

pmp_result run_pmp(body_model& model, const pmp_params& params,
                   const Eigen::Ref<const Eigen::VectorXd>& q0,
                   const Eigen::Ref<const Eigen::VectorXd>& rest,
                   const Eigen::Ref<const Eigen::VectorXd>& lower,
                   const Eigen::Ref<const Eigen::VectorXd>& upper,
                   const pmp_goal_spec& goal, bool keep_trajectory) {
  const int n = model.dof();
  if (q0.size() != n || rest.size() != n || lower.size() != n
      || upper.size() != n)
    throw std::invalid_argument("run_pmp: joint vectors must have "
                                + std::to_string(n) + " entries");
  if (params.steps < 1 || !(params.duration_s > 0))
    throw std::invalid_argument("run_pmp: steps and duration must be > 0");
  if (params.admittance.size() != 0 && params.admittance.size() != n)
    throw std::invalid_argument("run_pmp: admittance must have "
                                + std::to_string(n) + " entries");
  relaxer r{model, params, n};
  r.lo = lower.array() + params.limit_margin;
  r.hi = upper.array() - params.limit_margin;
  if ((r.lo.array() > r.hi.array()).any())
    throw std::invalid_argument("run_pmp: joint range narrower than margin");
  r.rest = rest.cwiseMax(r.lo).cwiseMin(r.hi);
  double wrist0 = 0, wrist_goal = 0;
  // A tool-down reach without a wrist goal keeps the wrist where it is (it
  // turns the tool about its own axis only: the comfort field would turn
  // it back to rest for nothing, and slowly).
  const bool drive_wrist =
    goal.has_wrist
    || (goal.tool_down && params.wrist_joint >= 0 && params.wrist_joint < n);
  if (goal.has_wrist && (params.wrist_joint < 0 || params.wrist_joint >= n))
    throw std::invalid_argument("run_pmp: this robot has no wrist joint "
                                "configured for the wrist orientation");
  if (drive_wrist) {
    wrist0 = std::clamp(q0[params.wrist_joint], r.lo[params.wrist_joint],
                        r.hi[params.wrist_joint]);
    wrist_goal = goal.has_wrist
                   ? std::clamp(goal.wrist, r.lo[params.wrist_joint],
                                r.hi[params.wrist_joint])
                   : wrist0;
    r.rest[params.wrist_joint] = wrist_goal;
  }
  r.A = params.admittance.size() == n ? params.admittance
                                      : Eigen::VectorXd::Ones(n);
  // A driven wrist follows its goal, not the task.
  if (drive_wrist)
    r.A[params.wrist_joint] = 0;
  r.q = q0.cwiseMax(r.lo).cwiseMin(r.hi);
  if (goal.tool_down) {
    if (params.tool_down.empty())
      throw std::invalid_argument("run_pmp: this robot has no tool-down "
                                  "coupling configured");
    auto why = check_couplings(params.tool_down, n);
    if (!why.empty())
      throw std::invalid_argument("run_pmp: tool_down: " + why);
    r.couplings = &params.tool_down;
    r.start_couplings();
  }
  r.evaluate();
  r.jacobian_every = std::max(1, params.jacobian_every);

  pmp_result res;
  if (keep_trajectory)
    res.trajectory.reserve(static_cast<std::size_t>(params.steps) + 1);
  const double T = params.duration_s;
  const double dt = T / params.steps;
  Eigen::Vector3d xv = r.x;
  time_base tbg{0.0, T};
  time_base tbg1, tbg2;
  if (goal.has_via) {
    double half = 0.5 * T;
    double ov = std::clamp(params.via_overlap, 0.0, 0.9);
    tbg1 = {0.0, half * (1.0 + ov)};
    tbg2 = {half * (1.0 - ov), T - half * (1.0 - ov)};
  }
  for (int k = 0; k < params.steps; ++k) {
    double t = k * dt;
    if (!goal.has_via) {
      xv = goal.target - (goal.target - xv) * tbg.remaining_factor(t, dt);
    } else {
      // Two overlapping generators (manual eq. 1): Euler, each pull capped
      // at the remaining distance.
      double g1 = std::min(1.0, tbg1.gamma(t) * dt);
      double g2 = std::min(1.0, tbg2.gamma(t) * dt);
      xv += g1 * (goal.via - xv) + g2 * (goal.target - xv);
      if (k + 1 == params.steps)
        xv = goal.target;
    }
    r.blend = 1.0 - time_base::xi(tbg.z(t + dt));
    // The wrist turns along the time base, smoothly (the task leaves it
    // alone): pulled by the comfort field it would turn fastest in the
    // first steps, and posture control would slow the whole motion to that
    // rate.
    if (drive_wrist)
      r.q[params.wrist_joint] =
        wrist0 + (wrist_goal - wrist0) * time_base::xi(tbg.z(t + dt));
    r.step(xv);
    if (keep_trajectory)
      res.trajectory.push_back(r.q);
  }
  // The hold settles the last millimetres on the task alone: with damping,
  // the comfort field leaks a little into badly conditioned directions.
  r.comfort = 0.0;
  r.blend = 0.0;
  r.jacobian_every = 1;
  r.since_jacobian = 0;
  if (params.jacobian_every > 1)
    r.evaluate(); // a fresh Jacobian for the hold
  for (; res.hold_iterations < params.hold_steps; ++res.hold_iterations) {
    if ((goal.target - r.x).norm() < params.hold_tolerance_m)
      break;
    r.step(goal.target);
  }
  if (keep_trajectory)
    res.trajectory.push_back(r.q);
  res.q = r.q;
  res.predicted = r.x;
  res.error = (goal.target - r.x).norm();
  res.success = res.error < params.success_m;
  if (r.couplings != nullptr) {
    for (const auto& c : *r.couplings) {
      const double e = std::abs(r.q[c.joint] - r.coupled(c));
      if (e > res.coupling_error) {
        res.coupling_error = e;
        res.broken_coupling = e > 1e-3 ? c.joint : res.broken_coupling;
      }
    }
    res.success = res.success && res.coupling_error < 1e-3;
  }
  return res;
}

std::string check_couplings(const std::vector<joint_coupling>& c, int dof) {
  std::vector<bool> coupled(static_cast<std::size_t>(std::max(dof, 0)));
  for (const auto& x : c) {
    if (x.joint < 0 || x.joint >= dof)
      return "joint " + std::to_string(x.joint) + " is not a joint index";
    if (coupled[static_cast<std::size_t>(x.joint)])
      return "joint " + std::to_string(x.joint) + " is coupled twice";
    coupled[static_cast<std::size_t>(x.joint)] = true;
  }
  for (const auto& x : c)
    for (auto [k, a] : x.terms) {
      if (k < 0 || k >= dof)
        return "term joint " + std::to_string(k) + " is not a joint index";
      if (coupled[static_cast<std::size_t>(k)])
        return "joint " + std::to_string(x.joint) + " depends on joint "
               + std::to_string(k) + ", which is coupled itself";
    }
  return {};
}

void body_model::position(const Eigen::Ref<const Eigen::VectorXd>& q,
                          Eigen::Ref<Eigen::Vector3d> x) {
  Eigen::MatrixXd J(3, dof());
  evaluate(q, x, J);
}

// -- the neural body model
// -----------------------------------------------------------

// The network in single precision for the PMP's hot loop: the same layers,
// with Eigen's vectorised float tanh (its double tanh is the scalar libm
// one, a third of a reach's time) and twice the lanes per product. The
// normalisation at both ends stays in double; positions differ from the
// double network's by about 1e-7 of the workspace (tests/neural/pmp_test).
struct mlp_body_model::impl {
  std::vector<Eigen::MatrixXf> W;
  std::vector<Eigen::VectorXf> b;
  Eigen::VectorXd in_mean, in_inv_scale, out_mean, out_scale;
  Eigen::MatrixXf gt_last; ///< (diag(out_scale) W[L-1])^T: constant
  std::vector<Eigen::VectorXf> a;
  /// gt[l]: sizes[l] x outputs, the transposed Jacobian of the outputs
  /// by layer l's activations: each output's column contiguous, so the
  /// backward products are dot products along W's columns.
  std::vector<Eigen::MatrixXf> gt;

  explicit impl(const mlp& net)
    : in_mean(net.in_mean)
    , in_inv_scale(net.in_scale.cwiseInverse())
    , out_mean(net.out_mean)
    , out_scale(net.out_scale) {
    const auto L = net.W.size();
    for (std::size_t l = 0; l < L; ++l) {
      W.push_back(net.W[l].cast<float>());
      b.push_back(net.b[l].cast<float>());
    }
    gt_last = (out_scale.asDiagonal() * net.W[L - 1]).transpose().cast<float>();
    a.resize(L + 1);
    gt.resize(L);
    a[0].resize(net.inputs());
    for (std::size_t l = 0; l < L; ++l) {
      a[l + 1].resize(net.W[l].rows());
      gt[l].resize(net.W[l].cols(), net.outputs());
    }
  }

  void forward(const Eigen::Ref<const Eigen::VectorXd>& q,
               Eigen::Ref<Eigen::Vector3d> x) {
    a[0] = (q - in_mean).cwiseProduct(in_inv_scale).cast<float>();
    const auto last = W.size() - 1;
    for (std::size_t l = 0; l < W.size(); ++l) {
      a[l + 1].noalias() = W[l] * a[l];
      a[l + 1] += b[l];
      if (l != last)
        a[l + 1] = a[l + 1].array().tanh();
    }
    x = out_mean + out_scale.cwiseProduct(a.back().cast<double>());
  }

  // Backward from the output, as mlp::jacobian.
  void jacobian(Eigen::Ref<Eigen::MatrixXd> J) {
    const auto L = W.size();
    gt[L - 1] = gt_last;
    for (std::size_t l = L - 1; l-- > 0;) {
      gt[l + 1].array().colwise() *= 1.0f - a[l + 1].array().square();
      for (Eigen::Index r = 0; r < gt[l].cols(); ++r)
        gt[l].col(r).noalias() = W[l].transpose() * gt[l + 1].col(r);
    }
    J.noalias() =
      (in_inv_scale.asDiagonal() * gt[0].cast<double>()).transpose();
  }
};

mlp_body_model::mlp_body_model(const mlp& net)
  : net_(net) {
  if (net.outputs() != 3)
    throw std::invalid_argument("mlp_body_model: the network has "
                                + std::to_string(net.outputs())
                                + " outputs, a position needs 3");
  impl_ = std::make_shared<impl>(net);
}

int mlp_body_model::dof() const {
  return net_.inputs();
}

void mlp_body_model::evaluate(const Eigen::Ref<const Eigen::VectorXd>& q,
                              Eigen::Ref<Eigen::Vector3d> x,
                              Eigen::Ref<Eigen::MatrixXd> J) {
  impl_->forward(q, x);
  impl_->jacobian(J);
}

void mlp_body_model::position(const Eigen::Ref<const Eigen::VectorXd>& q,
                              Eigen::Ref<Eigen::Vector3d> x) {
  impl_->forward(q, x);
}

std::vector<Eigen::Vector3d> push_stroke(const Eigen::Vector3d& start,
                                         const Eigen::Vector3d& end,
                                         double clearance_m) {
  const Eigen::Vector3d up{0, 0, clearance_m};
  return {start + up, start, end, end + up};
}

pmp_result run_pmp_through(body_model& model, const pmp_params& params,
                           const Eigen::Ref<const Eigen::VectorXd>& q0,
                           const Eigen::Ref<const Eigen::VectorXd>& rest,
                           const Eigen::Ref<const Eigen::VectorXd>& lower,
                           const Eigen::Ref<const Eigen::VectorXd>& upper,
                           pmp_goal_spec goal,
                           const std::vector<Eigen::Vector3d>& waypoints,
                           int* stopped_at) {
  pmp_result all;
  all.success = true;
  all.q = q0;
  if (stopped_at != nullptr)
    *stopped_at = -1;
  for (std::size_t k = 0; k < waypoints.size(); ++k) {
    goal.target = waypoints[k];
    auto r = run_pmp(model, params, all.q, rest, lower, upper, goal);
    all.trajectory.insert(all.trajectory.end(), r.trajectory.begin(),
                          r.trajectory.end());
    all.success = all.success && r.success;
    all.error = std::max(all.error, r.error);
    all.q = r.q;
    all.predicted = r.predicted;
    all.coupling_error = r.coupling_error;
    all.broken_coupling = r.broken_coupling;
    all.hold_iterations += r.hold_iterations;
    if (!r.success || r.broken_coupling >= 0) {
      if (stopped_at != nullptr)
        *stopped_at = static_cast<int>(k);
      break;
    }
  }
  return all;
}

} // namespace darwin::neural
