// Winding numbers against independent inside tests (analytic for boxes, spheres, tori, away from a thin shell
// around the tessellated surface), exact values for open boxes, and the hierarchical evaluation against the
// exact sum. Seeds and counts: DISHLOAD_TEST_SEED, DISHLOAD_TEST_COUNT.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <vector>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/geometry/primitives.h"
#include "dishload/geometry/winding_number.h"

using dishload::TriangleMesh;
using dishload::WindingNumberTree;

namespace {

// Prints measured figures when DISHLOAD_TEST_VERBOSE is set.
void Report(const char* what, double value) {
  if (std::getenv("DISHLOAD_TEST_VERBOSE")) std::printf("[winding_number] %s: %.3g\n", what, value);
}

// +1 inside, 0 outside, -1 in the thin shell around the surface where the tessellation makes the analytic
// answer unreliable.
using InsideTest = std::function<int(const Eigen::Vector3d&)>;

struct Shape {
  const char* name;
  TriangleMesh mesh;
  InsideTest inside;
  Eigen::Vector3d lo, hi;  // sampling box
};

std::vector<Shape> Shapes() {
  std::vector<Shape> shapes;
  const Eigen::Vector3d size(0.3, 0.2, 0.1);
  shapes.push_back({"box", dishload::MakeBox(size),
                    [size](const Eigen::Vector3d& p) {
                      const Eigen::Vector3d q = p.cwiseAbs() - 0.5 * size;
                      if (std::abs(q.maxCoeff()) < 1e-9) return -1;
                      return q.maxCoeff() < 0.0 ? 1 : 0;
                    },
                    -0.6 * size, 0.6 * size});
  // Every vertex of the UV sphere lies on the sphere, so the polyhedron is inside it; with 32 x 16 cells its
  // faces are within 1 - cos(pi/16) < 2% of the radius of the centre.
  const double r = 0.1;
  shapes.push_back({"sphere", dishload::MakeSphere(r, 32, 16),
                    [r](const Eigen::Vector3d& p) {
                      const double d = p.norm();
                      if (d > r) return 0;
                      return d < 0.97 * r ? 1 : -1;
                    },
                    Eigen::Vector3d::Constant(-1.3 * r), Eigen::Vector3d::Constant(1.3 * r)});
  // Torus: tube polygon of 16 sides (within 2% of r) and 48 major slices (chords within 0.2% of R = 10% of r).
  const double R = 0.1, t = 0.02;
  shapes.push_back({"torus", dishload::MakeTorus(R, t, 48, 16),
                    [R, t](const Eigen::Vector3d& p) {
                      const double rho = std::hypot(p.x(), p.y()) - R;
                      const double d = std::hypot(rho, p.z());
                      if (d < 0.85 * t) return 1;
                      return d > 1.15 * t ? 0 : -1;
                    },
                    Eigen::Vector3d(-1.3 * (R + t), -1.3 * (R + t), -2 * t),
                    Eigen::Vector3d(1.3 * (R + t), 1.3 * (R + t), 2 * t)});
  return shapes;
}

}  // namespace

TEST_CASE("winding_number: 1 inside and 0 outside, against analytic inside tests", "[geometry][winding_number]") {
  dishload::Pcg32 rng(dishload::test::TestSeed(), 1);
  const int count = dishload::test::TestCount(2000);
  for (const Shape& s : Shapes()) {
    CAPTURE(s.name);
    std::vector<Eigen::Vector3d> points;
    std::vector<int> truth;
    while (static_cast<int>(points.size()) < count) {
      const Eigen::Vector3d p = rng.UniformInBox(s.lo, s.hi);
      const int in = s.inside(p);
      if (in < 0) continue;
      points.push_back(p);
      truth.push_back(in);
    }
    const std::vector<double> exact = dishload::CalcWindingNumbers(s.mesh, points);
    const WindingNumberTree tree = WindingNumberTree::Build(s.mesh);
    const std::vector<double> fast = tree.Evaluate(points);
    int exact_wrong = 0, fast_wrong = 0, not_integer = 0;
    double fast_error = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if ((exact[i] > 0.5) != (truth[i] == 1)) ++exact_wrong;
      if ((fast[i] > 0.5) != (truth[i] == 1)) ++fast_wrong;
      // A closed mesh's winding number is an integer up to rounding.
      if (std::abs(exact[i] - truth[i]) > 1e-9) ++not_integer;
      fast_error = std::max(fast_error, std::abs(fast[i] - truth[i]));
      // The single-point exact version is the same function.
      if (i < 50) CHECK(dishload::CalcWindingNumber(s.mesh, points[i]) == exact[i]);
    }
    CHECK(exact_wrong == 0);
    CHECK(fast_wrong == 0);
    CHECK(not_integer == 0);
    CHECK(fast_error < 1e-2);
    Report(s.name, fast_error);
  }
}

TEST_CASE("winding_number: hierarchical agrees with exact, near and far", "[geometry][winding_number]") {
  dishload::Pcg32 rng(dishload::test::TestSeed(), 2);
  const int count = dishload::test::TestCount(2000) / 2;
  // 8192 triangles, so that the far field does most of the work.
  const TriangleMesh sphere = dishload::MakeSphere(0.1, 128, 32);
  TriangleMesh open = sphere;  // open and unevenly wound: remove a cap and flip a band
  open.triangles.resize(open.triangles.size() - 300);
  for (int f = 1000; f < 1200; ++f) std::swap(open.triangles[f][1], open.triangles[f][2]);
  for (const TriangleMesh* mesh : std::vector<const TriangleMesh*>{&sphere, &open}) {
    const WindingNumberTree tree = WindingNumberTree::Build(*mesh);
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < count; ++i) {
      // Half the points within 1 cm of the surface, half anywhere out to twice the radius.
      const double rad = (i % 2) ? rng.Uniform(0.09, 0.11) : rng.Uniform(0.0, 0.2);
      points.push_back(rad * rng.UnitVector());
    }
    const std::vector<double> exact = dishload::CalcWindingNumbers(*mesh, points);
    const std::vector<double> fast = tree.Evaluate(points);
    double max_error = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) max_error = std::max(max_error, std::abs(fast[i] - exact[i]));
    CHECK(max_error < 2e-3);  // 8e-4 measured at the default beta = 3
    CHECK(tree.num_nodes() > 100);
    Report(mesh == &sphere ? "fast vs exact, closed sphere" : "fast vs exact, open sphere", max_error);
    // A larger beta is more accurate.
    dishload::WindingNumberTreeConfig precise;
    precise.beta = 4.0;
    const std::vector<double> fast4 = WindingNumberTree::Build(*mesh, precise).Evaluate(points);
    double max_error4 = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) max_error4 = std::max(max_error4, std::abs(fast4[i] - exact[i]));
    CHECK(max_error4 <= max_error);
    Report("fast vs exact, beta = 4", max_error4);
  }
}

TEST_CASE("winding_number: open and inverted boxes, points on the surface", "[geometry][winding_number]") {
  const TriangleMesh box = dishload::MakeBox({1.0, 1.0, 1.0});
  // At the centre each face subtends 4 pi / 6: without one face (two triangles) the number is 5/6.
  for (int face = 0; face < 6; ++face) {
    TriangleMesh open = box;
    open.triangles.erase(open.triangles.begin() + 2 * face, open.triangles.begin() + 2 * face + 2);
    CHECK(dishload::CalcWindingNumber(open, Eigen::Vector3d::Zero()) == Approx(5.0 / 6.0).epsilon(1e-12));
    CHECK(WindingNumberTree::Build(open).Evaluate(Eigen::Vector3d::Zero()) == Approx(5.0 / 6.0).epsilon(1e-12));
  }
  // On a face (away from its edges and diagonal) the number is 1/2.
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.5, 0.1, 0.3), Eigen::Vector3d(-0.2, -0.5, 0.1),
                                   Eigen::Vector3d(0.3, -0.1, 0.5)}) {
    CAPTURE(p.transpose());
    CHECK(dishload::CalcWindingNumber(box, p) == Approx(0.5).epsilon(1e-12));
  }
  TriangleMesh inverted = box;
  for (Eigen::Vector3i& t : inverted.triangles) std::swap(t[1], t[2]);
  CHECK(dishload::CalcWindingNumber(inverted, {0.1, 0.2, 0.3}) == Approx(-1.0).epsilon(1e-12));
  CHECK(dishload::CalcWindingNumber(inverted, {2.0, 0.2, 0.3}) == Approx(0.0).margin(1e-12));
  // A single triangle seen face on from right behind its centroid, close up: the solid angle tends to 2 pi.
  CHECK(dishload::CalcTriangleSolidAngle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1.0 / 3, 1.0 / 3, -1e-9}) ==
        Approx(2 * M_PI).epsilon(1e-6));
  CHECK(dishload::CalcTriangleSolidAngle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1.0 / 3, 1.0 / 3, 1e-9}) ==
        Approx(-2 * M_PI).epsilon(1e-6));
}

TEST_CASE("winding_number: a triangle soup and a rigidly moved mesh give the same numbers",
          "[geometry][winding_number]") {
  dishload::Pcg32 rng(dishload::test::TestSeed(), 3);
  const TriangleMesh torus = dishload::MakeTorus(0.1, 0.03, 32, 12);
  TriangleMesh soup;  // every triangle with its own three vertices
  for (int f = 0; f < torus.num_triangles(); ++f) {
    for (int k = 0; k < 3; ++k) soup.vertices.push_back(torus.corner(f, k));
    soup.triangles.emplace_back(3 * f, 3 * f + 1, 3 * f + 2);
  }
  const Eigen::Matrix3d R_WM = rng.Rotation().toRotationMatrix();
  const Eigen::Vector3d p_WM(0.4, -0.2, 1.0);
  TriangleMesh moved = torus;
  moved.Transform(R_WM, p_WM);
  const WindingNumberTree tree = WindingNumberTree::Build(torus), moved_tree = WindingNumberTree::Build(moved);
  const int count = dishload::test::TestCount(2000) / 4;
  int soup_mismatches = 0, moved_mismatches = 0, tree_mismatches = 0;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d p_MQ = rng.UniformInBox({-0.15, -0.15, -0.05}, {0.15, 0.15, 0.05});
    const Eigen::Vector3d p_WQ = R_WM * p_MQ + p_WM;
    const double w = dishload::CalcWindingNumber(torus, p_MQ);
    // Same triangles, same order: the same sums.
    if (dishload::CalcWindingNumber(soup, p_MQ) != w) ++soup_mismatches;
    // Moving the mesh changes the rounding only (the mesh is 1 m from the origin: 1e-9).
    if (std::abs(dishload::CalcWindingNumber(moved, p_WQ) - w) > 1e-9) ++moved_mismatches;
    // The moved tree splits differently, so its approximation differs: within the tree's accuracy.
    if (std::abs(moved_tree.Evaluate(p_WQ) - tree.Evaluate(p_MQ)) > 2e-3) ++tree_mismatches;
  }
  CHECK(soup_mismatches == 0);
  CHECK(moved_mismatches == 0);
  CHECK(tree_mismatches == 0);
}

TEST_CASE("winding_number: bad input to the tree throws InvalidInput", "[geometry][winding_number]") {
  using dishload::InvalidInput;
  CHECK_THROWS_AS(WindingNumberTree::Build(TriangleMesh{}), InvalidInput);
  TriangleMesh nan = dishload::MakeBox({1, 1, 1});
  nan.vertices[2].x() = std::nan("");
  CHECK_THROWS_WITH(WindingNumberTree::Build(nan), Catch::Contains("vertex 2"));
  TriangleMesh bad = dishload::MakeBox({1, 1, 1});
  bad.triangles[3][1] = 8;
  CHECK_THROWS_WITH(WindingNumberTree::Build(bad), Catch::Contains("triangle 3"));
  dishload::WindingNumberTreeConfig config;
  config.beta = 0.5;
  CHECK_THROWS_WITH(WindingNumberTree::Build(dishload::MakeBox({1, 1, 1}), config), Catch::Contains("0.5"));
  config = {};
  config.max_leaf_triangles = 0;
  CHECK_THROWS_AS(WindingNumberTree::Build(dishload::MakeBox({1, 1, 1}), config), InvalidInput);
}
