// Primitives must be closed, 2-manifold and wound outward: checked edge by edge and by the signed volume
// against the analytic volume of the polyhedron each one approximates.
#include <map>
#include <utility>

#include <catch2/catch.hpp>

#include "dishload/core/error.h"
#include "dishload/geometry/primitives.h"

using dishload::TriangleMesh;

namespace {

// Every directed edge appears exactly once and its reverse exactly once: closed, oriented, manifold.
bool IsClosedOriented(const TriangleMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [e, count] : directed) {
    if (count != 1) return false;
    auto it = directed.find({e.second, e.first});
    if (it == directed.end() || it->second != 1) return false;
  }
  return true;
}

double SignedVolume(const TriangleMesh& m) {
  double v = 0.0;
  for (int f = 0; f < m.num_triangles(); ++f) v += m.corner(f, 0).dot(m.corner(f, 1).cross(m.corner(f, 2))) / 6.0;
  return v;
}

}  // namespace

TEST_CASE("primitives: box is closed, outward, exact volume", "[geometry][primitives]") {
  const TriangleMesh box = dishload::MakeBox({0.1, 0.2, 0.3});
  CHECK(box.num_triangles() == 12);
  CHECK(IsClosedOriented(box));
  CHECK(SignedVolume(box) == Approx(0.006).epsilon(1e-12));
  CHECK(box.CalcArea() == Approx(2 * (0.02 + 0.03 + 0.06)).epsilon(1e-12));
}

TEST_CASE("primitives: revolved shapes are closed and outward", "[geometry][primitives]") {
  const int slices = 64;
  // Inscribed polygon of n sides of radius r has area n/2 r^2 sin(2 pi / n).
  const double poly = slices / 2.0 * std::sin(2 * M_PI / slices);
  SECTION("cylinder") {
    const TriangleMesh c = dishload::MakeCylinder(0.05, 0.2, slices);
    CHECK(IsClosedOriented(c));
    CHECK(SignedVolume(c) == Approx(poly * 0.05 * 0.05 * 0.2).epsilon(1e-12));
  }
  SECTION("sphere") {
    const TriangleMesh s = dishload::MakeSphere(0.1, slices, 32);
    CHECK(IsClosedOriented(s));
    CHECK(SignedVolume(s) == Approx(4.0 / 3.0 * M_PI * 1e-3).epsilon(5e-3));
  }
  SECTION("torus") {
    const TriangleMesh t = dishload::MakeTorus(0.1, 0.02, 96, 32);
    CHECK(IsClosedOriented(t));
    // Pappus, with both circles replaced by their inscribed polygons (96 and 32 sides).
    const double major = 96 / (2 * M_PI) * std::sin(2 * M_PI / 96), minor = 32 / (2 * M_PI) * std::sin(2 * M_PI / 32);
    CHECK(SignedVolume(t) == Approx(2 * M_PI * M_PI * 0.1 * 0.02 * 0.02 * major * minor).epsilon(1e-3));
  }
  SECTION("cylinder between two points") {
    const TriangleMesh c = dishload::MakeCylinderBetween({0.1, 0.2, 0.3}, {0.4, -0.1, 0.5}, 0.01, slices);
    CHECK(IsClosedOriented(c));
    const double len = (Eigen::Vector3d(0.3, -0.3, 0.2)).norm();
    CHECK(SignedVolume(c) == Approx(poly * 1e-4 * len).epsilon(1e-9));
  }
}

TEST_CASE("primitives: swept tube is closed and outward", "[geometry][primitives]") {
  std::vector<Eigen::Vector3d> path;
  for (int i = 0; i <= 20; ++i) {
    const double a = M_PI * i / 20;  // a half circle of radius 0.05
    path.emplace_back(0.05 * std::cos(a), 0.0, 0.05 * std::sin(a));
  }
  const TriangleMesh tube = dishload::MakeSweptTube(path, 0.005, 24);
  CHECK(IsClosedOriented(tube));
  // Pappus: area of the section times the length of the centre line (within the polygonal approximation).
  const double expected = M_PI * 0.005 * 0.005 * M_PI * 0.05;
  CHECK(SignedVolume(tube) == Approx(expected).epsilon(0.02));
}

TEST_CASE("primitives: bad arguments throw InvalidInput", "[geometry][primitives]") {
  CHECK_THROWS_AS(dishload::MakeBox({0.1, 0.0, 0.1}), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::MakeSphere(-1.0), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::MakeCylinder(0.1, std::nan("")), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::MakeTorus(0.01, 0.02), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::MakeRevolved({{0.0, 0.0}, {0.0, 1.0}, {1.0, 0.5}}, 8), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::MakeSweptTube({{0, 0, 0}, {0, 0, 0}}, 0.01), dishload::InvalidInput);
}
