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

TEST_CASE("L-BFGS stops when the validation error has converged, and not "
          "before",
          "[neural][mlp]") {
  const int n = 2000;
  Eigen::MatrixXd X(2, n), Y(3, n);
  std::mt19937_64 rng{11};
  std::uniform_real_distribution<double> u{-1.5, 1.5};
  for (int i = 0; i < n; ++i) {
    double a = u(rng), b = u(rng);
    X.col(i) << a, b;
    Y.col(i) << 0.4 * std::cos(a) + 0.3 * std::cos(a + b),
      0.4 * std::sin(a) + 0.3 * std::sin(a + b), 0.2 * std::sin(b);
  }
  mlp net{{2, 8, 3}};
  net.init_random(3);
  darwin::neural::train_options opt;
  opt.adam_epochs = 5;
  opt.lbfgs_iterations = 20000;
  opt.patience = 1000000; // only the convergence rule ends it
  opt.converge_window = 200;
  opt.converge_fraction = 0.05;
  std::vector<double> best; // the best validation error at each validation
  opt.progress = [&](const char* phase, int, int, double, double val) {
    if (std::string(phase) == "lbfgs")
      best.push_back(best.empty() ? val : std::min(best.back(), val));
  };
  auto rep = darwin::neural::train(net, X, Y, opt);
  CHECK(rep.stop_reason == "converged");
  CHECK(rep.lbfgs_iterations < 20000);
  CHECK(rep.converge_window == 200);
  REQUIRE(best.size() == static_cast<std::size_t>(rep.lbfgs_iterations / 10));
  const std::size_t back = 200 / 10;
  REQUIRE(best.size() > back);
  // At the stop: less than 5 % better than 200 iterations before ...
  const double gain =
    (best[best.size() - 1 - back] - best.back()) / best[best.size() - 1 - back];
  CHECK(gain < 0.05);
  CHECK(rep.window_gain == Approx(gain));
  // ... and at every validation before it, at least 5 %.
  for (std::size_t k = back; k + 1 < best.size(); ++k)
    CHECK((best[k - back] - best[k]) / best[k - back] >= 0.05);
  // The rule off: the same training runs on past that point.
  opt.converge_fraction = 0;
  opt.lbfgs_iterations = rep.lbfgs_iterations + 50;
  mlp again{{2, 8, 3}};
  again.init_random(3);
  best.clear();
  auto all = darwin::neural::train(again, X, Y, opt);
  CHECK(all.stop_reason == "done");
  CHECK(all.lbfgs_iterations == rep.lbfgs_iterations + 50);
}
