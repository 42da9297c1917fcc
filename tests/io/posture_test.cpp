#include <catch2/catch.hpp>

#include "io/robot/posture.hpp"
#include "io/robot/robot_config.hpp"

using namespace darwin;

namespace {

// A straight joint-space path of 1000 points from `a` to `b`, the PMP's
// trajectory length.
std::vector<Eigen::VectorXd> line(const Eigen::VectorXd& a,
                                  const Eigen::VectorXd& b) {
  std::vector<Eigen::VectorXd> p;
  for (int k = 0; k <= 1000; ++k)
    p.push_back(a + (b - a) * (k / 1000.0));
  return p;
}

} // namespace

SCENARIO("posture control times the PMP's path within the robot's limits",
         "[io][posture]") {
  auto robot = io::load_robot("tx90l");
  auto lim = io::limits_of(robot.chain);
  const Eigen::VectorXd a = robot.rest;
  Eigen::VectorXd b = a;
  b[0] += 1.0;
  b[2] -= 0.5;
  auto path = line(a, b);
  GIVEN("full speed") {
    auto tr = io::time_path(path, lim);
    THEN("no joint exceeds its velocity limit; it starts and ends at rest") {
      for (const auto& qd : tr.qd)
        CHECK((qd.cwiseAbs().array() <= lim.velocity.array() * 1.001).all());
      CHECK(tr.qd.front().norm() == Approx(0).margin(1e-12));
      CHECK(tr.qd.back().norm() == Approx(0).margin(1e-12));
      CHECK(tr.q.front().isApprox(a));
      CHECK(tr.q.back().isApprox(b));
      CHECK_FALSE(tr.limited_by.empty());
      for (std::size_t k = 1; k < tr.q.size(); ++k) {
        const Eigen::VectorXd acc = (tr.qd[k] - tr.qd[k - 1]) / 0.004;
        CHECK(
          (acc.cwiseAbs().array() <= lim.acceleration.array() * 1.02).all());
      }
    }
    AND_THEN("at a third of the speed it takes at least three times longer") {
      io::posture_options slow;
      slow.speed = 1.0 / 3;
      auto st = io::time_path(path, lim, slow);
      CHECK(st.duration_s >= 2.9 * tr.duration_s);
    }
  }
  GIVEN("a path that leaves the URDF limits") {
    auto bad = path;
    bad[500][1] = lim.upper[1] + 0.1;
    THEN("the guard refuses it, naming the joint and the point") {
      CHECK_THROWS_WITH(io::time_path(bad, lim),
                        Catch::Contains("joint-limit guard")
                          && Catch::Contains(lim.names[1])
                          && Catch::Contains("point 500"));
      io::posture_options o;
      o.speed = 0;
      CHECK_THROWS_WITH(io::time_path(path, lim, o), Catch::Contains("speed"));
    }
  }
  GIVEN("an emergency stop at full speed") {
    Eigen::VectorXd qd = lim.velocity * 0.8;
    auto st = io::emergency_stop(a, qd, lim);
    THEN("every joint decelerates at its limit and comes to rest") {
      CHECK(st.qd.back().norm() == 0);
      CHECK(st.duration_s == Approx(0.8 * 0.3).margin(0.01));
      for (std::size_t k = 1; k < st.qd.size(); ++k)
        CHECK((((st.qd[k] - st.qd[k - 1]) / 0.004).cwiseAbs().array()
               <= lim.acceleration.array() * 1.0001)
                .all());
    }
  }
}
