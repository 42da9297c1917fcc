/// @file
/// The PMP benchmark (issue: neural PMP). Per robot: 1000 seeded random
/// reachable targets of the task workspace (tip positions of random joint
/// configurations inside the sample ranges), every reach from the rest
/// posture; side by side in one run:
///   - neural PMP: the loop on the learnt body schema (the shipped model,
///     through mlp_body_model: single precision);
///   - neural PMP in double: the same network through mlp's own double
///     forward pass and Jacobian (what mlp_body_model did before);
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
#include "io/robot/reach_evaluation.hpp"
#include "io/robot/robot_config.hpp"
#include "io/robot/synergy.hpp"
#include "neural/mlp/mlp.hpp"
#include "neural/pmp/pmp.hpp"

using namespace darwin;

namespace {

// The network in double precision, through mlp's own forward pass and
// Jacobian: the body model the PMP used before its single-precision one.
class double_mlp_model : public neural::body_model {
public:
  explicit double_mlp_model(const neural::mlp& net)
    : net_(net)
    , ws_(net.make_workspace())
    , y_(3) {}
  int dof() const override { return net_.inputs(); }
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& q,
                Eigen::Ref<Eigen::Vector3d> x,
                Eigen::Ref<Eigen::MatrixXd> J) override {
    net_.forward(q, ws_, y_);
    x = y_;
    net_.jacobian(ws_, J);
  }
  void position(const Eigen::Ref<const Eigen::VectorXd>& q,
                Eigen::Ref<Eigen::Vector3d> x) override {
    net_.forward(q, ws_, y_);
    x = y_;
  }

private:
  const neural::mlp& net_;
  neural::mlp::workspace ws_;
  Eigen::VectorXd y_;
};

#ifdef DARWIN_BENCH_KDL
// Runs bench_kdl on the same targets and reads back its joints and times.
std::vector<io::reach_outcome>
run_kdl(const io::robot_config& robot,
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
  std::vector<io::reach_outcome> out;
  if (std::system(cmd.str().c_str()) != 0)
    return out;
  std::ifstream r{stem + ".results"};
  Eigen::VectorXd q(robot.rest.size());
  for (auto& x : targets) {
    io::reach_outcome o;
    o.target = x;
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
    auto net = io::load_model_for(robot, robot.weights_path);
    // Targets: tips of random configurations, inside the task workspace
    // (io::reach_targets, as `darwin pmp evaluate`).
    const auto targets = io::reach_targets(robot, n_targets, 2024);
    std::vector<std::pair<std::string, io::reach_summary>> rows;
    neural::mlp_body_model neural_model{net};
    io::urdf_body_model exact{robot.chain};
    rows.emplace_back("neural PMP", io::summarise(io::run_reaches(
                                      robot, neural_model, targets)));
    double_mlp_model in_double{net};
    rows.emplace_back("neural PMP, double", io::summarise(io::run_reaches(
                                              robot, in_double, targets)));
    rows.emplace_back("URDF PMP (same loop)",
                      io::summarise(io::run_reaches(robot, exact, targets)));
#ifdef DARWIN_BENCH_KDL
    if (auto kdl = run_kdl(robot, targets); kdl.size() == targets.size())
      rows.emplace_back("KDL LMA", io::summarise(kdl));
#endif
    for (auto& [method, r] : rows)
      std::printf("| %s | %s | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.3f / "
                  "%.3f | %.3f / %.3f |\n",
                  robot.name.c_str(), method.c_str(), r.model_success_pct,
                  r.within_1mm_pct, r.in_limits_pct, r.good_pct, r.mean_mm,
                  r.p95_mm, r.median_ms, r.p95_ms);
    std::fflush(stdout);
  }
  return 0;
}
