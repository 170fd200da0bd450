// PGS and Lemke on LCPs whose solutions are known by construction, on each other, and on friction BLCPs
// whose complementarity conditions are checked row by row.
#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/sim/lcp.h"

using dishload::Blcp;
using dishload::Pcg32;

namespace {

Eigen::MatrixXd RandomMatrix(Pcg32& rng, int rows, int cols) {
  Eigen::MatrixXd M(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) M(i, j) = rng.Normal();
  return M;
}

// Symmetric positive definite: B B^T + 0.1 I.
Eigen::MatrixXd RandomSpd(Pcg32& rng, int n) {
  const Eigen::MatrixXd B = RandomMatrix(rng, n, n);
  return B * B.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
}

// A known solution: a random partition into z > 0 (w = 0) and z = 0 (w > 0); q = w - A z.
void MakeKnownSolution(Pcg32& rng, const Eigen::MatrixXd& A, Eigen::VectorXd* z, Eigen::VectorXd* q) {
  const int n = static_cast<int>(A.rows());
  Eigen::VectorXd w = Eigen::VectorXd::Zero(n);
  *z = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    if (rng.Uniform() < 0.5) {
      (*z)[i] = rng.Uniform(0.1, 2.0);
    } else {
      w[i] = rng.Uniform(0.1, 2.0);
    }
  }
  *q = w - A * *z;
}

}  // namespace

TEST_CASE("lcp: Lemke recovers known solutions of random SPD and P-matrix LCPs", "[sim][lcp]") {
  Pcg32 rng(dishload::test::TestSeed());
  const int cases = dishload::test::TestCount(200);
  int failures = 0;
  for (int c = 0; c < cases; ++c) {
    const int n = 1 + static_cast<int>(rng.Below(25));
    Eigen::MatrixXd A = RandomSpd(rng, n);
    if (c % 2 == 1) {
      // Non-symmetric P-matrix: strictly row diagonally dominant with a positive diagonal.
      A = RandomMatrix(rng, n, n);
      for (int i = 0; i < n; ++i) A(i, i) = A.row(i).cwiseAbs().sum() + 0.5;
    }
    Eigen::VectorXd z_star, q, z;
    MakeKnownSolution(rng, A, &z_star, &q);
    const auto report = dishload::SolveLemke(A, q, &z);
    // Solutions of P-matrix LCPs are unique, so z must be z_star up to rounding.
    const bool ok = report.solved && (z - z_star).cwiseAbs().maxCoeff() < 1e-8 && report.residual < 1e-9;
    if (!ok) {
      ++failures;
      UNSCOPED_INFO("case " << c << " n = " << n << " solved " << report.solved << " err "
                            << (z - z_star).cwiseAbs().maxCoeff());
    }
  }
  CHECK(failures == 0);
}

TEST_CASE("lcp: PGS converges to the known solution on random SPD LCPs and agrees with Lemke",
          "[sim][lcp]") {
  Pcg32 rng(dishload::test::TestSeed() + 1);
  const int cases = dishload::test::TestCount(100);
  int failures = 0;
  for (int c = 0; c < cases; ++c) {
    const int n = 1 + static_cast<int>(rng.Below(12));
    // Well conditioned, as contact Delassus matrices of a few contacts are after regularisation.
    const Eigen::MatrixXd B = RandomMatrix(rng, n, n);
    const Eigen::MatrixXd A = B * B.transpose() / n + Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd z_star, q, z_lemke, z_pgs;
    MakeKnownSolution(rng, A, &z_star, &q);
    dishload::SolveLemke(A, q, &z_lemke);
    const auto report = dishload::SolvePgs(Blcp::Standard(A, q), {5000, 1e-13, 1.0}, &z_pgs);
    const double err = (z_pgs - z_star).cwiseAbs().maxCoeff();
    const bool ok = report.converged && err < 1e-7 && (z_pgs - z_lemke).cwiseAbs().maxCoeff() < 1e-7;
    if (!ok) {
      ++failures;
      UNSCOPED_INFO("case " << c << " n = " << n << " iterations " << report.iterations << " err " << err);
    }
  }
  CHECK(failures == 0);
}

TEST_CASE("lcp: warm starting from the solution stops PGS at once", "[sim][lcp]") {
  Pcg32 rng(dishload::test::TestSeed() + 2);
  const int n = 10;
  const Eigen::MatrixXd A = RandomSpd(rng, n);
  Eigen::VectorXd z_star, q, z;
  MakeKnownSolution(rng, A, &z_star, &q);
  const Blcp p = Blcp::Standard(A, q);
  const auto cold = dishload::SolvePgs(p, {20000, 1e-12, 1.0}, &z);
  REQUIRE(cold.converged);
  const auto warm = dishload::SolvePgs(p, {20000, 1e-12, 1.0}, &z);
  CHECK(warm.iterations == 1);
  CHECK(warm.residual < 1e-9);
  CHECK(cold.iterations > warm.iterations);
}

TEST_CASE("lcp: friction BLCP solutions satisfy Coulomb's box and complementarity", "[sim][lcp]") {
  // Contact problems of one rigid body: k contacts with orthonormal (normal, tangent, tangent) frames at
  // random points, Delassus matrix J M^-1 J^T regularised by 1% of its mean diagonal (the simulator's
  // constraint force mixing), q = J v for a random velocity. PGS is not guaranteed to converge on frictional
  // problems (it can cycle); we require that every converged answer satisfies every Coulomb condition and
  // that almost all problems converge.
  Pcg32 rng(dishload::test::TestSeed() + 3);
  const int cases = dishload::test::TestCount(300);
  int wrong = 0, unconverged = 0;
  for (int c = 0; c < cases; ++c) {
    const int k = 1 + static_cast<int>(rng.Below(4));
    const int n = 3 * k;
    const double mass = rng.Uniform(0.1, 2.0);
    Eigen::Matrix<double, 6, 6> Minv = Eigen::Matrix<double, 6, 6>::Zero();
    Minv.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() / mass;
    for (int a = 3; a < 6; ++a) Minv(a, a) = 1.0 / rng.Uniform(1e-4, 1e-2);
    Eigen::MatrixXd J(n, 6);
    for (int i = 0; i < k; ++i) {
      const Eigen::Vector3d r = 0.1 * rng.UnitVector();
      const Eigen::Vector3d nrm = rng.Uniform() < 0.5 ? Eigen::Vector3d(-r.normalized()) : Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d t1 = nrm.unitOrthogonal(), t2 = nrm.cross(t1);
      const Eigen::Vector3d dirs[3] = {nrm, t1, t2};
      for (int t = 0; t < 3; ++t) {
        J.row(3 * i + t).head<3>() = dirs[t];
        J.row(3 * i + t).tail<3>() = r.cross(dirs[t]);
      }
    }
    Eigen::Matrix<double, 6, 1> v;
    for (int a = 0; a < 6; ++a) v[a] = rng.Normal();
    Blcp p;
    p.A = J * Minv * J.transpose();
    p.A.diagonal().array() += 1e-2 * p.A.diagonal().mean();
    p.q = J * v;
    p.lo = Eigen::VectorXd::Zero(n);
    p.hi = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
    p.friction_of.assign(n, -1);
    p.mu = Eigen::VectorXd::Zero(n);
    const double mu = rng.Uniform(0.1, 1.0);
    for (int i = 0; i < k; ++i) {
      for (int t = 1; t <= 2; ++t) {
        p.friction_of[3 * i + t] = 3 * i;
        p.mu[3 * i + t] = mu;
      }
    }
    Eigen::VectorXd z;
    const auto report = dishload::SolvePgs(p, {20000, 1e-12, 1.0}, &z);
    if (!report.converged) {
      ++unconverged;
      continue;
    }
    const Eigen::VectorXd w = p.A * z + p.q;
    const double scale = 1e-6 * (1.0 + p.q.cwiseAbs().maxCoeff());
    bool ok = report.residual < scale;
    for (int i = 0; i < k; ++i) {
      const double zn = z[3 * i], wn = w[3 * i];
      ok = ok && zn >= 0 && wn >= -scale && std::abs(zn * wn) < scale;
      for (int t = 1; t <= 2; ++t) {
        const double zt = z[3 * i + t], wt = w[3 * i + t], lim = mu * zn;
        ok = ok && std::abs(zt) <= lim + 1e-12;
        // Inside the box: no slip along that direction; on a face: the slip opposes the impulse.
        if (std::abs(zt) < lim * (1 - 1e-6)) ok = ok && std::abs(wt) < scale;
        if (zt >= lim * (1 - 1e-9) && lim > 0) ok = ok && wt <= scale;
        if (zt <= -lim * (1 - 1e-9) && lim > 0) ok = ok && wt >= -scale;
      }
    }
    if (!ok) {
      ++wrong;
      UNSCOPED_INFO("case " << c << " contacts " << k << " residual " << report.residual);
    }
  }
  CHECK(wrong == 0);
  CHECK(unconverged <= cases / 50);
}

TEST_CASE("lcp: bad problems throw InvalidInput", "[sim][lcp]") {
  Eigen::VectorXd z;
  Blcp p = Blcp::Standard(Eigen::MatrixXd::Identity(2, 2), Eigen::VectorXd::Ones(2));
  p.A(1, 1) = 0.0;
  CHECK_THROWS_AS(dishload::SolvePgs(p, {}, &z), dishload::InvalidInput);
  p.A(1, 1) = std::nan("");
  CHECK_THROWS_AS(dishload::SolvePgs(p, {}, &z), dishload::InvalidInput);
  p = Blcp::Standard(Eigen::MatrixXd::Identity(3, 3), Eigen::VectorXd::Ones(2));
  CHECK_THROWS_AS(dishload::SolvePgs(p, {}, &z), dishload::InvalidInput);
  p = Blcp::Standard(Eigen::MatrixXd::Identity(2, 2), Eigen::VectorXd::Ones(2));
  CHECK_THROWS_AS(dishload::SolvePgs(p, {0, 1e-9, 1.0}, &z), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::SolvePgs(p, {10, 1e-9, 2.5}, &z), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::SolveLemke(Eigen::MatrixXd::Identity(2, 3), Eigen::VectorXd::Ones(2), &z),
                  dishload::InvalidInput);
}
