#pragma once
/// @file
/// Closed, consistently wound primitive meshes (boxes, spheres, cylinders, tori, surfaces of revolution)
/// in their own frame, used by the asset generator and as analytic test shapes. Every mesh returned here is
/// watertight and 2-manifold with outward normals.

#include <vector>

#include <Eigen/Core>

#include "dishload/geometry/triangle_mesh.h"

namespace dishload {

/// Axis-aligned box centred at the origin, edge lengths `size` (each > 0); 12 triangles.
TriangleMesh MakeBox(const Eigen::Vector3d& size);

/// UV sphere of radius r centred at the origin, `slices` around z (>= 3) and `stacks` from pole to pole
/// (>= 2). Vertices lie on the sphere, so the volume is slightly below 4/3 pi r^3.
TriangleMesh MakeSphere(double radius, int slices = 32, int stacks = 16);

/// Cylinder of radius r along z from z = -h/2 to z = h/2, `slices` around (>= 3), with end caps.
TriangleMesh MakeCylinder(double radius, double height, int slices = 32);

/// Cylinder (capped) between two points a and b, radius r; used for rack wires.
TriangleMesh MakeCylinderBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                                 int slices = 12);

/// Torus about z: major radius R (centre of the tube), minor radius r < R.
TriangleMesh MakeTorus(double major_radius, double minor_radius, int major_slices = 48, int minor_slices = 16);

/// Surface of revolution about z of a closed profile. `profile` lists (radius, z) points in order; the
/// polygon it forms (closed implicitly from the last point back to the first) must be simple, traversed
/// counter-clockwise in the (r, z) half plane, and may touch the axis (r = 0) only at its first and last
/// points, which are then the poles. `slices` >= 3.
TriangleMesh MakeRevolved(const std::vector<Eigen::Vector2d>& profile, int slices = 64);

/// A tube swept along an open polyline `path` (at least 2 points) with circular cross-section radius r
/// and flat end caps; cross-sections are placed with rotation-minimising frames.
TriangleMesh MakeSweptTube(const std::vector<Eigen::Vector3d>& path, double radius, int slices = 16);

}  // namespace dishload
