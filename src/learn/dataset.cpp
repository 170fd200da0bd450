#include "dishload/learn/dataset.h"

#include <cmath>

#include "dishload/core/error.h"

namespace dishload {

void ValidateTrainingSet(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const Eigen::VectorXd& weights,
                         const std::string& what, bool require_both_classes) {
  DISHLOAD_THROW_UNLESS(X.rows() > 0 && X.cols() > 0,
                        what << ": needs at least one example and one feature, got X " << X.rows() << " x "
                             << X.cols());
  DISHLOAD_THROW_UNLESS(y.size() == X.rows(),
                        what << ": " << X.rows() << " feature rows but " << y.size() << " labels");
  if (!X.allFinite()) {
    for (Eigen::Index r = 0; r < X.rows(); ++r)
      for (Eigen::Index c = 0; c < X.cols(); ++c)
        DISHLOAD_THROW_UNLESS(std::isfinite(X(r, c)),
                              what << ": feature " << c << " of example " << r << " is not finite (" << X(r, c)
                                   << ")");
  }
  for (Eigen::Index i = 0; i < y.size(); ++i)
    DISHLOAD_THROW_UNLESS(y[i] == 0 || y[i] == 1, what << ": label " << i << " is " << y[i] << ", must be 0 or 1");
  if (require_both_classes) {
    const int pos = CountPositives(y);
    DISHLOAD_THROW_UNLESS(pos > 0 && pos < y.size(),
                          what << ": needs both classes, got " << pos << " positive and " << (y.size() - pos)
                               << " negative examples");
  }
  if (weights.size() > 0) {
    DISHLOAD_THROW_UNLESS(weights.size() == X.rows(),
                          what << ": " << X.rows() << " examples but " << weights.size() << " weights");
    for (Eigen::Index i = 0; i < weights.size(); ++i)
      DISHLOAD_THROW_UNLESS(std::isfinite(weights[i]) && weights[i] > 0.0,
                            what << ": weight " << i << " is " << weights[i] << ", must be finite and > 0");
  }
}

int CountPositives(const Eigen::VectorXi& y) { return static_cast<int>((y.array() == 1).count()); }

Standardizer Standardizer::Fit(const Eigen::MatrixXd& X) {
  DISHLOAD_THROW_UNLESS(X.rows() > 0 && X.cols() > 0 && X.allFinite(),
                        "standardiser needs a non-empty finite matrix, got " << X.rows() << " x " << X.cols());
  Standardizer s;
  s.mean = X.colwise().mean().transpose();
  s.scale.resize(X.cols());
  for (Eigen::Index c = 0; c < X.cols(); ++c) {
    const double var = (X.col(c).array() - s.mean[c]).square().mean();
    const double sd = std::sqrt(var);
    s.scale[c] = sd < 1e-12 ? 1.0 : sd;
  }
  return s;
}

Standardizer Standardizer::Identity(int d) {
  Standardizer s;
  s.mean = Eigen::VectorXd::Zero(d);
  s.scale = Eigen::VectorXd::Ones(d);
  return s;
}

Eigen::MatrixXd Standardizer::Apply(const Eigen::MatrixXd& X) const {
  DISHLOAD_THROW_UNLESS(X.cols() == mean.size(),
                        "standardiser has " << mean.size() << " features, data has " << X.cols());
  return (X.rowwise() - mean.transpose()).array().rowwise() / scale.transpose().array();
}

Eigen::VectorXd Standardizer::ApplyOne(const Eigen::VectorXd& x) const {
  DISHLOAD_THROW_UNLESS(x.size() == mean.size(),
                        "standardiser has " << mean.size() << " features, vector has " << x.size());
  return (x - mean).cwiseQuotient(scale);
}

Eigen::VectorXd ClassWeights(const Eigen::VectorXi& y, ClassWeighting weighting) {
  Eigen::VectorXd w = Eigen::VectorXd::Ones(y.size());
  if (weighting == ClassWeighting::kNone) return w;
  const int n = static_cast<int>(y.size());
  const int pos = CountPositives(y), neg = n - pos;
  DISHLOAD_THROW_UNLESS(pos > 0 && neg > 0,
                        "balanced class weights need both classes, got " << pos << " positive, " << neg << " negative");
  const double wp = static_cast<double>(n) / (2.0 * pos), wn = static_cast<double>(n) / (2.0 * neg);
  for (int i = 0; i < n; ++i) w[i] = y[i] == 1 ? wp : wn;
  return w;
}

Eigen::MatrixXd SelectRows(const Eigen::MatrixXd& X, const Eigen::VectorXi& rows) {
  Eigen::MatrixXd out(rows.size(), X.cols());
  for (Eigen::Index r = 0; r < rows.size(); ++r) out.row(r) = X.row(rows[r]);
  return out;
}
Eigen::VectorXi SelectEntries(const Eigen::VectorXi& y, const Eigen::VectorXi& rows) {
  Eigen::VectorXi out(rows.size());
  for (Eigen::Index r = 0; r < rows.size(); ++r) out[r] = y[rows[r]];
  return out;
}
Eigen::VectorXd SelectEntries(const Eigen::VectorXd& w, const Eigen::VectorXi& rows) {
  if (w.size() == 0) return w;
  Eigen::VectorXd out(rows.size());
  for (Eigen::Index r = 0; r < rows.size(); ++r) out[r] = w[rows[r]];
  return out;
}

}  // namespace dishload
