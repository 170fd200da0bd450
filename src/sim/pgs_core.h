#pragma once
// The projected Gauss-Seidel sweep, written once for every row representation. A `Rows` type provides
//   int size() const;
//   double Diagonal(int i) const;          // A_ii > 0
//   double Residual(int i) const;          // w_i = (A z + q)_i at the current iterate
//   void Apply(int i, double dz);          // z_i += dz, with whatever bookkeeping keeps Residual() current
//   void Bounds(int i, double* lo, double* hi) const;  // may read the current z (friction rows)
// The dense Blcp path (lcp.cpp) and the simulator's matrix-free contact rows (body velocities) both run
// this loop, so the solver tested against Lemke is the solver the simulator uses.

#include <algorithm>
#include <cmath>

#include "dishload/sim/lcp.h"

namespace dishload::internal {

template <class Rows>
PgsReport RunPgs(Rows& rows, const PgsConfig& config, const double* z_current) {
  PgsReport report;
  const int n = rows.size();
  for (int it = 0; it < config.max_iterations; ++it) {
    double max_change = 0.0;
    for (int i = 0; i < n; ++i) {
      const double zi = z_current[i];
      double target = zi - config.relaxation * rows.Residual(i) / rows.Diagonal(i);
      double lo, hi;
      rows.Bounds(i, &lo, &hi);
      target = std::min(std::max(target, lo), hi);
      const double dz = target - zi;
      if (dz != 0.0) rows.Apply(i, dz);
      max_change = std::max(max_change, std::abs(dz));
    }
    report.iterations = it + 1;
    report.last_change = max_change;
    if (max_change <= config.tolerance) {
      report.converged = true;
      break;
    }
  }
  return report;
}

}  // namespace dishload::internal
