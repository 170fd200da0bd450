#pragma once
/// @file
/// Support vector machines for the placement classifier (the paper's section IV.C trains "the SVM"), with
/// probabilities by Platt scaling.
///
/// * Linear, L1-loss (hinge) C-SVM by dual coordinate descent (Hsieh, Chang, Lin, Keerthi, Sundararajan,
///   ICML 2008, Algorithm 1, with the shrinking of their section 3.2). As in LIBLINEAR (and scikit-learn's LinearSVC), the bias is
///   a weight on a constant extra feature of value `bias_scale`, so it is regularised:
///     min_w  1/2 |w|^2 + 1/2 w_b^2 + sum_i C c_i max(0, 1 - s_i (w . x_i + bias_scale w_b)).
///   Dual: min_a 1/2 a^T Q a - e^T a, 0 <= a_i <= C c_i, Q_ij = s_i s_j (x_i . x_j + bias_scale^2).
/// * RBF-kernel C-SVM, K(x, z) = exp(-gamma |x - z|^2), by SMO with the second-order working-set selection
///   of Fan, Chen & Lin (JMLR 2005, WSS 2) as in LIBSVM, without shrinking, with an LRU cache of kernel
///   rows. Dual: min_a 1/2 a^T Q a - e^T a, 0 <= a_i <= C c_i, s^T a = 0; the bias is LIBSVM's rho.
/// * Platt scaling p(y = 1 | f) = 1 / (1 + exp(A f + B)), fitted by the Newton method with backtracking of
///   Lin, Lin & Weng (Machine Learning 2007), with Platt's regularised targets.
/// Labels y are 0 / 1; s_i = 2 y_i - 1.

#include <cstdint>

#include <Eigen/Core>

namespace dishload {

// ---------------------------------------------------------------------------------------------------------
// Linear SVM

struct LinearSvmConfig {
  double C = 1.0;            ///< > 0
  double bias_scale = 1.0;   ///< value of the constant feature carrying the bias (>= 0; 0: no bias)
  double tolerance = 1e-6;   ///< stop when max - min of the projected gradient is below this
  int max_epochs = 1000000;  ///< passes over the active (unshrunk) variables (>= 1); most are short
  std::uint64_t seed = 1;    ///< order of the coordinates in each pass (Pcg32)
};

struct LinearSvmModel {
  Eigen::VectorXd weights;  ///< w, d
  double bias{0.0};         ///< bias_scale * w_b
  Eigen::VectorXd Decision(const Eigen::MatrixXd& X) const;  ///< X n by d -> w . x + b
};

struct SvmReport {
  int iterations{0};      ///< passes over the active set (linear) or SMO steps (kernel)
  double gap{0.0};        ///< stopping measure at the end (projected-gradient spread / maximal violation)
  bool converged{false};
  Eigen::VectorXd alpha;  ///< the dual variables, n (for checking the KKT conditions)
  Eigen::VectorXd upper;  ///< their upper bounds C c_i, n
};

/// Throws InvalidInput on a bad training set (see ValidateTrainingSet) or config (C <= 0, ...).
LinearSvmModel TrainLinearSvm(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const Eigen::VectorXd& weights,
                              const LinearSvmConfig& config, SvmReport* report = nullptr);

// ---------------------------------------------------------------------------------------------------------
// RBF-kernel SVM

struct RbfSvmConfig {
  double C = 1.0;           ///< > 0
  double gamma = 1.0 / 36;  ///< > 0, 1 / m^2 in the units of the (standardised) features
  double tolerance = 1e-3;  ///< LIBSVM's eps: stop when the maximal violating pair's gap is below this
  long long max_iterations = 0;  ///< SMO steps; 0: max(10^7, 100 n) as LIBSVM
  double cache_megabytes = 200.0;  ///< kernel-row cache (rows are n doubles); at least two rows are kept
};

struct KernelSvmModel {
  Eigen::MatrixXd support_vectors;  ///< #SV by d (examples with a_i > 0)
  Eigen::VectorXd dual_coef;        ///< #SV, s_i a_i
  double bias{0.0};                 ///< -rho
  double gamma{1.0};
  int num_support(int label) const;  ///< SVs with label 1 (dual_coef > 0) or 0 (dual_coef < 0)
  Eigen::VectorXd Decision(const Eigen::MatrixXd& X) const;  ///< sum_k dual_coef_k K(sv_k, x) + bias
};

/// sum_k coef_k exp(-gamma |sv_k - x|^2) + bias for each row x of X (n by d); sv is m by d, coef m.
Eigen::VectorXd RbfDecision(const Eigen::MatrixXd& support_vectors, const Eigen::VectorXd& dual_coef, double bias,
                            double gamma, const Eigen::MatrixXd& X);

KernelSvmModel TrainRbfSvm(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const Eigen::VectorXd& weights,
                           const RbfSvmConfig& config, SvmReport* report = nullptr);

// ---------------------------------------------------------------------------------------------------------
// Platt scaling

struct PlattScaling {
  double a{0.0};
  double b{0.0};
  /// 1 / (1 + exp(a f + b)), computed without overflow. Increasing in f when a < 0.
  double Probability(double decision) const;
};

/// Fits A, B on decision values f (n) with labels y (n, 0/1; both classes needed). Throws InvalidInput on
/// mismatched sizes, non-finite values or a single class.
PlattScaling FitPlatt(const Eigen::VectorXd& decision, const Eigen::VectorXi& y);

}  // namespace dishload
