// Pcg32: reproducible streams and distributions with the moments they claim.
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/core/random.h"

using dishload::Pcg32;

TEST_CASE("random: PCG32 matches the reference output of pcg32_random_r", "[core][random]") {
  // First outputs of the reference implementation (pcg32-demo) for seed 42, stream 54.
  Pcg32 rng(42u, 54u);
  const std::uint32_t expected[6] = {0xa15c02b7u, 0x7b47f409u, 0xba1d3330u, 0x83d2f293u, 0xbfa4784bu, 0xcbed606eu};
  for (std::uint32_t e : expected) CHECK(rng.Next() == e);
}

TEST_CASE("random: same seed gives the same stream, different seeds differ", "[core][random]") {
  Pcg32 a(7), b(7), c(8);
  int same_c = 0;
  for (int i = 0; i < 1000; ++i) {
    const std::uint32_t x = a.Next();
    CHECK(x == b.Next());
    same_c += x == c.Next();
  }
  CHECK(same_c < 5);
}

TEST_CASE("random: distributions have the right moments", "[core][random]") {
  Pcg32 rng(dishload::test::TestSeed());
  const int n = dishload::test::TestCount(200000);
  double su = 0, su2 = 0, sn = 0, sn2 = 0;
  std::vector<int> bins(10, 0);
  Eigen::Vector3d mean_dir = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    su += u;
    su2 += u * u;
    const double g = rng.Normal();
    sn += g;
    sn2 += g * g;
    ++bins[rng.Below(10)];
    const Eigen::Vector3d d = rng.UnitVector();
    REQUIRE(std::abs(d.norm() - 1.0) < 1e-12);
    mean_dir += d;
  }
  // Standard errors: sqrt(1/12/n) for the uniform mean, 1/sqrt(n) for the normal mean; 6 sigma bounds.
  const double se = 1.0 / std::sqrt(static_cast<double>(n));
  CHECK(std::abs(su / n - 0.5) < 6 * se * std::sqrt(1.0 / 12));
  CHECK(std::abs(su2 / n - 1.0 / 3) < 6 * se);
  CHECK(std::abs(sn / n) < 6 * se);
  CHECK(std::abs(sn2 / n - 1.0) < 6 * se * std::sqrt(2.0));
  CHECK((mean_dir / n).norm() < 6 * se);
  // Chi-square with 9 degrees of freedom: 27.9 is the 0.999 quantile.
  double chi2 = 0;
  for (int b : bins) chi2 += (b - n / 10.0) * (b - n / 10.0) / (n / 10.0);
  CHECK(chi2 < 27.9);
}

TEST_CASE("random: rotations are proper and uniform", "[core][random]") {
  Pcg32 rng(dishload::test::TestSeed() + 1);
  const int n = dishload::test::TestCount(20000);
  Eigen::Matrix3d mean = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix3d R = rng.Rotation().toRotationMatrix();
    REQUIRE((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-12);
    REQUIRE(R.determinant() == Approx(1.0).epsilon(1e-12));
    mean += R;
  }
  // For Haar-uniform rotations E[R] = 0; each entry has variance 1/3.
  CHECK((mean / n).cwiseAbs().maxCoeff() < 6 * std::sqrt(1.0 / 3 / n));
}
