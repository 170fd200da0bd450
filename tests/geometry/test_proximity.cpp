// FindPointsNearMesh against brute force (MeshTree::SignedDistance at every point) on random poses of closed
// bodies, with clouds that put points on, near, far from and deep inside the body; and against PCL's
// kd-tree radius search around the body's bounding sphere, an independent candidate generator.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/geometry/cloud_ops.h"
#include "dishload/geometry/primitives.h"
#include "dishload/geometry/proximity.h"

// Counts heap allocations while g_count_allocations is set (replaces the global operator new for this test
// binary; everything else behaves as usual).
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t size) {
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using dishload::CloudTree;
using dishload::MeshTree;
using dishload::PointCloud;
using dishload::PointMeshProximity;
using dishload::TriangleMesh;

namespace {

// A dinner-plate-like body: flat well, conical rise to a rim, 2.5 mm thick, about 27 cm across.
TriangleMesh MakePlate(int slices) {
  const double R = 0.135, t = 0.0025;
  auto zb = [](double r) { return r < 0.08 ? 0.0 : 0.02 * (r - 0.08) / 0.055; };
  std::vector<Eigen::Vector2d> profile;
  const int n = 12;
  for (int i = 0; i <= n; ++i) {  // bottom, outward
    const double r = R * i / n;
    profile.emplace_back(r, zb(r));
  }
  for (int i = n; i >= 0; --i) {  // top, inward
    const double r = R * i / n;
    profile.emplace_back(r, zb(r) + t);
  }
  profile.back().x() = 0.0;
  return dishload::MakeRevolved(profile, slices);
}

struct Case {
  std::string name;
  TriangleMesh mesh;
  Eigen::Vector3d lo, hi;  // region of the body, in M
};

std::vector<Case> Cases() {
  std::vector<Case> cases;
  cases.push_back({"sphere", dishload::MakeSphere(0.05, 24, 12), Eigen::Vector3d::Constant(-0.05),
                   Eigen::Vector3d::Constant(0.05)});
  cases.push_back({"box", dishload::MakeBox({0.12, 0.06, 0.03}), Eigen::Vector3d(-0.06, -0.03, -0.015),
                   Eigen::Vector3d(0.06, 0.03, 0.015)});
  cases.push_back({"torus", dishload::MakeTorus(0.05, 0.015, 32, 12), Eigen::Vector3d(-0.065, -0.065, -0.015),
                   Eigen::Vector3d(0.065, 0.065, 0.015)});
  cases.push_back({"plate", MakePlate(64), Eigen::Vector3d(-0.135, -0.135, 0.0), Eigen::Vector3d(0.135, 0.135, 0.0225)});
  return cases;
}

// Points in W around the posed body: uniform in its inflated region, on the surface pushed in and out by up
// to 2 margins, and uniform inside its region (many deep inside for the box).
PointCloud MakeCloud(const Case& c, const Eigen::Isometry3d& X_WM, double margin, dishload::Pcg32* rng) {
  PointCloud cloud;
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(0.03);
  for (int i = 0; i < 4000; ++i) cloud.points.push_back(X_WM * rng->UniformInBox(c.lo - pad, c.hi + pad));
  dishload::SurfaceSamplingConfig sampling;
  sampling.count = 3000;
  sampling.seed = rng->Next();
  const PointCloud surface = dishload::SampleMeshSurface(c.mesh, sampling);
  for (int i = 0; i < surface.size(); ++i) {
    const double push = (i % 10 == 0) ? 0.0 : rng->Uniform(-2.0, 2.0) * std::max(margin, 1e-3);
    cloud.points.push_back(X_WM * (surface.points[i] + push * surface.normals[i]));
  }
  for (int i = 0; i < 2000; ++i) cloud.points.push_back(X_WM * rng->UniformInBox(c.lo, c.hi));
  // A far-away cluster, so that the cloud tree's root is much larger than the body.
  for (int i = 0; i < 1000; ++i) cloud.points.push_back(X_WM.translation() + rng->UniformInBox({1, 1, 1}, {1.2, 1.1, 1.3}));
  return cloud;
}

struct Expected {
  std::vector<PointMeshProximity> hits;
  std::vector<int> borderline;  // |sd - margin| tiny: either answer is right
};

Expected BruteForce(const PointCloud& cloud, const MeshTree& tree, const Eigen::Isometry3d& X_WM, double margin) {
  Expected e;
  const Eigen::Isometry3d X_MW = X_WM.inverse();
  for (int i = 0; i < cloud.size(); ++i) {
    const dishload::SignedDistanceResult r = tree.SignedDistance(X_MW * cloud.points[i]);
    if (std::abs(r.signed_distance - margin) < 1e-12) e.borderline.push_back(i);
    if (r.signed_distance < margin) {
      PointMeshProximity h;
      h.point = i;
      h.p_WP = cloud.points[i];
      h.p_WC = X_WM * r.p_MC;
      h.signed_distance = r.signed_distance;
      h.n_W = X_WM.linear() * r.normal_M;
      h.triangle = r.triangle;
      e.hits.push_back(h);
    }
  }
  return e;
}

// Number of disagreements between a result and the brute force.
int Compare(const std::vector<PointMeshProximity>& got, const Expected& expect) {
  auto borderline = [&](int i) { return std::binary_search(expect.borderline.begin(), expect.borderline.end(), i); };
  int bad = 0;
  std::size_t a = 0, b = 0;
  while (a < got.size() || b < expect.hits.size()) {
    if (b == expect.hits.size() || (a < got.size() && got[a].point < expect.hits[b].point)) {
      bad += !borderline(got[a].point);
      UNSCOPED_INFO("extra point " << got[a].point << " sd " << got[a].signed_distance);
      ++a;
    } else if (a == got.size() || expect.hits[b].point < got[a].point) {
      bad += !borderline(expect.hits[b].point);
      UNSCOPED_INFO("missed point " << expect.hits[b].point << " sd " << expect.hits[b].signed_distance);
      ++b;
    } else {
      const PointMeshProximity& g = got[a];
      const PointMeshProximity& x = expect.hits[b];
      // Same closest point and distance; the triangle may differ only at exact ties (a point equidistant
      // from two features), so it is not compared. SignedDistance's normal is (p - c) / d, whose rounding
      // error grows like 1e-16 / d near the surface (and whose length drifts from 1 with it); ours is
      // renormalised and, on faces, the exact face normal: compare within that error.
      const double n_tol = 1e-9 + 1e-15 / std::max(std::abs(x.signed_distance), 1e-300);
      const bool ok = std::abs(g.signed_distance - x.signed_distance) <= 1e-12 && (g.p_WC - x.p_WC).norm() <= 1e-12 &&
                      g.p_WP == x.p_WP && std::abs(g.n_W.norm() - 1.0) < 1e-12 && (g.n_W - x.n_W).norm() <= n_tol;
      if (!ok) {
        UNSCOPED_INFO("point " << g.point << " sd " << g.signed_distance << " vs " << x.signed_distance << ", C "
                                << g.p_WC.transpose() << " vs " << x.p_WC.transpose() << ", n " << g.n_W.transpose()
                                << " vs " << x.n_W.transpose() << ", triangle " << g.triangle << " vs " << x.triangle
                                << ", |dC| " << (g.p_WC - x.p_WC).norm() << ", |dn| " << (g.n_W - x.n_W).norm()
                                << ", |n| - 1 " << g.n_W.norm() - 1.0);
      }
      bad += !ok;
      ++a;
      ++b;
    }
  }
  return bad;
}

Eigen::Isometry3d RandomPose(dishload::Pcg32* rng) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = rng->Rotation().toRotationMatrix();
  X.translation() = rng->UniformInBox({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5});
  return X;
}

}  // namespace

TEST_CASE("proximity: FindPointsNearMesh matches brute force on random poses", "[geometry][proximity]") {
  dishload::Pcg32 rng(dishload::test::TestSeed());
  const int poses = dishload::test::TestCount(8);
  for (const Case& c : Cases()) {
    const MeshTree tree = MeshTree::Build(c.mesh);
    int mismatches = 0, deep = 0, found = 0;
    std::vector<PointMeshProximity> buffer;
    for (int k = 0; k < poses; ++k) {
      // The cloud is made around one pose; the body is queried at that pose and at a nearby one.
      const Eigen::Isometry3d X_WM0 = RandomPose(&rng);
      const double margin = k % 4 == 0 ? 0.0 : rng.Uniform(0.0, 0.02);
      const PointCloud cloud = MakeCloud(c, X_WM0, margin, &rng);
      dishload::CloudTreeConfig config;
      config.max_leaf_points = 1 + static_cast<int>(rng.Below(24));
      const CloudTree cloud_tree = CloudTree::Build(cloud, config);
      for (int q = 0; q < 2; ++q) {
        Eigen::Isometry3d X_WM = X_WM0;
        if (q == 1) {
          X_WM.translation() += 0.01 * rng.UnitVector();
          X_WM.linear() = Eigen::AngleAxisd(0.1, rng.UnitVector()).toRotationMatrix() * X_WM.linear();
        }
        const Expected expect = BruteForce(cloud, tree, X_WM, margin);
        dishload::FindPointsNearMesh(cloud_tree, tree, X_WM, margin, &buffer);
        CAPTURE(c.name, k, q, margin, config.max_leaf_points);
        const int bad = Compare(buffer, expect);
        CHECK(bad == 0);
        mismatches += bad;
        found += static_cast<int>(buffer.size());
        for (const auto& h : expect.hits) deep += h.signed_distance < -std::max(margin, 0.005);
        CHECK(std::is_sorted(buffer.begin(), buffer.end(),
                             [](const PointMeshProximity& a, const PointMeshProximity& b) { return a.point < b.point; }));
      }
    }
    CAPTURE(c.name, found, deep);
    CHECK(mismatches == 0);
    CHECK(found > 0);
    if (c.name == "box" || c.name == "sphere") CHECK(deep > 100);  // points far inside were really tested
  }
}

TEST_CASE("proximity: agrees with a PCL kd-tree radius search around the bounding sphere", "[geometry][proximity]") {
  // Independent candidates: every point within (bounding radius + margin) of the body's centre, from PCL's
  // FLANN kd-tree. Points found must be among them; candidates not found must have sd >= margin.
  dishload::Pcg32 rng(dishload::test::TestSeed() + 1);
  const Case plate = Cases()[3];
  const MeshTree tree = MeshTree::Build(plate.mesh);
  // A rack-like cloud: rows of tines.
  TriangleMesh rack;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 4; ++j) {
      const Eigen::Vector3d base(-0.2 + 0.04 * i, -0.15 + 0.1 * j, 0.0);
      rack.Append(dishload::MakeCylinderBetween(base, base + Eigen::Vector3d(0, 0.02, 0.12), 0.002, 8));
    }
  }
  dishload::SurfaceSamplingConfig sampling;
  sampling.points_per_m2 = 5e5;
  sampling.seed = 9;
  const PointCloud cloud = dishload::SampleMeshSurface(rack, sampling);
  const CloudTree cloud_tree = CloudTree::Build(cloud);
  pcl::PointCloud<pcl::PointXYZ>::Ptr pcl_cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : cloud.points) {
    pcl_cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> kdtree;
  kdtree.setInputCloud(pcl_cloud);
  Eigen::Vector3d lo, hi;
  plate.mesh.CalcBounds(&lo, &hi);
  const Eigen::Vector3d centre_M = 0.5 * (lo + hi);
  const double bound_radius = 0.5 * (hi - lo).norm();
  const int poses = dishload::test::TestCount(20);
  int violations = 0, found = 0;
  std::vector<PointMeshProximity> out;
  for (int k = 0; k < poses; ++k) {
    Eigen::Isometry3d X_WM = Eigen::Isometry3d::Identity();
    X_WM.linear() = rng.Rotation().toRotationMatrix();
    X_WM.translation() = rng.UniformInBox({-0.15, -0.1, 0.0}, {0.15, 0.1, 0.12});
    const double margin = rng.Uniform(0.0, 0.01);
    dishload::FindPointsNearMesh(cloud_tree, tree, X_WM, margin, &out);
    found += static_cast<int>(out.size());
    const Eigen::Vector3d c_W = X_WM * centre_M;
    std::vector<int> idx;
    std::vector<float> d2;
    // float32 positions in PCL: pad the radius by a micrometre.
    kdtree.radiusSearch(pcl::PointXYZ(static_cast<float>(c_W.x()), static_cast<float>(c_W.y()), static_cast<float>(c_W.z())),
                        bound_radius + margin + 1e-6, idx, d2);
    std::sort(idx.begin(), idx.end());
    std::size_t a = 0;
    const Eigen::Isometry3d X_MW = X_WM.inverse();
    for (int i : idx) {
      const bool reported = a < out.size() && out[a].point == i;
      if (reported) ++a;
      const double sd = tree.SignedDistance(X_MW * cloud.points[i]).signed_distance;
      violations += reported != (sd < margin);
    }
    violations += static_cast<int>(out.size() - a);  // reported but not a candidate
    CAPTURE(k, margin, out.size(), idx.size());
    CHECK(violations == 0);
  }
  CHECK(found > 0);
}

TEST_CASE("proximity: edge cases, the buffer overload reuses memory, bad input", "[geometry][proximity]") {
  const MeshTree sphere = MeshTree::Build(dishload::MakeSphere(0.05, 16, 8));
  dishload::Pcg32 rng(dishload::test::TestSeed() + 2);
  PointCloud cloud;
  for (int i = 0; i < 2000; ++i) cloud.points.push_back(rng.UniformInBox({-0.1, -0.1, -0.1}, {0.1, 0.1, 0.1}));
  const CloudTree tree = CloudTree::Build(cloud);
  Eigen::Isometry3d X_WM = Eigen::Isometry3d::Identity();
  std::vector<PointMeshProximity> out;
  dishload::FindPointsNearMesh(tree, sphere, X_WM, 0.01, &out);
  REQUIRE(!out.empty());
  const auto* data = out.data();
  const std::size_t n = out.size();
  dishload::FindPointsNearMesh(tree, sphere, X_WM, 0.01, &out);
  CHECK(out.data() == data);  // cleared, not reallocated
  CHECK(out.size() == n);
  // No heap allocation at all in a warmed-up call with a big enough buffer, at a new pose too.
  Eigen::Isometry3d X_moved = X_WM;
  X_moved.translation() = Eigen::Vector3d(0.01, -0.02, 0.005);
  out.reserve(2 * cloud.size());
  g_allocations = 0;
  g_count_allocations = true;
  dishload::FindPointsNearMesh(tree, sphere, X_moved, 0.01, &out);
  dishload::FindPointsNearMesh(tree, sphere, X_WM, 0.01, &out);
  g_count_allocations = false;
  CHECK(g_allocations == 0);
  CHECK(dishload::FindPointsNearMesh(tree, sphere, X_WM, 0.01).size() == n);
  // Far away: nothing.
  X_WM.translation() = Eigen::Vector3d(5, 0, 0);
  dishload::FindPointsNearMesh(tree, sphere, X_WM, 0.01, &out);
  CHECK(out.empty());
  // The whole cloud inside a big box: everything, all negative.
  const MeshTree box = MeshTree::Build(dishload::MakeBox({1, 1, 1}));
  const auto all = dishload::FindPointsNearMesh(tree, box, Eigen::Isometry3d::Identity(), 0.0);
  CHECK(static_cast<int>(all.size()) == cloud.size());
  int positive = 0;
  for (const auto& h : all) positive += h.signed_distance >= 0.0;
  CHECK(positive == 0);
  // A single-point cloud exactly on the surface, margin 0: distance 0 is not < 0, so not reported.
  PointCloud one;
  one.points.emplace_back(0.5, 0.1, 0.2);
  const CloudTree one_tree = CloudTree::Build(one);
  CHECK(dishload::FindPointsNearMesh(one_tree, box, Eigen::Isometry3d::Identity(), 0.0).empty());
  CHECK(dishload::FindPointsNearMesh(one_tree, box, Eigen::Isometry3d::Identity(), 1e-9).size() == 1);

  CHECK_THROWS_AS(dishload::FindPointsNearMesh(tree, sphere, X_WM, -0.1), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::FindPointsNearMesh(tree, sphere, X_WM, std::nan("")), dishload::InvalidInput);
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() *= 2.0;
  CHECK_THROWS_WITH(dishload::FindPointsNearMesh(tree, sphere, scaled, 0.01), Catch::Contains("rigid"));
  CHECK_THROWS_AS(dishload::FindPointsNearMesh(tree, sphere, X_WM, 0.01, nullptr), dishload::InvalidInput);
}
