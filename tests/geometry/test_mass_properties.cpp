// Mass properties: exact against analytic boxes and polygonal prisms, bounded analytically for spheres,
// cross-checked against an independent signed-tetrahedron covariance sum, invariant under rigid motions;
// the voxel fallback for open meshes within a stated tolerance of the exact figures, with its warning.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/core/log.h"
#include "dishload/core/random.h"
#include "dishload/geometry/mass_properties.h"
#include "dishload/geometry/primitives.h"

using dishload::CalcMassProperties;
using dishload::MassProperties;
using dishload::TriangleMesh;

namespace {

void Report(const char* what, double value) {
  if (std::getenv("DISHLOAD_TEST_VERBOSE")) std::printf("[mass_properties] %s: %.3g\n", what, value);
}

// Collects every library warning for the lifetime of the object (and so keeps them out of stderr). Tests of
// closed meshes check that it stays empty: a warning there is a failure.
struct CaptureWarnings {
  std::vector<std::string> messages;
  dishload::WarningSink previous;
  CaptureWarnings() {
    previous = dishload::SetWarningSink([this](const std::string& m) { messages.push_back(m); });
  }
  ~CaptureWarnings() { dishload::SetWarningSink(previous); }
};

// Independent method: sum over triangles of the signed tetrahedron (0, a, b, c), with the tetrahedron's
// covariance integral x x^T dV = V/20 (sum_i v_i v_i^T + s s^T), s = sum_i v_i (Tonon 2004), and the
// inertia as trace(C) 1 - C about the centre of mass.
MassProperties ByTetrahedra(const TriangleMesh& mesh, double density) {
  double v = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int f = 0; f < mesh.num_triangles(); ++f) {
    const Eigen::Vector3d &a = mesh.corner(f, 0), &b = mesh.corner(f, 1), &c = mesh.corner(f, 2);
    const double vt = a.dot(b.cross(c)) / 6.0;
    const Eigen::Vector3d s = a + b + c;
    v += vt;
    first += vt * s / 4.0;
    C += vt / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  MassProperties mp;
  mp.volume = v;
  mp.mass = density * v;
  mp.p_MCm = first / v;
  const Eigen::Matrix3d Ccm = C - v * mp.p_MCm * mp.p_MCm.transpose();
  mp.I_Cm_M = density * (Ccm.trace() * Eigen::Matrix3d::Identity() - Ccm);
  return mp;
}

// Relative difference of two inertia matrices (in the Frobenius norm).
double RelativeError(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) { return (a - b).norm() / b.norm(); }

}  // namespace

TEST_CASE("mass_properties: box is exact", "[geometry][mass_properties]") {
  CaptureWarnings warnings;
  const double a = 0.3, b = 0.2, c = 0.1, rho = 2700.0;
  const MassProperties mp = CalcMassProperties(dishload::MakeBox({a, b, c}), rho);
  const double m = rho * a * b * c;
  // Sums of a few dozen products of numbers of order 0.1: a few ulps, so 1e-12 relative is generous.
  CHECK(std::string(mp.method) == "exact");
  CHECK(mp.volume == Approx(a * b * c).epsilon(1e-12));
  CHECK(mp.mass == Approx(m).epsilon(1e-12));
  CHECK(mp.p_MCm.norm() < 1e-15);
  const Eigen::Vector3d diag(m / 12 * (b * b + c * c), m / 12 * (a * a + c * c), m / 12 * (a * a + b * b));
  CHECK(RelativeError(mp.I_Cm_M, diag.asDiagonal().toDenseMatrix()) < 1e-12);
  CHECK(warnings.messages.empty());
}

TEST_CASE("mass_properties: polygonal prism (cylinder) is exact", "[geometry][mass_properties]") {
  CaptureWarnings warnings;
  const double r = 0.05, h = 0.2, rho = 1000.0;
  for (const int n : {3, 7, 32, 100}) {
    CAPTURE(n);
    const MassProperties mp = CalcMassProperties(dishload::MakeCylinder(r, h, n), rho);
    // The inscribed regular n-gon: area n/2 r^2 sin(alpha), polar moment about its centre
    // n (r^2 sin(alpha)/2) r^2 (2 + cos(alpha))/6, alpha = 2 pi / n; half of it about each in-plane axis.
    const double alpha = 2 * M_PI / n;
    const double area = n / 2.0 * r * r * std::sin(alpha);
    const double polar = n * (r * r * std::sin(alpha) / 2) * r * r * (2 + std::cos(alpha)) / 6;
    const double m = rho * area * h;
    CHECK(mp.volume == Approx(area * h).epsilon(1e-12));
    CHECK(mp.mass == Approx(m).epsilon(1e-12));
    CHECK(mp.p_MCm.norm() < 1e-15);
    const Eigen::Vector3d diag(rho * (h * polar / 2 + area * h * h * h / 12), rho * (h * polar / 2 + area * h * h * h / 12),
                               rho * h * polar);
    CHECK(RelativeError(mp.I_Cm_M, diag.asDiagonal().toDenseMatrix()) < 1e-12);
  }
  CHECK(warnings.messages.empty());
}

TEST_CASE("mass_properties: sphere within the analytic bounds of its tessellation", "[geometry][mass_properties]") {
  CaptureWarnings warnings;
  const double r = 0.1, rho = 500.0;
  const TriangleMesh sphere = dishload::MakeSphere(r, 64, 32);
  // The UV sphere is convex with its vertices on the sphere: it lies between the ball of radius r and the
  // ball of radius r_in, the least distance from the centre to a face plane. Volume and every moment of
  // inertia about the centre are monotone in the set, so they lie between the two balls' figures.
  double r_in = r;
  for (int f = 0; f < sphere.num_triangles(); ++f) {
    const Eigen::Vector3d n =
        (sphere.corner(f, 1) - sphere.corner(f, 0)).cross(sphere.corner(f, 2) - sphere.corner(f, 0)).normalized();
    r_in = std::min(r_in, std::abs(n.dot(sphere.corner(f, 0))));
  }
  REQUIRE(r_in > 0.99 * r);
  const MassProperties mp = CalcMassProperties(sphere, rho);
  CHECK(mp.volume <= 4.0 / 3.0 * M_PI * r * r * r);
  CHECK(mp.volume >= 4.0 / 3.0 * M_PI * r_in * r_in * r_in);
  CHECK(mp.p_MCm.norm() < 1e-15);
  for (int k = 0; k < 3; ++k) {
    CHECK(mp.I_Cm_M(k, k) <= rho * 8.0 / 15.0 * M_PI * std::pow(r, 5));
    CHECK(mp.I_Cm_M(k, k) >= rho * 8.0 / 15.0 * M_PI * std::pow(r_in, 5));
  }
  // x and y are equivalent by the 64-fold symmetry about z; no products of inertia.
  CHECK(mp.I_Cm_M(0, 0) == Approx(mp.I_Cm_M(1, 1)).epsilon(1e-12));
  CHECK(std::abs(mp.I_Cm_M(0, 1)) + std::abs(mp.I_Cm_M(1, 2)) + std::abs(mp.I_Cm_M(0, 2)) < 1e-12 * mp.I_Cm_M(2, 2));
  // And against the independent tetrahedron sum.
  const MassProperties tet = ByTetrahedra(sphere, rho);
  CHECK(mp.volume == Approx(tet.volume).epsilon(1e-12));
  CHECK(RelativeError(mp.I_Cm_M, tet.I_Cm_M) < 1e-12);
  Report("sphere 64x32 volume deficit vs analytic", 1 - mp.volume / (4.0 / 3.0 * M_PI * r * r * r));
  CHECK(warnings.messages.empty());
}

TEST_CASE("mass_properties: rigid motion moves the centre of mass and rotates the inertia",
          "[geometry][mass_properties]") {
  CaptureWarnings warnings;
  dishload::Pcg32 rng(dishload::test::TestSeed(), 11);
  const int count = dishload::test::TestCount(2000) / 100;
  const std::vector<TriangleMesh> shapes = {dishload::MakeBox({0.3, 0.2, 0.1}), dishload::MakeTorus(0.1, 0.03, 32, 12),
                                            dishload::MakeCylinderBetween({0, 0, 0}, {0.1, 0.2, 0.3}, 0.02, 16)};
  for (int i = 0; i < count; ++i) {
    for (const TriangleMesh& shape : shapes) {
      const Eigen::Matrix3d R_WM = rng.Rotation().toRotationMatrix();
      const Eigen::Vector3d p_WM = rng.UniformInBox(Eigen::Vector3d::Constant(-5), Eigen::Vector3d::Constant(5));
      TriangleMesh moved = shape;
      moved.Transform(R_WM, p_WM);
      const MassProperties mp = CalcMassProperties(shape, 800.0);
      const MassProperties mw = CalcMassProperties(moved, 800.0);
      CHECK(mw.volume == Approx(mp.volume).epsilon(1e-10));
      CHECK((mw.p_MCm - (R_WM * mp.p_MCm + p_WM)).norm() < 1e-12);
      // I' = R I R^T: the inertia about the centre of mass only turns with the body.
      CHECK(RelativeError(mw.I_Cm_M, R_WM * mp.I_Cm_M * R_WM.transpose()) < 1e-9);
      // Independent method on the moved mesh (which is far from the origin: 1e-9 allows for the cancellation
      // in its covariance sum, our own integrals are taken about the box centre).
      const MassProperties tet = ByTetrahedra(moved, 800.0);
      CHECK(mw.volume == Approx(tet.volume).epsilon(1e-9));
      CHECK(RelativeError(mw.I_Cm_M, tet.I_Cm_M) < 1e-6);
    }
  }
  CHECK(warnings.messages.empty());
}

TEST_CASE("mass_properties: a mesh that is not watertight falls back to voxels, with a warning",
          "[geometry][mass_properties]") {
  dishload::Pcg32 rng(dishload::test::TestSeed(), 12);
  struct Case {
    const char* name;
    TriangleMesh closed;
    double tolerance;  // relative, on volume, centre of mass (relative to the size) and inertia
  };
  TriangleMesh rotated_box = dishload::MakeBox({0.3, 0.2, 0.1});
  rotated_box.Transform(rng.Rotation().toRotationMatrix(), {0.1, 0.2, 0.3});
  const std::vector<Case> cases = {
      {"box", dishload::MakeBox({0.3, 0.2, 0.1}), 0.01},
      {"rotated box", rotated_box, 0.02},
      {"sphere", dishload::MakeSphere(0.1, 32, 16), 0.02},
      {"torus", dishload::MakeTorus(0.1, 0.04, 32, 16), 0.02},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    const MassProperties exact = CalcMassProperties(c.closed, 1000.0);
    TriangleMesh open = c.closed;
    open.triangles.erase(open.triangles.begin() + 5);
    CaptureWarnings warnings;
    const MassProperties mp = CalcMassProperties(open, 1000.0);
    REQUIRE(warnings.messages.size() == 1);
    CHECK(warnings.messages[0].find("not watertight") != std::string::npos);
    CHECK(warnings.messages[0].find("3 boundary edges") != std::string::npos);
    CHECK(std::string(mp.method).find("winding number") != std::string::npos);
    Eigen::Vector3d lo, hi;
    c.closed.CalcBounds(&lo, &hi);
    const double size = (hi - lo).norm();
    const double volume_error = std::abs(mp.volume / exact.volume - 1);
    const double com_error = (mp.p_MCm - exact.p_MCm).norm() / size;
    const double inertia_error = RelativeError(mp.I_Cm_M, exact.I_Cm_M);
    CHECK(volume_error < c.tolerance);
    CHECK(com_error < c.tolerance);
    CHECK(inertia_error < c.tolerance);
    CHECK(mp.mass == Approx(1000.0 * mp.volume).epsilon(1e-12));
    if (std::getenv("DISHLOAD_TEST_VERBOSE")) {
      std::printf("[mass_properties] voxel fallback %s: volume %.2e, com %.2e, inertia %.2e\n", c.name, volume_error,
                  com_error, inertia_error);
    }
  }
}

TEST_CASE("mass_properties: bad input throws InvalidInput with the values", "[geometry][mass_properties]") {
  using dishload::InvalidInput;
  const TriangleMesh box = dishload::MakeBox({1, 1, 1});
  CHECK_THROWS_AS(CalcMassProperties(TriangleMesh{}, 1000.0), InvalidInput);
  CHECK_THROWS_WITH(CalcMassProperties(box, 0.0), Catch::Contains("density") && Catch::Contains("got 0"));
  CHECK_THROWS_WITH(CalcMassProperties(box, -3.5), Catch::Contains("-3.5"));
  CHECK_THROWS_WITH(CalcMassProperties(box, std::nan("")), Catch::Contains("nan"));
  CHECK_THROWS_WITH(CalcMassProperties(box, INFINITY), Catch::Contains("inf"));
  TriangleMesh nan = box;
  nan.vertices[4].y() = std::nan("");
  CHECK_THROWS_WITH(CalcMassProperties(nan, 1000.0), Catch::Contains("vertex 4"));
  TriangleMesh bad = box;
  bad.triangles[2][0] = 42;
  CHECK_THROWS_WITH(CalcMassProperties(bad, 1000.0), Catch::Contains("42"));
  TriangleMesh inward = box;
  for (Eigen::Vector3i& t : inward.triangles) std::swap(t[1], t[2]);
  CHECK_THROWS_WITH(CalcMassProperties(inward, 1000.0), Catch::Contains("-1 m^3") && Catch::Contains("inward"));
  TriangleMesh flat;  // closed (each edge used twice, once each way) but flat
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  flat.triangles = {{0, 1, 2}, {0, 2, 1}};
  CHECK_THROWS_WITH(CalcMassProperties(flat, 1000.0), Catch::Contains("0 m^3"));
  // Open and flat: the fallback finds no volume.
  TriangleMesh sheet;
  sheet.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  sheet.triangles = {{0, 1, 2}};
  CaptureWarnings warnings;
  CHECK_THROWS_WITH(CalcMassProperties(sheet, 1000.0), Catch::Contains("encloses no volume"));
}
