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

/// Loads ".pcd" (ASCII, binary or binary_compressed, fields x y z and optionally normal_x normal_y normal_z,
/// any numeric type), ".ply" (ASCII or binary, vertex x y z with optional nx ny nz or normal_x ...) or
/// ".xyz" / ".txt" (text: x y z [nx ny nz] per line, whitespace or commas, '#' comments). Throws FileError
/// naming the path for a missing, unreadable, corrupt, truncated or empty file (PCL's console messages
/// are silenced during the call; every failure is detected and thrown). A point with a non-finite
/// coordinate, or a non-finite or zero normal, is handled per `options.non_finite`. Loaded normals are
/// renormalised to unit length.
PointCloud LoadPointCloud(const std::string& path, const CloudLoadOptions& options = {});

/// Writes by extension (".pcd" binary, ".ply" binary little-endian, ".xyz" text with full precision),
/// normals included when the cloud has them; atomically (temporary file in the same directory, then
/// rename). Throws FileError. Precision: XYZ uses the shortest decimal that round-trips, so it is exact in
/// double; PCD and PLY store float32 (what PCL and viewers read), so a coordinate comes back as
/// static_cast<float>(x) exactly: relative error <= 2^-24 (60 nm at 1 m). PLY names normals nx ny nz.
void SavePointCloud(const std::string& path, const PointCloud& cloud);

/// Checks or cleans a cloud in memory according to `policy` (a point is bad if a coordinate is NaN or
/// infinite, or, when the cloud has normals, its normal is non-finite or zero); returns the number of
/// points dropped. kReject throws InvalidInput naming the first bad index; kDrop keeps the order of the
/// others and Warn()s the count.
int HandleNonFinite(PointCloud* cloud, NonFinitePolicy policy);

}  // namespace dishload
