#include "dishload/robot/robot_model.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dishload/core/error.h"
#include "dishload/geometry/primitives.h"

namespace dishload {

const char* JointTypeName(JointType type) {
  switch (type) {
    case JointType::kFixed: return "fixed";
    case JointType::kRevolute: return "revolute";
    case JointType::kContinuous: return "continuous";
    case JointType::kPrismatic: return "prismatic";
  }
  return "unknown";
}

TriangleMesh MakeShapeMesh(const CollisionShape& shape, int slices) {
  DISHLOAD_THROW_UNLESS(slices >= 3, "MakeShapeMesh: slices must be >= 3, got " << slices);
  switch (shape.type) {
    case CollisionShape::Type::kBox: return MakeBox(shape.box_size);
    case CollisionShape::Type::kCylinder: return MakeCylinder(shape.radius, shape.length, slices);
    case CollisionShape::Type::kSphere: return MakeSphere(shape.radius, slices, std::max(2, slices / 2));
    case CollisionShape::Type::kMesh:
      DISHLOAD_THROW_UNLESS(shape.mesh != nullptr, "MakeShapeMesh: mesh '" << shape.mesh_path
                                                                           << "' was not loaded (load_meshes = false; "
                                                                           << "call LoadCollisionMeshes)");
      return *shape.mesh;
  }
  return {};
}

RobotModel::RobotModel(std::string name, std::string source, std::vector<Link> links, std::vector<Joint> joints)
    : name_(std::move(name)), source_(std::move(source)), links_(std::move(links)), joints_(std::move(joints)) {
  DISHLOAD_THROW_UNLESS(!links_.empty(), source_ << ": robot '" << name_ << "' has no links");
  const int nl = num_links();
  std::vector<bool> reached(links_.size(), false);
  reached[0] = true;
  int max_q = -1;
  for (int j = 0; j < num_joints(); ++j) {
    const Joint& joint = joints_[static_cast<std::size_t>(j)];
    DISHLOAD_THROW_UNLESS(joint.parent_link >= 0 && joint.parent_link < nl && joint.child_link >= 0 &&
                              joint.child_link < nl,
                          source_ << ": joint '" << joint.name << "' has link indices out of range (parent "
                                  << joint.parent_link << ", child " << joint.child_link << ", " << nl
                                  << " links)");
    DISHLOAD_THROW_UNLESS(reached[static_cast<std::size_t>(joint.parent_link)],
                          source_ << ": joint '" << joint.name << "' comes before its parent link '"
                                  << links_[static_cast<std::size_t>(joint.parent_link)].name
                                  << "' is reached from the root");
    DISHLOAD_THROW_UNLESS(!reached[static_cast<std::size_t>(joint.child_link)],
                          source_ << ": link '" << links_[static_cast<std::size_t>(joint.child_link)].name
                                  << "' is reached twice (joint '" << joint.name << "')");
    reached[static_cast<std::size_t>(joint.child_link)] = true;
    DISHLOAD_THROW_UNLESS(links_[static_cast<std::size_t>(joint.child_link)].parent_joint == j,
                          source_ << ": link '" << links_[static_cast<std::size_t>(joint.child_link)].name
                                  << "' does not name joint '" << joint.name << "' as its parent joint");
    if (joint.is_moving()) {
      DISHLOAD_THROW_UNLESS(std::abs(joint.axis_J.norm() - 1.0) < 1e-9,
                            source_ << ": joint '" << joint.name << "' axis is not a unit vector: "
                                    << joint.axis_J.transpose());
      DISHLOAD_THROW_UNLESS(joint.limits.lower <= joint.limits.upper,
                            source_ << ": joint '" << joint.name << "' has lower limit " << joint.limits.lower
                                    << " above upper limit " << joint.limits.upper);
    }
    DISHLOAD_THROW_UNLESS(!(joint.q_index >= 0 && joint.is_mimic()),
                          source_ << ": joint '" << joint.name << "' is both actuated and a mimic");
    if (joint.q_index >= 0) {
      DISHLOAD_THROW_UNLESS(joint.is_moving(),
                            source_ << ": fixed joint '" << joint.name << "' has a configuration index");
      max_q = std::max(max_q, joint.q_index);
    }
  }
  for (int l = 1; l < nl; ++l) {
    DISHLOAD_THROW_UNLESS(reached[static_cast<std::size_t>(l)],
                          source_ << ": link '" << links_[static_cast<std::size_t>(l)].name
                                  << "' is not connected to the root link '" << links_[0].name << "'");
  }
  q_joints_.assign(static_cast<std::size_t>(max_q + 1), -1);
  for (int j = 0; j < num_joints(); ++j) {
    const int qi = joints_[static_cast<std::size_t>(j)].q_index;
    if (qi < 0) continue;
    DISHLOAD_THROW_UNLESS(q_joints_[static_cast<std::size_t>(qi)] < 0,
                          source_ << ": configuration index " << qi << " is used twice");
    q_joints_[static_cast<std::size_t>(qi)] = j;
  }
  for (std::size_t i = 0; i < q_joints_.size(); ++i) {
    DISHLOAD_THROW_UNLESS(q_joints_[i] >= 0, source_ << ": configuration index " << i << " has no joint");
  }
  for (const Joint& joint : joints_) {
    if (joint.is_mimic()) {
      DISHLOAD_THROW_UNLESS(joint.mimic_q_index < num_positions() && joint.is_moving(),
                            source_ << ": mimic joint '" << joint.name << "' has a bad source index "
                                    << joint.mimic_q_index);
    }
  }
}

int RobotModel::FindLink(const std::string& name) const {
  for (int l = 0; l < num_links(); ++l)
    if (links_[static_cast<std::size_t>(l)].name == name) return l;
  return -1;
}

int RobotModel::FindJoint(const std::string& name) const {
  for (int j = 0; j < num_joints(); ++j)
    if (joints_[static_cast<std::size_t>(j)].name == name) return j;
  return -1;
}

namespace {
template <typename T>
std::string JoinNames(const std::vector<T>& items) {
  std::ostringstream os;
  for (std::size_t i = 0; i < items.size(); ++i) os << (i ? ", " : "") << items[i].name;
  return os.str();
}
}  // namespace

int RobotModel::GetLinkIndex(const std::string& name) const {
  const int l = FindLink(name);
  DISHLOAD_THROW_UNLESS(l >= 0, source_ << ": robot '" << name_ << "' has no link named '" << name
                                        << "' (links: " << JoinNames(links_) << ")");
  return l;
}

int RobotModel::GetJointIndex(const std::string& name) const {
  const int j = FindJoint(name);
  DISHLOAD_THROW_UNLESS(j >= 0, source_ << ": robot '" << name_ << "' has no joint named '" << name
                                        << "' (joints: " << JoinNames(joints_) << ")");
  return j;
}

std::vector<std::string> RobotModel::position_names() const {
  std::vector<std::string> names;
  for (int j : q_joints_) names.push_back(joints_[static_cast<std::size_t>(j)].name);
  return names;
}

Eigen::VectorXd RobotModel::lower_limits() const {
  Eigen::VectorXd lo(num_positions());
  for (int i = 0; i < num_positions(); ++i) lo[i] = joints_[static_cast<std::size_t>(q_joints_[static_cast<std::size_t>(i)])].limits.lower;
  return lo;
}

Eigen::VectorXd RobotModel::upper_limits() const {
  Eigen::VectorXd hi(num_positions());
  for (int i = 0; i < num_positions(); ++i) hi[i] = joints_[static_cast<std::size_t>(q_joints_[static_cast<std::size_t>(i)])].limits.upper;
  return hi;
}

Eigen::VectorXd RobotModel::default_positions() const {
  return Eigen::VectorXd::Zero(num_positions()).cwiseMax(lower_limits()).cwiseMin(upper_limits());
}

double RobotModel::JointValue(int j, const Eigen::Ref<const Eigen::VectorXd>& q) const {
  const Joint& joint = joints_[static_cast<std::size_t>(j)];
  if (joint.q_index >= 0) return q[joint.q_index];
  if (joint.is_mimic()) return joint.mimic_multiplier * q[joint.mimic_q_index] + joint.mimic_offset;
  return 0.0;
}

void RobotModel::CheckConfiguration(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  DISHLOAD_THROW_UNLESS(q.size() == num_positions(), source_ << ": configuration of robot '" << name_ << "' has "
                                                             << q.size() << " entries, expected "
                                                             << num_positions());
  DISHLOAD_THROW_UNLESS(q.allFinite(), source_ << ": configuration of robot '" << name_
                                               << "' is not finite: " << q.transpose());
}

std::vector<int> RobotModel::JointPath(int link) const {
  DISHLOAD_THROW_UNLESS(link >= 0 && link < num_links(),
                        source_ << ": link index " << link << " out of range [0, " << num_links() << ")");
  std::vector<int> path;
  for (int j = links_[static_cast<std::size_t>(link)].parent_joint; j >= 0;
       j = links_[static_cast<std::size_t>(joints_[static_cast<std::size_t>(j)].parent_link)].parent_joint)
    path.push_back(j);
  std::reverse(path.begin(), path.end());
  return path;
}

}  // namespace dishload
