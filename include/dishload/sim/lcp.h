#pragma once
/// @file
/// Linear complementarity problems with bounds, as the contact solver poses them, and two solvers:
/// our projected Gauss-Seidel (the simulator's workhorse, warm-startable, allocation-free once sized) and
/// Lemke's complementary pivoting (exact, for small problems and for checking PGS).
///
/// The bounded LCP (BLCP): find z with lo <= z <= hi and w = A z + q such that for each row i
///   z_i = lo_i  =>  w_i >= 0,     z_i = hi_i  =>  w_i <= 0,     lo_i < z_i < hi_i  =>  w_i = 0.
/// A friction row i may take its bounds from a normal row: with `friction_of[i] = j >= 0` the bounds are
/// [-mu_i z_j, mu_i z_j] (Coulomb's law as a box, Anitescu & Potra 1997), updated as z_j changes.
/// The standard LCP (0 <= z perp A z + q >= 0) is the case lo = 0, hi = +inf, no friction rows.

#include <vector>

#include <Eigen/Core>

namespace dishload {

/// A bounded LCP with optional friction coupling. Sizes: A n x n, every vector n.
struct Blcp {
  Eigen::MatrixXd A;
  Eigen::VectorXd q;
  Eigen::VectorXd lo;           ///< lower bounds (may be -inf); ignored for friction rows
  Eigen::VectorXd hi;           ///< upper bounds (may be +inf); ignored for friction rows
  std::vector<int> friction_of; ///< empty, or per row: the normal row whose impulse bounds it, or -1
  Eigen::VectorXd mu;           ///< per row friction coefficient (used where friction_of[i] >= 0)

  /// A standard LCP (lo = 0, hi = inf) of size n.
  static Blcp Standard(const Eigen::MatrixXd& A, const Eigen::VectorXd& q);
  int size() const { return static_cast<int>(q.size()); }
  /// The effective bounds of row i for the current z.
  void Bounds(const Eigen::VectorXd& z, int i, double* lo_i, double* hi_i) const;
};

/// Natural-map residual max_i |z_i - clamp(z_i - w_i, lo_i, hi_i)|, zero exactly at a solution.
double BlcpResidual(const Blcp& problem, const Eigen::VectorXd& z);

struct PgsConfig {
  int max_iterations = 100;     ///< sweeps over all rows (>= 1)
  double tolerance = 1e-10;     ///< stop when the largest change of z over a sweep is below this
  double relaxation = 1.0;      ///< successive over-relaxation factor in (0, 2)
};

struct PgsReport {
  int iterations{0};            ///< sweeps done
  double last_change{0.0};      ///< largest |delta z| in the last sweep
  double residual{0.0};         ///< BlcpResidual at the returned z
  bool converged{false};        ///< last_change <= tolerance
};

/// Projected Gauss-Seidel on a BLCP whose diagonal is positive. `z` holds the warm start on entry (resized
/// and zeroed if its size is wrong) and the solution on return. Throws InvalidInput on mismatched sizes, a
/// non-positive or NaN diagonal, NaN data or a bad config. Deterministic (fixed row order).
PgsReport SolvePgs(const Blcp& problem, const PgsConfig& config, Eigen::VectorXd* z);

struct LemkeReport {
  bool solved{false};           ///< false when the method terminated on a secondary ray
  int pivots{0};
  double residual{0.0};
};

/// Lemke's method for the standard LCP 0 <= z perp A z + q >= 0 (covering vector of ones, Bland-style
/// tie breaking). Guaranteed to find a solution for P-matrices and for positive semi-definite A when one
/// exists. `max_pivots` bounds the work (default 50 n). Throws InvalidInput on bad sizes or NaN data.
LemkeReport SolveLemke(const Eigen::MatrixXd& A, const Eigen::VectorXd& q, Eigen::VectorXd* z,
                       int max_pivots = -1);

}  // namespace dishload
