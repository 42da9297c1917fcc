#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "neural/mlp/mlp.hpp"
#include "neural/pmp/pmp.hpp"

using namespace darwin::neural;

namespace {

// An exact spatial 3-joint arm (yaw, shoulder pitch, elbow pitch) as the
// body model, so these tests check the PMP loop and nothing else.
class three_link : public body_model {
public:
  int dof() const override { return 3; }
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& q,
                Eigen::Ref<Eigen::Vector3d> x,
                Eigen::Ref<Eigen::MatrixXd> J) override {
    const double l1 = 0.5, l2 = 0.4, h = 0.3;
    double c0 = std::cos(q[0]), s0 = std::sin(q[0]);
    double r = l1 * std::cos(q[1]) + l2 * std::cos(q[1] + q[2]);
    double z = h + l1 * std::sin(q[1]) + l2 * std::sin(q[1] + q[2]);
    x << c0 * r, s0 * r, z;
    double dr1 = -l1 * std::sin(q[1]) - l2 * std::sin(q[1] + q[2]);
    double dr2 = -l2 * std::sin(q[1] + q[2]);
    double dz1 = l1 * std::cos(q[1]) + l2 * std::cos(q[1] + q[2]);
    double dz2 = l2 * std::cos(q[1] + q[2]);
    J << -s0 * r, c0 * dr1, c0 * dr2, c0 * r, s0 * dr1, s0 * dr2, 0, dz1, dz2;
  }
};

Eigen::Vector3d position(three_link& m, const Eigen::VectorXd& q) {
  Eigen::Vector3d x;
  Eigen::MatrixXd J(3, 3);
  m.evaluate(q, x, J);
  return x;
}

} // namespace

TEST_CASE("the time base generator has the closed-form solution",
          "[neural][pmp]") {
  time_base tbg{0.0, 2.0};
  CHECK(time_base::xi(0) == 0);
  CHECK(time_base::xi(1) == Approx(1));
  CHECK(time_base::xi(0.5) == Approx(0.5));
  // Integrate x' = Gamma (x_T - x) finely and compare with
  // x0 + (x_T - x0) xi / alpha.
  const double x0 = 0.2, xT = 1.0, dt = 1e-5;
  double x = x0;
  for (double t = 0; t < 1.5; t += dt)
    x += dt * tbg.gamma(t) * (xT - x);
  double exact = x0 + (xT - x0) * time_base::xi(0.75) / tbg.alpha;
  CHECK(x == Approx(exact).epsilon(1e-4));
  // The incremental update used by the PMP is exact step by step.
  double y = x0;
  for (int k = 0; k < 150; ++k)
    y = xT - (xT - y) * tbg.remaining_factor(k * 0.01, 0.01);
  CHECK(
    y
    == Approx(x0 + (xT - x0) * time_base::xi(0.75) / tbg.alpha).epsilon(1e-9));
  CHECK(tbg.gamma(-0.1) == 0);
  CHECK(tbg.gamma(2.0) == 0);
}

TEST_CASE("the PMP reaches targets to well under a millimetre",
          "[neural][pmp]") {
  three_link arm;
  pmp_params p;
  Eigen::Vector3d lo{-2, -1, 0.1}, hi{2, 1.5, 2.5};
  Eigen::Vector3d rest{0, 0.5, 1.2}, q0 = rest;
  // Targets in front of the arm, as a task workspace is: the mirrored
  // branch behind the base is another basin the loop need not find.
  Eigen::Vector3d t_lo{-1.5, -0.5, 0.3}, t_hi{1.5, 0.9, 2.0};
  std::mt19937_64 rng{5};
  int reached = 0;
  const int n = 100;
  for (int k = 0; k < n; ++k) {
    Eigen::VectorXd qt(3);
    for (int i = 0; i < 3; ++i)
      qt[i] = std::uniform_real_distribution<double>{t_lo[i], t_hi[i]}(rng);
    pmp_goal_spec goal;
    goal.target = position(arm, qt);
    auto r = run_pmp(arm, p, q0, rest, lo, hi, goal);
    REQUIRE(r.trajectory.size() == static_cast<std::size_t>(p.steps) + 1);
    CHECK(((r.q.array() >= lo.array()) && (r.q.array() <= hi.array())).all());
    if (r.success && (position(arm, r.q) - goal.target).norm() < 1e-4)
      ++reached;
  }
  CHECK(reached >= 98);
}

TEST_CASE("the PMP never crosses a joint limit", "[neural][pmp]") {
  three_link arm;
  pmp_params p;
  // The elbow may not bend beyond 0.3 rad: a target that needs more is
  // approached as far as the limit allows, and reported as a failure.
  Eigen::Vector3d lo{-2, -1, 0.1}, hi{2, 1.5, 0.3};
  Eigen::Vector3d rest{0, 0.2, 0.2};
  pmp_goal_spec goal;
  goal.target = position(arm, Eigen::Vector3d{0.3, 0.2, 1.5});
  auto r = run_pmp(arm, p, rest, rest, lo, hi, goal);
  CHECK_FALSE(r.success);
  for (auto& q : r.trajectory)
    CHECK(((q.array() >= lo.array()) && (q.array() <= hi.array())).all());
}

TEST_CASE("a via point bends the path", "[neural][pmp]") {
  three_link arm;
  pmp_params p;
  Eigen::Vector3d lo{-2, -1, 0.1}, hi{2, 1.5, 2.5};
  Eigen::Vector3d rest{0, 0.5, 1.2};
  pmp_goal_spec goal;
  goal.target = position(arm, Eigen::Vector3d{0.6, 0.2, 1.0});
  goal.has_via = true;
  goal.via = position(arm, Eigen::Vector3d{0.3, 0.9, 0.6});
  auto r = run_pmp(arm, p, rest, rest, lo, hi, goal);
  CHECK(r.success);
  double closest = 1e9;
  for (auto& q : r.trajectory)
    closest = std::min(closest, (position(arm, q) - goal.via).norm());
  CHECK(closest < 0.05);
}

TEST_CASE("the comfort field works in the null space only", "[neural][pmp]") {
  three_link arm;
  pmp_params p;
  p.k_comfort = 0.5; // strong: it must still not pull off the target
  Eigen::Vector3d lo{-2, -1, 0.1}, hi{2, 1.5, 2.5};
  Eigen::Vector3d rest{1.0, 1.0, 2.0};
  pmp_goal_spec goal;
  goal.target = position(arm, Eigen::Vector3d{0.2, 0.3, 0.9});
  auto r = run_pmp(arm, p, Eigen::Vector3d{0, 0.5, 1.2}, rest, lo, hi, goal);
  CHECK(r.error < 1e-4);
  CHECK_THROWS_AS(run_pmp(arm, p, Eigen::VectorXd::Zero(2), rest, lo, hi, goal),
                  std::invalid_argument);
}

TEST_CASE("a push is four reaches through its stroke, joined, it stops at "
          "the first that fails",
          "[neural][pmp]") {
  const Eigen::Vector3d start{0.1, 0.2, 0.3}, end{0.4, 0.2, 0.3};
  auto stroke = push_stroke(start, end, 0.06);
  REQUIRE(stroke.size() == 4);
  CHECK((stroke[0] - Eigen::Vector3d{0.1, 0.2, 0.36}).norm() < 1e-12);
  CHECK(stroke[1] == start);
  CHECK(stroke[2] == end);
  CHECK((stroke[3] - Eigen::Vector3d{0.4, 0.2, 0.36}).norm() < 1e-12);

  three_link arm;
  pmp_params p;
  Eigen::Vector3d lo{-2, -1, 0.1}, hi{2, 1.5, 2.5};
  Eigen::Vector3d rest{0, 0.5, 1.2};
  std::vector<Eigen::Vector3d> through{
    position(arm, Eigen::Vector3d{0.2, 0.4, 1.0}),
    position(arm, Eigen::Vector3d{0.4, 0.5, 0.9}),
    position(arm, Eigen::Vector3d{0.6, 0.4, 1.1})};
  int stopped = 7;
  auto r = run_pmp_through(arm, p, rest, rest, lo, hi, pmp_goal_spec{}, through,
                           &stopped);
  CHECK(r.success);
  CHECK(stopped == -1);
  CHECK(r.trajectory.size() == 3 * (static_cast<std::size_t>(p.steps) + 1));
  CHECK((position(arm, r.q) - through[2]).norm() < 1e-3);
  // A waypoint out of reach (beyond the arm's length) ends the chain there.
  through[1] = Eigen::Vector3d{0, 0, 50};
  r = run_pmp_through(arm, p, rest, rest, lo, hi, pmp_goal_spec{}, through,
                      &stopped);
  CHECK_FALSE(r.success);
  CHECK(stopped == 1);
  CHECK(r.trajectory.size() == 2 * (static_cast<std::size_t>(p.steps) + 1));
}

TEST_CASE("the PMP's single-precision body model agrees with its network",
          "[neural][pmp]") {
  // The iCub's shape: 7 joints, two hidden layers of 96, with the
  // normalisation of a workspace about a metre across.
  mlp net{{7, 96, 96, 3}};
  net.init_random(7);
  net.in_mean = Eigen::VectorXd::Constant(7, 0.2);
  net.in_scale = Eigen::VectorXd::Constant(7, 1.3);
  net.out_mean = Eigen::Vector3d{0.3, -0.1, 0.5};
  net.out_scale = Eigen::Vector3d{0.4, 0.5, 0.3};
  mlp_body_model model{net};
  REQUIRE(model.dof() == 7);
  std::mt19937 rng{3};
  std::uniform_real_distribution<double> u{-2.0, 2.0};
  double worst_x = 0, worst_j = 0;
  for (int k = 0; k < 50; ++k) {
    Eigen::VectorXd q(7);
    for (int j = 0; j < 7; ++j)
      q[j] = u(rng);
    Eigen::Vector3d x, x_only;
    Eigen::MatrixXd J(3, 7);
    model.evaluate(q, x, J);
    model.position(q, x_only);
    CHECK(x == x_only);
    worst_x = std::max(worst_x, (x - net.forward(q)).norm());
    worst_j = std::max(worst_j, (J - net.jacobian(q)).cwiseAbs().maxCoeff()
                                  / net.jacobian(q).cwiseAbs().maxCoeff());
  }
  // Float keeps 24 bits: 0.2 um measured on this workspace, and the
  // Jacobian to 2.4e-7 of its largest entry.
  CHECK(worst_x < 1e-6);
  CHECK(worst_j < 3e-6);
  CHECK(worst_x > 0); // it is the float path, not the double one
}
