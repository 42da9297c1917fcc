#include "actors/body_schema_cli.hpp"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "io/robot/body_schema.hpp"
#include "io/robot/robot_config.hpp"

namespace darwin {

namespace {

constexpr const char* usage = R"(usage: darwin body-schema COMMAND [OPTIONS]

  generate --robot R --samples N --out FILE [--seed S] [--space task|joint]
      sample joint configurations and their tip positions (URDF kinematics);
      task: within the robot's sample ranges, tip inside the task workspace
      plus its margin; joint: anywhere within the URDF limits
  train --robot R --data FILE [--out MODEL] [--hidden 32,41] [--max-time S]
        [--seed S] [--adam-epochs N] [--batch N] [--lr X]
      train the forward model (default MODEL: the robot's shipped file)
  evaluate --robot R [--model MODEL] [--data FILE | --samples N --seed S]
           [--json] [--plot PNG]
      held-out errors in mm (RMS, p95, max) against the URDF; fresh
      samples (seed 9001 by default) unless --data is given
  import --robot R --proximal P --distal D --out FILE
      read the original's Proximal.txt (deg) and Distal.txt (mm)
  export --data FILE --proximal P --distal D
  regenerate [--robot R] [--samples N] [--max-time S]
      the one command that rebuilds the shipped models in config/robots
      (all robots unless --robot): generate, train, save, evaluate
)";

struct options {
  std::map<std::string, std::string> kv;
  bool has(const std::string& k) const { return kv.count(k) != 0; }
  std::string get(const std::string& k, const std::string& def = {}) const {
    auto i = kv.find(k);
    return i == kv.end() ? def : i->second;
  }
  std::string need(const std::string& k) const {
    auto i = kv.find(k);
    if (i == kv.end())
      throw std::invalid_argument("--" + k + " is required");
    return i->second;
  }
  long number(const std::string& k, long def) const {
    if (!has(k))
      return def;
    try {
      std::size_t used = 0;
      auto v = std::stol(get(k), &used);
      if (used != get(k).size())
        throw std::invalid_argument("");
      return v;
    } catch (const std::exception&) {
      throw std::invalid_argument("--" + k + " must be an integer, not '"
                                  + get(k) + "'");
    }
  }
};

options parse(const std::vector<std::string>& args, std::size_t first,
              const std::vector<std::string>& flags) {
  options o;
  for (std::size_t i = first; i < args.size(); ++i) {
    const auto& a = args[i];
    if (a.rfind("--", 0) != 0)
      throw std::invalid_argument("unexpected argument '" + a + "'");
    auto key = a.substr(2);
    if (std::find(flags.begin(), flags.end(), key) != flags.end()) {
      o.kv[key] = "1";
      continue;
    }
    if (i + 1 >= args.size())
      throw std::invalid_argument(a + " needs a value");
    o.kv[key] = args[++i];
  }
  return o;
}

// A progress bar on a terminal, a line per 10 % otherwise.
class progress_bar {
public:
  explicit progress_bar(std::string title)
    : title_(std::move(title))
    , tty_(::isatty(2) != 0)
    , start_(std::chrono::steady_clock::now()) {}

  void update(double frac, const std::string& detail) {
    frac = std::clamp(frac, 0.0, 1.0);
    double el =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_)
        .count();
    double left = frac > 0.01 ? el * (1 - frac) / frac : 0;
    char line[256];
    int filled = static_cast<int>(frac * 30);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(30, '.');
    std::snprintf(line, sizeof line,
                  "%s [%s] %3.0f%% %s, %4.0f s, ~%4.0f s left", title_.c_str(),
                  bar.c_str(), frac * 100, detail.c_str(), el, left);
    if (tty_) {
      std::fprintf(stderr, "\r%s", line);
    } else if (static_cast<int>(frac * 10) > last_decile_) {
      last_decile_ = static_cast<int>(frac * 10);
      std::fprintf(stderr, "%s\n", line);
    }
  }
  void done() {
    if (tty_)
      std::fprintf(stderr, "\n");
  }

private:
  std::string title_;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
  int last_decile_ = -1;
};

std::vector<int> parse_hidden(const std::string& s) {
  std::vector<int> out;
  std::stringstream ss{s};
  for (std::string part; std::getline(ss, part, ',');) {
    try {
      out.push_back(std::stoi(part));
    } catch (const std::exception&) {
      throw std::invalid_argument("--hidden takes sizes like 32,41, not '" + s
                                  + "'");
    }
    if (out.back() <= 0)
      throw std::invalid_argument("--hidden sizes must be positive");
  }
  if (out.empty())
    throw std::invalid_argument("--hidden needs at least one size");
  return out;
}

io::sample_space parse_space(const std::string& s) {
  if (s == "task")
    return io::sample_space::task;
  if (s == "joint")
    return io::sample_space::joint;
  throw std::invalid_argument("--space is task or joint, not '" + s + "'");
}

int cmd_generate(const options& o) {
  auto robot = io::load_robot(o.need("robot"));
  auto n = o.number("samples", 300000);
  if (n <= 0)
    throw std::invalid_argument("--samples must be positive");
  auto t0 = std::chrono::steady_clock::now();
  auto s = io::generate_samples(robot, static_cast<std::size_t>(n),
                                static_cast<uint64_t>(o.number("seed", 1)),
                                parse_space(o.get("space", "task")));
  double sec =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
      .count();
  io::save_samples(s, o.need("out"));
  std::cout << "wrote " << n << " samples of " << robot.name << " to "
            << o.need("out") << " in " << sec << " s\n";
  return 0;
}

neural::train_report train_robot(const io::robot_config& robot,
                                 const io::body_samples& data,
                                 const std::vector<int>& hidden,
                                 double max_time, uint64_t seed,
                                 neural::mlp& net, const options& o) {
  if (data.q.rows() != static_cast<Eigen::Index>(robot.chain.dof()))
    throw std::invalid_argument("the data has " + std::to_string(data.q.rows())
                                + " joints, robot " + robot.name + " has "
                                + std::to_string(robot.chain.dof()));
  std::vector<int> sizes{static_cast<int>(robot.chain.dof())};
  sizes.insert(sizes.end(), hidden.begin(), hidden.end());
  sizes.push_back(3);
  net = neural::mlp{sizes};
  net.init_random(seed);
  neural::train_options opt;
  opt.seed = seed;
  opt.max_seconds = max_time;
  opt.adam_epochs = static_cast<int>(o.number("adam-epochs", opt.adam_epochs));
  opt.batch = static_cast<int>(o.number("batch", opt.batch));
  if (o.has("lr"))
    opt.learning_rate = std::stod(o.get("lr"));
  if (opt.adam_epochs < 0 || opt.batch <= 0 || !(opt.learning_rate > 0))
    throw std::invalid_argument("--adam-epochs, --batch, --lr must be > 0");
  progress_bar bar{"train " + robot.name};
  opt.progress = [&](const char* phase, double frac, double loss, double val) {
    char d[96];
    std::snprintf(d, sizeof d, "%-5s loss %.2e val %.3f mm", phase, loss,
                  val * 1e3);
    bar.update(frac, d);
  };
  auto rep = neural::train(net, data.q, data.x, opt);
  bar.done();
  return rep;
}

void print_report(const neural::train_report& r) {
  std::printf("trained in %.0f s (%d Adam epochs, %d L-BFGS iterations, %s): "
              "validation RMS %.3f mm, p95 %.3f mm, max %.3f mm on %zu "
              "held-out samples\n",
              r.seconds, r.adam_epochs, r.lbfgs_iterations,
              r.stop_reason.c_str(), r.val_rms * 1e3, r.val_p95 * 1e3,
              r.val_max * 1e3, r.validation_samples);
}

int cmd_train(const options& o) {
  auto robot = io::load_robot(o.need("robot"));
  auto data = io::load_samples(o.need("data"));
  auto hidden = o.has("hidden") ? parse_hidden(o.get("hidden")) : robot.hidden;
  neural::mlp net;
  auto rep = train_robot(robot, data, hidden,
                         static_cast<double>(o.number("max-time", 280)),
                         static_cast<uint64_t>(o.number("seed", 1)), net, o);
  print_report(rep);
  auto out = o.get("out", robot.weights_path);
  io::save_model(net, robot.name, rep, out);
  std::cout << "wrote " << out << "\n";
  return 0;
}

nlohmann::json errors_json(const io::model_errors& e) {
  return {{"samples", e.samples},
          {"rms_mm", e.rms_mm},
          {"mean_mm", e.mean_mm},
          {"p95_mm", e.p95_mm},
          {"max_mm", e.max_mm}};
}

int evaluate(const io::robot_config& robot, const std::string& model_path,
             const options& o) {
  std::string model_robot;
  auto net = io::load_model(model_path, &model_robot);
  if (!model_robot.empty() && model_robot != robot.name)
    throw std::invalid_argument("model '" + model_path + "' is for robot '"
                                + model_robot + "', not '" + robot.name + "'");
  io::body_samples s;
  if (o.has("data"))
    s = io::load_samples(o.get("data"));
  else
    s = io::generate_samples(
      robot, static_cast<std::size_t>(o.number("samples", 20000)),
      static_cast<uint64_t>(o.number("seed", 9001)), io::sample_space::task);
  // The bars are about the task workspace; the margin is reported apart.
  io::body_samples task, margin;
  std::vector<Eigen::Index> in_task, in_margin;
  for (Eigen::Index i = 0; i < s.x.cols(); ++i)
    (robot.in_task_workspace(s.x.col(i)) ? in_task : in_margin).push_back(i);
  auto pick = [&](const std::vector<Eigen::Index>& idx, io::body_samples& out) {
    out.q.resize(s.q.rows(), static_cast<Eigen::Index>(idx.size()));
    out.x.resize(3, static_cast<Eigen::Index>(idx.size()));
    for (std::size_t k = 0; k < idx.size(); ++k) {
      out.q.col(static_cast<Eigen::Index>(k)) = s.q.col(idx[k]);
      out.x.col(static_cast<Eigen::Index>(k)) = s.x.col(idx[k]);
    }
  };
  pick(in_task, task);
  pick(in_margin, margin);
  auto et = io::evaluate_model(net, task);
  auto em = io::evaluate_model(net, margin);
  if (o.has("plot") && !io::plot_errors(net, s, robot, o.get("plot")))
    throw std::runtime_error("cannot write '" + o.get("plot") + "'");
  if (o.has("json")) {
    nlohmann::json j = {{"robot", robot.name},
                        {"model", model_path},
                        {"task_workspace", errors_json(et)},
                        {"margin", errors_json(em)}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("%s, model %s\n  task workspace: %zu samples, RMS %.3f mm, "
                "p95 %.3f mm, max %.3f mm\n  margin:         %zu samples, "
                "RMS %.3f mm, p95 %.3f mm, max %.3f mm\n",
                robot.name.c_str(), model_path.c_str(), et.samples, et.rms_mm,
                et.p95_mm, et.max_mm, em.samples, em.rms_mm, em.p95_mm,
                em.max_mm);
    if (o.has("plot"))
      std::printf("  error map: %s\n", o.get("plot").c_str());
  }
  return 0;
}

int cmd_evaluate(const options& o) {
  auto robot = io::load_robot(o.need("robot"));
  return evaluate(robot, o.get("model", robot.weights_path), o);
}

int cmd_import(const options& o) {
  auto robot = io::load_robot(o.need("robot"));
  auto s = io::import_proximal_distal(robot.name, o.need("proximal"),
                                      o.need("distal"));
  if (s.q.rows() != static_cast<Eigen::Index>(robot.chain.dof()))
    throw std::invalid_argument(o.need("proximal") + " has "
                                + std::to_string(s.q.rows())
                                + " joint angles per line; " + robot.name
                                + " has " + std::to_string(robot.chain.dof()));
  io::save_samples(s, o.need("out"));
  std::cout << "imported " << s.q.cols() << " samples into " << o.need("out")
            << "\n";
  return 0;
}

int cmd_export(const options& o) {
  auto s = io::load_samples(o.need("data"));
  io::export_proximal_distal(s, o.need("proximal"), o.need("distal"));
  std::cout << "exported " << s.q.cols() << " samples\n";
  return 0;
}

int cmd_regenerate(const options& o) {
  std::vector<std::string> robots;
  if (o.has("robot"))
    robots.push_back(o.get("robot"));
  else
    robots = io::shipped_robots();
  for (auto& name : robots) {
    auto robot = io::load_robot(name);
    auto n = o.number("samples", 300000);
    std::cout << "== " << robot.name << ": " << n << " samples\n";
    auto data = io::generate_samples(robot, static_cast<std::size_t>(n), 1,
                                     io::sample_space::task);
    neural::mlp net;
    auto rep =
      train_robot(robot, data, robot.hidden,
                  static_cast<double>(o.number("max-time", 280)), 1, net, o);
    print_report(rep);
    io::save_model(net, robot.name, rep, robot.weights_path);
    std::cout << "wrote " << robot.weights_path << "\n";
    options eval;
    evaluate(robot, robot.weights_path, eval);
  }
  return 0;
}

} // namespace

int body_schema_main(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "help" || args[0] == "--help") {
    std::cout << usage;
    return args.empty() ? 2 : 0;
  }
  const auto& cmd = args[0];
  try {
    if (cmd == "generate")
      return cmd_generate(parse(args, 1, {}));
    if (cmd == "train")
      return cmd_train(parse(args, 1, {}));
    if (cmd == "evaluate")
      return cmd_evaluate(parse(args, 1, {"json"}));
    if (cmd == "import")
      return cmd_import(parse(args, 1, {}));
    if (cmd == "export")
      return cmd_export(parse(args, 1, {}));
    if (cmd == "regenerate")
      return cmd_regenerate(parse(args, 1, {}));
  } catch (const std::exception& e) {
    std::cerr << "darwin body-schema " << cmd << ": " << e.what() << "\n";
    return 2;
  }
  std::cerr << "darwin body-schema: unknown command '" << cmd
            << "' (try 'darwin body-schema help')\n";
  return 2;
}

} // namespace darwin
