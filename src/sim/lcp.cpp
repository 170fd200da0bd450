#include "dishload/sim/lcp.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dishload/core/error.h"
#include "sim/pgs_core.h"

namespace dishload {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

void CheckBlcp(const Blcp& p) {
  const int n = p.size();
  DISHLOAD_THROW_UNLESS(p.A.rows() == n && p.A.cols() == n,
                        "Blcp: A is " << p.A.rows() << " x " << p.A.cols() << " but q has " << n << " rows");
  DISHLOAD_THROW_UNLESS(p.lo.size() == n && p.hi.size() == n,
                        "Blcp: bounds have sizes " << p.lo.size() << " and " << p.hi.size() << ", expected " << n);
  DISHLOAD_THROW_UNLESS(p.friction_of.empty() || static_cast<int>(p.friction_of.size()) == n,
                        "Blcp: friction_of has " << p.friction_of.size() << " entries, expected 0 or " << n);
  DISHLOAD_THROW_UNLESS(p.friction_of.empty() || p.mu.size() == n,
                        "Blcp: mu has " << p.mu.size() << " entries, expected " << n);
  DISHLOAD_THROW_UNLESS(p.A.allFinite() && p.q.allFinite(), "Blcp: A or q contains NaN or infinity");
  for (int i = 0; i < n; ++i) {
    DISHLOAD_THROW_UNLESS(!std::isnan(p.lo[i]) && !std::isnan(p.hi[i]) && p.lo[i] <= p.hi[i],
                          "Blcp: row " << i << " has bounds [" << p.lo[i] << ", " << p.hi[i] << "]");
    if (!p.friction_of.empty() && p.friction_of[i] >= 0) {
      const int j = p.friction_of[i];
      DISHLOAD_THROW_UNLESS(j < n && j != i && (p.friction_of[j] < 0),
                            "Blcp: friction row " << i << " refers to row " << j << ", which is not a normal row");
      DISHLOAD_THROW_UNLESS(std::isfinite(p.mu[i]) && p.mu[i] >= 0.0,
                            "Blcp: friction row " << i << " has mu = " << p.mu[i]);
    }
  }
}

// Dense rows: the residual is recomputed from A and z, so Apply only moves z.
struct DenseRows {
  const Blcp& p;
  Eigen::VectorXd& z;
  int size() const { return p.size(); }
  double Diagonal(int i) const { return p.A(i, i); }
  double Residual(int i) const { return p.A.row(i).dot(z) + p.q[i]; }
  void Apply(int i, double dz) { z[i] += dz; }
  void Bounds(int i, double* lo, double* hi) const { p.Bounds(z, i, lo, hi); }
};
}  // namespace

Blcp Blcp::Standard(const Eigen::MatrixXd& A, const Eigen::VectorXd& q) {
  Blcp p;
  p.A = A;
  p.q = q;
  p.lo = Eigen::VectorXd::Zero(q.size());
  p.hi = Eigen::VectorXd::Constant(q.size(), kInf);
  return p;
}

void Blcp::Bounds(const Eigen::VectorXd& z, int i, double* lo_i, double* hi_i) const {
  if (!friction_of.empty() && friction_of[i] >= 0) {
    const double limit = mu[i] * std::max(0.0, z[friction_of[i]]);
    *lo_i = -limit;
    *hi_i = limit;
  } else {
    *lo_i = lo[i];
    *hi_i = hi[i];
  }
}

double BlcpResidual(const Blcp& p, const Eigen::VectorXd& z) {
  const Eigen::VectorXd w = p.A * z + p.q;
  double r = 0.0;
  for (int i = 0; i < p.size(); ++i) {
    double lo, hi;
    p.Bounds(z, i, &lo, &hi);
    const double projected = std::min(std::max(z[i] - w[i], lo), hi);
    r = std::max(r, std::abs(z[i] - projected));
  }
  return r;
}

PgsReport SolvePgs(const Blcp& problem, const PgsConfig& config, Eigen::VectorXd* z) {
  CheckBlcp(problem);
  DISHLOAD_THROW_UNLESS(z != nullptr, "SolvePgs: z must not be null");
  DISHLOAD_THROW_UNLESS(config.max_iterations >= 1 && config.tolerance >= 0.0 && config.relaxation > 0.0 &&
                            config.relaxation < 2.0,
                        "SolvePgs: bad config: max_iterations = " << config.max_iterations << ", tolerance = "
                                                                  << config.tolerance << ", relaxation = "
                                                                  << config.relaxation);
  const int n = problem.size();
  for (int i = 0; i < n; ++i) {
    DISHLOAD_THROW_UNLESS(problem.A(i, i) > 0.0, "SolvePgs: diagonal A(" << i << "," << i << ") = "
                                                                         << problem.A(i, i) << " must be positive");
  }
  if (z->size() != n || !z->allFinite()) *z = Eigen::VectorXd::Zero(n);
  DenseRows rows{problem, *z};
  PgsReport report = internal::RunPgs(rows, config, z->data());
  report.residual = BlcpResidual(problem, *z);
  return report;
}

LemkeReport SolveLemke(const Eigen::MatrixXd& A, const Eigen::VectorXd& q, Eigen::VectorXd* z, int max_pivots) {
  const int n = static_cast<int>(q.size());
  DISHLOAD_THROW_UNLESS(A.rows() == n && A.cols() == n,
                        "SolveLemke: A is " << A.rows() << " x " << A.cols() << " but q has " << n << " rows");
  DISHLOAD_THROW_UNLESS(A.allFinite() && q.allFinite(), "SolveLemke: A or q contains NaN or infinity");
  DISHLOAD_THROW_UNLESS(z != nullptr, "SolveLemke: z must not be null");
  if (max_pivots < 0) max_pivots = 50 * std::max(n, 1);
  LemkeReport report;
  *z = Eigen::VectorXd::Zero(n);
  if (n == 0 || q.minCoeff() >= 0.0) {
    report.solved = true;
    return report;
  }
  // Tableau [I | -A | -1 | q] over the variables w (0..n-1), z (n..2n-1), z0 (2n); rhs in column 2n+1.
  const int z0 = 2 * n, rhs = 2 * n + 1;
  Eigen::MatrixXd T(n, 2 * n + 2);
  T.leftCols(n).setIdentity();
  T.middleCols(n, n) = -A;
  T.col(z0).setConstant(-1.0);
  T.col(rhs) = q;
  std::vector<int> basis(n);
  for (int i = 0; i < n; ++i) basis[i] = i;
  auto pivot = [&](int r, int c) {
    T.row(r) /= T(r, c);
    for (int i = 0; i < n; ++i) {
      if (i != r && T(i, c) != 0.0) T.row(i) -= T(i, c) * T.row(r);
    }
    const int leaving = basis[r];
    basis[r] = c;
    ++report.pivots;
    return leaving;
  };
  int r0 = 0;
  q.minCoeff(&r0);
  int leaving = pivot(r0, z0);
  const double eps = 1e-12 * std::max(1.0, A.cwiseAbs().maxCoeff());
  while (leaving != z0) {
    if (report.pivots >= max_pivots) break;
    const int entering = leaving < n ? leaving + n : leaving - n;  // complement of the variable that left
    int best = -1;
    double best_ratio = kInf;
    for (int i = 0; i < n; ++i) {
      if (T(i, entering) <= eps) continue;
      const double ratio = T(i, rhs) / T(i, entering);
      const bool better = ratio < best_ratio - 1e-15 ||
                          (ratio <= best_ratio + 1e-15 &&
                           (basis[i] == z0 || (best >= 0 && basis[best] != z0 && basis[i] < basis[best])));
      if (best < 0 || better) {
        best = i;
        best_ratio = ratio;
      }
    }
    if (best < 0) break;  // secondary ray: Lemke's method cannot proceed
    leaving = pivot(best, entering);
  }
  if (leaving == z0) {
    for (int i = 0; i < n; ++i) {
      if (basis[i] >= n && basis[i] < 2 * n) (*z)[basis[i] - n] = std::max(0.0, T(i, rhs));
    }
    report.solved = true;
  }
  report.residual = BlcpResidual(Blcp::Standard(A, q), *z);
  return report;
}

}  // namespace dishload
