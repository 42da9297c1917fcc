#include "io/robot/synergy.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "io/units.hpp"

namespace darwin::io {

void urdf_body_model::evaluate(const Eigen::Ref<const Eigen::VectorXd>& q,
                               Eigen::Ref<Eigen::Vector3d> x,
                               Eigen::Ref<Eigen::MatrixXd> J) {
  x = chain_.position(q);
  J = chain_.jacobian(q).topRows<3>();
}

namespace {

std::vector<int> coupled_joints(const robot_config& rc,
                                const synergy_options& opt) {
  const int n = static_cast<int>(rc.chain.dof());
  std::vector<int> w = opt.joints;
  if (w.empty())
    for (int j = std::max(0, n - 3); j < n; ++j)
      w.push_back(j);
  for (int j : w)
    if (j < 0 || j >= n)
      throw std::invalid_argument("synergy: joint " + std::to_string(j)
                                  + " is not a joint of " + rc.name + " (0-"
                                  + std::to_string(n - 1) + ")");
  if (static_cast<int>(w.size()) >= n)
    throw std::invalid_argument("synergy: coupling every joint leaves none "
                                "to reach with");
  return w;
}

std::vector<Eigen::Vector3d> grid_targets(const robot_config& rc, int g) {
  if (g < 2)
    throw std::invalid_argument("synergy: the grid needs 2 or more targets "
                                "per side");
  std::vector<Eigen::Vector3d> t;
  const Eigen::Vector3d lo = rc.workspace_min, hi = rc.workspace_max;
  for (int i = 0; i < g; ++i)
    for (int j = 0; j < g; ++j)
      for (int k = 0; k < g; ++k) {
        const Eigen::Vector3d f{i / double(g - 1), j / double(g - 1),
                                k / double(g - 1)};
        t.push_back(lo + (hi - lo).cwiseProduct(f));
      }
  return t;
}

neural::pmp_result reach(const robot_config& rc, neural::body_model& model,
                         const std::vector<neural::joint_coupling>& c,
                         const Eigen::Vector3d& target) {
  auto p = rc.pmp;
  p.tool_down = c;
  neural::pmp_goal_spec g;
  g.target = target;
  g.tool_down = !c.empty();
  return neural::run_pmp(model, p, rc.rest, rc.rest, rc.sample_lower,
                         rc.sample_upper, g, false);
}

double tilt_deg(const robot_config& rc, const Eigen::VectorXd& q,
                const Eigen::Vector3d& tool_axis, const Eigen::Vector3d& up) {
  const Eigen::Vector3d v = rc.chain.forward(q).linear() * tool_axis;
  return std::acos(std::clamp(v.dot(up), -1.0, 1.0)) / deg;
}

// The coupled joints' values that turn the tool's axis onto `up` at the
// rest of q, nearest q's own (damped Gauss-Newton on the URDF's angular
// Jacobian); false when it does not converge.
bool solve_axis(const robot_config& rc, Eigen::VectorXd& q,
                const Eigen::Vector3d& tool_axis, const Eigen::Vector3d& up,
                const std::vector<int>& w) {
  const auto m = static_cast<Eigen::Index>(w.size());
  for (int it = 0; it < 60; ++it) {
    const Eigen::Vector3d v = rc.chain.forward(q).linear() * tool_axis;
    const Eigen::Vector3d r = v - up;
    if (r.norm() < 1e-9)
      return true;
    const auto J = rc.chain.jacobian(q);
    Eigen::Matrix<double, 3, Eigen::Dynamic> Jv(3, m);
    for (Eigen::Index c = 0; c < m; ++c) {
      const Eigen::Vector3d omega = J.block<3, 1>(3, w[c]);
      const Eigen::Vector3d dv = omega.cross(v);
      Jv.col(c) = dv;
    }
    const Eigen::VectorXd dq =
      -(Jv.transpose() * Jv + 1e-8 * Eigen::MatrixXd::Identity(m, m))
         .ldlt()
         .solve(Jv.transpose() * r);
    for (Eigen::Index c = 0; c < m; ++c)
      q[w[c]] += dq[c];
  }
  return false;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

synergy_quality quality_of(int targets, const std::vector<double>& tilts) {
  synergy_quality s;
  s.targets = targets;
  s.reached = static_cast<int>(tilts.size());
  if (!tilts.empty()) {
    s.median_deg = percentile(tilts, 0.5);
    s.p95_deg = percentile(tilts, 0.95);
    s.max_deg = *std::max_element(tilts.begin(), tilts.end());
  }
  return s;
}

// Kept: the most targets reached, then the smallest p95 tilt; a round that
// reaches fewer than 80 % of the best one's targets never wins.
bool better(const synergy_quality& a, const synergy_quality& b) {
  if (a.reached < 0.8 * b.reached)
    return false;
  if (b.reached < 0.8 * a.reached)
    return true;
  return a.p95_deg < b.p95_deg;
}

} // namespace

Eigen::Vector3d reference_tool_axis(const robot_config& rc,
                                    neural::body_model& model,
                                    const Eigen::Vector3d& world_axis) {
  const Eigen::Vector3d centre = 0.5 * (rc.workspace_min + rc.workspace_max);
  const auto r0 = reach(rc, model, {}, centre);
  return rc.chain.forward(r0.q).linear().transpose() * world_axis.normalized();
}

synergy_quality
measure_tool_synergy(const robot_config& rc, neural::body_model& model,
                     const std::vector<neural::joint_coupling>& couplings,
                     const Eigen::Vector3d& tool_axis,
                     const synergy_options& opt) {
  const auto targets = grid_targets(rc, opt.grid);
  const Eigen::Vector3d up = opt.world_axis.normalized();
  std::vector<double> tilts;
  for (const auto& t : targets) {
    const auto r = reach(rc, model, couplings, t);
    if (r.success)
      tilts.push_back(tilt_deg(rc, r.q, tool_axis, up));
  }
  return quality_of(static_cast<int>(targets.size()), tilts);
}

synergy_fit fit_tool_synergy(const robot_config& rc, neural::body_model& model,
                             const synergy_options& opt) {
  if (model.dof() != static_cast<int>(rc.chain.dof()))
    throw std::invalid_argument(
      "synergy: the body model has " + std::to_string(model.dof())
      + " joints, robot " + rc.name + " " + std::to_string(rc.chain.dof()));
  const auto w = coupled_joints(rc, opt);
  const int n = static_cast<int>(rc.chain.dof());
  std::vector<int> inputs;
  for (int k = 0; k < n; ++k)
    if (std::find(w.begin(), w.end(), k) == w.end())
      inputs.push_back(k);
  const auto targets = grid_targets(rc, opt.grid);
  const Eigen::Vector3d up = opt.world_axis.normalized();

  synergy_fit fit;
  fit.tool_axis = reference_tool_axis(rc, model, up);

  std::vector<neural::joint_coupling> current;
  synergy_quality best_q;
  for (int round = -1; round < opt.rounds; ++round) {
    // Reach every target with the current couplings; the reached
    // postures, their wrists turned to hold the axis, are the samples.
    std::vector<Eigen::VectorXd> samples;
    std::vector<double> tilts;
    for (const auto& t : targets) {
      const auto r = reach(rc, model, current, t);
      if (!r.success)
        continue;
      tilts.push_back(tilt_deg(rc, r.q, fit.tool_axis, up));
      Eigen::VectorXd q = r.q;
      if (solve_axis(rc, q, fit.tool_axis, up, w)
          && (q.array() >= rc.sample_lower.array()).all()
          && (q.array() <= rc.sample_upper.array()).all())
        samples.push_back(q);
    }
    const auto quality = quality_of(static_cast<int>(targets.size()), tilts);
    if (round < 0) {
      fit.before = quality;
    } else {
      fit.rounds.push_back(quality);
      if (fit.best_round < 0 || better(quality, best_q)) {
        fit.best_round = round;
        best_q = quality;
        fit.couplings = current;
      }
    }
    if (round + 1 == opt.rounds)
      break;
    const auto m = static_cast<Eigen::Index>(inputs.size());
    if (static_cast<Eigen::Index>(samples.size()) < m + 1) {
      if (round < 0)
        throw std::runtime_error(
          "synergy: only " + std::to_string(samples.size()) + " of "
          + std::to_string(targets.size())
          + " reaches give a posture whose wrist can hold the axis within "
            "the sample ranges; nothing to fit");
      break;
    }
    // Ridge regression on centred inputs (the offset is not shrunk).
    const auto s = static_cast<Eigen::Index>(samples.size());
    Eigen::MatrixXd X(s, m), Y(s, static_cast<Eigen::Index>(w.size()));
    for (Eigen::Index i = 0; i < s; ++i) {
      for (Eigen::Index k = 0; k < m; ++k)
        X(i, k) = samples[static_cast<std::size_t>(i)][inputs[k]];
      for (std::size_t c = 0; c < w.size(); ++c)
        Y(i, static_cast<Eigen::Index>(c)) =
          samples[static_cast<std::size_t>(i)][w[c]];
    }
    const Eigen::RowVectorXd xm = X.colwise().mean(), ym = Y.colwise().mean();
    X.rowwise() -= xm;
    Y.rowwise() -= ym;
    const Eigen::MatrixXd G =
      (X.transpose() * X + opt.ridge * Eigen::MatrixXd::Identity(m, m))
        .ldlt()
        .solve(X.transpose() * Y);
    current.clear();
    for (std::size_t c = 0; c < w.size(); ++c) {
      neural::joint_coupling jc;
      jc.joint = w[c];
      const auto col = static_cast<Eigen::Index>(c);
      jc.offset = ym[col] - xm.dot(G.col(col));
      for (Eigen::Index k = 0; k < m; ++k)
        jc.terms.emplace_back(inputs[static_cast<std::size_t>(k)], G(k, col));
      current.push_back(jc);
    }
  }
  return fit;
}

std::string couplings_json(const robot_config& rc,
                           const std::vector<neural::joint_coupling>& c) {
  const auto& js = rc.chain.joints();
  std::ostringstream out;
  out << "[\n";
  for (std::size_t i = 0; i < c.size(); ++i) {
    nlohmann::ordered_json terms = nlohmann::ordered_json::object();
    for (const auto& [k, g] : c[i].terms)
      terms[js[static_cast<std::size_t>(k)].name] = std::round(g * 1e5) / 1e5;
    nlohmann::ordered_json one;
    one["joint"] = js[static_cast<std::size_t>(c[i].joint)].name;
    one["offset_deg"] = std::round(c[i].offset / deg * 1e3) / 1e3;
    one["terms"] = terms;
    out << "  " << one.dump() << (i + 1 < c.size() ? ",\n" : "\n");
  }
  out << "]";
  return out.str();
}

} // namespace darwin::io
