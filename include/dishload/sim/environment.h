#pragma once
/// @file
/// The static environment of a simulation as a point cloud (the scanned container, in the world frame W),
/// prepared once and shared by every World and thread that simulates against it: its hierarchy, and per point
/// an estimate of the surface's curvature that decides which normal a contact at that point uses.
///
/// Why curvature: a contact between an environment point P and a body pushes along one normal. On a flat
/// stretch of the environment (a table, the floor of a tub) the environment's normal is right and the body's
/// is wrong near the body's edges (ground sliding under a box's edge would act as a row of little walls); on a
/// thin wire it is the other way round (the flanks of a wire under a plate's face would push sideways). So a
/// point whose surface is flat enough (curvature below `flat_curvature`) lends its own normal to the contact,
/// and any other point uses the body's.

#include <memory>
#include <vector>

#include "dishload/geometry/cloud_tree.h"
#include "dishload/geometry/point_cloud.h"

namespace dishload {

struct StaticCloudConfig {
  double curvature_radius = 0.004;  ///< m: neighbours within this radius enter the curvature estimate (> 0)
  double flat_curvature = 60.0;     ///< 1/m: below this (radius of curvature above ~17 mm) a point is "flat"
  CloudTreeConfig tree;
};

class StaticCloud {
 public:
  /// Builds the tree and, when the cloud has normals, the curvature estimates (OpenMP). Throws InvalidInput
  /// for an empty cloud, a non-finite point or normal, or a bad config.
  static std::shared_ptr<const StaticCloud> Create(const PointCloud& cloud_W, const StaticCloudConfig& config = {});

  const CloudTree& tree() const { return tree_; }
  const PointCloud& cloud() const { return tree_.cloud(); }
  bool has_normals() const { return tree_.cloud().has_normals(); }
  /// Per point: max over neighbours j within curvature_radius of |n_j - n_i| / |p_j - p_i| (1/m), the
  /// chord estimate of the largest normal curvature; empty when the cloud has no normals.
  const std::vector<float>& curvature() const { return curvature_; }
  /// Whether point i lends its own normal to contacts (see the file comment).
  bool is_flat(int i) const { return !curvature_.empty() && curvature_[i] < flat_curvature_; }

 private:
  StaticCloud(CloudTree tree, std::vector<float> curvature, double flat_curvature)
      : tree_(std::move(tree)), curvature_(std::move(curvature)), flat_curvature_(flat_curvature) {}
  CloudTree tree_;
  std::vector<float> curvature_;
  double flat_curvature_{0.0};
};

}  // namespace dishload
