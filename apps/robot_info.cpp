// robot_info: prints a URDF's kinematic tree, joint limits and collision shapes, and the pose of a link.
//   robot_info --urdf FILE [--link NAME] [--q v1,v2,...] [--package-path DIR]... [--no-meshes]
// q defaults to zero clamped into the limits. Errors print one message to stderr and exit non-zero
// (1 for bad files or data, 2 for bad usage).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "dishload/core/error.h"
#include "dishload/robot/kinematics.h"
#include "dishload/robot/urdf.h"

using namespace dishload;

namespace {

const Eigen::IOFormat kRow(Eigen::StreamPrecision, Eigen::DontAlignCols, " ", " ");

const char* kUsage =
    "usage: robot_info --urdf FILE [--link NAME] [--q v1,v2,...] [--package-path DIR]... [--no-meshes]\n"
    "  Prints the kinematic tree, joint limits and collision shapes of FILE and, with --link, the pose\n"
    "  X_WL of link NAME at configuration q (radians / metres, one value per actuated joint, in the order\n"
    "  printed; default: zero clamped into the limits). --package-path adds a directory to search for\n"
    "  package:// URIs (before ROS_PACKAGE_PATH); --no-meshes checks that mesh files exist but does not\n"
    "  load them.\n";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

Eigen::VectorXd ParseQ(const std::string& text) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(v))
      throw UsageError("--q: '" + item + "' is not a finite number (in '" + text + "')");
    values.push_back(v);
  }
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

std::string Limit(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream os;
  os << v;
  return os.str();
}

void PrintTree(const RobotModel& model, int link, int depth) {
  const Link& l = model.links()[static_cast<std::size_t>(link)];
  const std::string indent(static_cast<std::size_t>(2 * depth), ' ');
  std::cout << indent << l.name;
  if (!l.collision.empty()) std::cout << "  (" << l.collision.size() << " collision shape" << (l.collision.size() > 1 ? "s" : "") << ")";
  std::cout << "\n";
  for (int j : l.child_joints) {
    const Joint& joint = model.joints()[static_cast<std::size_t>(j)];
    std::cout << indent << "  +- " << joint.name << " [" << JointTypeName(joint.type);
    if (joint.is_moving()) {
      const bool prismatic = joint.type == JointType::kPrismatic;
      std::cout << ", axis " << joint.axis_J.transpose().format(kRow);
      if (joint.q_index >= 0) std::cout << ", q[" << joint.q_index << "]";
      if (joint.is_mimic())
        std::cout << ", mimics " << joint.mimic_joint << ": " << joint.mimic_multiplier << " * q["
                  << joint.mimic_q_index << "] + " << joint.mimic_offset;
      std::cout << ", position [" << Limit(joint.limits.lower) << ", " << Limit(joint.limits.upper) << "] "
                << (prismatic ? "m" : "rad") << ", velocity " << Limit(joint.limits.velocity)
                << (prismatic ? " m/s" : " rad/s") << ", effort " << Limit(joint.limits.effort)
                << (prismatic ? " N" : " N m");
    }
    std::cout << "]\n";
    PrintTree(model, joint.child_link, depth + 2);
  }
}

const char* ShapeName(CollisionShape::Type t) {
  switch (t) {
    case CollisionShape::Type::kBox: return "box";
    case CollisionShape::Type::kCylinder: return "cylinder";
    case CollisionShape::Type::kSphere: return "sphere";
    case CollisionShape::Type::kMesh: return "mesh";
  }
  return "?";
}

int Run(int argc, char** argv) {
  std::string urdf, link, q_text;
  UrdfOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw UsageError(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--urdf") urdf = value();
    else if (arg == "--link") link = value();
    else if (arg == "--q") q_text = value();
    else if (arg == "--package-path") options.package_path.push_back(value());
    else if (arg == "--no-meshes") options.load_meshes = false;
    else if (arg == "-h" || arg == "--help") {
      std::cout << kUsage;
      return 0;
    } else {
      throw UsageError("unknown argument '" + arg + "'");
    }
  }
  if (urdf.empty()) throw UsageError("--urdf FILE is required");

  const RobotModel model = LoadUrdfFile(urdf, options);
  Eigen::VectorXd q = model.default_positions();
  if (!q_text.empty()) {
    q = ParseQ(q_text);
    model.CheckConfiguration(q);
  }
  std::cout << "robot " << model.name() << " (" << model.source() << "): " << model.num_links() << " links, "
            << model.num_joints() << " joints, " << model.num_positions() << " positions\n\ntree:\n";
  PrintTree(model, 0, 1);

  std::cout << "\nconfiguration:\n";
  const Eigen::VectorXd lo = model.lower_limits(), hi = model.upper_limits();
  const std::vector<std::string> names = model.position_names();
  for (int i = 0; i < model.num_positions(); ++i) {
    const bool outside = q[i] < lo[i] || q[i] > hi[i];
    std::cout << "  q[" << i << "] " << names[static_cast<std::size_t>(i)] << " = " << q[i] << "  in ["
              << Limit(lo[i]) << ", " << Limit(hi[i]) << "]" << (outside ? "  OUTSIDE THE LIMITS" : "") << "\n";
  }

  std::cout << "\ncollision shapes (pose in the link frame):\n";
  for (const Link& l : model.links()) {
    for (const CollisionShape& s : l.collision) {
      std::cout << "  " << l.name << ": " << ShapeName(s.type);
      switch (s.type) {
        case CollisionShape::Type::kBox: std::cout << " size " << s.box_size.transpose().format(kRow); break;
        case CollisionShape::Type::kCylinder: std::cout << " radius " << s.radius << " length " << s.length; break;
        case CollisionShape::Type::kSphere: std::cout << " radius " << s.radius; break;
        case CollisionShape::Type::kMesh:
          std::cout << " " << s.mesh_path << " scale " << s.mesh_scale.transpose().format(kRow);
          if (s.mesh) std::cout << " (" << s.mesh->num_triangles() << " triangles)";
          break;
      }
      std::cout << " at xyz " << s.X_LS.translation().transpose().format(kRow) << "\n";
    }
  }

  if (!link.empty()) {
    const Eigen::Isometry3d X_WL = CalcLinkPose(model, q, link);
    const Eigen::Quaterniond quat(X_WL.linear());
    const Eigen::Matrix3d& R = X_WL.linear();
    // URDF rpy (fixed axes x, y, z): R = Rz(yaw) Ry(pitch) Rx(roll).
    const double pitch = std::asin(std::max(-1.0, std::min(1.0, -R(2, 0))));
    const double roll = std::atan2(R(2, 1), R(2, 2)), yaw = std::atan2(R(1, 0), R(0, 0));
    std::cout << "\npose X_WL of " << link << " (W = " << model.root_link().name << "):\n"
              << "  xyz  " << X_WL.translation().transpose().format(kRow) << " m\n"
              << "  rpy  " << roll << " " << pitch << " " << yaw << " rad\n"
              << "  quat (w x y z) " << quat.w() << " " << quat.x() << " " << quat.y() << " " << quat.z() << "\n"
              << "  R\n" << R << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "robot_info: " << e.what() << "\n" << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "robot_info: " << e.what() << "\n";
    return 1;
  }
}
