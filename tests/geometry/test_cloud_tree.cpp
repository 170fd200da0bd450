// CloudTree: structural invariants, and radius / box / k-nearest queries against brute force on seeded
// random clouds (uniform, clustered with exact duplicates, flat). DISHLOAD_TEST_SEED / _COUNT replay.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/geometry/cloud_tree.h"

using dishload::CloudTree;
using dishload::PointCloud;

namespace {

PointCloud RandomCloud(dishload::Pcg32* rng, int n, int kind) {
  PointCloud c;
  for (int i = 0; i < n; ++i) {
    switch (kind) {
      case 0: c.points.push_back(rng->UniformInBox({-1, -1, -1}, {1, 2, 0.5})); break;
      case 1: {  // clusters, with exact duplicates
        if (i > 0 && rng->Below(5) == 0) {
          c.points.push_back(c.points[rng->Below(static_cast<std::uint32_t>(i))]);
        } else {
          const Eigen::Vector3d centre(rng->Below(4) * 0.5, rng->Below(3) * 0.5, 0.0);
          c.points.push_back(centre + 0.01 * rng->UnitVector());
        }
        break;
      }
      default: c.points.emplace_back(rng->Uniform(-1, 1), rng->Uniform(-1, 1), 0.25); break;  // flat
    }
  }
  return c;
}

}  // namespace

TEST_CASE("cloud_tree: structure is a valid hierarchy over a permutation", "[geometry][cloud_tree]") {
  dishload::Pcg32 rng(dishload::test::TestSeed());
  for (int kind = 0; kind < 3; ++kind) {
    for (int leaf : {1, 5, 16}) {
      const int n = 1 + static_cast<int>(rng.Below(3000));
      const PointCloud cloud = RandomCloud(&rng, n, kind);
      const CloudTree tree = CloudTree::Build(cloud, {leaf});
      CAPTURE(kind, leaf, n);
      const auto& order = tree.ordered_points();
      REQUIRE(static_cast<int>(order.size()) == n);
      std::vector<int> sorted = order;
      std::sort(sorted.begin(), sorted.end());
      std::vector<int> iota(n);
      std::iota(iota.begin(), iota.end(), 0);
      CHECK(sorted == iota);
      int violations = 0;
      for (int i = 0; i < n; ++i) violations += tree.ordered_positions()[i] != cloud.points[order[i]];
      const auto& nodes = tree.nodes();
      CHECK(nodes[0].first == 0);
      CHECK(nodes[0].count == n);
      for (const auto& node : nodes) {
        for (int i = node.first; i < node.first + node.count; ++i) {
          const Eigen::Vector3d& p = tree.ordered_positions()[i];
          violations += (p.array() < node.lo.array()).any() || (p.array() > node.hi.array()).any();
        }
        if (node.is_leaf()) {
          violations += node.count > leaf || node.count < 1;
        } else {
          const auto& l = nodes[node.left];
          const auto& r = nodes[node.right];
          violations += l.first != node.first || r.first != l.first + l.count || l.count + r.count != node.count;
        }
      }
      CHECK(violations == 0);
    }
  }
}

TEST_CASE("cloud_tree: radius, box and k-nearest queries match brute force", "[geometry][cloud_tree]") {
  dishload::Pcg32 rng(dishload::test::TestSeed() + 1);
  const int queries = dishload::test::TestCount(300);
  for (int kind = 0; kind < 3; ++kind) {
    const PointCloud cloud = RandomCloud(&rng, 4000, kind);
    const CloudTree tree = CloudTree::Build(cloud);
    int mismatches = 0;
    for (int q = 0; q < queries; ++q) {
      // Query points on cloud points (exact hits), and anywhere around.
      const Eigen::Vector3d p = q % 3 == 0 ? cloud.points[rng.Below(4000)] : rng.UniformInBox({-1.5, -1.5, -1}, {1.5, 2.5, 1});
      const double radius = q % 7 == 0 ? 0.0 : rng.Uniform(0.0, 0.6);
      std::vector<int> expect;
      for (int i = 0; i < cloud.size(); ++i) {
        if ((cloud.points[i] - p).squaredNorm() <= radius * radius) expect.push_back(i);
      }
      mismatches += tree.PointsWithin(p, radius) != expect;

      const Eigen::Vector3d a = rng.UniformInBox({-1.5, -1.5, -1}, {1.5, 2.5, 1});
      const Eigen::Vector3d half(rng.Uniform(0, 0.5), rng.Uniform(0, 0.5), rng.Uniform(0, 0.5));
      const Eigen::Vector3d lo = a - half, hi = a + half;
      expect.clear();
      for (int i = 0; i < cloud.size(); ++i) {
        if ((cloud.points[i].array() >= lo.array()).all() && (cloud.points[i].array() <= hi.array()).all()) {
          expect.push_back(i);
        }
      }
      mismatches += tree.PointsInBox(lo, hi) != expect;

      const int k = 1 + static_cast<int>(rng.Below(40));
      std::vector<std::pair<double, int>> all;
      for (int i = 0; i < cloud.size(); ++i) all.emplace_back((cloud.points[i] - p).squaredNorm(), i);
      std::sort(all.begin(), all.end());
      std::vector<int> knn_expect;
      for (int j = 0; j < k; ++j) knn_expect.push_back(all[j].second);
      std::vector<int> knn;
      std::vector<double> d2;
      tree.KNearest(p, k, &knn, &d2);
      mismatches += knn != knn_expect;
      for (int j = 0; j < k; ++j) mismatches += d2[j] != all[j].first;
    }
    CAPTURE(kind, queries);
    CHECK(mismatches == 0);
  }
}

TEST_CASE("cloud_tree: edge cases", "[geometry][cloud_tree]") {
  PointCloud one;
  one.points.emplace_back(1, 2, 3);
  CloudTree tree = CloudTree::Build(one);
  CHECK(tree.nodes().size() == 1);
  CHECK(tree.PointsWithin({1, 2, 3}, 0.0) == std::vector<int>{0});
  CHECK(tree.PointsWithin({1, 2, 3.1}, 0.05).empty());
  CHECK(tree.PointsInBox({0, 0, 0}, {1, 2, 3}) == std::vector<int>{0});
  CHECK(tree.PointsInBox({2, 0, 0}, {1, 2, 3}).empty());  // inverted box
  CHECK(tree.KNearest({0, 0, 0}, 5) == std::vector<int>{0});
  CHECK_THROWS_AS(tree.PointsWithin({0, 0, 0}, -1.0), dishload::InvalidInput);
  CHECK_THROWS_AS(tree.KNearest({0, 0, 0}, 0), dishload::InvalidInput);

  CHECK_THROWS_AS(CloudTree::Build(PointCloud{}), dishload::InvalidInput);
  PointCloud bad = one;
  bad.points.emplace_back(0.0, std::nan(""), 0.0);
  CHECK_THROWS_WITH(CloudTree::Build(bad), Catch::Contains("point 1"));
  CHECK_THROWS_AS(CloudTree::Build(one, {0}), dishload::InvalidInput);

  // The tree keeps its own copy; moving it keeps queries valid.
  CloudTree moved = std::move(tree);
  CHECK(moved.cloud().size() == 1);
}
