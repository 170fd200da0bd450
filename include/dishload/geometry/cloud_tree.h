#pragma once
/// @file
/// A bounding-volume hierarchy over a static point cloud, for the cloud-vs-mesh proximity query and
/// for box and radius queries.

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "dishload/geometry/point_cloud.h"

namespace dishload {

struct CloudTreeConfig {
  int max_leaf_points = 16;  ///< a node with at most this many points is a leaf (>= 1)
};

/// One node: an axis-aligned box (in the cloud's frame) around the points ordered_points()[first, first+count).
struct CloudTreeNode {
  Eigen::Vector3d lo{Eigen::Vector3d::Zero()};
  Eigen::Vector3d hi{Eigen::Vector3d::Zero()};
  int left{-1};
  int right{-1};
  int first{0};
  int count{0};
  bool is_leaf() const { return left < 0; }
};

/// Hierarchy of axis-aligned boxes over a cloud's points (in whatever frame the cloud is; the simulator's
/// container cloud is in the world frame W). Built in one call that throws InvalidInput on an empty cloud
/// or a non-finite point (naming its index). Immutable; queries are const and thread-safe.
class CloudTree {
 public:
  static CloudTree Build(const PointCloud& cloud, const CloudTreeConfig& config = {});

  CloudTree(CloudTree&&) noexcept;
  CloudTree& operator=(CloudTree&&) noexcept;
  ~CloudTree();

  const PointCloud& cloud() const;
  const std::vector<CloudTreeNode>& nodes() const;  ///< nodes()[0] is the root
  /// Point indices in leaf order; ordered_points()[i] indexes cloud().points. The points themselves are
  /// also stored contiguously in this order (ordered_positions()) for cache-friendly traversal.
  const std::vector<int>& ordered_points() const;
  const std::vector<Eigen::Vector3d>& ordered_positions() const;

  /// Indices of the points within `radius` of p, ascending.
  std::vector<int> PointsWithin(const Eigen::Vector3d& p, double radius) const;
  /// Indices of the points inside the axis-aligned box [lo, hi], ascending.
  std::vector<int> PointsInBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const;

  /// The min(k, size) points nearest to p, nearest first (equal distances by ascending index), k >= 1.
  std::vector<int> KNearest(const Eigen::Vector3d& p, int k) const;
  /// The same into caller-owned buffers (cleared first; capacity reused); `squared_distances` may be null.
  void KNearest(const Eigen::Vector3d& p, int k, std::vector<int>* indices,
                std::vector<double>* squared_distances) const;

 private:
  struct Impl;
  explicit CloudTree(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dishload
