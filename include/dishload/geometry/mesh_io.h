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
///
/// Readers:
///  - ".obj" and ".ply" (ascii, binary little and big endian) are read by our own parsers, in double
///    precision: Debian's assimp is built with single-precision ai_real, which would round every
///    coordinate to float and break exact save/load round trips. OBJ polygons and PLY faces with more than
///    three corners are triangulated by ear clipping in their plane (concave ones too; a convex polygon
///    becomes the fan from its first corner); OBJ negative indices are supported;
///    texture coordinates, normals, groups and materials are ignored.
///  - everything else (STL ascii and binary, DAE, glTF/GLB, FBX, 3DS, ...) through assimp (triangulated;
///    coordinates are single precision there), with node transforms composed in double precision; a
///    mirroring node transform flips the winding of its triangles so that they stay outward.
///  - Collada: the file's <unit meter="..."> is honoured (a DAE in centimetres loads in metres) and its
///    <up_axis> is ignored, so the geometry stays in the file's own axes. This is what ROS does (rviz and
///    MoveIt's geometric_shapes undo assimp's conversion to Y-up), so a Z-up DAE referenced from a URDF
///    loads the same way here as there. glTF (metres, Y-up by its spec) is taken as is, without rotation.
///
/// After reading: any NaN or infinite coordinate is a FileError naming the vertex (and its OBJ line);
/// welding maps each vertex to the first earlier vertex (in file order) within `weld_tolerance`, found
/// with a spatial hash, so the result depends only on the file; triangles that then repeat a vertex are
/// dropped with a Warn(); vertices no triangle uses are dropped; the rest keep their file order (so a file
/// written by SaveMesh loads back with the same vertices, bit for bit, in the same order).
TriangleMesh LoadMesh(const std::string& path, const MeshLoadOptions& options = {});

/// Writes the mesh as OBJ (".obj") or PLY (".ply", binary little-endian), chosen by the extension.
/// Numbers are written with full round-trip precision, so the output is deterministic. The file is written
/// to a temporary name and renamed, so a failure never leaves a half-written file. Throws FileError for
/// an unsupported extension or a failed write, InvalidInput (writing nothing) for a mesh with a non-finite
/// vertex or an out-of-range index. OBJ numbers are the shortest decimal form that reads back to the same
/// double (std::to_chars); PLY stores x, y, z as float64 and faces as uchar-counted int32 lists.
void SaveMesh(const std::string& path, const TriangleMesh& mesh);

}  // namespace dishload
