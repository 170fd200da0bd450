#pragma once
/// @file
/// Topology and validity report of a triangle mesh: degenerate triangles, open (boundary) edges,
/// non-manifold edges, inconsistent orientation, watertightness.

#include <string>
#include <utility>
#include <vector>

#include "dishload/geometry/triangle_mesh.h"

namespace dishload {

struct MeshReport {
  int num_vertices{0};
  int num_triangles{0};
  std::vector<int> nonfinite_vertices;        ///< vertices with a NaN or infinite coordinate
  std::vector<int> bad_index_triangles;       ///< triangles with an index out of range or repeated
  std::vector<int> degenerate_triangles;      ///< zero (or below `area_tolerance`) area
  std::vector<std::pair<int, int>> boundary_edges;      ///< edges (a < b) used by exactly one triangle
  std::vector<std::pair<int, int>> nonmanifold_edges;   ///< edges used by more than two triangles
  std::vector<std::pair<int, int>> misoriented_edges;   ///< two triangles traverse the edge the same way
  int num_components{0};                      ///< connected components over shared edges
  double signed_volume{0.0};                  ///< divergence-theorem volume, m^3 (meaningful when closed)

  /// Closed, 2-manifold and consistently oriented, with finite vertices and valid indices.
  bool is_watertight() const {
    return nonfinite_vertices.empty() && bad_index_triangles.empty() && boundary_edges.empty() &&
           nonmanifold_edges.empty() && misoriented_edges.empty() && num_triangles > 0;
  }
  /// One line per problem found, empty when there is none.
  std::string Summary() const;
};

/// Examines the mesh; never throws for a bad mesh (that is what it reports).
/// @param area_tolerance  triangles with area at or below this (m^2) count as degenerate.
MeshReport CheckMesh(const TriangleMesh& mesh, double area_tolerance = 1e-14);

}  // namespace dishload
