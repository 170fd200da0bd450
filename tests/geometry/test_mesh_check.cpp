// CheckMesh on closed primitives (watertight) and on meshes broken in exactly one known way each, so that
// every list in MeshReport is checked for both its content and its absence.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include "dishload/geometry/mesh_check.h"
#include "dishload/geometry/primitives.h"

using dishload::CheckMesh;
using dishload::MeshReport;
using dishload::TriangleMesh;

namespace {

using Edge = std::pair<int, int>;

// The edges of triangle t as sorted (a < b) pairs.
std::vector<Edge> EdgesOf(const Eigen::Vector3i& t) {
  std::vector<Edge> e;
  for (int k = 0; k < 3; ++k) e.emplace_back(std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3]));
  std::sort(e.begin(), e.end());
  return e;
}

}  // namespace

TEST_CASE("mesh_check: closed primitives are watertight", "[geometry][mesh_check]") {
  struct Case {
    const char* name;
    TriangleMesh mesh;
    double volume;  // of the polyhedron, or a bound on it
    double tolerance;
  };
  const int n = 48;
  const double poly = n / (2 * M_PI) * std::sin(2 * M_PI / n);  // inscribed n-gon area / circle area
  const std::vector<Case> cases = {
      {"box", dishload::MakeBox({0.1, 0.2, 0.3}), 0.006, 1e-12},
      {"sphere", dishload::MakeSphere(0.1, 48, 24), 4.0 / 3.0 * M_PI * 1e-3, 1e-2},
      {"torus", dishload::MakeTorus(0.1, 0.02, n, n), 2 * M_PI * M_PI * 0.1 * 0.02 * 0.02 * poly * poly, 1e-2},
      {"cylinder", dishload::MakeCylinder(0.05, 0.2, n), poly * M_PI * 0.05 * 0.05 * 0.2, 1e-12},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    const MeshReport r = CheckMesh(c.mesh);
    CHECK(r.is_watertight());
    CHECK(r.Summary().empty());
    CHECK(r.num_vertices == c.mesh.num_vertices());
    CHECK(r.num_triangles == c.mesh.num_triangles());
    CHECK(r.num_components == 1);
    CHECK(r.boundary_edges.empty());
    CHECK(r.nonmanifold_edges.empty());
    CHECK(r.misoriented_edges.empty());
    CHECK(r.degenerate_triangles.empty());
    CHECK(r.signed_volume == Approx(c.volume).epsilon(c.tolerance));
  }
}

TEST_CASE("mesh_check: a box without one triangle has exactly its three edges open", "[geometry][mesh_check]") {
  for (int removed = 0; removed < 12; ++removed) {
    CAPTURE(removed);
    TriangleMesh box = dishload::MakeBox({1.0, 2.0, 3.0});
    const Eigen::Vector3i gone = box.triangles[removed];
    box.triangles.erase(box.triangles.begin() + removed);
    const MeshReport r = CheckMesh(box);
    CHECK_FALSE(r.is_watertight());
    CHECK(r.boundary_edges == EdgesOf(gone));
    CHECK(r.nonmanifold_edges.empty());
    CHECK(r.misoriented_edges.empty());
    CHECK(r.num_components == 1);
    CHECK(r.Summary().find("3 boundary edges") != std::string::npos);
  }
}

TEST_CASE("mesh_check: a flipped triangle makes its three edges misoriented", "[geometry][mesh_check]") {
  TriangleMesh box = dishload::MakeBox({1.0, 1.0, 1.0});
  std::swap(box.triangles[5][1], box.triangles[5][2]);
  const MeshReport r = CheckMesh(box);
  CHECK_FALSE(r.is_watertight());
  CHECK(r.misoriented_edges == EdgesOf(box.triangles[5]));
  CHECK(r.boundary_edges.empty());
  CHECK(r.nonmanifold_edges.empty());
  CHECK(r.Summary().find("misoriented") != std::string::npos);
  // Flipping every triangle keeps the orientation consistent; the volume turns negative.
  TriangleMesh inward = dishload::MakeBox({1.0, 1.0, 1.0});
  for (Eigen::Vector3i& t : inward.triangles) std::swap(t[1], t[2]);
  const MeshReport ri = CheckMesh(inward);
  CHECK(ri.is_watertight());
  CHECK(ri.signed_volume == Approx(-1.0).epsilon(1e-12));
}

TEST_CASE("mesh_check: three triangles on one edge is non-manifold", "[geometry][mesh_check]") {
  TriangleMesh box = dishload::MakeBox({1.0, 1.0, 1.0});
  // A fin on the edge of triangle 0 (corners 0 and 2), pointing away from the box.
  const int a = box.triangles[0][0], b = box.triangles[0][1];
  box.vertices.emplace_back(-2.0, -2.0, -2.0);
  box.triangles.emplace_back(a, b, box.num_vertices() - 1);
  const MeshReport r = CheckMesh(box);
  CHECK_FALSE(r.is_watertight());
  CHECK(r.nonmanifold_edges == std::vector<Edge>{{std::min(a, b), std::max(a, b)}});
  CHECK(r.boundary_edges.size() == 2);  // the fin's two free edges
  CHECK(r.num_components == 1);
  CHECK(r.Summary().find("non-manifold") != std::string::npos);
}

TEST_CASE("mesh_check: zero-area triangles are degenerate", "[geometry][mesh_check]") {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}, {1e-9, 0, 0}};
  m.triangles = {{0, 1, 2}, {0, 1, 3}, {0, 4, 2}};
  const MeshReport r = CheckMesh(m);
  CHECK(r.degenerate_triangles == std::vector<int>{1});  // collinear; triangle 2 has area 5e-10 > 1e-14
  CHECK(CheckMesh(m, 1e-9).degenerate_triangles == std::vector<int>{1, 2});
  CHECK(r.Summary().find("degenerate") != std::string::npos);
}

TEST_CASE("mesh_check: bad indices, non-finite vertices, components", "[geometry][mesh_check]") {
  TriangleMesh m = dishload::MakeBox({1.0, 1.0, 1.0});
  TriangleMesh other = dishload::MakeBox({1.0, 1.0, 1.0});
  other.Transform(Eigen::Matrix3d::Identity(), {3.0, 0.0, 0.0});
  m.Append(other);
  CHECK(CheckMesh(m).is_watertight());
  CHECK(CheckMesh(m).num_components == 2);
  CHECK(CheckMesh(m).signed_volume == Approx(2.0).epsilon(1e-12));

  TriangleMesh bad = m;
  bad.triangles.emplace_back(0, 0, 1);
  bad.triangles.emplace_back(0, 1, 16);
  bad.triangles.emplace_back(-1, 1, 2);
  MeshReport r = CheckMesh(bad);
  CHECK(r.bad_index_triangles == std::vector<int>{24, 25, 26});
  CHECK_FALSE(r.is_watertight());
  CHECK(r.num_components == 2);  // invalid triangles join nothing
  CHECK(r.Summary().find("out-of-range or repeated") != std::string::npos);

  TriangleMesh nan = m;
  nan.vertices[3].y() = std::nan("");
  nan.vertices[9].z() = INFINITY;
  r = CheckMesh(nan);
  CHECK(r.nonfinite_vertices == std::vector<int>{3, 9});
  CHECK_FALSE(r.is_watertight());
  CHECK(r.degenerate_triangles.empty());
  CHECK(std::isfinite(r.signed_volume));

  const MeshReport empty = CheckMesh(TriangleMesh{});
  CHECK_FALSE(empty.is_watertight());
  CHECK(empty.num_components == 0);
  CHECK(empty.Summary().find("no triangles") != std::string::npos);
}
