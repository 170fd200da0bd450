// The unified classifier, its trainer, cross-validation and grid search. See classifier.h.
#include "dishload/learn/classifier.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <vector>

#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/learn/metrics.h"

namespace dishload {

std::string ToString(ModelKind kind) {
  switch (kind) {
    case ModelKind::kLogistic: return "logistic";
    case ModelKind::kLinearSvm: return "linear_svm";
    case ModelKind::kRbfSvm: return "rbf_svm";
  }
  return "unknown";
}

Eigen::VectorXd Classifier::Decision(const Eigen::MatrixXd& X) const {
  DISHLOAD_THROW_UNLESS(X.cols() == num_features(),
                        "classifier expects " << num_features() << " features, got " << X.cols());
  const Eigen::MatrixXd Z = standardizer.Apply(X);
  if (kind == ModelKind::kRbfSvm) return RbfDecision(support_vectors, dual_coef, bias, gamma, Z);
  return (Z * weights).array() + bias;
}

Eigen::VectorXd Classifier::Probability(const Eigen::MatrixXd& X) const {
  const Eigen::VectorXd f = Decision(X);
  if (kind == ModelKind::kLogistic && !has_platt) return f.unaryExpr([](double t) { return Sigmoid(t); });
  DISHLOAD_THROW_UNLESS(has_platt, ToString(kind) << " classifier has no Platt calibration (trained with "
                                                     "PlattSource::kNone), so it gives no probabilities");
  return f.unaryExpr([this](double t) { return platt.Probability(t); });
}

Eigen::VectorXi Classifier::Predict(const Eigen::MatrixXd& X) const { return Threshold(Decision(X), 0.0); }

namespace {

// Trains the chosen model on (X, y) without calibration.
Classifier TrainRaw(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const TrainerConfig& config) {
  ValidateTrainingSet(X, y, {}, "classifier training set");
  Classifier c;
  c.kind = config.kind;
  c.standardizer = config.standardize ? Standardizer::Fit(X) : Standardizer::Identity(static_cast<int>(X.cols()));
  const Eigen::MatrixXd Z = c.standardizer.Apply(X);
  const Eigen::VectorXd w = ClassWeights(y, config.weighting);
  switch (config.kind) {
    case ModelKind::kLogistic: {
      const LogisticModel m = TrainLogistic(Z, y, w, config.logistic);
      c.weights = m.weights;
      c.bias = m.bias;
      break;
    }
    case ModelKind::kLinearSvm: {
      const LinearSvmModel m = TrainLinearSvm(Z, y, w, config.linear_svm);
      c.weights = m.weights;
      c.bias = m.bias;
      break;
    }
    case ModelKind::kRbfSvm: {
      const KernelSvmModel m = TrainRbfSvm(Z, y, w, config.rbf_svm);
      c.support_vectors = m.support_vectors;
      c.dual_coef = m.dual_coef;
      c.bias = m.bias;
      c.gamma = m.gamma;
      break;
    }
  }
  return c;
}

int MinorityCount(const Eigen::VectorXi& y) {
  const int pos = CountPositives(y);
  return std::min(pos, static_cast<int>(y.size()) - pos);
}

}  // namespace

Classifier TrainClassifier(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const TrainerConfig& config) {
  ValidateTrainingSet(X, y, {}, "classifier training set");
  if (config.kind == ModelKind::kLogistic || config.platt == PlattSource::kNone) return TrainRaw(X, y, config);
  TrainerConfig inner = config;
  inner.platt = PlattSource::kNone;
  if (config.platt == PlattSource::kCrossValidation) {
    const int k = std::min(config.platt_folds, MinorityCount(y));
    DISHLOAD_THROW_UNLESS(config.platt_folds >= 2 && k >= 2,
                          "Platt scaling by cross-validation needs platt_folds >= 2 and at least 2 examples of each "
                          "class, got platt_folds = " << config.platt_folds << ", minority class size "
                                                      << MinorityCount(y));
    const Eigen::VectorXi folds = StratifiedFolds(y, k, config.seed);
    const Eigen::VectorXd f = CrossValidatedDecisions(X, y, inner, folds);
    Classifier c = TrainRaw(X, y, inner);
    c.platt = FitPlatt(f, y);
    c.has_platt = true;
    return c;
  }
  // Hold-out: the first ceil(fraction * n_class) of each shuffled class.
  DISHLOAD_THROW_UNLESS(config.platt_holdout_fraction > 0.0 && config.platt_holdout_fraction < 1.0,
                        "platt_holdout_fraction must be in (0, 1), got " << config.platt_holdout_fraction);
  DISHLOAD_THROW_UNLESS(MinorityCount(y) >= 2, "Platt hold-out needs at least 2 examples of each class");
  Pcg32 rng(config.seed);
  std::vector<int> fit_rows, hold_rows;
  for (int label = 0; label <= 1; ++label) {
    std::vector<int> idx;
    for (int i = 0; i < y.size(); ++i)
      if (y[i] == label) idx.push_back(i);
    for (int k = static_cast<int>(idx.size()) - 1; k > 0; --k)
      std::swap(idx[k], idx[rng.Below(static_cast<std::uint32_t>(k + 1))]);
    int h = static_cast<int>(std::ceil(config.platt_holdout_fraction * idx.size()));
    h = std::clamp(h, 1, static_cast<int>(idx.size()) - 1);
    hold_rows.insert(hold_rows.end(), idx.begin(), idx.begin() + h);
    fit_rows.insert(fit_rows.end(), idx.begin() + h, idx.end());
  }
  std::sort(fit_rows.begin(), fit_rows.end());
  std::sort(hold_rows.begin(), hold_rows.end());
  const Eigen::VectorXi fr = Eigen::Map<const Eigen::VectorXi>(fit_rows.data(), fit_rows.size());
  const Eigen::VectorXi hr = Eigen::Map<const Eigen::VectorXi>(hold_rows.data(), hold_rows.size());
  Classifier c = TrainRaw(SelectRows(X, fr), SelectEntries(y, fr), inner);
  c.platt = FitPlatt(c.Decision(SelectRows(X, hr)), SelectEntries(y, hr));
  c.has_platt = true;
  return c;
}

// ---------------------------------------------------------------------------------------------------------

Eigen::VectorXi StratifiedFolds(const Eigen::VectorXi& y, int k, std::uint64_t seed) {
  const int n = static_cast<int>(y.size());
  DISHLOAD_THROW_UNLESS(k >= 2 && k <= n, "stratified folds need 2 <= k <= n, got k = " << k << ", n = " << n);
  for (int i = 0; i < n; ++i)
    DISHLOAD_THROW_UNLESS(y[i] == 0 || y[i] == 1, "stratified folds: label " << i << " is " << y[i]);
  Eigen::VectorXi fold(n);
  Pcg32 rng(seed);
  int offset = 0;  // continue the round robin across classes so fold sizes stay balanced
  for (int label = 0; label <= 1; ++label) {
    std::vector<int> idx;
    for (int i = 0; i < n; ++i)
      if (y[i] == label) idx.push_back(i);
    for (int q = static_cast<int>(idx.size()) - 1; q > 0; --q)
      std::swap(idx[q], idx[rng.Below(static_cast<std::uint32_t>(q + 1))]);
    for (std::size_t q = 0; q < idx.size(); ++q) fold[idx[q]] = static_cast<int>((offset + q) % k);
    offset = static_cast<int>((offset + idx.size()) % k);
  }
  return fold;
}

Eigen::VectorXd CrossValidatedDecisions(const Eigen::MatrixXd& X, const Eigen::VectorXi& y,
                                        const TrainerConfig& config, const Eigen::VectorXi& folds) {
  ValidateTrainingSet(X, y, {}, "cross-validation set");
  DISHLOAD_THROW_UNLESS(folds.size() == y.size(), folds.size() << " fold indices for " << y.size() << " examples");
  const int k = folds.maxCoeff() + 1;
  TrainerConfig inner = config;
  inner.platt = PlattSource::kNone;
  Eigen::VectorXd f(y.size());
  for (int q = 0; q < k; ++q) {
    std::vector<int> tr, te;
    for (int i = 0; i < y.size(); ++i) (folds[i] == q ? te : tr).push_back(i);
    if (te.empty()) continue;
    const Eigen::VectorXi tri = Eigen::Map<const Eigen::VectorXi>(tr.data(), tr.size());
    const Eigen::VectorXi tei = Eigen::Map<const Eigen::VectorXi>(te.data(), te.size());
    const Classifier c = TrainRaw(SelectRows(X, tri), SelectEntries(y, tri), inner);
    const Eigen::VectorXd ft = c.Decision(SelectRows(X, tei));
    for (Eigen::Index r = 0; r < tei.size(); ++r) f[tei[r]] = ft[r];
  }
  return f;
}

GridSearchResult GridSearch(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const TrainerConfig& base,
                            const GridSearchConfig& grid) {
  ValidateTrainingSet(X, y, {}, "grid search set");
  auto check = [](const std::vector<double>& v, const char* name) {
    DISHLOAD_THROW_UNLESS(!v.empty(), "grid search: the " << name << " grid is empty");
    for (double x : v) DISHLOAD_THROW_UNLESS(std::isfinite(x) && x > 0.0, "grid search: " << name << " = " << x
                                                                                         << " must be > 0");
  };
  std::vector<GridSearchRow> table;
  switch (base.kind) {
    case ModelKind::kLogistic:
      check(grid.lambda_values, "lambda");
      for (double l : grid.lambda_values) table.push_back({0.0, 0.0, l, 0, 0, 0, 0});
      break;
    case ModelKind::kLinearSvm:
      check(grid.C_values, "C");
      for (double C : grid.C_values) table.push_back({C, 0.0, 0.0, 0, 0, 0, 0});
      break;
    case ModelKind::kRbfSvm:
      check(grid.C_values, "C");
      check(grid.gamma_values, "gamma");
      for (double C : grid.C_values)
        for (double g : grid.gamma_values) table.push_back({C, g, 0.0, 0, 0, 0, 0});
      break;
  }
  DISHLOAD_THROW_UNLESS(grid.folds >= 2 && grid.folds <= MinorityCount(y),
                        "grid search needs 2 <= folds <= size of the smaller class, got folds = "
                            << grid.folds << ", smaller class " << MinorityCount(y));
  const Eigen::VectorXi folds = StratifiedFolds(y, grid.folds, grid.seed);
  auto configure = [&](const GridSearchRow& row) {
    TrainerConfig c = base;
    c.platt = PlattSource::kNone;
    if (base.kind == ModelKind::kLogistic) c.logistic.lambda = row.lambda;
    if (base.kind == ModelKind::kLinearSvm) c.linear_svm.C = row.C;
    if (base.kind == ModelKind::kRbfSvm) {
      c.rbf_svm.C = row.C;
      c.rbf_svm.gamma = row.gamma;
    }
    return c;
  };
  const int rows = static_cast<int>(table.size());
  std::vector<std::exception_ptr> errors(rows);
#pragma omp parallel for schedule(dynamic, 1)
  for (int r = 0; r < rows; ++r) {
    try {
      const Eigen::VectorXd f = CrossValidatedDecisions(X, y, configure(table[r]), folds);
      std::vector<double> err(grid.folds, 0.0), berr(grid.folds, 0.0), picks(grid.folds, 0.0);
      for (int q = 0; q < grid.folds; ++q) {
        std::vector<int> lab, pred;
        std::vector<double> dec;
        for (int i = 0; i < y.size(); ++i)
          if (folds[i] == q) {
            lab.push_back(y[i]);
            pred.push_back(f[i] > 0.0 ? 1 : 0);
            dec.push_back(f[i]);
          }
        const Eigen::Map<const Eigen::VectorXi> lab_q(lab.data(), static_cast<Eigen::Index>(lab.size()));
        const ConfusionCounts cc =
            Confusion(lab_q, Eigen::Map<const Eigen::VectorXi>(pred.data(), static_cast<Eigen::Index>(pred.size())));
        err[q] = cc.Error();
        berr[q] = cc.BalancedError();
        // Every fold holds both classes (stratified, folds <= smaller class), so this is finite.
        picks[q] = ExpectedPicksRanked(lab_q, Eigen::Map<const Eigen::VectorXd>(dec.data(),
                                                                                  static_cast<Eigen::Index>(dec.size())));
      }
      double m = 0, mb = 0, mp = 0, v = 0;
      for (int q = 0; q < grid.folds; ++q) {
        m += err[q] / grid.folds;
        mb += berr[q] / grid.folds;
        mp += picks[q] / grid.folds;
      }
      table[r].mean_picks = mp;
      for (int q = 0; q < grid.folds; ++q) v += (err[q] - m) * (err[q] - m) / grid.folds;
      table[r].mean_error = m;
      table[r].mean_balanced_error = mb;
      table[r].std_error = std::sqrt(v);
    } catch (...) {
      errors[r] = std::current_exception();
    }
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);

  GridSearchResult result;
  result.table = table;
  auto score = [&](const GridSearchRow& r) {
    switch (grid.metric) {
      case CvMetric::kError: return r.mean_error;
      case CvMetric::kBalancedError: return r.mean_balanced_error;
      case CvMetric::kExpectedPicks: return r.mean_picks;
    }
    return r.mean_balanced_error;
  };
  // "More regularised" ordering for ties: smaller C, then smaller gamma, then larger lambda.
  auto simpler = [](const GridSearchRow& a, const GridSearchRow& b) {
    if (a.C != b.C) return a.C < b.C;
    if (a.gamma != b.gamma) return a.gamma < b.gamma;
    return a.lambda > b.lambda;
  };
  for (int r = 0; r < rows; ++r) {
    if (result.best_index < 0) {
      result.best_index = r;
      continue;
    }
    const GridSearchRow& best = table[result.best_index];
    const double d = score(table[r]) - score(best);
    if (d < -1e-12 || (std::abs(d) <= 1e-12 && simpler(table[r], best))) result.best_index = r;
  }
  result.best = configure(table[result.best_index]);
  result.best.platt = base.platt;
  return result;
}

}  // namespace dishload
