// Logistic regression by Newton / IRLS: separable data, optimality (zero gradient, finite differences),
// intercept options, bad input.
#include <cmath>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/learn/dataset.h"
#include "dishload/learn/logistic_regression.h"
#include "dishload/learn/metrics.h"
#include "synthetic.h"

using dishload::LogisticConfig;
using dishload::LogisticModel;
using dishload::Pcg32;

TEST_CASE("logistic regression: separable data, tiny lambda -> zero training error", "[learn][logistic]") {
  Pcg32 rng(dishload::test::TestSeed(11));
  const auto p = dishload::test::SeparableWithMargin(rng, 300, 8, 0.3);
  LogisticConfig cfg;
  cfg.lambda = 1e-6;
  dishload::LogisticReport rep;
  const LogisticModel m = dishload::TrainLogistic(p.X, p.y, {}, cfg, &rep);
  CAPTURE(rep.iterations, rep.gradient_norm);
  CHECK(rep.converged);
  const auto cc = dishload::Confusion(p.y, dishload::Threshold(m.Decision(p.X)));
  CHECK(cc.Error() == 0.0);
}

TEST_CASE("logistic regression: zero gradient at the optimum, analytic gradient = finite differences",
          "[learn][logistic]") {
  Pcg32 rng(dishload::test::TestSeed(12));
  const auto p = dishload::test::GaussianClasses(rng, 400, 6, 0.8);
  const Eigen::VectorXd w = dishload::ClassWeights(p.y, dishload::ClassWeighting::kBalanced);
  struct Case {
    const char* name;
    bool fit_intercept, penalize_intercept;
    bool weighted;
  };
  for (const Case& c : {Case{"intercept", true, false, false}, Case{"no intercept", false, false, false},
                        Case{"penalised intercept", true, true, false}, Case{"balanced weights", true, false, true}}) {
    CAPTURE(c.name);
    LogisticConfig cfg;
    cfg.lambda = 0.5;
    cfg.fit_intercept = c.fit_intercept;
    cfg.penalize_intercept = c.penalize_intercept;
    const Eigen::VectorXd weights = c.weighted ? w : Eigen::VectorXd();
    dishload::LogisticReport rep;
    const LogisticModel m = dishload::TrainLogistic(p.X, p.y, weights, cfg, &rep);
    Eigen::VectorXd g;
    const double L = dishload::LogisticObjective(p.X, p.y, weights, cfg, m, &g);
    CHECK(rep.converged);
    CHECK(rep.iterations < 15);
    CHECK(g.lpNorm<Eigen::Infinity>() < 1e-8);
    CHECK(L == Approx(rep.objective).epsilon(1e-14));
    if (!c.fit_intercept) CHECK(m.bias == 0.0);

    // Finite differences at a point away from the optimum (central, h = 1e-6: error ~ h^2 |L'''| + eps/h).
    LogisticModel q = m;
    for (int k = 0; k < q.weights.size(); ++k) q.weights[k] += 0.3 * std::sin(k + 1.0);
    if (c.fit_intercept) q.bias += 0.2;
    Eigen::VectorXd gq;
    dishload::LogisticObjective(p.X, p.y, weights, cfg, q, &gq);
    const double h = 1e-6;
    for (int k = 0; k <= q.weights.size(); ++k) {
      if (k == q.weights.size() && !c.fit_intercept) continue;
      LogisticModel a = q, b = q;
      if (k < q.weights.size()) {
        a.weights[k] += h;
        b.weights[k] -= h;
      } else {
        a.bias += h;
        b.bias -= h;
      }
      const double fd = (dishload::LogisticObjective(p.X, p.y, weights, cfg, a, nullptr) -
                         dishload::LogisticObjective(p.X, p.y, weights, cfg, b, nullptr)) /
                        (2 * h);
      CAPTURE(k, fd, gq[k]);
      CHECK(std::abs(fd - gq[k]) <= 1e-5 * std::max(1.0, std::abs(gq[k])));
    }
    // And the finite-difference gradient at the optimum is zero too (to FD accuracy).
    for (int k = 0; k < m.weights.size(); ++k) {
      LogisticModel a = m, b = m;
      a.weights[k] += h;
      b.weights[k] -= h;
      const double fd = (dishload::LogisticObjective(p.X, p.y, weights, cfg, a, nullptr) -
                         dishload::LogisticObjective(p.X, p.y, weights, cfg, b, nullptr)) /
                        (2 * h);
      CHECK(std::abs(fd) < 1e-5);
    }
  }
}

TEST_CASE("logistic regression: probabilities are the sigmoid of the decision", "[learn][logistic]") {
  Pcg32 rng(dishload::test::TestSeed(13));
  const auto p = dishload::test::GaussianClasses(rng, 200, 4, 0.5);
  const LogisticModel m = dishload::TrainLogistic(p.X, p.y, {}, LogisticConfig{});
  const Eigen::VectorXd f = m.Decision(p.X), pr = m.Probability(p.X);
  for (int i = 0; i < f.size(); ++i) CHECK(pr[i] == Approx(1.0 / (1.0 + std::exp(-f[i]))).epsilon(1e-14));
  CHECK(dishload::Sigmoid(-800.0) >= 0.0);
  CHECK(dishload::Sigmoid(800.0) == 1.0);
  CHECK(dishload::Log1pExp(800.0) == 800.0);
  CHECK(dishload::Log1pExp(-800.0) == Approx(0.0).margin(1e-300));
}

TEST_CASE("logistic regression: bad input", "[learn][logistic]") {
  Pcg32 rng(dishload::test::TestSeed(14));
  auto p = dishload::test::GaussianClasses(rng, 50, 3, 1.0);
  LogisticConfig cfg;
  auto train = [&](const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const LogisticConfig& c) {
    return dishload::TrainLogistic(X, y, {}, c);
  };
  Eigen::MatrixXd Xnan = p.X;
  Xnan(7, 2) = std::nan("");
  CHECK_THROWS_WITH(train(Xnan, p.y, cfg), Catch::Contains("feature 2 of example 7"));
  CHECK_THROWS_WITH(train(p.X, Eigen::VectorXi::Ones(50), cfg), Catch::Contains("needs both classes"));
  CHECK_THROWS_WITH(train(p.X, p.y.head(40), cfg), Catch::Contains("50 feature rows but 40 labels"));
  Eigen::VectorXi y3 = p.y;
  y3[4] = 2;
  CHECK_THROWS_WITH(train(p.X, y3, cfg), Catch::Contains("label 4 is 2"));
  cfg.lambda = 0.0;
  CHECK_THROWS_WITH(train(p.X, p.y, cfg), Catch::Contains("lambda"));
  cfg.lambda = 1.0;
  CHECK_THROWS_AS(dishload::TrainLogistic(p.X, p.y, Eigen::VectorXd::Ones(3), cfg), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::TrainLogistic(p.X, p.y, -Eigen::VectorXd::Ones(50), cfg), dishload::InvalidInput);
  CHECK_THROWS_AS(train(Eigen::MatrixXd(0, 3), Eigen::VectorXi(0), cfg), dishload::InvalidInput);
}
