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
/// `margin` (>= 0): both the points within `margin` outside the surface and every point inside it.
/// Results are ordered by point index, so they do not depend on the thread count.
/// @param cloud  hierarchy over the static points, world frame W.
/// @param mesh   hierarchy over the body's mesh, in its frame M.
/// @param X_WM   pose of M in W.
std::vector<PointMeshProximity> FindPointsNearMesh(const CloudTree& cloud, const MeshTree& mesh,
                                                   const Eigen::Isometry3d& X_WM, double margin);

/// The same into a caller-owned buffer (cleared first), so that a per-step caller allocates nothing.
void FindPointsNearMesh(const CloudTree& cloud, const MeshTree& mesh, const Eigen::Isometry3d& X_WM,
                        double margin, std::vector<PointMeshProximity>* out);

}  // namespace dishload
