#include <cmath>
#include <limits>
#include <random>

#include <catch2/catch.hpp>

#include "neural/mlp/mlp.hpp"
#include "neural/mlp/train.hpp"

using darwin::neural::mlp;

TEST_CASE("the weight Jacobian matches finite differences", "[neural][mlp]") {
  mlp net{{6, 32, 41, 3}};
  net.init_random(11);
  net.in_mean = Eigen::VectorXd::LinSpaced(6, -0.5, 0.5);
  net.in_scale = Eigen::VectorXd::LinSpaced(6, 0.5, 2.0);
  net.out_mean << 0.1, -0.2, 0.3;
  net.out_scale << 0.4, 0.7, 1.3;
  std::mt19937_64 rng{1};
  std::uniform_real_distribution<double> u{-2, 2};
  for (int k = 0; k < 20; ++k) {
    Eigen::VectorXd q(6);
    for (auto& v : q)
      v = u(rng);
    Eigen::MatrixXd J = net.jacobian(q);
    const double h = 1e-6;
    for (int i = 0; i < 6; ++i) {
      Eigen::VectorXd qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      Eigen::VectorXd fd = (net.forward(qp) - net.forward(qm)) / (2 * h);
      CHECK((J.col(i) - fd).norm() < 1e-7);
    }
    // J^T v without forming J.
    auto ws = net.make_workspace(), tmp = net.make_workspace();
    Eigen::VectorXd y(3), out(6), v(3);
    v << 0.3, -1.1, 0.7;
    net.forward(q, ws, y);
    net.jacobian_transpose_times(ws, v, tmp, out);
    CHECK((out - J.transpose() * v).norm() < 1e-12);
  }
}

TEST_CASE("the network refuses inputs of the wrong size", "[neural][mlp]") {
  mlp net{{3, 4, 2}};
  CHECK_THROWS_AS(net.forward(Eigen::VectorXd::Zero(4)), std::invalid_argument);
  CHECK_THROWS_AS(mlp({3}), std::invalid_argument);
  CHECK_THROWS_AS(mlp({3, 0, 2}), std::invalid_argument);
}

TEST_CASE("training fits a smooth map and keeps the best weights",
          "[neural][mlp][train]") {
  // A 2-joint planar arm, lengths 0.4 and 0.3 m: x = f(q).
  const int n = 4000;
  Eigen::MatrixXd X(2, n), Y(3, n);
  std::mt19937_64 rng{3};
  std::uniform_real_distribution<double> u{-1.5, 1.5};
  for (int i = 0; i < n; ++i) {
    double a = u(rng), b = u(rng);
    X.col(i) << a, b;
    Y.col(i) << 0.4 * std::cos(a) + 0.3 * std::cos(a + b),
      0.4 * std::sin(a) + 0.3 * std::sin(a + b), 0.1;
  }
  mlp net{{2, 16, 16, 3}};
  net.init_random(1);
  darwin::neural::train_options opt;
  opt.adam_epochs = 30;
  opt.lbfgs_iterations = 500;
  // Bounded by iterations alone, the default (a wall-time cap stops
  // earlier on a loaded machine and the fit would depend on its speed).
  int calls = 0;
  opt.progress = [&](const char*, int done, int planned, double, double) {
    CHECK(done <= planned);
    ++calls;
  };
  auto rep = darwin::neural::train(net, X, Y, opt);
  CHECK(calls > 0);
  CHECK_FALSE(rep.cut_by_time);
  CHECK(darwin::neural::cut_warning(rep).empty());
  CHECK(rep.planned_adam_epochs == 30);
  CHECK(rep.adam_epochs == 30);
  CHECK(rep.validation_samples == 400);
  CHECK(rep.val_rms < 5e-3); // under 5 mm on a 0.7 m arm after a short fit
  CHECK(rep.val_max >= rep.val_p95);
  // The constant output z does not break the normalisation.
  CHECK(net.out_scale[2] == 1.0);
  CHECK_THROWS_AS(darwin::neural::train(net, X.leftCols(5), Y.leftCols(5), opt),
                  std::invalid_argument);
}

TEST_CASE("training twice with the same data, seed and threads gives the "
          "same weights, and a time cap that cuts says so",
          "[neural][mlp]") {
  const int n = 3000;
  Eigen::MatrixXd X(3, n), Y(3, n);
  std::mt19937_64 rng{5};
  std::uniform_real_distribution<double> u{-1.5, 1.5};
  for (int i = 0; i < n; ++i) {
    double a = u(rng), b = u(rng), c = u(rng);
    X.col(i) << a, b, c;
    Y.col(i) << 0.4 * std::cos(a) + 0.3 * std::cos(a + b),
      0.4 * std::sin(a) + 0.3 * std::sin(a + b), 0.2 * std::sin(c);
  }
  darwin::neural::train_options opt;
  opt.adam_epochs = 20;
  opt.batch = 64;
  opt.lbfgs_iterations = 100;
  auto once = [&](uint64_t seed) {
    mlp net{{3, 24, 24, 3}};
    net.init_random(seed);
    opt.seed = seed;
    auto rep = darwin::neural::train(net, X, Y, opt);
    return std::make_pair(net, rep);
  };
  const auto [a, ra] = once(7);
  const auto [b, rb] = once(7);
  REQUIRE(a.layers() == b.layers());
  for (std::size_t l = 0; l < a.layers(); ++l) {
    CHECK(a.W[l] == b.W[l]); // bit for bit
    CHECK(a.b[l] == b.b[l]);
  }
  CHECK(ra.val_rms == rb.val_rms);
  CHECK(ra.lbfgs_iterations == rb.lbfgs_iterations);
  const auto [c, rc] = once(8);
  CHECK_FALSE(c.W[0] == a.W[0]); // another seed, other weights

  // A cap too short for one epoch: cut, and the report says what was cut.
  opt.max_seconds = 1e-9;
  mlp net{{3, 24, 24, 3}};
  net.init_random(7);
  auto cut = darwin::neural::train(net, X, Y, opt);
  CHECK(cut.cut_by_time);
  CHECK(cut.stop_reason == "time cap");
  const auto w = darwin::neural::cut_warning(cut);
  CHECK(w.find("cut the training: Adam ran 0 of 20 epochs")
        != std::string::npos);
  CHECK(w.find("without --max-time") != std::string::npos);
}
