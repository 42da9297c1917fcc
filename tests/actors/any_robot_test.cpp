/// @file
/// Any embodiment through the whole stack: a 7-joint arm that is not a
/// shipped robot, written here from DH-like parameters, declared with
/// robot init's draft, sampled, trained (bounded by iterations), evaluated
/// on its true kinematics, and reached through a node's PMP service.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include <catch2/catch.hpp>

#include "actors/fixture.hpp"
#include "actors/pmp.hpp"
#include "actors/services.hpp"
#include "io/robot/body_schema.hpp"
#include "io/robot/reach_evaluation.hpp"
#include "io/robot/robot_init.hpp"

using namespace darwin;
using darwin::test::node_fixture;

namespace {

// A 7-joint arm like a light-weight cobot: joint axes alternate z and y,
// link offsets along z (a, d in m), limits in deg.
std::string seven_joint_urdf() {
  struct link {
    const char* axis;
    double d, lim;
  };
  const link links[] = {{"0 0 1", 0.34, 165}, {"0 1 0", 0.0, 115},
                        {"0 0 1", 0.40, 165}, {"0 1 0", 0.0, 115},
                        {"0 0 1", 0.40, 165}, {"0 1 0", 0.0, 115},
                        {"0 0 1", 0.13, 170}};
  std::ostringstream u;
  u << "<?xml version=\"1.0\"?>\n<robot name=\"arm7\">\n  <link "
       "name=\"base\"/>\n";
  for (int i = 0; i < 7; ++i)
    u << "  <link name=\"l" << i + 1 << "\"/>\n";
  u << "  <link name=\"tool\"/>\n";
  const char* parent = "base";
  std::string names[7];
  for (int i = 0; i < 7; ++i) {
    names[i] = "l" + std::to_string(i + 1);
    const double rad = links[i].lim * M_PI / 180;
    u << "  <joint name=\"j" << i + 1 << "\" type=\"revolute\">\n    <parent "
      << "link=\"" << parent << "\"/><child link=\"" << names[i]
      << "\"/>\n    <origin xyz=\"0 0 " << (i == 0 ? 0.0 : links[i - 1].d)
      << "\" rpy=\"0 0 0\"/>\n    <axis xyz=\"" << links[i].axis
      << "\"/>\n    <limit lower=\"" << -rad << "\" upper=\"" << rad
      << "\" velocity=\"2\" effort=\"50\"/>\n  </joint>\n";
    parent = names[i].c_str();
  }
  u << "  <joint name=\"flange\" type=\"fixed\">\n    <parent link=\"l7\"/>"
       "<child link=\"tool\"/>\n    <origin xyz=\"0 0 0.13\" rpy=\"0 0 "
       "0\"/>\n  </joint>\n</robot>\n";
  return u.str();
}

std::string scratch() {
  auto d = std::filesystem::path{"/tmp"}
           / ("darwin_arm7_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}

} // namespace

SCENARIO("a 7-joint arm that is not shipped: init, generate, train, "
         "evaluate, and reaches through a node judged on its URDF",
         "[actors][pmp][any-robot]") {
  const auto dir = scratch();
  std::ofstream{dir + "/arm7.urdf"} << seven_joint_urdf();
  GIVEN("robot init's draft of its robot.json") {
    io::robot_draft_options o;
    o.urdf = dir + "/arm7.urdf";
    o.urdf_entry = "arm7.urdf";
    o.samples = 20000;
    const auto draft = io::draft_robot(o);
    CHECK(draft.name == "arm7");
    CHECK(draft.base == "base");
    CHECK(draft.tip == "tool");
    CHECK(draft.joints.size() == 7);
    CHECK(draft.hidden
          == io::default_hidden(7, (draft.box_max - draft.box_min).norm()));
    CHECK(draft.kept_fraction > 0.01);
    std::ofstream{dir + "/robot.json"} << draft.text;
    const auto robot = io::load_robot(dir + "/robot.json");
    REQUIRE(robot.chain.dof() == 7);
    // The drafted box lies within the arm's reach; the rest posture's tip
    // in the box, its joints inside the ranges (the URDF's limits).
    CHECK(robot.workspace_max.norm() < draft.reach_m);
    CHECK(robot.in_task_workspace(robot.chain.position(robot.rest)));
    CHECK(robot.chain.within_limits(robot.rest));

    WHEN("its body schema is trained (short, bounded by iterations)") {
      auto data = io::generate_samples(robot, 20000, 1, io::sample_space::task);
      std::vector<int> sizes{7};
      sizes.insert(sizes.end(), robot.hidden.begin(), robot.hidden.end());
      sizes.push_back(3);
      neural::mlp net{sizes};
      net.init_random(1);
      neural::train_options t;
      t.adam_epochs = 40;
      t.lbfgs_iterations = 150;
      t.threads = 1;
      const auto rep = neural::train(net, data.q, data.x, t);
      CHECK_FALSE(rep.cut_by_time);
      const auto model = dir + "/body_schema.json";
      io::save_model(net, robot, rep, model);

      THEN("pmp evaluate's reaches are judged on the URDF") {
        const auto bound = io::load_model_for(robot, model);
        neural::mlp_body_model m{bound};
        const auto s = io::summarise(
          io::run_reaches(robot, m, io::reach_targets(robot, 30, 5)));
        INFO("mean " << s.mean_mm << " mm, p95 " << s.p95_mm << " mm, max "
                     << s.max_mm << " mm, validation " << rep.val_rms * 1e3
                     << " mm");
        CHECK(s.reaches == 30);
        CHECK(s.in_limits_pct == 100.0);
        // A short training: millimetres, not the shipped models' tenths.
        CHECK(s.mean_mm < 6.0); // measured 2.3 mm
        CHECK(s.mean_mm > 0.0);
      }
      AND_THEN("a node's PMP reaches through it, and the URDF says where the "
               "arm really went") {
        node_fixture f{
          builtin_services(), {"pmp"}, 3, false, [&](node_context& c) {
            c.options<pmp_options>().robot = dir + "/robot.json";
            c.options<pmp_options>().model = model;
          }};
        auto pmp = f.lookup<pmp_actor>("pmp");
        const Eigen::Vector3d target =
          0.5 * (robot.workspace_min + robot.workspace_max);
        pmp_request req;
        req.target_m = {target.x(), target.y(), target.z()};
        auto r = f.ask<pmp_reply>(pmp, req);
        REQUIRE(r);
        REQUIRE(r->joints_rad.size() == 7);
        Eigen::VectorXd q(7);
        for (int j = 0; j < 7; ++j)
          q[j] = r->joints_rad[static_cast<std::size_t>(j)];
        const double true_mm = (robot.chain.position(q) - target).norm() * 1e3;
        const Eigen::Vector3d said{r->predicted_m.x, r->predicted_m.y,
                                   r->predicted_m.z};
        INFO("true error " << true_mm << " mm, the model's "
                           << (said - target).norm() * 1e3 << " mm");
        CHECK(r->success);
        CHECK((said - target).norm() < 1e-3); // the model's own verdict
        CHECK(true_mm < 8.0);                 // the truth, coarse model
        CHECK(robot.chain.within_limits(q));
      }
    }
  }
  std::filesystem::remove_all(dir);
}
