#pragma once
/// @file
/// The query the simulator lives on: which points of a (static, world-frame) cloud are within a margin of,
/// or inside, a posed mesh, with their closest surface points, signed distances and normals.

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dishload/geometry/cloud_tree.h"
#include "dishload/geometry/mesh_tree.h"

namespace dishload {

/// One cloud point P near (or in) the mesh.
struct PointMeshProximity {
  int point{-1};                                    ///< index of P in the cloud
  Eigen::Vector3d p_WP{Eigen::Vector3d::Zero()};    ///< the point, world frame
  Eigen::Vector3d p_WC{Eigen::Vector3d::Zero()};    ///< closest point C on the mesh surface, world frame
  double signed_distance{0.0};                      ///< < 0 when P is inside the mesh
  Eigen::Vector3d n_W{Eigen::Vector3d::UnitZ()};    ///< unit outward surface normal of the mesh at C, world
  int triangle{-1};                                 ///< mesh triangle containing C
};

/// All points P of the cloud tree (points in W) with signed distance to the mesh (posed at X_WM) below
/// `margin` (>= 0): both the points within `margin` outside the surface and every point inside it, however
/// deep. Results are ordered by point index, so they do not depend on the thread count. The values are
/// those of MeshTree::SignedDistance at P (to rounding; on a face the normal is the exact face normal,
/// always renormalised to unit length). Throws InvalidInput for a negative or non-finite margin or a pose
/// that is not a finite rigid transform.
///
/// Method: a dual traversal of the cloud's AABBs (in W) against the mesh's OBBs posed into W and inflated by
/// the margin; cloud leaves near the surface test their points against the triangles of the mesh leaves
/// they overlap; cloud boxes overlapping the body's root box but no inflated leaf box are crossed by no
/// surface, so one signed-distance query (or a cached free-space ball from an earlier query) gives the
/// sign of the whole box: outside boxes are dropped, inside boxes reported point by point. Single
/// threaded (the simulator parallelises over bodies); thread-safe; scratch space is thread-local and
/// reused, so after the first calls on a thread nothing is allocated except growth of `out`.
///
/// The mesh should be closed and consistently wound (see MeshTree): for an open mesh, "inside" follows the
/// pseudonormal sign at a representative point of each surface-free box, so points far from an open
/// surface may be classified differently from a per-point SignedDistance.
/// @param cloud  hierarchy over the static points, world frame W.
/// @param mesh   hierarchy over the body's mesh, in its frame M.
/// @param X_WM   pose of M in W.
std::vector<PointMeshProximity> FindPointsNearMesh(const CloudTree& cloud, const MeshTree& mesh,
                                                   const Eigen::Isometry3d& X_WM, double margin);

/// The same into a caller-owned buffer (cleared first, capacity kept), so that a per-step caller allocates
/// nothing once the buffer has grown to its working size. `out` must not be null.
void FindPointsNearMesh(const CloudTree& cloud, const MeshTree& mesh, const Eigen::Isometry3d& X_WM,
                        double margin, std::vector<PointMeshProximity>* out);

}  // namespace dishload
