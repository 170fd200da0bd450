// MeshTree: every query cross-checked against an independent brute force over all triangles (closest point
// by plane projection + segment clamping, inside/outside by the generalized winding number, rays by plane
// intersection), against FCL 0.7's OBBRSS distance, plus analytic cases, degenerate triangles, rigid
// invariance and bad input. Seed and count: DISHLOAD_TEST_SEED / DISHLOAD_TEST_COUNT.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <fcl/fcl.h>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/geometry/mesh_tree.h"
#include "dishload/geometry/primitives.h"

using dishload::ClosestPointResult;
using dishload::MeshFeature;
using dishload::MeshTree;
using dishload::MeshTreeConfig;
using dishload::Pcg32;
using dishload::TriangleMesh;
using Eigen::Vector3d;

namespace {

// ------------------------------------------------------------------------------------------------------
// Independent brute force.

struct BruteClosest {
  double d2{INFINITY};
  Vector3d p{Vector3d::Zero()};
  MeshFeature kind{MeshFeature::kFace};
  int index{-1};  // edge k (k, k+1) or local corner k
  bool clear{false};  // the classification is not within rounding of a neighbouring feature
};

// Closest point on a segment [a, b]: parameter t in [0, 1] and the unclamped parameter.
double SegmentParam(const Vector3d& a, const Vector3d& b, const Vector3d& p, double* raw) {
  const Vector3d ab = b - a;
  *raw = ab.dot(p - a) / ab.squaredNorm();
  return std::clamp(*raw, 0.0, 1.0);
}

// Closest point on triangle (a, b, c) by projection onto the plane, else the nearest of the three edges.
BruteClosest BruteTriangle(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& p) {
  constexpr double kClear = 1e-9;  // relative margin for "clearly on this feature"
  BruteClosest r;
  const Vector3d n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  const Vector3d q = p - n * (n.dot(p - a) / n2);
  // Barycentric coordinates of the projection by sub-triangle areas.
  const double la = (c - b).cross(q - b).dot(n) / n2;
  const double lb = (a - c).cross(q - c).dot(n) / n2;
  const double lc = (b - a).cross(q - a).dot(n) / n2;
  if (la >= 0 && lb >= 0 && lc >= 0) {
    r.p = q;
    r.d2 = (p - q).squaredNorm();
    r.kind = MeshFeature::kFace;
    r.clear = std::min({la, lb, lc}) > kClear;
    return r;
  }
  const Vector3d v[3] = {a, b, c};
  for (int k = 0; k < 3; ++k) {
    double raw = 0.0;
    const double t = SegmentParam(v[k], v[(k + 1) % 3], p, &raw);
    const Vector3d s = v[k] + t * (v[(k + 1) % 3] - v[k]);
    const double d2 = (p - s).squaredNorm();
    if (d2 < r.d2) {
      r.d2 = d2;
      r.p = s;
      if (t > 0.0 && t < 1.0) {
        r.kind = MeshFeature::kEdge;
        r.index = k;
        r.clear = raw > kClear && raw < 1 - kClear && std::min({la, lb, lc}) < -kClear;
      } else {
        r.kind = MeshFeature::kVertex;
        r.index = t == 0.0 ? k : (k + 1) % 3;
        r.clear = raw < -kClear || raw > 1 + kClear;
      }
    }
  }
  if (r.kind == MeshFeature::kVertex) {
    // Clearly a vertex only if clamped on both edges at that corner.
    const int k = r.index;
    double raw1 = 0.0, raw2 = 0.0;
    SegmentParam(v[k], v[(k + 1) % 3], p, &raw1);
    SegmentParam(v[k], v[(k + 2) % 3], p, &raw2);
    r.clear = raw1 < -kClear && raw2 < -kClear;
  }
  return r;
}

bool IsDegenerate(const TriangleMesh& m, int f) {
  const Vector3d a = m.corner(f, 0), b = m.corner(f, 1), c = m.corner(f, 2);
  const double longest = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  return !((b - a).cross(c - a).norm() > 1e-12 * longest);
}

double BruteDistance(const TriangleMesh& m, const Vector3d& p, int* tri = nullptr) {
  double best = INFINITY;
  for (int f = 0; f < m.num_triangles(); ++f) {
    if (IsDegenerate(m, f)) continue;
    const double d2 = BruteTriangle(m.corner(f, 0), m.corner(f, 1), m.corner(f, 2), p).d2;
    if (d2 < best) {
      best = d2;
      if (tri) *tri = f;
    }
  }
  return std::sqrt(best);
}

// Generalized winding number (Jacobson et al. 2013) with each triangle's solid angle by Van Oosterom &
// Strackee 1983: 1 inside a closed outward-wound surface, 0 outside.
double WindingNumber(const TriangleMesh& m, const Vector3d& p) {
  double sum = 0.0;
  for (int f = 0; f < m.num_triangles(); ++f) {
    const Vector3d a = m.corner(f, 0) - p, b = m.corner(f, 1) - p, c = m.corner(f, 2) - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    sum += 2.0 * std::atan2(num, den);
  }
  return sum / (4.0 * M_PI);
}

// ------------------------------------------------------------------------------------------------------
// Random test meshes.

Eigen::Matrix3d RandomRotation(Pcg32& rng) { return rng.Rotation().toRotationMatrix(); }

TriangleMesh PerturbedSphere(Pcg32& rng, double radius, int slices, int stacks, double amount) {
  TriangleMesh m = dishload::MakeSphere(radius, slices, stacks);
  for (Vector3d& v : m.vertices) v *= 1.0 + amount * rng.Uniform(-1.0, 1.0);  // radial: stays embedded
  return m;
}

TriangleMesh PerturbedTorus(Pcg32& rng, double R, double r, int ns, int nr, double amount) {
  TriangleMesh m = dishload::MakeTorus(R, r, ns, nr);
  for (Vector3d& v : m.vertices) {
    // Move along the tube's radial direction, a fraction of the tube radius: stays embedded.
    const Vector3d ring = Vector3d(v.x(), v.y(), 0.0).normalized() * R;
    v = ring + (v - ring) * (1.0 + amount * rng.Uniform(-1.0, 1.0));
  }
  return m;
}

TriangleMesh TriangleSoup(Pcg32& rng, int n, double size) {
  TriangleMesh m;
  for (int i = 0; i < n; ++i) {
    const Vector3d c = rng.UniformInBox(Vector3d::Constant(-size), Vector3d::Constant(size));
    for (int k = 0; k < 3; ++k) m.vertices.push_back(c + 0.2 * size * Vector3d(rng.Normal(), rng.Normal(), rng.Normal()));
    m.triangles.emplace_back(3 * i, 3 * i + 1, 3 * i + 2);
  }
  return m;
}

struct NamedMesh {
  std::string name;
  TriangleMesh mesh;
  bool closed;
};

// Closed meshes, rotated and translated at random; plus a soup (open, unsigned only).
std::vector<NamedMesh> TestMeshes(Pcg32& rng) {
  std::vector<NamedMesh> out;
  out.push_back({"perturbed sphere", PerturbedSphere(rng, 0.1, 40, 20, 0.08), true});
  out.push_back({"perturbed torus", PerturbedTorus(rng, 0.1, 0.03, 48, 16, 0.1), true});
  out.push_back({"box", dishload::MakeBox({rng.Uniform(0.05, 0.3), rng.Uniform(0.05, 0.3), rng.Uniform(0.05, 0.3)}), true});
  out.push_back({"cylinder", dishload::MakeCylinder(0.04, 0.2, 24), true});
  out.push_back({"soup", TriangleSoup(rng, 300, 0.1), false});
  for (NamedMesh& nm : out) nm.mesh.Transform(RandomRotation(rng), rng.UniformInBox(Vector3d::Constant(-1), Vector3d::Constant(1)));
  return out;
}

// Query points in and around a mesh: uniform in the enlarged bounds, near the surface on both sides,
// next to vertices, and (for closed meshes) near the centroid, deep inside.
std::vector<Vector3d> QueryPoints(Pcg32& rng, const TriangleMesh& m, int n) {
  Vector3d lo, hi;
  m.CalcBounds(&lo, &hi);
  const Vector3d mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  const double scale = half.norm();
  Vector3d centroid = Vector3d::Zero();
  for (const Vector3d& v : m.vertices) centroid += v;
  centroid /= m.num_vertices();
  std::vector<Vector3d> q;
  for (int i = 0; i < n; ++i) {
    switch (i % 4) {
      case 0: q.push_back(rng.UniformInBox(mid - 1.5 * half, mid + 1.5 * half)); break;
      case 1: {
        const int f = static_cast<int>(rng.Below(static_cast<std::uint32_t>(m.num_triangles())));
        double u = rng.Uniform(), v = rng.Uniform();
        if (u + v > 1) u = 1 - u, v = 1 - v;
        const Vector3d s = m.corner(f, 0) + u * (m.corner(f, 1) - m.corner(f, 0)) + v * (m.corner(f, 2) - m.corner(f, 0));
        q.push_back(s + 0.05 * scale * rng.Uniform(-1, 1) * rng.UnitVector());
        break;
      }
      case 2: {
        const int k = static_cast<int>(rng.Below(static_cast<std::uint32_t>(m.num_vertices())));
        q.push_back(m.vertices[k] + 0.02 * scale * rng.Uniform() * rng.UnitVector());
        break;
      }
      default: q.push_back(centroid + 0.1 * scale * rng.Uniform() * rng.UnitVector()); break;
    }
  }
  return q;
}

double Scale(const TriangleMesh& m) {
  Vector3d lo, hi;
  m.CalcBounds(&lo, &hi);
  return (hi - lo).norm();
}

}  // namespace

// ------------------------------------------------------------------------------------------------------

TEST_CASE("mesh_tree: analytic distances to a cube", "[geometry][mesh_tree]") {
  const MeshTree tree = MeshTree::Build(dishload::MakeBox({1.0, 1.0, 1.0}));
  constexpr double kEps = 1e-14;  // exact arithmetic on small integers and halves, up to rounding
  struct Case {
    const char* name;
    Vector3d p;
    double sd;
    MeshFeature kind;
  };
  const Case cases[] = {
      {"face +x", {2.0, 0.1, -0.2}, 1.5, MeshFeature::kFace},
      {"edge +x+y", {1.0, 1.0, 0.1}, std::sqrt(0.5), MeshFeature::kEdge},
      {"vertex +++", {1.0, 1.0, 1.0}, std::sqrt(0.75), MeshFeature::kVertex},
      {"vertex ---", {-0.6, -0.7, -0.8}, std::sqrt(0.01 + 0.04 + 0.09), MeshFeature::kVertex},
      {"centre", {0.0, 0.0, 0.0}, -0.5, MeshFeature::kFace},
      {"inside near -z", {0.1, -0.2, -0.45}, -0.05, MeshFeature::kFace},
      {"on the surface", {0.5, 0.2, 0.3}, 0.0, MeshFeature::kFace},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    const auto r = tree.SignedDistance(c.p);
    CHECK(r.signed_distance == Approx(c.sd).margin(kEps));
    if (c.kind != MeshFeature::kFace || c.sd != -0.5) CHECK(r.feature == c.kind);
    CHECK(r.normal_M.norm() == Approx(1.0).margin(kEps));
    const auto cp = tree.ClosestPoint(c.p);
    REQUIRE(cp);
    CHECK(cp->distance == Approx(std::abs(c.sd)).margin(kEps));
    CHECK((cp->p_MC - c.p).norm() == Approx(cp->distance).margin(kEps));
  }
  // Normal at a surface point is the face normal; outside the +x face it is +x.
  CHECK((tree.SignedDistance({0.5, 0.2, 0.3}).normal_M - Vector3d::UnitX()).norm() < kEps);
  CHECK((tree.SignedDistance({0.7, 0.2, 0.3}).normal_M - Vector3d::UnitX()).norm() < kEps);
  CHECK((tree.SignedDistance({0.3, 0.2, 0.1}).normal_M - Vector3d::UnitX()).norm() < kEps);  // inside, outward
  // max_distance pruning.
  CHECK_FALSE(tree.ClosestPoint({2.0, 0.0, 0.0}, 1.4));
  CHECK(tree.ClosestPoint({2.0, 0.0, 0.0}, 1.5));
  // Rays.
  const auto hit = tree.Raycast({-3.0, 0.1, 0.2}, {2.0, 0.0, 0.0});
  REQUIRE(hit);
  CHECK(hit->t == Approx(1.25).margin(kEps));
  CHECK((hit->normal_M + Vector3d::UnitX()).norm() < kEps);
  CHECK_FALSE(tree.Raycast({-3.0, 0.1, 0.2}, {2.0, 0.0, 0.0}, 1.2));
  CHECK_FALSE(tree.Raycast({-3.0, 0.1, 0.2}, {-1.0, 0.0, 0.0}));
  const auto from_inside = tree.Raycast({0.0, 0.1, 0.2}, {0.0, 0.0, 1.0});
  REQUIRE(from_inside);
  CHECK(from_inside->t == Approx(0.5 - 0.2).margin(kEps));
  CHECK(tree.TrianglesWithin({2.0, 0.0, 0.0}, 1.49).empty());
  CHECK(tree.TrianglesWithin({2.0, 0.0, 0.0}, 1.5).size() == 2);  // both triangles of the +x face
}

TEST_CASE("mesh_tree: closest point, feature and signed distance vs brute force", "[geometry][mesh_tree]") {
  Pcg32 rng(dishload::test::TestSeed(), 1);
  const int count = dishload::test::TestCount(200);
  for (const NamedMesh& nm : TestMeshes(rng)) {
    for (int leaf : {1, 4, 16}) {
      MeshTreeConfig config;
      config.max_leaf_triangles = leaf;
      const MeshTree tree = MeshTree::Build(nm.mesh, config);
      const double scale = Scale(nm.mesh);
      // Both sides compute the same Euclidean distance exactly up to rounding; 1e-12 of the mesh size
      // allows for the cancellation in barycentric solves on far points.
      const double tol = 1e-12 * scale;
      int distance_errors = 0, point_errors = 0, feature_errors = 0, sign_errors = 0, sign_checked = 0;
      for (const Vector3d& p : QueryPoints(rng, nm.mesh, count)) {
        CAPTURE(nm.name, leaf, p.transpose());
        const double d_bf = BruteDistance(nm.mesh, p);
        const auto r = tree.ClosestPoint(p);
        REQUIRE(r);
        if (std::abs(r->distance - d_bf) > tol) ++distance_errors;
        // The reported point lies on the reported triangle, where the brute force puts it, at the
        // reported distance, with consistent barycentric coordinates.
        const int f = r->triangle;
        const BruteClosest bf = BruteTriangle(nm.mesh.corner(f, 0), nm.mesh.corner(f, 1), nm.mesh.corner(f, 2), p);
        const Vector3d from_bary = r->barycentric[0] * nm.mesh.corner(f, 0) + r->barycentric[1] * nm.mesh.corner(f, 1) +
                                   r->barycentric[2] * nm.mesh.corner(f, 2);
        if ((r->p_MC - bf.p).norm() > 1e-9 * scale || (from_bary - r->p_MC).norm() > 1e-9 * scale ||
            std::abs((p - r->p_MC).norm() - r->distance) > tol) {
          ++point_errors;
        }
        if (bf.clear) {
          bool ok = r->feature == bf.kind;
          if (ok && bf.kind == MeshFeature::kEdge) ok = r->feature_index == bf.index;
          if (ok && bf.kind == MeshFeature::kVertex) ok = r->feature_index == nm.mesh.triangles[f][bf.index];
          if (!ok) ++feature_errors;
        }
        const auto sd = tree.SignedDistance(p);
        CHECK(std::abs(std::abs(sd.signed_distance) - r->distance) <= tol);
        CHECK(sd.normal_M.norm() == Approx(1.0).margin(1e-12));
        if (nm.closed && r->distance > 1e-9 * scale) {
          ++sign_checked;
          const bool inside = WindingNumber(nm.mesh, p) > 0.5;
          if (inside != (sd.signed_distance < 0)) ++sign_errors;
          // normal_M points from the surface towards Q outside, away from Q inside.
          const Vector3d expect = (inside ? -1.0 : 1.0) * (p - sd.p_MC) / r->distance;
          CHECK((sd.normal_M - expect).norm() < 1e-9);
        }
      }
      CHECK(distance_errors == 0);
      CHECK(point_errors == 0);
      CHECK(feature_errors == 0);
      CHECK(sign_errors == 0);
      if (nm.closed) CHECK(sign_checked > count / 2);
    }
  }
}

TEST_CASE("mesh_tree: max_distance pruning and TrianglesWithin vs brute force", "[geometry][mesh_tree]") {
  Pcg32 rng(dishload::test::TestSeed(), 2);
  const int count = dishload::test::TestCount(200);
  for (const NamedMesh& nm : TestMeshes(rng)) {
    const MeshTree tree = MeshTree::Build(nm.mesh);
    const double scale = Scale(nm.mesh);
    const double tol = 1e-12 * scale;  // as above: rounding only
    int within_errors = 0, prune_errors = 0;
    for (const Vector3d& p : QueryPoints(rng, nm.mesh, count / 4)) {
      CAPTURE(nm.name, p.transpose());
      const double radius = rng.Uniform(0.0, 0.3) * scale;
      std::vector<int> expect, ambiguous;
      for (int f = 0; f < nm.mesh.num_triangles(); ++f) {
        const double d = std::sqrt(BruteTriangle(nm.mesh.corner(f, 0), nm.mesh.corner(f, 1), nm.mesh.corner(f, 2), p).d2);
        if (std::abs(d - radius) <= tol) ambiguous.push_back(f);
        else if (d < radius) expect.push_back(f);
      }
      std::vector<int> got = tree.TrianglesWithin(p, radius);
      CHECK(std::is_sorted(got.begin(), got.end()));
      got.erase(std::remove_if(got.begin(), got.end(),
                               [&](int f) { return std::binary_search(ambiguous.begin(), ambiguous.end(), f); }),
                got.end());
      if (got != expect) ++within_errors;
      const double d_bf = BruteDistance(nm.mesh, p);
      const auto r = tree.ClosestPoint(p, radius);
      if (std::abs(d_bf - radius) > tol && (r.has_value() != (d_bf <= radius))) ++prune_errors;
      if (r && std::abs(r->distance - d_bf) > tol) ++prune_errors;
    }
    CHECK(within_errors == 0);
    CHECK(prune_errors == 0);
  }
}

TEST_CASE("mesh_tree: first ray hit vs brute force", "[geometry][mesh_tree]") {
  Pcg32 rng(dishload::test::TestSeed(), 3);
  const int count = dishload::test::TestCount(200);
  for (const NamedMesh& nm : TestMeshes(rng)) {
    const MeshTree tree = MeshTree::Build(nm.mesh);
    const double scale = Scale(nm.mesh);
    int errors = 0, hits = 0;
    for (const Vector3d& o : QueryPoints(rng, nm.mesh, count)) {
      const Vector3d dir = rng.UnitVector() * rng.Uniform(0.5, 2.0);
      const double max_t = rng.Uniform() < 0.3 ? rng.Uniform(0.0, 0.5) * scale : INFINITY;
      CAPTURE(nm.name, o.transpose(), dir.transpose(), max_t);
      // Brute force: intersect each triangle's plane, keep hits inside the triangle. A hit within 1e-9
      // (barycentric) of an edge is ambiguous: a neighbour may take it, or rounding may drop it.
      double best = INFINITY;
      bool ambiguous = false;
      for (int f = 0; f < nm.mesh.num_triangles(); ++f) {
        if (IsDegenerate(nm.mesh, f)) continue;
        const Vector3d a = nm.mesh.corner(f, 0), b = nm.mesh.corner(f, 1), c = nm.mesh.corner(f, 2);
        const Vector3d n = (b - a).cross(c - a);
        const double den = n.dot(dir);
        if (std::abs(den) < 1e-14 * n.norm() * dir.norm()) continue;
        const double t = n.dot(a - o) / den;
        if (t < -1e-12 * scale || t > max_t + 1e-12 * scale) continue;
        const Vector3d h = o + t * dir;
        const double n2 = n.squaredNorm();
        const double la = (c - b).cross(h - b).dot(n) / n2, lb = (a - c).cross(h - c).dot(n) / n2,
                     lc = (b - a).cross(h - a).dot(n) / n2;
        const double margin = std::min({la, lb, lc});
        if (std::abs(margin) < 1e-9 || std::abs(t) < 1e-12 * scale || std::abs(t - max_t) < 1e-12 * scale) {
          if (t < best + 1e-9 * scale) ambiguous = true;
        }
        if (margin >= 0 && t >= 0 && t <= max_t && t < best) best = t;
      }
      const auto hit = tree.Raycast(o, dir, max_t);
      if (hit) {
        ++hits;
        CHECK((hit->p_MH - (o + hit->t * dir)).norm() < 1e-12 * scale);
        CHECK(hit->normal_M.norm() == Approx(1.0).margin(1e-12));
      }
      if (ambiguous) continue;
      if (hit.has_value() != std::isfinite(best)) ++errors;
      else if (hit && std::abs(hit->t - best) > 1e-9 * scale) ++errors;
    }
    CHECK(errors == 0);
    CHECK(hits > 0);
  }
}

TEST_CASE("mesh_tree: distances agree with FCL's OBBRSS distance", "[geometry][mesh_tree][fcl]") {
  Pcg32 rng(dishload::test::TestSeed(), 4);
  const int count = dishload::test::TestCount(200);
  for (const NamedMesh& nm : TestMeshes(rng)) {
    const MeshTree tree = MeshTree::Build(nm.mesh);
    auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
    std::vector<fcl::Vector3d> verts(nm.mesh.vertices.begin(), nm.mesh.vertices.end());
    std::vector<fcl::Triangle> tris;
    for (const auto& t : nm.mesh.triangles) tris.emplace_back(t[0], t[1], t[2]);
    model->beginModel();
    model->addSubModel(verts, tris);
    model->endModel();
    fcl::CollisionObjectd mesh_obj(model);
    // A point as a sphere of negligible radius; FCL reports its distance to the surface minus the radius.
    constexpr double kRadius = 1e-9;
    auto sphere = std::make_shared<fcl::Sphered>(kRadius);
    const double scale = Scale(nm.mesh);
    int errors = 0, compared = 0;
    for (const Vector3d& p : QueryPoints(rng, nm.mesh, count)) {
      const double d = tree.ClosestPoint(p)->distance;
      if (d < 1e-6 * scale) continue;  // FCL reports 0 for contact; skip touching spheres
      fcl::CollisionObjectd point_obj(sphere, fcl::Transform3d(Eigen::Translation3d(p)));
      fcl::DistanceRequestd request;
      fcl::DistanceResultd result;
      fcl::distance(&mesh_obj, &point_obj, request, result);
      ++compared;
      // FCL's sphere-triangle distance is closed form; 1e-9 of the size covers its internal tolerances.
      if (std::abs(result.min_distance + kRadius - d) > 1e-9 * scale) {
        ++errors;
        UNSCOPED_INFO(nm.name << " p = " << p.transpose() << " ours " << d << " fcl " << result.min_distance + kRadius);
      }
    }
    CHECK(errors == 0);
    CHECK(compared > count / 2);
  }
}

TEST_CASE("mesh_tree: zero-area triangles change nothing", "[geometry][mesh_tree]") {
  Pcg32 rng(dishload::test::TestSeed(), 5);
  const int count = dishload::test::TestCount(200);
  TriangleMesh clean = PerturbedSphere(rng, 0.1, 24, 12, 0.05);
  clean.Transform(RandomRotation(rng), Vector3d(0.3, -0.2, 0.1));
  TriangleMesh dirty = clean;
  std::vector<int> added;
  const int nv = clean.num_vertices();
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3i t = clean.triangles[rng.Below(static_cast<std::uint32_t>(clean.num_triangles()))];
    added.push_back(dirty.num_triangles());
    switch (i % 4) {
      case 0: dirty.triangles.emplace_back(t[0], t[0], t[1]); break;  // repeated index
      case 1: {                                                        // duplicated vertex position
        dirty.vertices.push_back(clean.vertices[t[1]]);
        dirty.triangles.emplace_back(t[1], dirty.num_vertices() - 1, t[2]);
        break;
      }
      case 2: {  // collinear: an edge's midpoint
        dirty.vertices.push_back(0.5 * (clean.vertices[t[0]] + clean.vertices[t[1]]));
        dirty.triangles.emplace_back(t[0], dirty.num_vertices() - 1, t[1]);
        break;
      }
      default: dirty.triangles.emplace_back(t[2], t[2], t[2]); break;  // a point
    }
  }
  // Degenerate triangles interleaved with the good ones, not only at the end.
  std::vector<int> perm(dirty.triangles.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = static_cast<int>(i);
  for (std::size_t i = perm.size() - 1; i > 0; --i) std::swap(perm[i], perm[rng.Below(static_cast<std::uint32_t>(i + 1))]);
  TriangleMesh shuffled = dirty;
  std::vector<int> expected_degenerate;
  for (std::size_t i = 0; i < perm.size(); ++i) {
    shuffled.triangles[i] = dirty.triangles[perm[i]];
    if (perm[i] >= clean.num_triangles()) expected_degenerate.push_back(static_cast<int>(i));
  }
  (void)nv;
  const MeshTree a = MeshTree::Build(clean);
  const MeshTree b = MeshTree::Build(shuffled);
  CHECK(a.degenerate_triangles().empty());
  CHECK(b.degenerate_triangles() == expected_degenerate);
  for (int f : b.degenerate_triangles()) CHECK(b.face_normal(f) == Vector3d::Zero());
  const double tol = 1e-12 * Scale(clean);  // same triangles, different tree: rounding only
  int errors = 0;
  for (const Vector3d& p : QueryPoints(rng, clean, count)) {
    const auto sa = a.SignedDistance(p), sb = b.SignedDistance(p);
    if (std::abs(sa.signed_distance - sb.signed_distance) > tol) ++errors;
    if (std::abs(sb.signed_distance) > tol && (sa.signed_distance < 0) != (sb.signed_distance < 0)) ++errors;
    if (std::find(expected_degenerate.begin(), expected_degenerate.end(), sb.triangle) != expected_degenerate.end()) ++errors;
    const Vector3d dir = rng.UnitVector();
    const auto ha = a.Raycast(p, dir), hb = b.Raycast(p, dir);
    if (ha.has_value() != hb.has_value() || (ha && std::abs(ha->t - hb->t) > tol)) ++errors;
  }
  CHECK(errors == 0);
}

TEST_CASE("mesh_tree: invariant under a random rigid transform", "[geometry][mesh_tree]") {
  Pcg32 rng(dishload::test::TestSeed(), 6);
  const int count = dishload::test::TestCount(200);
  const TriangleMesh m = PerturbedTorus(rng, 0.1, 0.03, 32, 12, 0.1);
  const MeshTree tree = MeshTree::Build(m);
  const double scale = Scale(m);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Matrix3d R = RandomRotation(rng);
    const Vector3d t = rng.UniformInBox(Vector3d::Constant(-2), Vector3d::Constant(2));
    TriangleMesh moved = m;
    moved.Transform(R, t);
    const MeshTree tree2 = MeshTree::Build(moved);
    // Transforming the mesh rounds each vertex (relative 1e-16 of |t| + size); distances follow to 1e-12.
    const double tol = 1e-12 * (scale + t.norm());
    int errors = 0;
    for (const Vector3d& p : QueryPoints(rng, m, count)) {
      const auto a = tree.SignedDistance(p), b = tree2.SignedDistance(R * p + t);
      if (std::abs(a.signed_distance - b.signed_distance) > tol) ++errors;
      if ((R * a.p_MC + t - b.p_MC).norm() > 1e-9 * scale) ++errors;
      if (std::abs(a.signed_distance) > 1e-9 && (R * a.normal_M - b.normal_M).norm() > 1e-6) ++errors;
    }
    CHECK(errors == 0);
  }
}

TEST_CASE("mesh_tree: hierarchy invariants", "[geometry][mesh_tree]") {
  Pcg32 rng(dishload::test::TestSeed(), 7);
  TriangleMesh m = PerturbedSphere(rng, 0.2, 48, 24, 0.1);
  m.Append(TriangleSoup(rng, 200, 0.3));
  for (int leaf : {1, 3, 8}) {
    MeshTreeConfig config;
    config.max_leaf_triangles = leaf;
    const MeshTree tree = MeshTree::Build(m, config);
    const auto& nodes = tree.nodes();
    const auto& ordered = tree.ordered_triangles();
    CHECK(ordered.size() == static_cast<std::size_t>(m.num_triangles()));  // no degenerate ones here
    std::vector<int> seen(m.num_triangles(), 0);
    int leaves = 0;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const auto& node = nodes[i];
      // Every box is a proper rotation and contains everything below it (1e-12: rounding in fitting).
      CHECK((node.box.axes.transpose() * node.box.axes - Eigen::Matrix3d::Identity()).norm() < 1e-12);
      CHECK(node.box.axes.determinant() == Approx(1.0).margin(1e-12));
      if (node.is_leaf()) {
        ++leaves;
        CHECK(node.count >= 1);
        CHECK(node.count <= leaf);
        for (int s = node.first; s < node.first + node.count; ++s) ++seen[ordered[s]];
      } else {
        CHECK(node.left > static_cast<int>(i));
        CHECK(node.right > node.left);
      }
      std::vector<int> stack = {static_cast<int>(i)};
      while (!stack.empty()) {
        const auto& n = nodes[stack.back()];
        stack.pop_back();
        if (!n.is_leaf()) {
          stack.push_back(n.left);
          stack.push_back(n.right);
          continue;
        }
        for (int s = n.first; s < n.first + n.count; ++s)
          for (int k = 0; k < 3; ++k) CHECK(node.box.Contains(m.corner(ordered[s], k), 1e-12));
      }
    }
    CHECK(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));
    CHECK(leaves >= (m.num_triangles() + leaf - 1) / leaf);
  }
}

TEST_CASE("mesh_tree: bad input throws InvalidInput", "[geometry][mesh_tree]") {
  using dishload::InvalidInput;
  const TriangleMesh box = dishload::MakeBox({1, 1, 1});
  TriangleMesh m = box;
  m.vertices[3].y() = NAN;
  CHECK_THROWS_AS(MeshTree::Build(m), InvalidInput);
  CHECK_THROWS_WITH(MeshTree::Build(m), Catch::Contains("vertex 3"));
  m = box;
  m.vertices[5].z() = INFINITY;
  CHECK_THROWS_WITH(MeshTree::Build(m), Catch::Contains("vertex 5"));
  m = box;
  m.triangles[7][1] = 8;
  CHECK_THROWS_AS(MeshTree::Build(m), InvalidInput);
  CHECK_THROWS_WITH(MeshTree::Build(m), Catch::Contains("triangle 7") && Catch::Contains("8"));
  m = box;
  m.triangles[2][0] = -1;
  CHECK_THROWS_WITH(MeshTree::Build(m), Catch::Contains("triangle 2") && Catch::Contains("-1"));
  m = box;
  m.triangles.clear();
  CHECK_THROWS_WITH(MeshTree::Build(m), Catch::Contains("no triangles"));
  m = box;
  for (auto& t : m.triangles) t = Eigen::Vector3i(t[0], t[0], t[1]);
  CHECK_THROWS_WITH(MeshTree::Build(m), Catch::Contains("zero area"));
  MeshTreeConfig config;
  config.max_leaf_triangles = 0;
  CHECK_THROWS_AS(MeshTree::Build(box, config), InvalidInput);
  MeshTree tree = MeshTree::Build(box);
  CHECK_THROWS_AS(tree.ClosestPoint(Vector3d(NAN, 0, 0)), InvalidInput);
  CHECK_THROWS_AS(tree.ClosestPoint(Vector3d::Zero(), -1.0), InvalidInput);
  CHECK_THROWS_AS(tree.SignedDistance(Vector3d(0, INFINITY, 0)), InvalidInput);
  CHECK_THROWS_AS(tree.Raycast(Vector3d::Zero(), Vector3d::Zero()), InvalidInput);
  CHECK_THROWS_AS(tree.TrianglesWithin(Vector3d::Zero(), -0.1), InvalidInput);
  CHECK_THROWS_AS(tree.face_normal(12), InvalidInput);
  // Moved-from and moved-to trees work.
  MeshTree moved = std::move(tree);
  CHECK(moved.ClosestPoint(Vector3d(2, 0, 0))->distance == Approx(1.5));
}
