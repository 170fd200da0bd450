// Linear SVM (dual coordinate descent) and RBF SVM (SMO, WSS 2): separable data, KKT conditions of the
// duals, primal-dual consistency, kernel cache independence, Platt scaling, bad input.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/learn/dataset.h"
#include "dishload/learn/metrics.h"
#include "dishload/learn/svm.h"
#include "synthetic.h"

using dishload::Pcg32;
using dishload::SvmReport;

namespace {

// Counts violations of the dual's KKT conditions with margin values m_i = s_i f(x_i):
// a_i = 0 -> m_i >= 1 - tol; 0 < a_i < U_i -> |m_i - 1| <= tol; a_i = U_i -> m_i <= 1 + tol; 0 <= a <= U.
int KktViolations(const SvmReport& rep, const Eigen::VectorXd& f, const Eigen::VectorXi& y, double tol) {
  int bad = 0;
  for (int i = 0; i < y.size(); ++i) {
    const double a = rep.alpha[i], U = rep.upper[i], m = (y[i] == 1 ? 1.0 : -1.0) * f[i];
    bool ok = a >= 0.0 && a <= U;
    if (a <= 0.0) ok = ok && m >= 1.0 - tol;
    else if (a >= U) ok = ok && m <= 1.0 + tol;
    else ok = ok && std::abs(m - 1.0) <= tol;
    if (!ok) {
      ++bad;
      UNSCOPED_INFO("example " << i << ": alpha " << a << " of " << U << ", margin " << m);
    }
  }
  return bad;
}

}  // namespace

TEST_CASE("linear SVM: separable data -> zero training error", "[learn][svm]") {
  Pcg32 rng(dishload::test::TestSeed(21));
  const auto p = dishload::test::SeparableWithMargin(rng, 300, 8, 0.3);
  dishload::LinearSvmConfig cfg;
  cfg.C = 100.0;
  SvmReport rep;
  const auto m = dishload::TrainLinearSvm(p.X, p.y, {}, cfg, &rep);
  CHECK(rep.converged);
  CHECK(dishload::Confusion(p.y, dishload::Threshold(m.Decision(p.X))).Error() == 0.0);
}

TEST_CASE("linear SVM: KKT conditions and w = sum a_i s_i x_i", "[learn][svm]") {
  Pcg32 rng(dishload::test::TestSeed(22));
  const auto p = dishload::test::GaussianClasses(rng, 400, 6, 0.7);
  for (bool balanced : {false, true}) {
    CAPTURE(balanced);
    const Eigen::VectorXd w =
        balanced ? dishload::ClassWeights(p.y, dishload::ClassWeighting::kBalanced) : Eigen::VectorXd();
    dishload::LinearSvmConfig cfg;
    cfg.C = 0.5;
    cfg.tolerance = 1e-8;
    SvmReport rep;
    const auto m = dishload::TrainLinearSvm(p.X, p.y, w, cfg, &rep);
    CHECK(rep.converged);
    CHECK(KktViolations(rep, m.Decision(p.X), p.y, 1e-6) == 0);
    Eigen::VectorXd wsum = Eigen::VectorXd::Zero(6);
    double bsum = 0.0;
    for (int i = 0; i < 400; ++i) {
      const double s = p.y[i] == 1 ? 1.0 : -1.0;
      wsum += rep.alpha[i] * s * p.X.row(i).transpose();
      bsum += rep.alpha[i] * s;  // bias_scale 1: w_b = sum a_i s_i
      if (balanced) CHECK(rep.upper[i] == Approx(cfg.C * w[i]));
    }
    CHECK((wsum - m.weights).lpNorm<Eigen::Infinity>() < 1e-10);
    CHECK(std::abs(bsum - m.bias) < 1e-10);
    CHECK((rep.alpha.array() >= rep.upper.array() - 1e-15).count() > 0);  // overlapping classes: bound SVs
  }
}

TEST_CASE("RBF SVM: separable data (rings) -> zero training error, which a linear SVM cannot reach", "[learn][svm]") {
  Pcg32 rng(dishload::test::TestSeed(23));
  const auto p = dishload::test::Rings(rng, 300, 3);
  dishload::RbfSvmConfig cfg;
  cfg.C = 100.0;
  cfg.gamma = 1.0;
  SvmReport rep;
  const auto m = dishload::TrainRbfSvm(p.X, p.y, {}, cfg, &rep);
  CHECK(rep.converged);
  CHECK(dishload::Confusion(p.y, dishload::Threshold(m.Decision(p.X))).Error() == 0.0);
  const auto lin = dishload::TrainLinearSvm(p.X, p.y, {}, dishload::LinearSvmConfig{});
  CHECK(dishload::Confusion(p.y, dishload::Threshold(lin.Decision(p.X))).Error() > 0.2);
}

TEST_CASE("RBF SVM: KKT conditions, sum s a = 0, support counts", "[learn][svm]") {
  Pcg32 rng(dishload::test::TestSeed(24));
  const auto p = dishload::test::GaussianClasses(rng, 300, 5, 0.6);
  for (bool balanced : {false, true}) {
    CAPTURE(balanced);
    const Eigen::VectorXd w =
        balanced ? dishload::ClassWeights(p.y, dishload::ClassWeighting::kBalanced) : Eigen::VectorXd();
    dishload::RbfSvmConfig cfg;
    cfg.C = 2.0;
    cfg.gamma = 0.2;
    cfg.tolerance = 1e-7;
    SvmReport rep;
    const auto m = dishload::TrainRbfSvm(p.X, p.y, w, cfg, &rep);
    CHECK(rep.converged);
    double sum = 0.0;
    for (int i = 0; i < 300; ++i) sum += (p.y[i] == 1 ? 1.0 : -1.0) * rep.alpha[i];
    CHECK(std::abs(sum) < 1e-10 * cfg.C * 300);
    CHECK(KktViolations(rep, m.Decision(p.X), p.y, 2e-7) == 0);
    CHECK(m.num_support(0) + m.num_support(1) == (rep.alpha.array() > 0.0).count());
    CHECK(m.support_vectors.rows() == m.dual_coef.size());
  }
}

TEST_CASE("RBF SVM: a two-row kernel cache gives the same model as a full one", "[learn][svm]") {
  Pcg32 rng(dishload::test::TestSeed(25));
  const auto p = dishload::test::GaussianClasses(rng, 200, 4, 0.5);
  dishload::RbfSvmConfig big, small;
  small.cache_megabytes = 0.0;
  const auto a = dishload::TrainRbfSvm(p.X, p.y, {}, big);
  const auto b = dishload::TrainRbfSvm(p.X, p.y, {}, small);
  CHECK(a.dual_coef == b.dual_coef);
  CHECK(a.bias == b.bias);
}

TEST_CASE("Platt scaling: monotone in the decision value, recovers a known sigmoid", "[learn][svm][platt]") {
  Pcg32 rng(dishload::test::TestSeed(26));
  // Decision values uniform on [-4, 4], labels drawn with p = 1 / (1 + exp(A f + B)), A = -1.5, B = 0.4.
  const int n = 4000;
  Eigen::VectorXd f(n);
  Eigen::VectorXi y(n);
  for (int i = 0; i < n; ++i) {
    f[i] = rng.Uniform(-4.0, 4.0);
    y[i] = rng.Uniform() < 1.0 / (1.0 + std::exp(-1.5 * f[i] + 0.4)) ? 1 : 0;
  }
  const dishload::PlattScaling pl = dishload::FitPlatt(f, y);
  CHECK(pl.a == Approx(-1.5).margin(0.15));
  CHECK(pl.b == Approx(0.4).margin(0.15));
  double prev = -1.0;
  for (double t = -10.0; t <= 10.0; t += 0.01) {
    const double q = pl.Probability(t);
    CHECK(q >= prev);
    CHECK(q >= 0.0);
    CHECK(q <= 1.0);
    prev = q;
  }
  CHECK(pl.Probability(1e6) == Approx(1.0));
  CHECK(pl.Probability(-1e6) == Approx(0.0).margin(1e-300));

  // On an SVM's decision values for a held-out half.
  const auto p = dishload::test::GaussianClasses(rng, 400, 5, 0.6);
  const Eigen::MatrixXd Xa = p.X.topRows(200), Xb = p.X.bottomRows(200);
  const Eigen::VectorXi ya = p.y.head(200), yb = p.y.tail(200);
  const auto m = dishload::TrainRbfSvm(Xa, ya, {}, dishload::RbfSvmConfig{});
  const Eigen::VectorXd fb = m.Decision(Xb);
  const dishload::PlattScaling ps = dishload::FitPlatt(fb, yb);
  CHECK(ps.a < 0.0);
  std::vector<int> order(200);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int i, int j) { return fb[i] < fb[j]; });
  for (int k = 1; k < 200; ++k) CHECK(ps.Probability(fb[order[k]]) >= ps.Probability(fb[order[k - 1]]));

  CHECK_THROWS_AS(dishload::FitPlatt(f, Eigen::VectorXi::Zero(n)), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::FitPlatt(f.head(10), y), dishload::InvalidInput);
}

TEST_CASE("SVMs: bad input", "[learn][svm]") {
  Pcg32 rng(dishload::test::TestSeed(27));
  const auto p = dishload::test::GaussianClasses(rng, 40, 3, 1.0);
  dishload::LinearSvmConfig lc;
  dishload::RbfSvmConfig rc;
  lc.C = 0.0;
  CHECK_THROWS_WITH(dishload::TrainLinearSvm(p.X, p.y, {}, lc), Catch::Contains("C must be"));
  lc.C = -1.0;
  CHECK_THROWS_AS(dishload::TrainLinearSvm(p.X, p.y, {}, lc), dishload::InvalidInput);
  rc.C = 0.0;
  CHECK_THROWS_WITH(dishload::TrainRbfSvm(p.X, p.y, {}, rc), Catch::Contains("C must be"));
  rc.C = 1.0;
  rc.gamma = 0.0;
  CHECK_THROWS_WITH(dishload::TrainRbfSvm(p.X, p.y, {}, rc), Catch::Contains("gamma must be"));
  rc.gamma = -2.0;
  CHECK_THROWS_AS(dishload::TrainRbfSvm(p.X, p.y, {}, rc), dishload::InvalidInput);
  rc.gamma = 1.0;
  Eigen::MatrixXd Xnan = p.X;
  Xnan(3, 1) = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(dishload::TrainRbfSvm(Xnan, p.y, {}, rc), Catch::Contains("feature 1 of example 3"));
  CHECK_THROWS_WITH(dishload::TrainLinearSvm(Xnan, p.y, {}, dishload::LinearSvmConfig{}),
                    Catch::Contains("not finite"));
  CHECK_THROWS_WITH(dishload::TrainRbfSvm(p.X, Eigen::VectorXi::Zero(40), {}, rc), Catch::Contains("both classes"));
  CHECK_THROWS_WITH(dishload::TrainLinearSvm(p.X, p.y.head(39), {}, dishload::LinearSvmConfig{}),
                    Catch::Contains("40 feature rows but 39 labels"));
}
