#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include "io/robot/kinematics.hpp"
#include "io/robot/reach_evaluation.hpp"
#include "io/robot/robot_config.hpp"
#include "io/robot/synergy.hpp"

using namespace darwin::io;

namespace {

const std::string robots = DARWIN_SOURCE_DIR "/config/robots/";

Eigen::VectorXd random_q(const serial_chain& c, std::mt19937_64& rng) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(c.dof()));
  for (std::size_t i = 0; i < c.dof(); ++i) {
    std::uniform_real_distribution<double> u{c.joints()[i].lower,
                                             c.joints()[i].upper};
    q[static_cast<Eigen::Index>(i)] = u(rng);
  }
  return q;
}

// The iCub's published DH table, computed directly (not via the URDF).
Eigen::Isometry3d icub_dh(const Eigen::VectorXd& q) {
  const double P = M_PI, d = M_PI / 180;
  const double A[] = {0.032, 0, -0.0233647, 0, 0, -0.015, 0.015, 0, 0, 0.0625};
  const double D[] = {0,        -0.0055, -0.1433, -0.10774, 0,
                      -0.15228, 0,       -0.1413, 0,        0.02598};
  const double alpha[] = {P / 2,  P / 2, P / 2, P / 2, -P / 2,
                          -P / 2, P / 2, P / 2, P / 2, 0};
  const double off[] = {0,        -P / 2, -105 * d, -P / 2, -P / 2,
                        -105 * d, 0,      -P / 2,   P / 2,  P};
  Eigen::Matrix4d H = Eigen::Matrix4d::Zero();
  H(0, 1) = -1;
  H(1, 2) = -1;
  H(2, 0) = 1;
  H(3, 3) = 1;
  for (int i = 0; i < 10; ++i) {
    double th = q[i] + off[i];
    double ct = std::cos(th), st = std::sin(th);
    double ca = std::cos(alpha[i]), sa = std::sin(alpha[i]);
    Eigen::Matrix4d Hi;
    Hi << ct, -st * ca, st * sa, A[i] * ct, st, ct * ca, -ct * sa, A[i] * st, 0,
      sa, ca, D[i], 0, 0, 0, 1;
    H = H * Hi;
  }
  Eigen::Isometry3d X;
  X.matrix() = H;
  return X;
}

} // namespace

TEST_CASE("the TX90L tool point at q = 0 is where the data sheet puts it",
          "[io][kinematics]") {
  auto c = serial_chain::from_urdf_file(robots + "tx90l/tx90l.urdf",
                                        "base_link", "link_6");
  REQUIRE(c.dof() == 6);
  auto p = c.position(Eigen::VectorXd::Zero(6));
  CHECK(p.isApprox(Eigen::Vector3d{0.05, 0.05, 1.628}, 1e-12));
}

TEST_CASE("the iCub URDF matches the published DH table", "[io][kinematics]") {
  auto c = serial_chain::from_urdf_file(robots + "icub/icub_right_arm.urdf",
                                        "root_link", "r_hand");
  REQUIRE(c.dof() == 10);
  std::mt19937_64 rng{7};
  for (int k = 0; k < 200; ++k) {
    auto q = random_q(c, rng);
    auto X = c.forward(q);
    auto R = icub_dh(q);
    // The URDF holds its angles to 9 decimals: agreement to 1e-8.
    CHECK((X.translation() - R.translation()).norm() < 1e-8);
    CHECK((X.linear() - R.linear()).norm() < 1e-8);
  }
}

TEST_CASE("the geometric Jacobian matches finite differences",
          "[io][kinematics]") {
  for (auto [file, base, tip] :
       {std::tuple{"tx90l/tx90l.urdf", "base_link", "link_6"},
        std::tuple{"rx130b/rx130b.urdf", "base_link", "link_6"},
        std::tuple{"icub/icub_right_arm.urdf", "root_link", "r_hand"}}) {
    INFO(file);
    auto c = serial_chain::from_urdf_file(robots + file, base, tip);
    std::mt19937_64 rng{3};
    for (int k = 0; k < 20; ++k) {
      auto q = random_q(c, rng);
      auto J = c.jacobian(q);
      const double h = 1e-6;
      for (Eigen::Index i = 0; i < q.size(); ++i) {
        Eigen::VectorXd qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        auto Xp = c.forward(qp), Xm = c.forward(qm);
        Eigen::Vector3d v = (Xp.translation() - Xm.translation()) / (2 * h);
        Eigen::AngleAxisd dR{Xp.linear() * Xm.linear().transpose()};
        Eigen::Vector3d w = dR.axis() * dR.angle() / (2 * h);
        CHECK((J.col(i).head<3>() - v).norm() < 1e-6);
        CHECK((J.col(i).tail<3>() - w).norm() < 1e-6);
      }
    }
  }
}

TEST_CASE("URDF problems are reported with the file and the cause",
          "[io][kinematics]") {
  CHECK_THROWS_WITH(
    serial_chain::from_urdf_file("/nonexistent.urdf", "a", "b"),
    Catch::Contains("cannot read URDF file '/nonexistent.urdf'"));
  CHECK_THROWS_WITH(
    serial_chain::from_urdf_string("<robot name='x'><link", "a", "b", "bad"),
    Catch::Contains("URDF 'bad' is malformed"));
  const auto tx = robots + "tx90l/tx90l.urdf";
  CHECK_THROWS_WITH(serial_chain::from_urdf_file(tx, "base_link", "gripper"),
                    Catch::Contains("has no link 'gripper'")
                      && Catch::Contains("link_6"));
  CHECK_THROWS_WITH(serial_chain::from_urdf_file(tx, "link_3", "link_1"),
                    Catch::Contains("no serial chain"));
  const char* floating = R"(<robot name="f"><link name="a"/><link name="b"/>
    <joint name="j" type="floating"><parent link="a"/><child link="b"/>
    </joint></robot>)";
  CHECK_THROWS_WITH(serial_chain::from_urdf_string(floating, "a", "b"),
                    Catch::Contains("floating or planar"));
  // #38 S8: a joint from a link to itself looped at 100 % CPU.
  const char* self_joint = R"(<robot name="s"><link name="a"/><link name="b"/>
    <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
    </joint>
    <joint name="j2" type="revolute"><parent link="b"/><child link="b"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
    </joint></robot>)";
  CHECK_THROWS_WITH(
    serial_chain::from_urdf_string(self_joint, "a", "b", "self.urdf"),
    Catch::Contains("joint 'j2' has link 'b' as both its parent and its "
                    "child"));
}

TEST_CASE("every shipped robot configuration loads", "[io][robots]") {
  for (auto name : {"tx90l", "rx130b", "icub"}) {
    INFO(name);
    auto r = load_robot(std::string{robots} + name + "/robot.json");
    CHECK(r.name == name);
    CHECK(r.rest.size() == static_cast<Eigen::Index>(r.chain.dof()));
    CHECK(r.chain.within_limits(r.rest));
    CHECK((r.sample_lower.array() < r.sample_upper.array()).all());
  }
  CHECK_THROWS_WITH(load_robot("no_such_robot"),
                    Catch::Contains("unknown robot 'no_such_robot'"));
}

TEST_CASE("robot.json is checked as a schema: unknown keys get the closest "
          "valid one, ranges beyond the URDF and joint indexes are refused",
          "[io][robots]") {
  auto dir = std::string{"/tmp/darwin_schema_"} + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(std::string{robots} + "tx90l/tx90l.urdf",
                             dir + "/tx90l.urdf",
                             std::filesystem::copy_options::overwrite_existing);
  std::ifstream in{std::string{robots} + "tx90l/robot.json"};
  const std::string shipped{std::istreambuf_iterator<char>(in), {}};
  // robot.json with `from` replaced by `to` (once).
  auto with = [&](const std::string& from, const std::string& to) {
    auto text = shipped;
    auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
    std::ofstream{dir + "/robot.json", std::ios::trunc} << text;
    return dir + "/robot.json";
  };
  CHECK(load_robot(with("\"name\"", "\"name\"")).name == "tx90l");
  CHECK(load_robot(with("\"name\"", "\"name\"")).pmp.wrist_joint == 5);
  CHECK_THROWS_WITH(
    load_robot(with("\"sample_ranges_deg\"", "\"sample_range_deg\"")),
    Catch::Contains("sample_range_deg is not a key of robot.json")
      && Catch::Contains("did you mean \"sample_ranges_deg\"")
      && Catch::Contains("docs/robot_json.md"));
  CHECK_THROWS_WITH(load_robot(with("\"k_force_per_step\"", "\"k_force\"")),
                    Catch::Contains("pmp.k_force is not a key")
                      && Catch::Contains("\"k_force_per_step\""));
  CHECK_THROWS_WITH(load_robot(with("\"hidden\"", "\"hiden\"")),
                    Catch::Contains("network.hiden")
                      && Catch::Contains("did you mean \"hidden\""));
  CHECK_THROWS_WITH(load_robot(with("\"min\"", "\"mn\"")),
                    Catch::Contains("task_workspace_m"));
  CHECK_THROWS_WITH(load_robot(with("\"offset_deg\": 0", "\"offset\": 0")),
                    Catch::Contains("tool_down.offset is not a key")
                      && Catch::Contains("\"offset_deg\""));
  // The TX90L's joint 5 is limited to [-115, 140] deg in its URDF.
  CHECK_THROWS_WITH(load_robot(with("[15, 120]", "[15, 150]")),
                    Catch::Contains("joint_5 (entry 5) [15, 150] deg, beyond "
                                    "its URDF limits [-115, 140] deg"));
  CHECK_THROWS_WITH(load_robot(with("[15, 120]", "[120, 15]")),
                    Catch::Contains("low must be below high"));
  CHECK_THROWS_WITH(
    load_robot(with("\"wrist_joint\": \"joint_6\"", "\"wrist_joint\": 5")),
    Catch::Contains("pmp.wrist_joint must name a joint of the chain (one of "
                    "joint_1, joint_2")
      && Catch::Contains("not give an index"));
  CHECK_THROWS_WITH(
    load_robot(
      with("\"wrist_joint\": \"joint_6\"", "\"wrist_joint\": \"joint_7\"")),
    Catch::Contains("'joint_7', which is not a joint of the chain"));
  CHECK_THROWS_WITH(load_robot(with("\"steps\": 1000", "\"steps\": 1000.5")),
                    Catch::Contains("pmp.steps must be a whole number"));
  // #38 S16: before, accepted, and `pmp evaluate` hung.
  CHECK_THROWS_WITH(
    load_robot(with("\"steps\": 1000", "\"steps\": 1000000000")),
    Catch::Contains("pmp.steps is 1000000000: at most 100000"));
  CHECK_THROWS_WITH(load_robot(with("\"sample_margin_m\": 0.05",
                                    "\"sample_margin_m\": \"5 cm\"")),
                    Catch::Contains("sample_margin_m must be a length"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("tool-down couplings point the TX90 flange at the table and are "
          "checked",
          "[io][robots]") {
  for (auto name : {"tx90l", "rx130b"}) {
    INFO(name);
    auto r = load_robot(std::string{robots} + name + "/robot.json");
    REQUIRE(r.pmp.tool_down.size() == 2);
    // Any q2, q3 with the couplings applied: the flange z is (0, 0, -1).
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    for (int k = 0; k < 20; ++k) {
      Eigen::VectorXd q = r.rest;
      q[0] += u(rng);
      q[1] += u(rng);
      q[2] += u(rng);
      q[5] += u(rng);
      for (const auto& c : r.pmp.tool_down) {
        double v = c.offset;
        for (auto [j, a] : c.terms)
          v += a * q[j];
        q[c.joint] = v;
      }
      const Eigen::Vector3d z = r.chain.forward(q).linear().col(2);
      CHECK((z - Eigen::Vector3d{0, 0, -1}).norm() < 1e-9);
    }
  }
  // A coupling naming no joint, or one coupled joint feeding another.
  auto dir = std::string{"/tmp/darwin_robot_"} + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(std::string{robots} + "tx90l/tx90l.urdf",
                             dir + "/tx90l.urdf",
                             std::filesystem::copy_options::overwrite_existing);
  auto write = [&](const std::string& couplings) {
    std::ifstream in{std::string{robots} + "tx90l/robot.json"};
    std::string text{std::istreambuf_iterator<char>(in), {}};
    auto at = text.find("\"tool_down\"");
    REQUIRE(at != std::string::npos);
    text = text.substr(0, at) + "\"tool_down\": " + couplings + "\n}\n";
    std::ofstream{dir + "/robot.json"} << text;
    return dir + "/robot.json";
  };
  CHECK_THROWS_WITH(load_robot(write("[{\"joint\": \"joint_9\"}]")),
                    Catch::Contains("joint_9") && Catch::Contains("tool_down"));
  CHECK_THROWS_WITH(
    load_robot(write("[{\"joint\": \"joint_4\"}, {\"joint\": \"joint_5\", "
                     "\"terms\": {\"joint_4\": 1}}]")),
    Catch::Contains("coupled itself"));
  std::filesystem::remove_all(dir);
}

namespace {

// The URDF's kinematics shifted by `offset`: a body model that is wrong by
// a known amount everywhere.
class shifted_model : public darwin::neural::body_model {
public:
  shifted_model(const serial_chain& c, Eigen::Vector3d offset)
    : exact_(c)
    , offset_(std::move(offset)) {}
  int dof() const override { return exact_.dof(); }
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& q,
                Eigen::Ref<Eigen::Vector3d> x,
                Eigen::Ref<Eigen::MatrixXd> J) override {
    exact_.evaluate(q, x, J);
    x += offset_;
  }

private:
  urdf_body_model exact_;
  Eigen::Vector3d offset_;
};

} // namespace

TEST_CASE("reaches are judged on the true kinematics, not the model's "
          "verdict",
          "[io][robots][pmp]") {
  const auto robot = load_robot(std::string{robots} + "tx90l/robot.json");
  const auto targets = reach_targets(robot, 12, 3);
  REQUIRE(targets.size() == 12);
  for (const auto& t : targets)
    CHECK(robot.in_task_workspace(t));
  CHECK(reach_targets(robot, 12, 3) == targets); // seeded
  urdf_body_model exact{robot.chain};
  const auto good = summarise(run_reaches(robot, exact, targets));
  CHECK(good.reaches == 12);
  CHECK(good.within_1mm_pct == 100.0);
  CHECK(good.in_limits_pct == 100.0);
  CHECK(good.false_successes == 0);
  CHECK(good.max_mm < 0.1);
  // A model 3 mm off: the PMP believes it reached every target (its model
  // says so), the URDF says every reach missed by about 3 mm.
  shifted_model off{robot.chain, {0.003, 0, 0}};
  const auto outcomes = run_reaches(robot, off, targets);
  const auto bad = summarise(outcomes);
  CHECK(bad.model_success_pct == 100.0);
  CHECK(bad.within_1mm_pct == 0.0);
  CHECK(bad.false_successes == 12);
  CHECK(bad.mean_mm == Approx(3.0).margin(0.1));
  const auto png =
    std::string{"/tmp/darwin_reach_"} + std::to_string(::getpid()) + ".png";
  CHECK(plot_reach_errors(robot, outcomes, png));
  CHECK(std::filesystem::file_size(png) > 1000);
  std::filesystem::remove(png);
  CHECK_FALSE(plot_reach_errors(robot, outcomes, "/no/such/dir/x.png"));
}
