#pragma once
/// @file
/// A point cloud: positions with optional per-point normals.

#include <vector>

#include <Eigen/Core>

namespace dishload {

/// Points in the frame named by the owner (a scanned container cloud is in the world frame W; a sensor's raw
/// cloud is in the sensor's optical frame). `normals` is either empty or the same size as `points`, each a
/// unit vector.
struct PointCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;

  int size() const { return static_cast<int>(points.size()); }
  bool empty() const { return points.empty(); }
  bool has_normals() const { return !normals.empty() && normals.size() == points.size(); }
};

}  // namespace dishload
