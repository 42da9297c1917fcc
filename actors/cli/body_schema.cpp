/// @file
/// `darwin body-schema ...`: learn a robot's forward model (its body
/// schema) from URDF kinematics, evaluate it, and read or write the
/// original's sample files.

#include "io/robot/body_schema.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "actors/cli/body_schema_internal.hpp"
#include "actors/cli/cli.hpp"
#include "actors/cli/train_progress.hpp"
#include "io/robot/robot_config.hpp"

namespace darwin::cli {

using namespace body_schema_detail;

namespace {

const char* const robot_help =
  "a robot name in config/robots (tx90l, rx130b, icub) or a robot.json";

void add_generate(CLI::App* bs, action& act) {
  struct flags {
    std::string robot, out, space = "task";
    std::size_t samples = 300000;
    uint64_t seed = 1;
  };
  auto o = std::make_shared<flags>();
  auto* c = bs->add_subcommand(
    "generate", "Sample joint configurations and their tip positions (URDF "
                "kinematics).");
  c->add_option("--robot", o->robot, robot_help)->required();
  c->add_option("--samples", o->samples, "how many")
    ->check(CLI::PositiveNumber)
    ->capture_default_str();
  c->add_option("--out", o->out, "the samples file to write")->required();
  c->add_option("--seed", o->seed, "random seed")->capture_default_str();
  c->add_option("--space", o->space,
                "task: within the robot's sample ranges, tip inside the "
                "task workspace plus its margin; joint: anywhere within the "
                "URDF limits")
    ->check(CLI::IsMember({"task", "joint"}))
    ->capture_default_str();
  c->callback([o, &act] {
    act = [o] {
      auto robot = io::load_robot(o->robot);
      auto t0 = std::chrono::steady_clock::now();
      auto s = io::generate_samples(
        robot, o->samples, o->seed,
        o->space == "task" ? io::sample_space::task : io::sample_space::joint);
      double sec =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
      io::save_samples(s, o->out);
      std::cout << "wrote " << o->samples << " samples of " << robot.name
                << " to " << o->out << " in " << sec << " s\n";
      return 0;
    };
  });
}

void add_train(CLI::App* bs, action& act) {
  struct flags {
    std::string robot, data, out;
    train_flags t;
  };
  auto o = std::make_shared<flags>();
  auto* c = bs->add_subcommand("train", "Train the forward model.");
  c->add_option("--robot", o->robot, robot_help)->required();
  c->add_option("--data", o->data, "the samples file (generate or import)")
    ->required();
  c->add_option("--out", o->out,
                "the model file to write (default: the robot's shipped "
                "model)");
  c->add_option("--hidden", o->t.hidden,
                "hidden layer sizes, e.g. 32,41 (default: robot.json's "
                "network.hidden; a model of other sizes is used only once "
                "network.hidden says the same)")
    ->delimiter(',')
    ->check(CLI::PositiveNumber);
  c->add_option("--seed", o->t.seed, "random seed")->capture_default_str();
  add_train_flags(c, o->t);
  c->callback([o, &act] {
    act = [o] {
      auto robot = io::load_robot(o->robot);
      auto data = io::load_samples(o->data);
      neural::mlp net;
      auto rep = train_robot(robot, data,
                             o->t.hidden.empty() ? robot.hidden : o->t.hidden,
                             o->t, net);
      print_report(rep);
      auto out = o->out.empty() ? robot.weights_path : o->out;
      io::save_model(net, robot, rep, out);
      std::cout << "wrote " << out << "\n";
      return 0;
    };
  });
}

void add_evaluate(CLI::App* bs, action& act) {
  auto o = std::make_shared<evaluate_flags>();
  auto* c = bs->add_subcommand(
    "evaluate", "Held-out errors in mm (RMS, p95, max) against the URDF, "
                "on fresh samples unless --data is given.");
  c->add_option("--robot", o->robot, robot_help)->required();
  c->add_option("--model", o->model,
                "the model file (default: the robot's shipped model)");
  auto* data = c->add_option("--data", o->data, "a samples file");
  c->add_option("--samples", o->samples, "fresh samples")
    ->check(CLI::PositiveNumber)
    ->capture_default_str()
    ->excludes(data);
  c->add_option("--seed", o->seed, "seed of the fresh samples")
    ->capture_default_str()
    ->excludes(data);
  c->add_flag("--json", o->json, "print the errors as JSON");
  c->add_option("--plot", o->plot, "write an error map PNG");
  c->callback([o, &act] {
    act = [o] {
      auto robot = io::load_robot(o->robot);
      return evaluate(robot, o->model.empty() ? robot.weights_path : o->model,
                      *o);
    };
  });
}

void add_import(CLI::App* bs, action& act) {
  struct flags {
    std::string robot, proximal, distal, out;
  };
  auto o = std::make_shared<flags>();
  auto* c = bs->add_subcommand(
    "import", "Read the original's Proximal.txt (deg) and Distal.txt (mm).");
  c->add_option("--robot", o->robot, robot_help)->required();
  c->add_option("--proximal", o->proximal, "Proximal.txt")->required();
  c->add_option("--distal", o->distal, "Distal.txt")->required();
  c->add_option("--out", o->out, "the samples file to write")->required();
  c->callback([o, &act] {
    act = [o] {
      auto robot = io::load_robot(o->robot);
      auto s = io::import_proximal_distal(robot.name, o->proximal, o->distal);
      if (s.q.rows() != static_cast<Eigen::Index>(robot.chain.dof()))
        throw std::invalid_argument(
          o->proximal + " has " + std::to_string(s.q.rows())
          + " joint angles per line; " + robot.name + " has "
          + std::to_string(robot.chain.dof()));
      io::save_samples(s, o->out);
      std::cout << "imported " << s.q.cols() << " samples into " << o->out
                << "\n";
      return 0;
    };
  });
}

void add_export(CLI::App* bs, action& act) {
  struct flags {
    std::string data, proximal, distal;
  };
  auto o = std::make_shared<flags>();
  auto* c = bs->add_subcommand(
    "export", "Write a samples file as the original's Proximal.txt and "
              "Distal.txt.");
  c->add_option("--data", o->data, "the samples file")->required();
  c->add_option("--proximal", o->proximal, "Proximal.txt to write")->required();
  c->add_option("--distal", o->distal, "Distal.txt to write")->required();
  c->callback([o, &act] {
    act = [o] {
      auto s = io::load_samples(o->data);
      io::export_proximal_distal(s, o->proximal, o->distal);
      std::cout << "exported " << s.q.cols() << " samples\n";
      return 0;
    };
  });
}

void add_regenerate(CLI::App* bs, action& act) {
  struct flags {
    std::string robot, out_dir;
    std::size_t samples = 300000;
    train_flags t;
  };
  auto o = std::make_shared<flags>();
  auto* c = bs->add_subcommand(
    "regenerate", "Rebuild the shipped models (all robots unless --robot): "
                  "generate, train, save, evaluate.");
  c->add_option("--robot", o->robot, robot_help);
  c->add_option("--samples", o->samples, "training samples per robot")
    ->check(CLI::PositiveNumber)
    ->capture_default_str();
  c->add_option("--out-dir", o->out_dir,
                "write DIR/ROBOT/body_schema.json instead of the robot's "
                "own model file");
  add_train_flags(c, o->t);
  c->callback([o, &act] {
    act = [o] {
      if (o->out_dir.empty() && !io::is_source_config(io::config_directory()))
        throw std::runtime_error(
          "the models live in " + io::config_directory()
          + ", which is not darwin's source tree: give --out-dir DIR "
            "(an installed tree is never rewritten)");
      std::vector<std::string> robots;
      if (!o->robot.empty())
        robots.push_back(o->robot);
      else
        robots = io::shipped_robots();
      for (auto& name : robots) {
        auto robot = io::load_robot(name);
        std::cout << "== " << robot.name << ": " << o->samples << " samples\n";
        auto data =
          io::generate_samples(robot, o->samples, 1, io::sample_space::task);
        neural::mlp net;
        auto rep = train_robot(robot, data, robot.hidden, o->t, net);
        print_report(rep);
        std::string out = robot.weights_path;
        if (!o->out_dir.empty()) {
          auto dir = std::filesystem::path(o->out_dir) / robot.name;
          std::filesystem::create_directories(dir);
          out = (dir / "body_schema.json").string();
        }
        io::save_model(net, robot, rep, out);
        std::cout << "wrote " << out << "\n";
        evaluate(robot, out, evaluate_flags{});
      }
      return 0;
    };
  });
}

} // namespace

void add_body_schema(CLI::App& app, action& act) {
  auto* bs = app.add_subcommand(
    "body-schema", "Learn a robot's forward model (its body schema) from its "
                   "URDF: sample, train, evaluate; the original's files.");
  bs->require_subcommand(1);
  add_generate(bs, act);
  add_train(bs, act);
  add_evaluate(bs, act);
  add_import(bs, act);
  add_export(bs, act);
  add_regenerate(bs, act);
  add_synergy(bs, act);
}

} // namespace darwin::cli
