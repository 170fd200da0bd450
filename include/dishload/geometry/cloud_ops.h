#pragma once
/// @file
/// Operations on point clouds: normal estimation by local PCA, voxel-grid downsampling, and area-weighted
/// sampling of a mesh surface (how the asset generator turns meshes into clouds).

#include <cstdint>

#include <Eigen/Core>

#include "dishload/geometry/point_cloud.h"
#include "dishload/geometry/triangle_mesh.h"

namespace dishload {

// ---------------------------------------------------------------------------------------------------------
/// @name Normal estimation
/// @{

/// How EstimateNormals resolves the sign ambiguity of a PCA normal.
enum class NormalOrientation {
  kNone,             ///< whatever sign the eigen solver gives (not meaningful)
  kTowardViewpoint,  ///< n . (viewpoint - p) >= 0, as for a sensor's cloud (viewpoint = sensor origin)
  kConsistent,       ///< propagated along a minimum spanning tree of the k-NN graph (Hoppe et al. 1992,
                     ///< weights 1 - |n_i . n_j|); each connected component is seeded at its highest point
                     ///< (largest z) with n_z >= 0, which makes the normals of a closed surface point outward
};

struct NormalEstimationConfig {
  /// Neighbourhood: the k nearest points (the point itself included), k >= 3 ...
  int k = 16;
  /// ... or, if radius > 0, every point within radius (at least the 3 nearest, whatever the radius).
  double radius = 0.0;
  NormalOrientation orientation = NormalOrientation::kTowardViewpoint;
  Eigen::Vector3d viewpoint{Eigen::Vector3d::Zero()};  ///< in the cloud's frame; for kTowardViewpoint
};

/// Sets cloud->normals (one unit normal per point, replacing any present) to the eigenvector of the
/// smallest eigenvalue of the covariance of each point's neighbourhood, oriented per `config`. Throws
/// InvalidInput on a cloud with fewer than 3 points, a non-finite point or a bad config. Deterministic.
/// Returns the number of points whose neighbourhood was degenerate (collinear or coincident points); they
/// get the best normal available (any direction orthogonal to the line, or +z for coincident points).
int EstimateNormals(PointCloud* cloud, const NormalEstimationConfig& config = {});

/// @}
// ---------------------------------------------------------------------------------------------------------
/// @name Voxel-grid downsampling
/// @{

/// Replaces the points falling into each cubic voxel [origin + i s, origin + (i+1) s) by their centroid
/// (and their normals, if any, by the normalised mean normal; by the first point's normal if the mean is
/// zero). Output voxels are ordered by voxel index (x, then y, then z, ascending), so the result does not
/// depend on the input order beyond floating-point summation order, which is by ascending point index.
/// Our own sort-based bucketing: no limit on extent / voxel_size (unlike PCL's VoxelGrid, whose 32-bit
/// voxel index overflows for small voxels over large extents). Throws InvalidInput unless voxel_size > 0
/// and finite and every point is finite.
PointCloud VoxelDownsample(const PointCloud& cloud, double voxel_size,
                           const Eigen::Vector3d& origin = Eigen::Vector3d::Zero());

/// @}
// ---------------------------------------------------------------------------------------------------------
/// @name Mesh surface sampling
/// @{

struct SurfaceSamplingConfig {
  /// Density: if > 0, the number of points is round(area * points_per_m2) ...
  double points_per_m2 = 0.0;
  /// ... else exactly `count` points (>= 1).
  int count = 0;
  std::uint64_t seed = 1;  ///< seeds a Pcg32; the same mesh, config and seed give the same cloud everywhere
  /// true: systematic sampling along the triangles' cumulative area (each triangle gets floor or ceil of
  /// its expected share, so no clumps or holes; every point is still uniform over the surface). false:
  /// independent samples (multinomial over triangles).
  bool stratified = true;
};

/// Uniform random points on the surface of `mesh` (in its frame), area weighted, with the unit face normal
/// of the triangle each point lies on (outward for an outward-wound mesh). Points come in triangle order.
/// Zero-area triangles get no points. Throws InvalidInput on a mesh with non-finite vertices, out-of-range
/// indices or zero area, or a config that asks for no points. O(#points + #triangles).
PointCloud SampleMeshSurface(const TriangleMesh& mesh, const SurfaceSamplingConfig& config);

/// @}

}  // namespace dishload
