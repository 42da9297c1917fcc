// Loads a shipped robot and its trained body schema from an installed
// darwin, and checks the network against the robot's true kinematics.
//   consumer ROBOT   (prints "ROBOT: N samples, rms X mm, max Y mm")
#include <cstdio>
#include <exception>
#include <string>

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
    std::printf("config %s\n%s: %zu samples, rms %.2f mm, max %.2f mm\n",
                darwin::io::config_directory().c_str(), robot.name.c_str(),
                err.samples, err.rms_mm, err.max_mm);
    return err.rms_mm < 5.0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
