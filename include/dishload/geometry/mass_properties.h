#pragma once
/// @file
/// Mass properties of a solid bounded by a triangle mesh: the simulator's mass, centre of mass and
/// inertia tensor.

#include <Eigen/Core>

#include "dishload/geometry/triangle_mesh.h"

namespace dishload {

/// Mass properties of a uniform-density solid, in the mesh frame M.
struct MassProperties {
  double volume{0.0};                                  ///< m^3, > 0
  double mass{0.0};                                    ///< kg = density * volume
  Eigen::Vector3d p_MCm{Eigen::Vector3d::Zero()};      ///< centre of mass Cm, in M
  Eigen::Matrix3d I_Cm_M{Eigen::Matrix3d::Zero()};     ///< inertia about Cm, expressed in M's axes, kg m^2
  /// How the figures were obtained: "exact" (closed mesh, divergence theorem) or a description of the
  /// fallback used for a mesh that is not closed (a Warn() says the same).
  const char* method{"exact"};
};

/// Exact mass properties of the solid enclosed by a closed, consistently oriented mesh, by the divergence
/// theorem over signed tetrahedra (Mirtich 1996 / Eberly). `density` in kg/m^3, > 0.
///
/// A mesh that is not closed (mesh_check.h) still gets usable figures: the solid is taken as the region
/// where the mesh's generalized winding number (winding_number.h) exceeds 1/2, integrated on a voxel grid,
/// `method` says so and a Warn() gives the grid, the result and the mesh's problems. The grid has 32 cells
/// along the longest side of the bounding box, refined 3x per axis in the cells the surface may cross
/// (effective 96). Measured with one triangle removed: volume and inertia within 0.05% of the closed
/// mesh's exact figures for boxes, spheres and tori, 1.5% for a cup whose wall is 3 cells thick; error
/// grows as parts get thinner than a few cells. Cost: about 1 s for a few thousand triangles.
///
/// Throws InvalidInput for an empty mesh, NaN vertices, out-of-range indices, a density that is not
/// finite and positive, or a solid of zero or negative volume (an inward-wound or flat mesh), printing
/// the values.
MassProperties CalcMassProperties(const TriangleMesh& mesh, double density);

}  // namespace dishload
