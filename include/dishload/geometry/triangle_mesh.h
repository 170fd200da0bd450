#pragma once
/// @file
/// The indexed triangle mesh every other geometry component works on.

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross(), used with these types everywhere: keep its definition visible

namespace dishload {

/// An indexed triangle mesh. Vertices are expressed in the mesh's own frame M, in metres; triangles index
/// into `vertices` and are wound counter-clockwise seen from outside (outward normal by the right-hand
/// rule). The struct is plain data; validity is checked where it matters (see mesh_check.h) and by every
/// factory that consumes it (MeshTree::Build throws on NaN vertices, out-of-range indices, no triangles).
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;   ///< p_MV for each vertex V.
  std::vector<Eigen::Vector3i> triangles;  ///< #F vertex-index triples.

  int num_vertices() const { return static_cast<int>(vertices.size()); }
  int num_triangles() const { return static_cast<int>(triangles.size()); }
  bool empty() const { return triangles.empty(); }

  /// Corner k (0, 1, 2) of triangle f.
  const Eigen::Vector3d& corner(int f, int k) const { return vertices[triangles[f][k]]; }

  /// Appends `other`'s vertices and triangles (indices shifted). No welding.
  void Append(const TriangleMesh& other);

  /// Applies p_M' = R p_M + t to every vertex (R must be a rotation to keep the winding meaningful).
  void Transform(const Eigen::Matrix3d& R, const Eigen::Vector3d& t);

  /// Multiplies every vertex by `s` (s > 0).
  void Scale(double s);

  /// Axis-aligned bounds in M; (+inf, -inf) when there are no vertices.
  void CalcBounds(Eigen::Vector3d* lo, Eigen::Vector3d* hi) const;

  /// Total surface area, m^2.
  double CalcArea() const;
};

}  // namespace dishload
