#pragma once
/// @file
/// Generalized winding number of a triangle mesh (Jacobson et al. 2013): the signed solid angle the mesh
/// subtends at a query point Q, divided by 4 pi. For a closed, outward-wound mesh it is 1 inside, 0 outside
/// and 1/2 on the surface (away from edges and vertices); for an open mesh or a triangle soup it varies
/// smoothly and thresholding it at 1/2 gives a robust inside test (the mass-property fallback does that).
///
/// Two ways to evaluate it:
///  - CalcWindingNumber / CalcWindingNumbers: exact sum of per-triangle solid angles (Van Oosterom and
///    Strackee 1983), O(#F) per point; the many-point version is OpenMP-parallel over points.
///  - WindingNumberTree: hierarchical evaluation after Barill et al. 2018, "Fast winding numbers for soups
///    and clouds": a BVH over the triangles, exact near the query, a far-field Taylor expansion to second
///    order for clusters seen from more than `beta` times their radius. About O(log #F) per point.
///
/// All points are in the mesh frame M. Results are deterministic: each point is evaluated on its own, in a
/// fixed order, whatever the number of threads.

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "dishload/geometry/triangle_mesh.h"

namespace dishload {

/// Solid angle (steradians, in [-2 pi, 2 pi]) subtended at p_MQ by the triangle (a, b, c), positive when Q
/// is on the side opposite to the triangle's right-hand normal (that is, behind an outward-facing triangle).
/// Zero when Q lies in the triangle's plane.
double CalcTriangleSolidAngle(const Eigen::Vector3d& p_MA, const Eigen::Vector3d& p_MB,
                              const Eigen::Vector3d& p_MC, const Eigen::Vector3d& p_MQ);

/// Exact winding number of `mesh` at p_MQ. The mesh must have valid indices (mesh_check.h); triangles with
/// non-finite corners contribute nothing.
double CalcWindingNumber(const TriangleMesh& mesh, const Eigen::Vector3d& p_MQ);

/// Exact winding numbers at many points, OpenMP-parallel over points.
/// @param p_MQ  #Q query points. @return #Q winding numbers, in the order of `p_MQ`.
std::vector<double> CalcWindingNumbers(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& p_MQ);

/// Build options for WindingNumberTree.
struct WindingNumberTreeConfig {
  int max_leaf_triangles = 8;  ///< a node with at most this many triangles is a leaf (>= 1)
  /// Far-field acceptance: a cluster of radius r about its area-weighted centroid p is approximated when
  /// |p_MQ - p| > beta * r (> 1). Barill et al. use 2. Measured on a 16k-triangle sphere, largest error
  /// against the exact sum over points out to twice the radius: 7e-3 at beta = 2, 8e-4 at 3, 2e-4 at 4, at
  /// about 2, 4 and 7 us per point (one core) against 320 us for the exact sum.
  double beta = 3.0;
};

/// Hierarchical (fast) winding number of one mesh, for many queries. Immutable once built; queries are
/// const and thread-safe.
class WindingNumberTree {
 public:
  /// Builds the tree over a copy of the mesh. Throws InvalidInput for a mesh without triangles, with a
  /// non-finite vertex, an out-of-range index, or for a bad config, naming the offending value.
  static WindingNumberTree Build(const TriangleMesh& mesh, const WindingNumberTreeConfig& config = {});

  WindingNumberTree(WindingNumberTree&&) noexcept;
  WindingNumberTree& operator=(WindingNumberTree&&) noexcept;
  ~WindingNumberTree();

  /// Approximate winding number at p_MQ.
  double Evaluate(const Eigen::Vector3d& p_MQ) const;

  /// Approximate winding numbers at many points, OpenMP-parallel over points.
  /// @param p_MQ  #Q query points. @return #Q winding numbers, in the order of `p_MQ`.
  std::vector<double> Evaluate(const std::vector<Eigen::Vector3d>& p_MQ) const;

  int num_nodes() const;

 private:
  struct Impl;
  explicit WindingNumberTree(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dishload
