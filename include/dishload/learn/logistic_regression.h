#pragma once
/// @file
/// L2-regularised logistic regression by Newton's method (IRLS) with a backtracking line search: the
/// paper's p(x | Omega, R) = 1 / (1 + exp(-phi^T theta)), equation (1) of section IV.C.
///
/// Minimises  L(w, b) = sum_i c_i log(1 + exp(-s_i (w . x_i + b))) + (lambda / 2) |w|^2  [+ (lambda/2) b^2
/// when penalize_intercept], s_i = 2 y_i - 1, c_i the example weights. This is scikit-learn's
/// LogisticRegression(C = 1 / lambda) objective with its default unpenalised intercept.

#include <Eigen/Core>

namespace dishload {

struct LogisticConfig {
  double lambda = 1.0;              ///< L2 strength (> 0)
  bool fit_intercept = true;
  bool penalize_intercept = false;  ///< also apply lambda to b (off: scikit-learn's lbfgs/newton behaviour)
  int max_iterations = 100;         ///< Newton steps (>= 1)
  double gradient_tolerance = 1e-10;  ///< stop when |grad L|_inf <= tol * max(1, sum_i c_i)
};

struct LogisticModel {
  Eigen::VectorXd weights;  ///< w, d
  double bias{0.0};         ///< b
  /// Decision value w . x + b for each row of X (n by d).
  Eigen::VectorXd Decision(const Eigen::MatrixXd& X) const;
  /// p(y = 1 | x) = sigmoid(w . x + b) for each row.
  Eigen::VectorXd Probability(const Eigen::MatrixXd& X) const;
};

struct LogisticReport {
  int iterations{0};
  double objective{0.0};      ///< L at the returned point
  double gradient_norm{0.0};  ///< |grad L|_inf at the returned point
  bool converged{false};
};

/// Trains on X (n by d, typically standardised), labels y in {0, 1}, example weights (empty = ones).
/// Throws InvalidInput on a bad training set (see ValidateTrainingSet) or config.
LogisticModel TrainLogistic(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const Eigen::VectorXd& weights,
                            const LogisticConfig& config, LogisticReport* report = nullptr);

/// The objective L and its gradient (d + 1 entries, the last one for b; 0 there when !fit_intercept) at
/// (w, b): for checking optimality.
double LogisticObjective(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const Eigen::VectorXd& weights,
                         const LogisticConfig& config, const LogisticModel& at, Eigen::VectorXd* gradient);

/// Numerically stable sigmoid and log(1 + exp(t)).
double Sigmoid(double t);
double Log1pExp(double t);

}  // namespace dishload
