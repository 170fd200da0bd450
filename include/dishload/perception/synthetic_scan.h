#pragma once
/// @file
/// Synthetic partial scans of a mesh, for testing and benchmarking the database matcher: surface samples
/// kept where a viewpoint sees them (back-face culling by the face normal, and a ray cast for
/// self-occlusion), with seeded Gaussian noise. No sensor model beyond that (no range limits, no
/// mixed pixels).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "dishload/geometry/mesh_tree.h"

namespace dishload {

struct SyntheticScanConfig {
  int samples_per_view = 3000;  ///< surface samples drawn (over the whole surface) for each view, >= 1
  double noise_sigma = 0.002;   ///< standard deviation of the isotropic Gaussian noise per axis, m (>= 0)
  bool occlusion = true;        ///< ray-cast each candidate to the viewpoint (self-occlusion)
  std::uint64_t seed = 1;       ///< seeds the sampling (per view: seed + view index) and the noise
};

/// Points of the tree's mesh, in its frame M, visible from any of `viewpoints_M` (each view draws its own
/// samples; the views are concatenated in order), with noise added. Deterministic for a given seed.
/// Throws InvalidInput for no viewpoints, a non-finite viewpoint or a bad config.
std::vector<Eigen::Vector3d> SimulatePartialScan(const MeshTree& tree, const std::vector<Eigen::Vector3d>& viewpoints_M,
                                                 const SyntheticScanConfig& config = {});

}  // namespace dishload
