#pragma once
/// @file
/// Reading and writing point clouds (PCD, PLY, XYZ) and cleaning non-finite points.

#include <string>

#include "dishload/geometry/point_cloud.h"

namespace dishload {

/// What to do with points that have a NaN or infinite coordinate.
enum class NonFinitePolicy {
  kReject,  ///< throw (InvalidInput in memory, FileError from a file), naming the first bad index
  kDrop,    ///< remove them (and their normals), with a Warn() giving how many were dropped
};

struct CloudLoadOptions {
  NonFinitePolicy non_finite = NonFinitePolicy::kReject;
  bool allow_empty = false;  ///< an empty cloud (after dropping) throws unless this is set
};

/// Loads ".pcd" (ASCII or binary, fields x y z and optionally normal_x normal_y normal_z), ".ply" (ASCII or
/// binary, vertex x y z with optional nx ny nz) or ".xyz" (text: x y z [nx ny nz] per line). Throws
/// FileError naming the path for a missing, unreadable, corrupt or empty file.
PointCloud LoadPointCloud(const std::string& path, const CloudLoadOptions& options = {});

/// Writes by extension (".pcd" binary, ".ply" binary little-endian, ".xyz" text with full precision),
/// normals included when the cloud has them; atomically (temporary file, then rename). Throws FileError.
void SavePointCloud(const std::string& path, const PointCloud& cloud);

/// Checks or cleans a cloud in memory according to `policy`; returns the number of points dropped.
int HandleNonFinite(PointCloud* cloud, NonFinitePolicy policy);

}  // namespace dishload
