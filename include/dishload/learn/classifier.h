#pragma once
/// @file
/// One trained placement classifier of any kind (logistic regression, linear SVM, RBF SVM) with its
/// feature standardisation and probability calibration, trained in one call from raw features; stratified
/// k-fold cross-validation and a grid search over C, gamma and lambda.
///
/// Pipeline of TrainClassifier on raw X (n by d), labels y (0/1):
///   1. Standardizer::Fit(X) (or the identity when `standardize` is off); z = (x - mean) / scale.
///   2. Example weights from `weighting` (balanced: n / (2 n_class)).
///   3. The chosen trainer on (z, y, weights).
///   4. Probabilities: logistic regression's own sigmoid; for the SVMs, Platt scaling fitted on decision
///      values that the final model did not see: k-fold cross-validated ones (default, as LIBSVM) or those
///      of a stratified held-out part (then the SVM is trained on the rest only).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dishload/learn/dataset.h"
#include "dishload/learn/logistic_regression.h"
#include "dishload/learn/svm.h"

namespace dishload {

enum class ModelKind { kLogistic, kLinearSvm, kRbfSvm };

/// "logistic", "linear_svm", "rbf_svm".
std::string ToString(ModelKind kind);

enum class PlattSource {
  kCrossValidation,  ///< fit A, B on `platt_folds`-fold cross-validated decision values (train on all)
  kHoldout,          ///< hold out `platt_holdout_fraction` (stratified), train on the rest, fit on it
  kNone,             ///< no calibration: Probability() throws for SVMs
};

struct TrainerConfig {
  ModelKind kind = ModelKind::kLogistic;
  LogisticConfig logistic;
  LinearSvmConfig linear_svm;
  RbfSvmConfig rbf_svm;
  ClassWeighting weighting = ClassWeighting::kNone;
  bool standardize = true;
  PlattSource platt = PlattSource::kCrossValidation;
  int platt_folds = 5;
  double platt_holdout_fraction = 0.3;
  std::uint64_t seed = 1;  ///< folds and hold-out split (Pcg32)
};

/// A trained classifier. Parameters live in the standardised feature space.
struct Classifier {
  ModelKind kind = ModelKind::kLogistic;
  Standardizer standardizer;
  Eigen::VectorXd weights;          ///< logistic / linear SVM: w (d)
  double bias{0.0};                 ///< all kinds
  Eigen::MatrixXd support_vectors;  ///< RBF: #SV by d (standardised)
  Eigen::VectorXd dual_coef;        ///< RBF: s_i a_i
  double gamma{0.0};                ///< RBF
  bool has_platt{false};
  PlattScaling platt;

  int num_features() const { return standardizer.size(); }
  /// Decision values for raw feature rows X (n by d): w . z + b, or the kernel expansion.
  Eigen::VectorXd Decision(const Eigen::MatrixXd& X) const;
  /// p(valid | x) for each row: the sigmoid for logistic regression, Platt's for the SVMs (throws
  /// InvalidInput if the SVM was trained with PlattSource::kNone).
  Eigen::VectorXd Probability(const Eigen::MatrixXd& X) const;
  /// 1 where Decision > 0.
  Eigen::VectorXi Predict(const Eigen::MatrixXd& X) const;
};

/// Trains on raw features. Throws InvalidInput on a bad training set or config.
Classifier TrainClassifier(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const TrainerConfig& config);

// ---------------------------------------------------------------------------------------------------------
// Cross-validation

/// Fold index (0..k-1) for each example: each class is shuffled with Pcg32(seed) and dealt round-robin,
/// so every fold gets floor or ceil of n_class / k examples of each class. Throws InvalidInput unless
/// 2 <= k <= n.
Eigen::VectorXi StratifiedFolds(const Eigen::VectorXi& y, int k, std::uint64_t seed);

/// Decision values of each example from the model trained on the other folds (no Platt fitting inside).
Eigen::VectorXd CrossValidatedDecisions(const Eigen::MatrixXd& X, const Eigen::VectorXi& y,
                                        const TrainerConfig& config, const Eigen::VectorXi& folds);

enum class CvMetric {
  kError,          ///< plain error of the sign of the decision value
  kBalancedError,  ///< mean of the two classes' error rates
  /// ExpectedPicksRanked of each fold's decision values (metrics.h): how many of the fold's candidates,
  /// tried in the model's order, until a valid one; the figure the placer is judged by.
  kExpectedPicks,
};

struct GridSearchConfig {
  std::vector<double> C_values = {0.01, 0.1, 1.0, 10.0, 100.0};  ///< SVMs
  std::vector<double> gamma_values = {0.01, 0.03, 0.1, 0.3};      ///< RBF SVM
  std::vector<double> lambda_values = {100.0, 10.0, 1.0, 0.1, 0.01, 0.001};  ///< logistic regression
  int folds = 5;
  CvMetric metric = CvMetric::kError;
  std::uint64_t seed = 1;
};

struct GridSearchRow {
  double C{0.0};       ///< 0 when not used by the kind
  double gamma{0.0};
  double lambda{0.0};
  double mean_error{0.0};           ///< mean over folds of the fold's error
  double std_error{0.0};            ///< population std over folds
  double mean_balanced_error{0.0};
  double mean_picks{0.0};           ///< mean over folds of ExpectedPicksRanked
};

struct GridSearchResult {
  std::vector<GridSearchRow> table;  ///< one row per grid point, in grid order (C outer, gamma inner)
  int best_index{-1};
  TrainerConfig best;                ///< `base` with the best parameters filled in
};

/// k-fold stratified cross-validation of `base.kind` over the grid for that kind. Best = lowest mean of
/// the chosen metric; ties (within 1e-12) go to the most regularised model: smaller C, then smaller gamma,
/// larger lambda. The same folds are used for every grid point. Platt fitting is skipped inside the
/// search. Throws InvalidInput on an empty grid or a non-positive value in it.
GridSearchResult GridSearch(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const TrainerConfig& base,
                            const GridSearchConfig& grid);

}  // namespace dishload
