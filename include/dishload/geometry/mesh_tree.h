#pragma once
/// @file
/// Our own OBB hierarchy over a triangle mesh, and the proximity queries the simulator and the perception
/// stand on: closest point with the feature hit, signed distance with angle-weighted pseudonormals, first
/// ray hit, and all triangles within a distance. All query points and results are in the mesh frame M.

#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "dishload/geometry/obb.h"
#include "dishload/geometry/triangle_mesh.h"

namespace dishload {

/// Build options for MeshTree.
struct MeshTreeConfig {
  int max_leaf_triangles = 3;  ///< a node with at most this many triangles is a leaf (>= 1)
};

/// The feature of a triangle on which a closest point lies.
enum class MeshFeature { kFace, kEdge, kVertex };

/// Closest point on the mesh to a query point Q.
struct ClosestPointResult {
  Eigen::Vector3d p_MC{Eigen::Vector3d::Zero()};  ///< the closest point C on the surface
  double distance{0.0};                             ///< |p_MQ - p_MC| >= 0
  int triangle{-1};                                 ///< triangle that contains C
  MeshFeature feature{MeshFeature::kFace};          ///< which feature of that triangle C lies on
  int feature_index{-1};  ///< vertex index (kVertex), the edge's local index 0..2 as (k, k+1) (kEdge), or -1
  Eigen::Vector3d barycentric{Eigen::Vector3d::Zero()};  ///< of C in `triangle`
};

/// Signed distance of Q: negative inside the closed surface.
struct SignedDistanceResult {
  double signed_distance{0.0};
  Eigen::Vector3d p_MC{Eigen::Vector3d::Zero()};  ///< closest surface point
  /// Unit outward direction at Q: (p_MQ - p_MC)/d, flipped to point outward when Q is inside; the
  /// angle-weighted pseudonormal of the feature when d is (near) zero.
  Eigen::Vector3d normal_M{Eigen::Vector3d::UnitZ()};
  int triangle{-1};
  MeshFeature feature{MeshFeature::kFace};
};

/// First intersection of a ray with the mesh.
struct RayHit {
  double t{0.0};                                    ///< p_MH = origin + t * direction, t >= 0
  Eigen::Vector3d p_MH{Eigen::Vector3d::Zero()};
  Eigen::Vector3d normal_M{Eigen::Vector3d::UnitZ()};  ///< unit face normal of the triangle hit
  int triangle{-1};
};

/// One node of the binary hierarchy (exposed for traversal by cloud-vs-mesh queries and tests). nodes() are
/// in depth-first preorder: an internal node's left child is the next node.
struct MeshTreeNode {
  Obb box;           ///< in M; contains every triangle below this node
  int left{-1};      ///< child node indices, -1 for a leaf
  int right{-1};
  int first{0};      ///< leaf: triangles ordered_triangles()[first, first + count)
  int count{0};
  bool is_leaf() const { return left < 0; }
};

/// A bounding-volume hierarchy of oriented boxes over a mesh, built top-down with boxes fitted to the
/// covariance of the triangles' area-weighted surface (Gottschalk et al. 1996), split along a box axis
/// at the mean or at a bin boundary of the centroids, whichever has the least surface-area cost (median
/// below depth 40, so the depth stays bounded). Immutable
/// once built; queries are const, thread-safe and allocate nothing (TrianglesWithin allocates its
/// result). The distance queries run on an internal 4-ary copy of nodes() with single-precision boxes
/// made conservative; results are computed in double on the triangles and are exact to rounding.
///
/// The mesh must have no NaN or infinite vertex, no out-of-range index and at least one triangle with
/// non-zero area; zero-area triangles are kept out of the queries so that they cannot corrupt a result.
/// Signed distances need a closed, consistently oriented mesh for their sign; on an open mesh the sign
/// follows the pseudonormals and may be wrong away from the surface (mesh_check.h says which meshes are
/// closed). A query point outside the bounding box of the surface is always reported outside.
/// Memory: about 330 B per triangle in all (mesh copy, normals and pseudonormals, both hierarchies).
class MeshTree {
 public:
  /// Builds the tree; throws InvalidInput (naming the problem and the offending index or value) on bad
  /// input. The mesh is copied into the tree.
  static MeshTree Build(const TriangleMesh& mesh, const MeshTreeConfig& config = {});
  // Every query throws InvalidInput on a non-finite point or direction, a distance query point farther
  // than 1e100 from the mesh, a negative bound or a zero direction.

  MeshTree(MeshTree&&) noexcept;
  MeshTree& operator=(MeshTree&&) noexcept;
  ~MeshTree();

  const TriangleMesh& mesh() const;
  const std::vector<MeshTreeNode>& nodes() const;  ///< nodes()[0] is the root
  const std::vector<int>& ordered_triangles() const;
  /// Triangles excluded from queries for having (near) zero area: twice the area at most 1e-12 times the
  /// longest edge squared (repeated or coincident corners, collinear corners). Ascending.
  const std::vector<int>& degenerate_triangles() const;

  /// Closest point on the surface to p_MQ. If `max_distance` is given and no surface point is within it,
  /// returns nullopt (the search prunes by it, so it is much faster for small bounds).
  std::optional<ClosestPointResult> ClosestPoint(const Eigen::Vector3d& p_MQ,
                                                 double max_distance = INFINITY) const;

  /// Signed distance at p_MQ, sign from the angle-weighted pseudonormal of the closest feature (face
  /// normal, sum of the edge's face normals, or angle-weighted vertex normal; Baerentzen & Aanaes 2005).
  SignedDistanceResult SignedDistance(const Eigen::Vector3d& p_MQ) const;

  /// First hit of the ray origin + t direction for t in [0, max_t]; `direction` need not be unit (t is in
  /// its units). nullopt if it hits nothing.
  std::optional<RayHit> Raycast(const Eigen::Vector3d& p_MO, const Eigen::Vector3d& direction,
                                double max_t = INFINITY) const;

  /// Indices of all triangles whose closest point to p_MQ is within `distance`, ascending.
  std::vector<int> TrianglesWithin(const Eigen::Vector3d& p_MQ, double distance) const;

  /// Unit face normal of triangle f (zero for a degenerate one).
  const Eigen::Vector3d& face_normal(int f) const;

 private:
  struct Impl;
  explicit MeshTree(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dishload
