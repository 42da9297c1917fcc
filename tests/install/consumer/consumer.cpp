// Loads a shipped robot and its trained body schema from an installed
// darwin, and checks the network against the robot's true kinematics.
// Built without -march (darwin's CPU level is its own): the forward
// kinematics are also computed here, from the chain's Eigen members as
// this translation unit lays them out, and must agree with darwin's.
//   consumer ROBOT   (prints "ROBOT: N samples, rms X mm, max Y mm")
#include <cstdio>
#include <exception>
#include <string>

#include <Eigen/Geometry>

#include "io/robot/body_schema.hpp"
#include "io/robot/robot_config.hpp"

int main(int argc, char** argv) {
  std::string name = argc > 1 ? argv[1] : "tx90l";
  try {
    auto robot = darwin::io::load_robot(name);
    auto net = darwin::io::load_model(robot.weights_path);
    auto samples = darwin::io::generate_samples(robot, 500, 7,
                                                darwin::io::sample_space::task);
    auto err = darwin::io::evaluate_model(net, samples);
    // The tip by hand: every joint's fixed frame, then its motion.
    const auto& chain = robot.chain;
    Eigen::VectorXd q = 0.5 * (chain.lower_limits() + chain.upper_limits());
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    for (std::size_t k = 0; k < chain.dof(); ++k) {
      const auto& j = chain.joints()[k];
      X = X * j.X_prev_joint;
      const double v = q[static_cast<Eigen::Index>(k)];
      if (j.kind == darwin::io::chain_joint::revolute)
        X.rotate(Eigen::AngleAxisd(v, j.axis));
      else
        X.translate(v * j.axis);
    }
    X = X * chain.tip_offset();
    const double off_m =
      (X.translation() - chain.forward(q).translation()).norm();
    std::printf("forward kinematics here and in darwin: %s (%.1e m apart)\n",
                off_m < 1e-9 ? "the same" : "DIFFERENT", off_m);
    if (!(off_m < 1e-9))
      return 1;
    std::printf("config %s\n%s: %zu samples, rms %.2f mm, max %.2f mm\n",
                darwin::io::config_directory().c_str(), robot.name.c_str(),
                err.samples, err.rms_mm, err.max_mm);
    return err.rms_mm < 5.0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
