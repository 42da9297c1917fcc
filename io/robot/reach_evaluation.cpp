#include "io/robot/reach_evaluation.hpp"

#include <algorithm>
#include <chrono>
#include <random>

namespace darwin::io {

std::vector<Eigen::Vector3d> reach_targets(const robot_config& robot, int n,
                                           uint64_t seed) {
  std::vector<Eigen::Vector3d> targets;
  std::mt19937_64 rng{seed};
  std::uniform_real_distribution<double> u{0, 1};
  Eigen::VectorXd q(static_cast<Eigen::Index>(robot.chain.dof()));
  const long max_tries = 2000L * std::max(n, 1000);
  for (long tried = 0; static_cast<int>(targets.size()) < n; ++tried) {
    if (tried > max_tries)
      throw std::runtime_error(
        "robot '" + robot.name
        + "': fewer than 1 in 2000 configurations of sample_ranges_deg put "
          "the tip in the task workspace; check both");
    for (Eigen::Index j = 0; j < q.size(); ++j)
      q[j] = robot.sample_lower[j]
             + (robot.sample_upper[j] - robot.sample_lower[j]) * u(rng);
    const Eigen::Vector3d p = robot.chain.position(q);
    if (robot.in_task_workspace(p))
      targets.push_back(p);
  }
  return targets;
}

std::vector<reach_outcome> run_reaches(const robot_config& robot,
                                       neural::body_model& model,
                                       const std::vector<Eigen::Vector3d>& t) {
  std::vector<reach_outcome> out;
  out.reserve(t.size());
  for (const auto& x : t) {
    neural::pmp_goal_spec g;
    g.target = x;
    const auto t0 = std::chrono::steady_clock::now();
    const auto r =
      neural::run_pmp(model, robot.pmp, robot.rest, robot.rest,
                      robot.sample_lower, robot.sample_upper, g, false);
    reach_outcome o;
    o.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
        .count();
    o.target = x;
    o.model_success = r.success;
    o.true_error_m = (robot.chain.position(r.q) - x).norm();
    o.in_limits = robot.chain.within_limits(r.q);
    out.push_back(o);
  }
  return out;
}

namespace {

double percentile(std::vector<double> v, double p) {
  if (v.empty())
    return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

} // namespace

reach_summary summarise(const std::vector<reach_outcome>& os) {
  reach_summary s;
  s.reaches = os.size();
  if (os.empty())
    return s;
  std::vector<double> err, ms;
  for (const auto& o : os) {
    const bool near = o.true_error_m < 1e-3;
    s.model_success_pct += o.model_success;
    s.within_1mm_pct += near;
    s.in_limits_pct += o.in_limits;
    s.good_pct += near && o.in_limits;
    s.false_successes += o.model_success && !near;
    err.push_back(o.true_error_m * 1e3);
    ms.push_back(o.seconds * 1e3);
  }
  const double n = static_cast<double>(os.size());
  for (double* p :
       {&s.model_success_pct, &s.within_1mm_pct, &s.in_limits_pct, &s.good_pct})
    *p *= 100 / n;
  for (double e : err)
    s.mean_mm += e / n;
  s.p95_mm = percentile(err, 0.95);
  s.max_mm = *std::max_element(err.begin(), err.end());
  s.median_ms = percentile(ms, 0.5);
  s.p95_ms = percentile(ms, 0.95);
  return s;
}

} // namespace darwin::io
