#pragma once
/// @file
/// Reading meshes in any format assimp reads (OBJ, STL, PLY, DAE, glTF, ...) into one welded, indexed
/// TriangleMesh, and writing OBJ and PLY.

#include <string>

#include "dishload/geometry/triangle_mesh.h"

namespace dishload {

struct MeshLoadOptions {
  /// Multiplies every vertex after loading (for example 0.001 for a model in millimetres). > 0.
  double scale = 1.0;
  /// Vertices closer than this (in metres, after scaling) are merged into one. 0 merges exact duplicates
  /// only; negative disables welding.
  double weld_tolerance = 1e-9;
};

/// Loads every mesh of the file's scene, with node transforms applied, merged into one mesh in the file's
/// root frame (times `scale`), triangulated, with duplicate vertices welded. Throws FileError (path first)
/// for a missing, unreadable or corrupt file, or one without triangles; InvalidInput for bad options.
TriangleMesh LoadMesh(const std::string& path, const MeshLoadOptions& options = {});

/// Writes the mesh as OBJ (".obj") or PLY (".ply", binary little-endian), chosen by the extension.
/// Numbers are written with full round-trip precision, so the output is deterministic. The file is written
/// to a temporary name and renamed, so a failure never leaves a half-written file. Throws FileError.
void SaveMesh(const std::string& path, const TriangleMesh& mesh);

}  // namespace dishload
