/// @file
/// The PMP benchmark (issue: neural PMP). Per robot: 1000 seeded random
/// reachable targets of the task workspace (tip positions of random joint
/// configurations inside the sample ranges), every reach from the rest
/// posture; side by side in one run:
///   - neural PMP: the loop on the learnt body schema (the shipped model);
///   - URDF PMP: the same loop on the exact URDF Jacobian;
///   - KDL LMA: ChainIkSolverPos_LMA, position only (if KDL was found).
/// Reported: success within 1 mm in the model's own frame, the true (URDF)
/// error of the final joints, the share with every joint inside its URDF
/// limits, and the median and p95 time per reach (one thread).
///
///   build-bench/tests/bench/bench_pmp [robot...] [--targets N]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "io/robot/body_schema.hpp"
#include "io/robot/robot_config.hpp"
#include "io/robot/synergy.hpp"
#include "neural/pmp/pmp.hpp"

using namespace darwin;

namespace {

using clock_type = std::chrono::steady_clock;

struct outcome {
  bool model_success = false; ///< within 1 mm in the solver's own frame
  double true_error_m = 0;    ///< URDF position of the final joints
  bool in_limits = false;     ///< URDF limits
  double seconds = 0;
};

struct summary {
  std::string method;
  double success = 0, true_1mm = 0, in_limits = 0, true_1mm_in_limits = 0;
  double mean_err_mm = 0, p95_err_mm = 0, median_ms = 0, p95_ms = 0;
};

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

summary summarise(const std::string& name, const std::vector<outcome>& os) {
  summary s;
  s.method = name;
  std::vector<double> err, t;
  for (auto& o : os) {
    s.success += o.model_success;
    s.true_1mm += o.true_error_m < 1e-3;
    s.in_limits += o.in_limits;
    s.true_1mm_in_limits += o.true_error_m < 1e-3 && o.in_limits;
    err.push_back(o.true_error_m * 1e3);
    t.push_back(o.seconds * 1e3);
  }
  auto n = static_cast<double>(os.size());
  s.success *= 100 / n;
  s.true_1mm *= 100 / n;
  s.in_limits *= 100 / n;
  s.true_1mm_in_limits *= 100 / n;
  for (double e : err)
    s.mean_err_mm += e / n;
  s.p95_err_mm = percentile(err, 0.95);
  s.median_ms = percentile(t, 0.5);
  s.p95_ms = percentile(t, 0.95);
  return s;
}

template <class F>
std::vector<outcome> run_all(const io::robot_config& robot,
                             const std::vector<Eigen::Vector3d>& targets,
                             F solve) {
  std::vector<outcome> out;
  for (auto& x : targets) {
    auto t0 = clock_type::now();
    Eigen::VectorXd q;
    bool ok = solve(x, q);
    double sec = std::chrono::duration<double>(clock_type::now() - t0).count();
    outcome o;
    o.model_success = ok;
    o.true_error_m = (robot.chain.position(q) - x).norm();
    o.in_limits = robot.chain.within_limits(q);
    o.seconds = sec;
    out.push_back(o);
  }
  return out;
}

#ifdef DARWIN_BENCH_KDL
// Runs bench_kdl on the same targets and reads back its joints and times.
std::vector<outcome> run_kdl(const io::robot_config& robot,
                             const std::vector<Eigen::Vector3d>& targets) {
  auto stem = "/tmp/darwin_bench_kdl_" + robot.name;
  {
    std::ofstream t{stem + ".targets"};
    t.precision(17);
    for (auto& x : targets)
      t << x.x() << " " << x.y() << " " << x.z() << "\n";
  }
  std::ostringstream cmd;
  cmd.precision(17);
  cmd << DARWIN_BENCH_KDL << " " << robot.urdf_path << " "
      << robot.chain.base_link() << " " << robot.chain.tip_link() << " " << stem
      << ".targets " << stem << ".results";
  for (Eigen::Index j = 0; j < robot.rest.size(); ++j)
    cmd << " " << robot.rest[j];
  std::vector<outcome> out;
  if (std::system(cmd.str().c_str()) != 0)
    return out;
  std::ifstream r{stem + ".results"};
  Eigen::VectorXd q(robot.rest.size());
  for (auto& x : targets) {
    outcome o;
    if (!(r >> o.seconds))
      break;
    for (Eigen::Index j = 0; j < q.size(); ++j)
      r >> q[j];
    o.true_error_m = (robot.chain.position(q) - x).norm();
    o.model_success = o.true_error_m < 1e-3;
    o.in_limits = robot.chain.within_limits(q);
    out.push_back(o);
  }
  return out;
}
#endif

} // namespace

int main(int argc, char** argv) {
  std::vector<std::string> robots;
  int n_targets = 1000;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--targets" && i + 1 < argc)
      n_targets = std::atoi(argv[++i]);
    else
      robots.push_back(a);
  }
  if (robots.empty())
    robots = {"tx90l", "rx130b", "icub"};
  std::printf("| robot | method | success (model frame) | true error < 1 mm | "
              "joints in URDF limits | both | mean / p95 true error (mm) | "
              "median / p95 time (ms) |\n|---|---|---|---|---|---|---|---|\n");
  for (auto& name : robots) {
    auto robot = io::load_robot(name);
    auto net = io::load_model(robot.weights_path);
    // Targets: tips of random configurations, inside the task workspace.
    std::vector<Eigen::Vector3d> targets;
    std::mt19937_64 rng{2024};
    std::uniform_real_distribution<double> u{0, 1};
    Eigen::VectorXd q(static_cast<Eigen::Index>(robot.chain.dof()));
    while (static_cast<int>(targets.size()) < n_targets) {
      for (Eigen::Index j = 0; j < q.size(); ++j)
        q[j] = robot.sample_lower[j]
               + (robot.sample_upper[j] - robot.sample_lower[j]) * u(rng);
      auto p = robot.chain.position(q);
      if (robot.in_task_workspace(p))
        targets.push_back(p);
    }
    std::vector<summary> rows;
    neural::mlp_body_model neural_model{net};
    io::urdf_body_model exact{robot.chain};
    auto pmp_with = [&](neural::body_model& m) {
      return [&](const Eigen::Vector3d& x, Eigen::VectorXd& qout) {
        neural::pmp_goal_spec g;
        g.target = x;
        auto r =
          neural::run_pmp(m, robot.pmp, robot.rest, robot.rest,
                          robot.sample_lower, robot.sample_upper, g, false);
        qout = r.q;
        return r.success;
      };
    };
    rows.push_back(
      summarise("neural PMP", run_all(robot, targets, pmp_with(neural_model))));
    rows.push_back(summarise("URDF PMP (same loop)",
                             run_all(robot, targets, pmp_with(exact))));
#ifdef DARWIN_BENCH_KDL
    if (auto kdl = run_kdl(robot, targets); kdl.size() == targets.size())
      rows.push_back(summarise("KDL LMA", kdl));
#endif
    for (auto& r : rows)
      std::printf("| %s | %s | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.3f / "
                  "%.3f | %.3f / %.3f |\n",
                  robot.name.c_str(), r.method.c_str(), r.success, r.true_1mm,
                  r.in_limits, r.true_1mm_in_limits, r.mean_err_mm,
                  r.p95_err_mm, r.median_ms, r.p95_ms);
    std::fflush(stdout);
  }
  return 0;
}
