// The unified classifier (standardisation, class weights, Platt by CV or hold-out), stratified folds and
// the grid search.
#include <cmath>
#include <set>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/learn/classifier.h"
#include "dishload/learn/metrics.h"
#include "synthetic.h"

using dishload::ModelKind;
using dishload::Pcg32;
using dishload::TrainerConfig;

TEST_CASE("stratified folds: balanced per class, seeded", "[learn][cv]") {
  Pcg32 rng(dishload::test::TestSeed(41));
  Eigen::VectorXi y(103);
  for (int i = 0; i < 103; ++i) y[i] = rng.Uniform() < 0.3 ? 1 : 0;
  const int pos = dishload::CountPositives(y), neg = 103 - pos;
  const Eigen::VectorXi f = dishload::StratifiedFolds(y, 5, 7);
  for (int q = 0; q < 5; ++q) {
    int p = 0, m = 0;
    for (int i = 0; i < 103; ++i)
      if (f[i] == q) (y[i] == 1 ? p : m)++;
    CAPTURE(q, p, m, pos, neg);
    CHECK(p >= pos / 5);
    CHECK(p <= (pos + 4) / 5);
    CHECK(m >= neg / 5);
    CHECK(m <= (neg + 4) / 5);
    CHECK(p + m >= 103 / 5);
    CHECK(p + m <= 103 / 5 + 1);
  }
  CHECK(dishload::StratifiedFolds(y, 5, 7) == f);
  CHECK(dishload::StratifiedFolds(y, 5, 8) != f);
  CHECK_THROWS_AS(dishload::StratifiedFolds(y, 1, 7), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::StratifiedFolds(y, 104, 7), dishload::InvalidInput);
}

TEST_CASE("classifier: standardisation is stored and used, and constant features are harmless", "[learn][classifier]") {
  Pcg32 rng(dishload::test::TestSeed(42));
  auto p = dishload::test::GaussianClasses(rng, 300, 5, 0.8);
  p.X.col(1) *= 1000.0;
  p.X.col(2) = p.X.col(2) * 0.001 + Eigen::VectorXd::Constant(300, 50.0);
  p.X.col(4).setConstant(3.0);
  TrainerConfig cfg;
  const dishload::Classifier c = dishload::TrainClassifier(p.X, p.y, cfg);
  CHECK(c.standardizer.scale[4] == 1.0);
  CHECK(c.standardizer.mean[4] == 3.0);
  CHECK(c.standardizer.mean[2] == Approx(50.0).epsilon(1e-3));
  const Eigen::MatrixXd Z = c.standardizer.Apply(p.X);
  CHECK(Z.colwise().mean().cwiseAbs().maxCoeff() < 1e-9);  // column 2: (50 +- 1e-3 - 50) / 1e-3 loses ~1e-11
  CHECK((Z.array().square().colwise().mean() - Eigen::Array<double, 1, 5>(1, 1, 1, 1, 0)).abs().maxCoeff() < 1e-9);
  // Standardised and raw training agree for the scale-invariant parts: predictions identical to training
  // directly on Z with an identity standardiser.
  TrainerConfig raw = cfg;
  raw.standardize = false;
  const dishload::Classifier cz = dishload::TrainClassifier(Z, p.y, raw);
  CHECK((c.Decision(p.X) - cz.Decision(Z)).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(dishload::Confusion(p.y, c.Predict(p.X)).Error() < 0.3);
}

TEST_CASE("classifier: balanced class weights help the minority class", "[learn][classifier]") {
  Pcg32 rng(dishload::test::TestSeed(43));
  const auto p = dishload::test::GaussianClasses(rng, 600, 4, 0.5, 0.12);
  for (ModelKind kind : {ModelKind::kLogistic, ModelKind::kLinearSvm, ModelKind::kRbfSvm}) {
    CAPTURE(dishload::ToString(kind));
    TrainerConfig cfg;
    cfg.kind = kind;
    cfg.platt = dishload::PlattSource::kNone;
    const auto plain = dishload::Confusion(p.y, dishload::TrainClassifier(p.X, p.y, cfg).Predict(p.X));
    cfg.weighting = dishload::ClassWeighting::kBalanced;
    const auto bal = dishload::Confusion(p.y, dishload::TrainClassifier(p.X, p.y, cfg).Predict(p.X));
    CHECK(bal.true_positive > plain.true_positive);
    CHECK(bal.BalancedError() < plain.BalancedError());
  }
  const Eigen::VectorXd w = dishload::ClassWeights(p.y, dishload::ClassWeighting::kBalanced);
  double wp = 0, wn = 0;
  for (int i = 0; i < 600; ++i) (p.y[i] ? wp : wn) += w[i];
  CHECK(wp == Approx(300.0));
  CHECK(wn == Approx(300.0));
}

TEST_CASE("classifier: SVM probabilities by Platt (cross-validated and hold-out) are calibrated and monotone",
          "[learn][classifier][platt]") {
  Pcg32 rng(dishload::test::TestSeed(44));
  const auto p = dishload::test::GaussianClasses(rng, 400, 5, 0.6);
  const auto t = dishload::test::GaussianClasses(rng, 400, 5, 0.6);
  for (ModelKind kind : {ModelKind::kLinearSvm, ModelKind::kRbfSvm}) {
    for (auto src : {dishload::PlattSource::kCrossValidation, dishload::PlattSource::kHoldout}) {
      CAPTURE(dishload::ToString(kind), static_cast<int>(src));
      TrainerConfig cfg;
      cfg.kind = kind;
      cfg.platt = src;
      const dishload::Classifier c = dishload::TrainClassifier(p.X, p.y, cfg);
      REQUIRE(c.has_platt);
      CHECK(c.platt.a < 0.0);
      const Eigen::VectorXd f = c.Decision(t.X), pr = c.Probability(t.X);
      for (int i = 0; i < 400; ++i)
        for (int j = 0; j < 400; j += 37)
          if (f[i] > f[j]) CHECK(pr[i] >= pr[j]);
      // Calibration: the mean predicted probability is near the positive rate on fresh data.
      CHECK(pr.mean() == Approx(static_cast<double>(dishload::CountPositives(t.y)) / 400).margin(0.06));
    }
  }
  TrainerConfig none;
  none.kind = ModelKind::kRbfSvm;
  none.platt = dishload::PlattSource::kNone;
  const dishload::Classifier c = dishload::TrainClassifier(p.X, p.y, none);
  CHECK_THROWS_WITH(c.Probability(t.X), Catch::Contains("no Platt calibration"));
}

TEST_CASE("grid search: picks a sensible C, gamma and lambda", "[learn][cv]") {
  Pcg32 rng(dishload::test::TestSeed(45));
  SECTION("linear SVM, unstandardised data far from the origin: a tiny C cannot place the (penalised) bias") {
    // With C -> 0 every alpha sits at C and w -> C sum_i s_i x_i, which points along the data's offset
    // weighted by the class imbalance, not between the classes.
    auto p = dishload::test::GaussianClasses(rng, 300, 4, 1.5, 0.3);
    p.X.array() += 5.0;
    TrainerConfig base;
    base.kind = ModelKind::kLinearSvm;
    base.standardize = false;
    base.linear_svm.tolerance = 1e-3;  // ill-conditioned (offset 5): keep the large-C fits short
    dishload::GridSearchConfig grid;
    grid.C_values = {1e-4, 1e-2, 1.0};
    const auto r = dishload::GridSearch(p.X, p.y, base, grid);
    REQUIRE(r.table.size() == 3);
    CHECK(r.best_index > 0);
    CHECK(r.table[0].mean_error > r.table[r.best_index].mean_error + 0.05);
    CHECK(r.best.linear_svm.C == r.table[r.best_index].C);
    for (const auto& row : r.table) {
      CHECK(row.mean_error >= 0.0);
      CHECK(row.mean_balanced_error >= 0.0);
      CHECK(row.std_error >= 0.0);
    }
  }
  SECTION("RBF SVM on rings: a tiny gamma is nearly linear and fails") {
    const auto p = dishload::test::Rings(rng, 200, 3);
    TrainerConfig base;
    base.kind = ModelKind::kRbfSvm;
    base.standardize = false;
    dishload::GridSearchConfig grid;
    grid.C_values = {1.0, 10.0};
    grid.gamma_values = {1e-4, 1.0};
    grid.folds = 4;
    const auto r = dishload::GridSearch(p.X, p.y, base, grid);
    REQUIRE(r.table.size() == 4);
    CHECK(r.best.rbf_svm.gamma == 1.0);
    CHECK(r.table[r.best_index].mean_error < 0.05);
    // Ties go to the smaller C.
    if (r.table[1].mean_error == r.table[3].mean_error) CHECK(r.best.rbf_svm.C == 1.0);
  }
  SECTION("logistic: huge lambda shrinks to the prior") {
    const auto p = dishload::test::GaussianClasses(rng, 300, 4, 0.7, 0.3);
    TrainerConfig base;
    dishload::GridSearchConfig grid;
    grid.lambda_values = {1e5, 1.0, 0.01};
    grid.metric = dishload::CvMetric::kBalancedError;
    const auto r = dishload::GridSearch(p.X, p.y, base, grid);
    CHECK(r.best.logistic.lambda != 1e5);
    CHECK(r.table[0].mean_balanced_error > 0.45);
  }
  SECTION("bad grids") {
    const auto p = dishload::test::GaussianClasses(rng, 100, 3, 0.7);
    TrainerConfig base;
    base.kind = ModelKind::kRbfSvm;
    dishload::GridSearchConfig grid;
    grid.gamma_values = {};
    CHECK_THROWS_WITH(dishload::GridSearch(p.X, p.y, base, grid), Catch::Contains("gamma grid is empty"));
    grid.gamma_values = {0.1, -1.0};
    CHECK_THROWS_WITH(dishload::GridSearch(p.X, p.y, base, grid), Catch::Contains("gamma = -1"));
    grid.gamma_values = {0.1};
    grid.C_values = {0.0};
    CHECK_THROWS_AS(dishload::GridSearch(p.X, p.y, base, grid), dishload::InvalidInput);
  }
}

TEST_CASE("grid search: the expected-picks metric is the fold mean of ExpectedPicksRanked and picks its minimum",
          "[learn][cv]") {
  Pcg32 rng(dishload::test::TestSeed(46));
  // Imbalanced classes (about 1 in 6 positive), as placing points are.
  auto p = dishload::test::GaussianClasses(rng, 240, 5, 1.0, 0.15);
  TrainerConfig base;
  base.kind = ModelKind::kLogistic;
  base.weighting = dishload::ClassWeighting::kBalanced;
  dishload::GridSearchConfig grid;
  grid.lambda_values = {1000.0, 1.0, 0.01};
  grid.folds = 4;
  grid.metric = dishload::CvMetric::kExpectedPicks;
  const auto r = dishload::GridSearch(p.X, p.y, base, grid);
  REQUIRE(r.table.size() == 3);
  const Eigen::VectorXi folds = dishload::StratifiedFolds(p.y, grid.folds, grid.seed);
  for (std::size_t g = 0; g < r.table.size(); ++g) {
    TrainerConfig c = base;
    c.platt = dishload::PlattSource::kNone;
    c.logistic.lambda = r.table[g].lambda;
    const Eigen::VectorXd f = dishload::CrossValidatedDecisions(p.X, p.y, c, folds);
    double mean = 0;
    for (int q = 0; q < grid.folds; ++q) {
      std::vector<int> lab;
      std::vector<double> dec;
      for (int i = 0; i < p.y.size(); ++i) {
        if (folds[i] != q) continue;
        lab.push_back(p.y[i]);
        dec.push_back(f[i]);
      }
      mean += dishload::ExpectedPicksRanked(Eigen::Map<Eigen::VectorXi>(lab.data(), static_cast<int>(lab.size())),
                                            Eigen::Map<Eigen::VectorXd>(dec.data(), static_cast<int>(dec.size()))) /
              grid.folds;
    }
    CAPTURE(g);
    CHECK(r.table[g].mean_picks == Approx(mean).epsilon(1e-12));
    CHECK(r.table[g].mean_picks >= 1.0);
    CHECK(r.table[r.best_index].mean_picks <= r.table[g].mean_picks);
  }
  CHECK(r.best.logistic.lambda == r.table[r.best_index].lambda);
}
