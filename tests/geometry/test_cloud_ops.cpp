// Cloud operations: surface sampling (on the surface, area weighted, deterministic), PCA normals on shapes
// with analytic normals, and voxel downsampling against a brute-force bucketing.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <vector>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/geometry/cloud_ops.h"
#include "dishload/geometry/primitives.h"

using dishload::NormalEstimationConfig;
using dishload::NormalOrientation;
using dishload::PointCloud;
using dishload::SurfaceSamplingConfig;
using dishload::TriangleMesh;

namespace {

SurfaceSamplingConfig Count(int n, std::uint64_t seed, bool stratified = true) {
  SurfaceSamplingConfig c;
  c.count = n;
  c.seed = seed;
  c.stratified = stratified;
  return c;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------

TEST_CASE("cloud_ops: SampleMeshSurface puts points on the surface with face normals", "[geometry][cloud_ops]") {
  const Eigen::Vector3d size(0.1, 0.2, 0.4);
  const TriangleMesh box = dishload::MakeBox(size);
  for (bool stratified : {true, false}) {
    const PointCloud c = dishload::SampleMeshSurface(box, Count(20000, dishload::test::TestSeed(), stratified));
    REQUIRE(c.size() == 20000);
    REQUIRE(c.has_normals());
    int off_surface = 0, bad_normal = 0;
    std::array<int, 3> per_axis{0, 0, 0};  // points on the faces normal to x, y, z
    for (int i = 0; i < c.size(); ++i) {
      const Eigen::Vector3d q = c.points[i].cwiseQuotient(0.5 * size);  // on the surface: max |q_k| = 1
      int axis = 0;
      const double m = q.cwiseAbs().maxCoeff(&axis);
      off_surface += std::abs(m - 1.0) > 1e-12;
      const Eigen::Vector3d expect = Eigen::Vector3d::Unit(axis) * (q[axis] > 0 ? 1.0 : -1.0);
      bad_normal += (c.normals[i] - expect).norm() > 1e-12;
      ++per_axis[axis];
    }
    CHECK(off_surface == 0);
    CHECK(bad_normal == 0);
    // Area weighting: faces normal to x have area 2 * 0.2 * 0.4, etc.
    const double area = box.CalcArea();
    const std::array<double, 3> share{2 * 0.08 / area, 2 * 0.04 / area, 2 * 0.02 / area};
    for (int k = 0; k < 3; ++k) {
      const double expect = share[k] * c.size();
      CAPTURE(stratified, k, per_axis[k], expect);
      // Stratified: each of the 12 triangles gets floor or ceil of its share. IID: 5 binomial sigmas.
      const double tol = stratified ? 4.0 : 5.0 * std::sqrt(expect * (1 - share[k]));
      CHECK(std::abs(per_axis[k] - expect) <= tol);
    }
  }
}

TEST_CASE("cloud_ops: SampleMeshSurface is uniform within triangles and deterministic", "[geometry][cloud_ops]") {
  TriangleMesh tri;
  tri.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}};
  tri.triangles = {{0, 1, 2}};
  const int n = 40000;
  const PointCloud c = dishload::SampleMeshSurface(tri, Count(n, 5));
  // Moments of the uniform distribution on the triangle: mean = centroid, E[x^2] = (sum x_i^2 + sum
  // x_i x_j) / 6 over the vertices.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double xx = 0, yy = 0;
  int outside = 0;
  for (const auto& p : c.points) {
    mean += p;
    xx += p.x() * p.x();
    yy += p.y() * p.y();
    outside += p.x() < 0 || p.y() < 0 || p.x() + p.y() / 2 > 1 + 1e-15 || p.z() != 0;
  }
  mean /= n;
  CHECK(outside == 0);
  // Standard errors are about 0.24/sqrt(n) = 1.2e-3 for x and 2.4e-3 for y; allow 5 of them.
  CHECK(mean.x() == Approx(1.0 / 3).margin(6e-3));
  CHECK(mean.y() == Approx(2.0 / 3).margin(1.2e-2));
  CHECK(xx / n == Approx(1.0 / 6).margin(6e-3));
  CHECK(yy / n == Approx(4.0 / 6).margin(2.4e-2));
  CHECK(c.normals[0] == Eigen::Vector3d(0, 0, 1));

  const TriangleMesh sphere = dishload::MakeSphere(0.1, 24, 12);
  const PointCloud a = dishload::SampleMeshSurface(sphere, Count(1000, 42));
  const PointCloud b = dishload::SampleMeshSurface(sphere, Count(1000, 42));
  const PointCloud d = dishload::SampleMeshSurface(sphere, Count(1000, 43));
  CHECK(a.points == b.points);
  CHECK(a.normals == b.normals);
  CHECK(a.points != d.points);
  // Density mode.
  SurfaceSamplingConfig density;
  density.points_per_m2 = 1e5;
  CHECK(dishload::SampleMeshSurface(sphere, density).size() == static_cast<int>(std::round(sphere.CalcArea() * 1e5)));
}

TEST_CASE("cloud_ops: SampleMeshSurface skips zero-area triangles and rejects bad input", "[geometry][cloud_ops]") {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}};
  m.triangles = {{0, 1, 3}, {0, 1, 2}, {1, 1, 3}};  // first and last have zero area
  const PointCloud c = dishload::SampleMeshSurface(m, Count(500, 1));
  int wrong = 0;
  for (const auto& n : c.normals) wrong += n != Eigen::Vector3d(0, 0, 1);
  CHECK(wrong == 0);
  CHECK_THROWS_AS(dishload::SampleMeshSurface(TriangleMesh{}, Count(10, 1)), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::SampleMeshSurface(m, Count(0, 1)), dishload::InvalidInput);
  TriangleMesh bad = m;
  bad.triangles.emplace_back(0, 1, 7);
  CHECK_THROWS_WITH(dishload::SampleMeshSurface(bad, Count(10, 1)), Catch::Contains("triangle 3"));
  bad = m;
  bad.vertices[2].x() = std::nan("");
  CHECK_THROWS_WITH(dishload::SampleMeshSurface(bad, Count(10, 1)), Catch::Contains("vertex 2"));
  TriangleMesh flat;
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.triangles = {{0, 1, 2}};
  CHECK_THROWS_WITH(dishload::SampleMeshSurface(flat, Count(10, 1)), Catch::Contains("zero area"));
}

// ---------------------------------------------------------------------------------------------------------

TEST_CASE("cloud_ops: EstimateNormals on a plane is exact and faces the viewpoint", "[geometry][cloud_ops]") {
  dishload::Pcg32 rng(dishload::test::TestSeed());
  PointCloud plane;
  for (int i = 0; i < 2000; ++i) plane.points.emplace_back(rng.Uniform(-1, 1), rng.Uniform(-1, 1), 0.3);
  // Tilt it by a random rotation: the normal must follow.
  const Eigen::Matrix3d R = rng.Rotation().toRotationMatrix();
  for (auto& p : plane.points) p = R * p;
  const Eigen::Vector3d n_expect = R.col(2);
  for (double radius : {0.0, 0.1}) {
    NormalEstimationConfig config;
    config.radius = radius;
    config.viewpoint = R * Eigen::Vector3d(0, 0, 5);
    PointCloud c = plane;
    CHECK(dishload::EstimateNormals(&c, config) == 0);
    REQUIRE(c.has_normals());
    int bad = 0;
    for (const auto& n : c.normals) bad += (n - n_expect).norm() > 1e-9;
    CAPTURE(radius);
    CHECK(bad == 0);
  }
}

TEST_CASE("cloud_ops: EstimateNormals on a sphere and a torus vs analytic normals", "[geometry][cloud_ops]") {
  dishload::Pcg32 rng(dishload::test::TestSeed() + 1);
  const double r = 0.1;
  PointCloud sphere;
  for (int i = 0; i < 5000; ++i) sphere.points.push_back(r * rng.UnitVector());
  SECTION("toward a viewpoint at the centre: inward") {
    NormalEstimationConfig config;  // k = 16, viewpoint = origin
    PointCloud c = sphere;
    dishload::EstimateNormals(&c, config);
    double worst = 0, mean = 0;
    for (int i = 0; i < c.size(); ++i) {
      const double e = (c.normals[i] + c.points[i] / r).norm();
      worst = std::max(worst, e);
      mean += e / c.size();
    }
    // 16 neighbours at ~5 mm spacing span about 0.11 rad of the sphere; a lopsided neighbourhood tilts
    // PCA's plane by a fraction of that, a balanced one not at all.
    CHECK(worst < 0.1);
    CHECK(mean < 0.03);
  }
  SECTION("consistent: outward") {
    NormalEstimationConfig config;
    config.orientation = NormalOrientation::kConsistent;
    PointCloud c = sphere;
    dishload::EstimateNormals(&c, config);
    double worst = 0;
    for (int i = 0; i < c.size(); ++i) worst = std::max(worst, (c.normals[i] - c.points[i] / r).norm());
    CHECK(worst < 0.1);
  }
  SECTION("consistent on a torus (not star-shaped): outward everywhere") {
    const double R = 0.1, a = 0.03;
    PointCloud torus;
    std::vector<Eigen::Vector3d> analytic;
    for (int i = 0; i < 8000; ++i) {
      // Uniform in the two angles is fine for this check (density varies, normals do not care).
      const double u = rng.Uniform(0, 2 * M_PI), v = rng.Uniform(0, 2 * M_PI);
      const Eigen::Vector3d n(std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v));
      torus.points.push_back(Eigen::Vector3d(R * std::cos(u), R * std::sin(u), 0) + a * n);
      analytic.push_back(n);
    }
    NormalEstimationConfig config;
    config.orientation = NormalOrientation::kConsistent;
    config.k = 12;
    dishload::EstimateNormals(&torus, config);
    int flipped = 0;
    double worst = 0;
    for (int i = 0; i < torus.size(); ++i) {
      flipped += torus.normals[i].dot(analytic[i]) < 0;
      worst = std::max(worst, (torus.normals[i] - analytic[i]).norm());
    }
    CHECK(flipped == 0);
    CHECK(worst < 0.2);
  }
}

TEST_CASE("cloud_ops: EstimateNormals degenerate neighbourhoods and bad input", "[geometry][cloud_ops]") {
  PointCloud line;
  for (int i = 0; i < 20; ++i) line.points.emplace_back(0.01 * i, 0, 0);
  CHECK(dishload::EstimateNormals(&line) == 20);
  int bad = 0;
  for (const auto& n : line.normals) bad += std::abs(n.norm() - 1) > 1e-12 || std::abs(n.x()) > 1e-9;
  CHECK(bad == 0);
  PointCloud two;
  two.points = {{0, 0, 0}, {1, 0, 0}};
  CHECK_THROWS_AS(dishload::EstimateNormals(&two), dishload::InvalidInput);
  PointCloud nan = line;
  nan.points[5].y() = std::nan("");
  CHECK_THROWS_WITH(dishload::EstimateNormals(&nan), Catch::Contains("point 5"));
  NormalEstimationConfig config;
  config.k = 2;
  CHECK_THROWS_AS(dishload::EstimateNormals(&line, config), dishload::InvalidInput);
}

// ---------------------------------------------------------------------------------------------------------

namespace {

// Brute force: bucket by floor((p - origin) / s) in a std::map, centroid by a plain sum in index order.
PointCloud BruteVoxels(const PointCloud& cloud, double s, const Eigen::Vector3d& origin) {
  std::map<std::array<long long, 3>, std::vector<int>> buckets;
  for (int i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d q = (cloud.points[i] - origin) / s;
    buckets[{static_cast<long long>(std::floor(q.x())), static_cast<long long>(std::floor(q.y())),
             static_cast<long long>(std::floor(q.z()))}]
        .push_back(i);
  }
  PointCloud out;
  for (const auto& [key, members] : buckets) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), nsum = Eigen::Vector3d::Zero();
    for (int i : members) {
      sum += cloud.points[i];
      if (cloud.has_normals()) nsum += cloud.normals[i];
    }
    out.points.push_back(sum / static_cast<double>(members.size()));
    if (cloud.has_normals()) out.normals.push_back(nsum.normalized());
  }
  return out;
}

}  // namespace

TEST_CASE("cloud_ops: VoxelDownsample matches brute-force bucketing", "[geometry][cloud_ops]") {
  dishload::Pcg32 rng(dishload::test::TestSeed() + 2);
  const int trials = dishload::test::TestCount(20);
  int mismatches = 0;
  for (int t = 0; t < trials; ++t) {
    PointCloud cloud;
    const int n = 1 + static_cast<int>(rng.Below(5000));
    const bool normals = t % 2 == 0;
    for (int i = 0; i < n; ++i) {
      cloud.points.push_back(rng.UniformInBox({-0.5, -0.3, -0.2}, {0.5, 0.3, 0.2}));
      if (normals) cloud.normals.push_back(rng.UnitVector());
    }
    const double s = rng.Uniform(0.005, 0.2);
    const Eigen::Vector3d origin = rng.UniformInBox({-1, -1, -1}, {1, 1, 1});
    const PointCloud got = dishload::VoxelDownsample(cloud, s, origin);
    const PointCloud expect = BruteVoxels(cloud, s, origin);
    CAPTURE(t, n, s);
    REQUIRE(got.size() == expect.size());
    REQUIRE(got.has_normals() == normals);
    for (int i = 0; i < got.size(); ++i) {
      mismatches += (got.points[i] - expect.points[i]).norm() > 1e-12;
      if (normals) mismatches += (got.normals[i] - expect.normals[i]).norm() > 1e-9;
    }
  }
  CHECK(mismatches == 0);
}

TEST_CASE("cloud_ops: VoxelDownsample with tiny voxels over a large extent, order independence", "[geometry][cloud_ops]") {
  dishload::Pcg32 rng(dishload::test::TestSeed() + 3);
  PointCloud cloud;
  // 1e-6 m voxels over 200 m: 2e8 voxels per axis, beyond PCL VoxelGrid's 32-bit index.
  for (int i = 0; i < 3000; ++i) cloud.points.push_back(rng.UniformInBox({-100, -100, -100}, {100, 100, 100}));
  cloud.points.push_back(cloud.points[7] + Eigen::Vector3d(1e-8, 0, 0));  // the only pair sharing a voxel
  const PointCloud out = dishload::VoxelDownsample(cloud, 1e-6);
  CHECK(out.size() == 3000);
  // Output ordered by voxel index, so shuffling the input changes nothing beyond summation rounding.
  PointCloud shuffled = cloud;
  for (int i = shuffled.size() - 1; i > 0; --i) {
    std::swap(shuffled.points[i], shuffled.points[rng.Below(static_cast<std::uint32_t>(i + 1))]);
  }
  const PointCloud out2 = dishload::VoxelDownsample(shuffled, 1e-6);
  REQUIRE(out2.size() == out.size());
  double worst = 0;
  for (int i = 0; i < out.size(); ++i) worst = std::max(worst, (out.points[i] - out2.points[i]).norm());
  CHECK(worst < 1e-12);
  std::vector<std::array<double, 3>> keys;
  for (const auto& p : out.points) {
    const Eigen::Vector3d q = (p / 1e-6).array().floor();
    keys.push_back({q.x(), q.y(), q.z()});
  }
  CHECK(std::is_sorted(keys.begin(), keys.end()));
  CHECK_THROWS_AS(dishload::VoxelDownsample(cloud, 0.0), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::VoxelDownsample(cloud, -1.0), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::VoxelDownsample(cloud, std::nan("")), dishload::InvalidInput);
  CHECK(dishload::VoxelDownsample(PointCloud{}, 0.1).empty());
}
