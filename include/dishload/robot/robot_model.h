#pragma once
/// @file
/// A robot's kinematic tree as plain Eigen data: links, joints, limits and the links' collision shapes.
/// Built in one factory call from a URDF (see urdf.h); immutable afterwards, so it can be shared between
/// threads. Kinematics (kinematics.h) and inverse kinematics (ik.h) work on it.
///
/// Frames. Every link L has its own frame; the root link's frame is the model frame B (the "world" of
/// forward kinematics unless a base pose X_WB is given). Joint J connects parent link P and child link C:
/// X_PJ is the joint frame in P (URDF <origin>), the joint moves C relative to J about / along axis_J, and
/// at joint value 0 the child frame coincides with J.
///
/// Configuration. The configuration vector q holds one value per independent actuated joint (revolute,
/// continuous, prismatic, not a mimic), in depth-first order from the root (children of a link in order of
/// the joints' names), radians or metres. Fixed joints have no value; a mimic joint's value is
/// multiplier * value(mimicked) + offset, resolved through chains of mimics at load time.

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dishload/geometry/triangle_mesh.h"

namespace dishload {

enum class JointType { kFixed, kRevolute, kContinuous, kPrismatic };

/// "fixed", "revolute", "continuous" or "prismatic".
const char* JointTypeName(JointType type);

/// Limits of one joint, SI units (rad or m; rad/s or m/s; N m or N). A continuous joint has
/// lower = -inf, upper = +inf; velocity and effort are +inf when the URDF gives none (or 0 for them).
struct JointLimits {
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  double velocity = std::numeric_limits<double>::infinity();
  double effort = std::numeric_limits<double>::infinity();
  bool has_position_limits() const { return lower > -std::numeric_limits<double>::infinity(); }
};

struct Joint {
  std::string name{};
  JointType type = JointType::kFixed;
  int parent_link = -1;                                   ///< index into RobotModel::links()
  int child_link = -1;                                    ///< index into RobotModel::links()
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();  ///< joint frame J in the parent link frame P
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitX();      ///< unit axis in J (unused for fixed joints)
  JointLimits limits{};
  /// Index into q for an independent actuated joint; -1 for fixed and mimic joints.
  int q_index = -1;
  /// For a mimic joint: the name of the joint named in the URDF, and the resolved relation
  /// value = mimic_multiplier * q[mimic_q_index] + mimic_offset (chains of mimics composed).
  std::string mimic_joint{};
  int mimic_q_index = -1;
  double mimic_multiplier = 1.0;
  double mimic_offset = 0.0;

  bool is_mimic() const { return mimic_q_index >= 0; }
  bool is_moving() const { return type != JointType::kFixed; }
};

/// One collision shape of a link, in its own frame S, posed in the link frame L by X_LS.
/// Box: centred, edge lengths `box_size`. Cylinder: along z of S, centred, `radius`, `length`.
/// Sphere: `radius`. Mesh: vertices of `mesh` are in S, already multiplied by `mesh_scale`.
struct CollisionShape {
  enum class Type { kBox, kCylinder, kSphere, kMesh };
  Type type = Type::kBox;
  std::string name{};                                     ///< URDF <collision name>, may be empty
  Eigen::Isometry3d X_LS = Eigen::Isometry3d::Identity();
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();
  double radius = 0.0;
  double length = 0.0;
  std::string mesh_uri{};   ///< the filename as written in the URDF
  std::string mesh_path{};  ///< resolved absolute path
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();
  /// The loaded, scaled mesh; null when the model was loaded with load_meshes = false.
  std::shared_ptr<const TriangleMesh> mesh{};
};

/// The shape as a closed triangle mesh in its own frame S (primitives tessellated with primitives.h, `slices`
/// around the axis of cylinders and spheres; meshes returned as loaded). Throws InvalidInput for a mesh
/// shape whose mesh was not loaded (see UrdfOptions::load_meshes) or slices < 3.
TriangleMesh MakeShapeMesh(const CollisionShape& shape, int slices = 24);

struct Link {
  std::string name{};
  int parent_joint = -1;          ///< index into RobotModel::joints(); -1 for the root
  std::vector<int> child_joints{};  ///< indices into RobotModel::joints()
  std::vector<CollisionShape> collision{};
};

class RobotModel {
 public:
  /// Assembles and validates a model (used by the URDF loader; tests may build models directly).
  /// `joints` must be ordered parents before children, the root link is links[0]; q indices and mimic
  /// fields must already be set. Throws InvalidInput when the data are inconsistent.
  RobotModel(std::string name, std::string source, std::vector<Link> links, std::vector<Joint> joints);

  const std::string& name() const { return name_; }
  /// The file the model came from ("<string>" for XML given in memory).
  const std::string& source() const { return source_; }
  const std::vector<Link>& links() const { return links_; }
  /// Joints in topological order (a joint's parent link is reached before its child link).
  const std::vector<Joint>& joints() const { return joints_; }
  int num_links() const { return static_cast<int>(links_.size()); }
  int num_joints() const { return static_cast<int>(joints_.size()); }
  /// Size of the configuration vector q.
  int num_positions() const { return static_cast<int>(q_joints_.size()); }
  const Link& root_link() const { return links_.front(); }

  /// Index of a link / joint by name; -1 when there is none.
  int FindLink(const std::string& name) const;
  int FindJoint(const std::string& name) const;
  /// As above but throws InvalidInput naming the model's source and the name, with the known names.
  int GetLinkIndex(const std::string& name) const;
  int GetJointIndex(const std::string& name) const;

  /// The joint (index into joints()) that owns q[i].
  int position_joint(int i) const { return q_joints_[static_cast<std::size_t>(i)]; }
  /// Names of the q entries, in order.
  std::vector<std::string> position_names() const;
  /// Lower / upper position limits of q (-inf / +inf for continuous joints).
  Eigen::VectorXd lower_limits() const;
  Eigen::VectorXd upper_limits() const;
  /// A zero configuration clamped into the limits (so it is always within them).
  Eigen::VectorXd default_positions() const;

  /// The value of joint j (index into joints()) for configuration q; 0 for fixed joints.
  double JointValue(int j, const Eigen::Ref<const Eigen::VectorXd>& q) const;

  /// Throws InvalidInput unless q has num_positions() finite entries.
  void CheckConfiguration(const Eigen::Ref<const Eigen::VectorXd>& q) const;

  /// Joints (indices into joints(), root first) on the path from the root to link `link`.
  std::vector<int> JointPath(int link) const;

 private:
  std::string name_;
  std::string source_;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  std::vector<int> q_joints_;
};

}  // namespace dishload
