#pragma once
/// @file
/// Training-set conventions shared by the trainers, feature standardisation and class weights.
///
/// A training set is X, #examples n by #features d (one example per row), and labels y, n entries each
/// 0 (an invalid placing point) or 1 (valid). Trainers use s_i = 2 y_i - 1 in {-1, +1} internally.
/// Per-example weights c_i > 0 multiply each example's loss (SVMs: its box bound C c_i); an empty weight
/// vector means all ones.

#include <string>

#include <Eigen/Core>

namespace dishload {

/// Throws InvalidInput unless X is non-empty, finite (the message names the first bad row and column),
/// y has X.rows() entries all 0 or 1, both classes are present (when `require_both_classes`), and
/// `weights` is empty or has n finite positive entries. `what` prefixes the message (for example the
/// trainer's name).
void ValidateTrainingSet(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const Eigen::VectorXd& weights = {},
                         const std::string& what = "training set", bool require_both_classes = true);

/// Number of examples with label 1.
int CountPositives(const Eigen::VectorXi& y);

/// Per-feature affine map z = (x - mean) / scale fitted on a training set. Features whose standard
/// deviation is below 1e-12 (constant) get scale 1, so they map to 0 and never divide by zero (as
/// scikit-learn's StandardScaler). The standard deviation is the population one (divide by n).
struct Standardizer {
  Eigen::VectorXd mean;   ///< d
  Eigen::VectorXd scale;  ///< d, all > 0

  static Standardizer Fit(const Eigen::MatrixXd& X);
  /// The identity map on d features.
  static Standardizer Identity(int d);
  int size() const { return static_cast<int>(mean.size()); }
  /// Standardised copy of X (n by d); throws InvalidInput if X.cols() != size().
  Eigen::MatrixXd Apply(const Eigen::MatrixXd& X) const;
  Eigen::VectorXd ApplyOne(const Eigen::VectorXd& x) const;
};

enum class ClassWeighting {
  kNone,      ///< every example weight 1
  kBalanced,  ///< weight n / (2 n_class) for each example of a class (scikit-learn's "balanced")
};

/// Per-example weights for labels y (n entries). With kBalanced both classes carry the same total weight.
Eigen::VectorXd ClassWeights(const Eigen::VectorXi& y, ClassWeighting weighting);

/// Rows `rows` of X and entries of y (and of w when non-empty): helpers for folds and hold-out splits.
Eigen::MatrixXd SelectRows(const Eigen::MatrixXd& X, const Eigen::VectorXi& rows);
Eigen::VectorXi SelectEntries(const Eigen::VectorXi& y, const Eigen::VectorXi& rows);
Eigen::VectorXd SelectEntries(const Eigen::VectorXd& w, const Eigen::VectorXi& rows);

}  // namespace dishload
