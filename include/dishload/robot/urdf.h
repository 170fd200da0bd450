#pragma once
/// @file
/// Loading a RobotModel from URDF (parsed with urdfdom; no urdfdom type appears here).
///
/// Supported: links with collision shapes (box, cylinder, sphere, mesh with scale), joints of type fixed,
/// revolute, continuous and prismatic with origin, axis, limits and mimic. Rejected with an error naming the
/// joint: floating and planar joints. Visual and inertial elements are parsed by urdfdom and ignored.
///
/// Mesh filenames are resolved as
///   - `package://pkg/rest`: `P/rest`, where P is the package directory found in the first directory `dir`
///     of the search path (the options' package_path, then the entries of ROS_PACKAGE_PATH if set) that
///     has it: `dir/pkg`, or `dir` itself when it is named `pkg`, or else (like rospack crawling a
///     workspace) the lexicographically first directory named `pkg` that holds a package.xml, at most
///     three levels below `dir`;
///   - `file:///abs/path`: the absolute path;
///   - anything else: relative to the directory of the URDF file (the working directory for XML strings,
///     or `base_directory` when given).
///
/// Errors: FileError (what() starts with the URDF path, or "<string>") for a file that cannot be read,
/// malformed XML, missing or duplicate links, a joint naming an unknown link or joint, unknown or
/// unsupported joint types, several roots, a link with two parents, a cycle, a mesh that cannot be
/// resolved, found or loaded. The message names the link or joint concerned.

#include <string>
#include <vector>

#include "dishload/robot/robot_model.h"

namespace dishload {

struct UrdfOptions {
  /// Directories searched for `package://` URIs, before ROS_PACKAGE_PATH.
  std::vector<std::string> package_path{};
  /// Also search the directories listed in ROS_PACKAGE_PATH (colon separated), if it is set.
  bool use_ros_package_path = true;
  /// Load the collision meshes now (through LoadMesh). When false, mesh shapes keep their resolved path
  /// (the file must still exist) and a null `mesh`; call LoadCollisionMeshes later.
  bool load_meshes = true;
  /// Directory against which relative mesh paths of a URDF given as a string are resolved; empty means
  /// the current working directory. Ignored for files (their own directory is used).
  std::string base_directory{};
};

/// Reads and validates a URDF file. Throws FileError as described above.
RobotModel LoadUrdfFile(const std::string& path, const UrdfOptions& options = {});

/// Parses URDF XML held in memory; `source_name` stands for the file in messages and source().
RobotModel LoadUrdfString(const std::string& xml, const UrdfOptions& options = {},
                          const std::string& source_name = "<string>");

/// Resolves a URDF resource URI (see above) to an absolute, normalised path. `urdf_dir` is the base for
/// relative paths. Returns the path even when the file does not exist, except for `package://` URIs whose
/// package is not found in the search path, where it throws InvalidInput naming the package and the
/// directories searched.
std::string ResolveUrdfUri(const std::string& uri, const std::string& urdf_dir, const UrdfOptions& options);

/// Returns a copy of `model` in which every mesh shape without a mesh has it loaded from mesh_path.
/// Throws FileError naming the mesh and the link.
RobotModel LoadCollisionMeshes(const RobotModel& model);

}  // namespace dishload
