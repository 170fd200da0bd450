// Obb: containment and distance region by region, the 15-axis overlap test against FCL 0.7's OBB test on
// random pairs and on analytic touching / separated configurations (face-face, edge-edge, parallel edges),
// and the tightness of FitObbWithAxes. Seed and count: DISHLOAD_TEST_SEED / DISHLOAD_TEST_COUNT.
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>
#include <fcl/math/bv/OBB.h>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/geometry/obb.h"

using dishload::Obb;
using dishload::Pcg32;
using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

Obb RandomBox(Pcg32& rng, double max_half = 1.0) {
  Obb b;
  b.center = rng.UniformInBox(Vector3d::Constant(-1.5), Vector3d::Constant(1.5));
  b.axes = rng.Rotation().toRotationMatrix();
  b.half_extents = rng.UniformInBox(Vector3d::Constant(0.01), Vector3d::Constant(max_half));
  return b;
}

bool FclOverlap(const Obb& a, const Obb& b) {
  fcl::OBBd fa, fb;
  fa.axis = a.axes;
  fa.To = a.center;
  fa.extent = a.half_extents;
  fb.axis = b.axes;
  fb.To = b.center;
  fb.extent = b.half_extents;
  return fa.overlap(fb);
}

// Separated along one of the 6 face axes only (no edge-edge axes): to count the pairs that only an
// edge-edge axis separates.
bool FaceAxesSeparate(const Obb& a, const Obb& b) {
  for (const Obb* box : {&a, &b}) {
    for (int i = 0; i < 3; ++i) {
      const Vector3d u = box->axes.col(i);
      const double ra = (a.axes.transpose() * u).cwiseAbs().dot(a.half_extents);
      const double rb = (b.axes.transpose() * u).cwiseAbs().dot(b.half_extents);
      if (std::abs(u.dot(b.center - a.center)) > ra + rb) return true;
    }
  }
  return false;
}

Obb Scaled(Obb b, double s) {
  b.half_extents *= s;
  return b;
}

Matrix3d RotZ(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix(); }
Matrix3d RotY(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix(); }

}  // namespace

TEST_CASE("obb: Contains and Distance in all 27 regions", "[geometry][obb]") {
  Pcg32 rng(dishload::test::TestSeed(), 11);
  const int count = dishload::test::TestCount(200);
  constexpr double kEps = 1e-12;  // rotations and centres of order 1: rounding only
  for (int trial = 0; trial < count / 10 + 1; ++trial) {
    const Obb box = RandomBox(rng);
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j)
        for (int k = -1; k <= 1; ++k) {
          const int s[3] = {i, j, k};
          Vector3d p_B, excess = Vector3d::Zero();
          for (int a = 0; a < 3; ++a) {
            if (s[a] == 0) {
              p_B[a] = rng.Uniform(-1.0, 1.0) * box.half_extents[a];
            } else {
              excess[a] = rng.Uniform(0.01, 1.0);
              p_B[a] = s[a] * (box.half_extents[a] + excess[a]);
            }
          }
          CAPTURE(i, j, k, trial);
          const Vector3d p_F = box.center + box.axes * p_B;
          CHECK(box.Distance(p_F) == Approx(excess.norm()).margin(kEps));
          CHECK(box.Contains(p_F) == (i == 0 && j == 0 && k == 0));
          // Same box and point in another frame.
          const Matrix3d R = rng.Rotation().toRotationMatrix();
          const Vector3d t = rng.UniformInBox(Vector3d::Constant(-1), Vector3d::Constant(1));
          CHECK(box.Transformed(R, t).Distance(R * p_F + t) == Approx(excess.norm()).margin(kEps));
        }
    // On the surface: contained, distance zero; just outside by more than a tolerance: not contained.
    const Vector3d corner = box.center + box.axes * box.half_extents;
    CHECK(box.Contains(corner, kEps));
    CHECK(box.Distance(corner) < kEps);
    CHECK_FALSE(box.Contains(box.center + box.axes * (box.half_extents * 1.01)));
    CHECK(box.Contains(box.center + box.axes * (box.half_extents * 1.01), 0.02));
  }
}

TEST_CASE("obb: HasOverlap agrees with FCL's OBB test on random pairs", "[geometry][obb][fcl]") {
  Pcg32 rng(dishload::test::TestSeed(), 12);
  const int count = dishload::test::TestCount(200) * 100;
  int disagreements = 0, overlaps = 0, separated = 0, edge_separated = 0;
  for (int i = 0; i < count; ++i) {
    const Obb a = RandomBox(rng), b = RandomBox(rng);
    const bool ours = dishload::HasOverlap(a, b);
    CHECK(ours == dishload::HasOverlap(b, a));  // symmetric
    // Near-touching pairs are decided by each test's own epsilon (ours 1e-12, FCL 1e-6 on |R|): a pair is
    // compared only if shrinking and growing both boxes by 1e-4 gives the same answer.
    const bool shrunk = dishload::HasOverlap(Scaled(a, 1 - 1e-4), Scaled(b, 1 - 1e-4));
    const bool grown = dishload::HasOverlap(Scaled(a, 1 + 1e-4), Scaled(b, 1 + 1e-4));
    if (shrunk != grown) continue;
    if (ours != FclOverlap(a, b)) ++disagreements;
    if (ours) ++overlaps;
    else ++separated;
    if (!ours && !FaceAxesSeparate(a, b)) ++edge_separated;
  }
  CHECK(disagreements == 0);
  // The sample exercises all three kinds of outcome, including separation by an edge-edge axis alone.
  CHECK(overlaps > count / 10);
  CHECK(separated > count / 10);
  CHECK(edge_separated > 0);
}

TEST_CASE("obb: analytic touching and separated boxes", "[geometry][obb]") {
  Obb a;
  a.half_extents = {1.0, 2.0, 3.0};
  SECTION("face-face along each axis, in several orientations") {
    Pcg32 rng(dishload::test::TestSeed(), 13);
    for (int trial = 0; trial < 10; ++trial) {
      const Matrix3d R = trial == 0 ? Matrix3d::Identity() : rng.Rotation().toRotationMatrix();
      const Vector3d t = trial == 0 ? Vector3d::Zero() : rng.UniformInBox(Vector3d::Constant(-5), Vector3d::Constant(5));
      for (int axis = 0; axis < 3; ++axis) {
        for (double side : {-1.0, 1.0}) {
          Obb b;
          b.half_extents = {0.5, 0.5, 0.5};
          const double touch = a.half_extents[axis] + 0.5;
          CAPTURE(trial, axis, side);
          for (double gap : {-1e-3, 0.0, 1e-6, 1e-3}) {
            b.center = Vector3d::Zero();
            b.center[axis] = side * (touch + gap);
            const bool expect = gap <= 0.0;  // touching counts as overlap
            if (trial == 0 || std::abs(gap) > 1e-9) {  // exact touching only without rounding from R, t
              CHECK(dishload::HasOverlap(a.Transformed(R, t), b.Transformed(R, t)) == expect);
            }
          }
        }
      }
    }
  }
  SECTION("separated by an edge-edge axis only") {
    // A turned 45 deg about z, B 45 deg about y, unit half extents: A's vertical edge at x = sqrt(2) and
    // B's edge along y at x = cx - sqrt(2). Their cross product, x, is the only separating axis.
    Obb A, B;
    A.half_extents = B.half_extents = Vector3d::Ones();
    A.axes = RotZ(M_PI / 4);
    B.axes = RotY(M_PI / 4);
    const double touch = 2.0 * std::sqrt(2.0);
    for (double gap : {1e-3, 1e-6}) {
      B.center = {touch + gap, 0.0, 0.0};
      CHECK_FALSE(FaceAxesSeparate(A, B));
      CHECK_FALSE(dishload::HasOverlap(A, B));
      B.center = {touch - gap, 0.0, 0.0};
      CHECK(dishload::HasOverlap(A, B));
    }
    B.center = {touch, 0.0, 0.0};
    CHECK(dishload::HasOverlap(A, B));  // touching edges
  }
  SECTION("parallel edges do not fool the edge-edge axes") {
    // Same orientation: all nine cross products vanish; only the face axes may decide.
    for (double angle : {0.0, 1e-13, 1e-9, 0.3}) {
      Obb b;
      b.axes = a.axes = RotZ(angle);
      b.half_extents = {1.0, 2.0, 3.0};
      b.center = a.axes * Vector3d(2.0 + 1e-3, 0.5, 0.0);
      CAPTURE(angle);
      CHECK_FALSE(dishload::HasOverlap(a, b));
      b.center = a.axes * Vector3d(2.0 - 1e-3, 0.5, 0.0);
      CHECK(dishload::HasOverlap(a, b));
      // Flat (zero-thickness) coplanar boxes, as a single triangle's box.
      Obb fa = a, fb = b;
      fa.half_extents.z() = fb.half_extents.z() = 0.0;
      fb.center = a.axes * Vector3d(1.5, 1.0, 0.0);
      CHECK(dishload::HasOverlap(fa, fb));
      fb.center = a.axes * Vector3d(1.5, 1.0, 1e-3);
      CHECK_FALSE(dishload::HasOverlap(fa, fb));
    }
    a.axes.setIdentity();
  }
}

TEST_CASE("obb: FitObbWithAxes is the tightest box of that orientation", "[geometry][obb]") {
  Pcg32 rng(dishload::test::TestSeed(), 14);
  for (int trial = 0; trial < 20; ++trial) {
    const Matrix3d R = rng.Rotation().toRotationMatrix();
    std::vector<Vector3d> p;
    const int n = 1 + static_cast<int>(rng.Below(50));
    for (int i = 0; i < n; ++i) p.push_back(rng.UniformInBox(Vector3d::Constant(-2), Vector3d::Constant(3)));
    const Obb box = dishload::FitObbWithAxes(p, R);
    CHECK((box.axes - R).norm() == 0.0);
    constexpr double kEps = 1e-12;  // coordinates of order 1: rounding only
    for (const Vector3d& q : p) CHECK(box.Contains(q, kEps));
    // Each of the six faces touches a point.
    for (int a = 0; a < 3; ++a) {
      double lo = INFINITY, hi = -INFINITY;
      for (const Vector3d& q : p) {
        const double s = R.col(a).dot(q - box.center);
        lo = std::min(lo, s);
        hi = std::max(hi, s);
      }
      CHECK(lo == Approx(-box.half_extents[a]).margin(kEps));
      CHECK(hi == Approx(box.half_extents[a]).margin(kEps));
    }
  }
  CHECK_THROWS_AS(dishload::FitObbWithAxes({}, Matrix3d::Identity()), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::FitObbWithAxes({Vector3d(NAN, 0, 0)}, Matrix3d::Identity()), dishload::InvalidInput);
}
