#include <cstdio>
#include <fstream>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "io/files/atomic_file.hpp"
#include "io/robot/body_schema.hpp"
#include "io/robot/robot_config.hpp"

using namespace darwin;

namespace {

std::string tmp(const std::string& name) {
  return "/tmp/darwin_bs_" + std::to_string(::getpid()) + "_" + name;
}

io::robot_config tx90l() {
  return io::load_robot(DARWIN_SOURCE_DIR "/config/robots/tx90l/robot.json");
}

void flip_byte(const std::string& path, std::size_t from_end) {
  auto data = io::read_file(path);
  data[data.size() - from_end] ^= 0x20;
  std::ofstream{path, std::ios::binary | std::ios::trunc} << data;
}

} // namespace

TEST_CASE("task-space samples are seeded and lie in the trusted box",
          "[io][body-schema]") {
  auto robot = tx90l();
  auto a = io::generate_samples(robot, 500, 42, io::sample_space::task);
  auto b = io::generate_samples(robot, 500, 42, io::sample_space::task);
  CHECK(a.q == b.q);
  for (Eigen::Index i = 0; i < a.x.cols(); ++i) {
    CHECK(robot.in_trusted_workspace(a.x.col(i)));
    CHECK(a.x.col(i).isApprox(robot.chain.position(a.q.col(i))));
  }
}

TEST_CASE("sample files round-trip and refuse damage", "[io][body-schema]") {
  auto robot = tx90l();
  auto s = io::generate_samples(robot, 200, 1, io::sample_space::joint);
  auto path = tmp("a.samples");
  io::save_samples(s, path);
  auto back = io::load_samples(path);
  CHECK(back.robot == "tx90l");
  CHECK(back.q == s.q);
  CHECK(back.x == s.x);
  flip_byte(path, 5);
  CHECK_THROWS_WITH(io::load_samples(path), Catch::Contains("corrupt"));
  std::ofstream{path, std::ios::app} << "x";
  CHECK_THROWS_WITH(io::load_samples(path), Catch::Contains("truncated"));
  std::remove(path.c_str());
}

TEST_CASE("the original's Proximal/Distal files round-trip",
          "[io][body-schema]") {
  auto robot = tx90l();
  auto s = io::generate_samples(robot, 50, 2, io::sample_space::task);
  auto p = tmp("Proximal.txt"), d = tmp("Distal.txt");
  io::export_proximal_distal(s, p, d);
  auto back = io::import_proximal_distal("tx90l", p, d);
  CHECK(back.q.isApprox(s.q, 1e-8));
  CHECK(back.x.isApprox(s.x, 1e-8));
  std::ofstream{d, std::ios::app} << "1 2\n";
  CHECK_THROWS_WITH(io::import_proximal_distal("tx90l", p, d),
                    Catch::Contains(":51: expected 3 numbers"));
  std::remove(p.c_str());
  std::remove(d.c_str());
}

TEST_CASE("model files round-trip and a corrupt one is refused",
          "[io][body-schema]") {
  neural::mlp net{{6, 8, 7, 3}};
  net.init_random(5);
  net.in_scale.setConstant(2.0);
  neural::train_report rep;
  auto path = tmp("model.json");
  io::save_model(net, tx90l(), rep, path);
  std::string robot;
  auto back = io::load_model(path, &robot);
  CHECK(robot == "tx90l");
  Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(6, -1, 1);
  CHECK(back.forward(q) == net.forward(q));
  // Change one digit of one weight: the checksum catches it.
  auto text = io::read_file(path);
  auto at = text.find("\"W\"");
  at = text.find_first_of("123456789", at);
  text[at] = text[at] == '9' ? '8' : '9';
  std::ofstream{path, std::ios::trunc} << text;
  CHECK_THROWS_WITH(io::load_model(path), Catch::Contains("checksum"));
  std::ofstream{path, std::ios::trunc} << "{\"format\": ";
  CHECK_THROWS_WITH(io::load_model(path), Catch::Contains("not valid JSON"));
  std::remove(path.c_str());
}

TEST_CASE("a model is bound to what it learnt: another chain, workspace, "
          "sample ranges or network is refused naming what changed",
          "[io][body-schema]") {
  const auto robot = tx90l();
  neural::mlp net{{6, 32, 41, 3}};
  net.init_random(5);
  auto path = tmp("bound.json");
  io::save_model(net, robot, neural::train_report{}, path);
  CHECK(io::load_model_for(robot, path).sizes() == net.sizes());
  auto refused = [&](const io::robot_config& r) {
    try {
      io::load_model_for(r, path);
    } catch (const io::model_mismatch& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  auto wide = robot;
  wide.workspace_max.x() += 0.3; // a box beyond the arm's reach
  auto why = refused(wide);
  CHECK_THAT(why, Catch::Contains("was trained for another tx90l")
                    && Catch::Contains("task_workspace_m (trained for")
                    && Catch::Contains("regenerate --robot tx90l"));
  auto ranges = robot;
  ranges.sample_upper[4] -= 0.1;
  CHECK_THAT(refused(ranges), Catch::Contains("sample_ranges_deg"));
  auto margin = robot;
  margin.sample_margin_m = 0.08;
  CHECK_THAT(refused(margin), Catch::Contains("sample_margin_m"));
  auto other =
    io::load_robot(DARWIN_SOURCE_DIR "/config/robots/rx130b/robot.json");
  other.name = "tx90l";
  other.workspace_min = robot.workspace_min;
  other.workspace_max = robot.workspace_max;
  other.sample_margin_m = robot.sample_margin_m;
  other.sample_lower = robot.sample_lower;
  other.sample_upper = robot.sample_upper;
  CHECK_THAT(refused(other), Catch::Contains("the URDF's kinematics"));
  CHECK(io::chain_digest(other.chain) != io::chain_digest(robot.chain));
  CHECK(io::chain_digest(robot.chain) == io::chain_digest(tx90l().chain));
  auto bigger = robot;
  bigger.hidden = {64, 64};
  CHECK_THAT(refused(bigger), Catch::Contains("[6,64,64,3]")
                                && Catch::Contains("network.hidden"));
  auto renamed = robot;
  renamed.name = "tx90l_b";
  CHECK_THAT(refused(renamed), Catch::Contains("is for robot 'tx90l'"));
  // A model that records nothing of what it learnt (an older file).
  auto doc = nlohmann::json::parse(io::read_file(path));
  doc.erase("trained_for");
  doc.erase("checksum");
  doc["checksum"] = "fnv1a64:" + io::fnv1a64_hex(doc.dump());
  std::ofstream{path, std::ios::trunc} << doc.dump();
  CHECK(io::load_model(path).sizes() == net.sizes()); // readable
  CHECK_THAT(refused(robot), Catch::Contains("does not record what it was "
                                             "trained for"));
  std::remove(path.c_str());
}

TEST_CASE("an atomic write that fails leaves the old file whole",
          "[io][files]") {
  auto path = tmp("atomic.txt");
  io::write_file_atomically(path, "old");
  CHECK(io::read_file(path) == "old");
  CHECK_THROWS_WITH(io::write_file_atomically("/nonexistent/dir/x", "new"),
                    Catch::Contains("cannot create"));
  io::write_file_atomically(path, "new");
  CHECK(io::read_file(path) == "new");
  std::remove(path.c_str());
}

TEST_CASE("samples split into the task workspace and its margin, in order",
          "[io][body-schema]") {
  auto robot = tx90l();
  auto s = io::generate_samples(robot, 400, 3, io::sample_space::task);
  auto [task, margin] = io::split_by_workspace(robot, s);
  CHECK(task.x.cols() + margin.x.cols() == s.x.cols());
  CHECK(task.x.cols() > 0);
  CHECK(margin.x.cols() > 0); // the trusted box is larger than the task one
  for (Eigen::Index i = 0; i < task.x.cols(); ++i)
    CHECK(robot.in_task_workspace(task.x.col(i)));
  for (Eigen::Index i = 0; i < margin.x.cols(); ++i)
    CHECK_FALSE(robot.in_task_workspace(margin.x.col(i)));
  // The first task sample is the first of s inside the task box.
  Eigen::Index first = 0;
  while (!robot.in_task_workspace(s.x.col(first)))
    ++first;
  CHECK(task.q.col(0) == s.q.col(first));
}

TEST_CASE("the drafted network grows with the joints and with the task "
          "workspace",
          "[io][robot]") {
  // 64 wide up to 7 joints, 96 from 8, for a box up to 0.75 m across.
  CHECK(io::default_hidden(6, 0.5) == std::vector<int>{64, 64});
  CHECK(io::default_hidden(7, 0.75) == std::vector<int>{64, 64});
  CHECK(io::default_hidden(10, 0.36) == std::vector<int>{96, 96});
  // In proportion to the diagonal beyond, in steps of 8, at most twice.
  CHECK(io::default_hidden(7, 1.2) == std::vector<int>{104, 104});
  CHECK(io::default_hidden(6, 0.95) == std::vector<int>{80, 80});
  CHECK(io::default_hidden(6, 9.0) == std::vector<int>{128, 128});
  for (double d = 0.1; d < 3; d += 0.05) {
    const auto h = io::default_hidden(7, d);
    CHECK(h[0] % 8 == 0);
    CHECK(h[0] >= io::default_hidden(7, d - 0.05)[0]); // never narrower
  }
}
