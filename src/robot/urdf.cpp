// URDF -> RobotModel through urdfdom. urdfdom reports problems through console_bridge and returns null, so
// the parse runs with a capturing output handler and its messages go into our FileError. Checks urdfdom
// does not make (several parents, cycles, unsupported joint types, mimic targets, meshes) are ours.
#include "dishload/robot/urdf.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include <console_bridge/console.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include "dishload/core/error.h"
#include "dishload/core/log.h"
#include "dishload/geometry/mesh_io.h"

namespace fs = std::filesystem;

namespace dishload {
namespace {

// Collects urdfdom's warnings and errors while a parse runs. console_bridge's handler is process-global,
// hence the mutex around every parse.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages.push_back(text);
  }
  std::vector<std::string> messages;
};

std::mutex& ParseMutex() {
  static std::mutex mutex;
  return mutex;
}

std::string Join(const std::vector<std::string>& items, const char* sep = "; ") {
  std::ostringstream os;
  for (std::size_t i = 0; i < items.size(); ++i) os << (i ? sep : "") << items[i];
  return os.str();
}

urdf::ModelInterfaceSharedPtr ParseWithUrdfdom(const std::string& xml, const std::string& source) {
  CapturingHandler handler;
  urdf::ModelInterfaceSharedPtr model;
  {
    std::lock_guard<std::mutex> lock(ParseMutex());
    console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
    console_bridge::useOutputHandler(&handler);
    try {
      model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      handler.messages.push_back(e.what());
      model.reset();
    }
    console_bridge::useOutputHandler(previous);
  }
  if (model) {
    for (const std::string& message : handler.messages) Warn(source + ": urdfdom: " + message);
  } else {
    throw FileError(source, "cannot parse URDF: " +
                                (handler.messages.empty() ? std::string("urdfdom gave no reason")
                                                          : Join(handler.messages)));
  }
  return model;
}

// urdfdom links own their children through shared_ptr; a URDF with a cycle therefore makes a reference
// cycle that would leak. Breaking the child links when we are done frees any model.
struct UrdfModelGuard {
  urdf::ModelInterfaceSharedPtr model;
  ~UrdfModelGuard() {
    if (!model) return;
    for (auto& entry : model->links_) {
      entry.second->child_links.clear();
      entry.second->child_joints.clear();
      entry.second->parent_joint.reset();
    }
  }
};

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  Eigen::Quaterniond quat(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  const double n = quat.norm();
  if (n > 0) quat.coeffs() /= n;
  X.linear() = quat.toRotationMatrix();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

std::vector<std::string> SearchPath(const UrdfOptions& options) {
  std::vector<std::string> dirs = options.package_path;
  if (options.use_ros_package_path) {
    if (const char* env = std::getenv("ROS_PACKAGE_PATH")) {
      std::stringstream ss(env);
      std::string item;
      while (std::getline(ss, item, ':'))
        if (!item.empty()) dirs.push_back(item);
    }
  }
  return dirs;
}

// The directory of ROS package `package` under search-path entry `dir`: dir/package, dir itself when it is
// named so, or else the lexicographically first directory named `package` holding a package.xml within
// kPackageSearchDepth levels below dir (as rospack crawls a workspace). Empty when there is none.
constexpr int kPackageSearchDepth = 3;
fs::path FindPackage(const fs::path& dir, const std::string& package) {
  std::error_code ec;
  if (fs::is_directory(dir / package, ec)) return dir / package;
  if (dir.filename() == package && fs::is_directory(dir, ec)) return dir;
  if (!fs::is_directory(dir, ec)) return {};
  fs::path best;
  fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    if (it.depth() >= kPackageSearchDepth) it.disable_recursion_pending();
    if (!it->is_directory(ec) || it->path().filename() != package) continue;
    if (fs::is_regular_file(it->path() / "package.xml", ec) && (best.empty() || it->path() < best)) best = it->path();
  }
  return best;
}

bool StartsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

TriangleMesh LoadScaledMesh(const std::string& path, const Eigen::Vector3d& scale) {
  TriangleMesh mesh = LoadMesh(path);
  for (auto& v : mesh.vertices) v = v.cwiseProduct(scale);
  if (scale.prod() < 0) {  // a mirroring scale flips the winding
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  }
  return mesh;
}

// Loaded meshes by path and scale, so that a file used by several shapes is read once per model.
using MeshCache = std::map<std::string, std::shared_ptr<const TriangleMesh>>;

void LoadShapeMesh(CollisionShape* shape, const std::string& source, const std::string& link, MeshCache* cache) {
  std::ostringstream key;
  key.precision(17);
  key << shape->mesh_path << '|' << shape->mesh_scale.x() << ' ' << shape->mesh_scale.y() << ' '
      << shape->mesh_scale.z();
  const auto hit = cache->find(key.str());
  if (hit != cache->end()) {
    shape->mesh = hit->second;
    return;
  }
  try {
    shape->mesh = std::make_shared<const TriangleMesh>(LoadScaledMesh(shape->mesh_path, shape->mesh_scale));
    (*cache)[key.str()] = shape->mesh;
  } catch (const Error& e) {
    throw FileError(source, "link '" + link + "': cannot load collision mesh '" + shape->mesh_uri +
                                "' (resolved to '" + shape->mesh_path + "'): " + e.what());
  }
}

CollisionShape ConvertCollision(const urdf::Collision& collision, const std::string& source,
                                const std::string& link, const std::string& urdf_dir, const UrdfOptions& options,
                                MeshCache* cache) {
  CollisionShape shape;
  shape.name = collision.name;
  shape.X_LS = ToIsometry(collision.origin);
  if (!collision.geometry) throw FileError(source, "link '" + link + "' has a collision without geometry");
  const urdf::Geometry& g = *collision.geometry;
  std::ostringstream bad;
  switch (g.type) {
    case urdf::Geometry::BOX: {
      const auto& box = static_cast<const urdf::Box&>(g);
      shape.type = CollisionShape::Type::kBox;
      shape.box_size = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
      if (!(shape.box_size.minCoeff() > 0)) bad << "box size " << shape.box_size.transpose();
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& cyl = static_cast<const urdf::Cylinder&>(g);
      shape.type = CollisionShape::Type::kCylinder;
      shape.radius = cyl.radius;
      shape.length = cyl.length;
      if (!(cyl.radius > 0 && cyl.length > 0)) bad << "cylinder radius " << cyl.radius << " length " << cyl.length;
      break;
    }
    case urdf::Geometry::SPHERE: {
      const auto& sphere = static_cast<const urdf::Sphere&>(g);
      shape.type = CollisionShape::Type::kSphere;
      shape.radius = sphere.radius;
      if (!(sphere.radius > 0)) bad << "sphere radius " << sphere.radius;
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& mesh = static_cast<const urdf::Mesh&>(g);
      shape.type = CollisionShape::Type::kMesh;
      shape.mesh_uri = mesh.filename;
      shape.mesh_scale = Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z);
      if (!(shape.mesh_scale.cwiseAbs().minCoeff() > 0) || !shape.mesh_scale.allFinite()) {
        bad << "mesh scale " << shape.mesh_scale.transpose();
        break;
      }
      try {
        shape.mesh_path = ResolveUrdfUri(mesh.filename, urdf_dir, options);
      } catch (const InvalidInput& e) {
        throw FileError(source, "link '" + link + "': cannot resolve collision mesh '" + mesh.filename +
                                    "': " + e.what());
      }
      if (!fs::is_regular_file(shape.mesh_path)) {
        throw FileError(source, "link '" + link + "': collision mesh '" + mesh.filename + "' resolved to '" +
                                    shape.mesh_path + "', which does not exist");
      }
      if (options.load_meshes) LoadShapeMesh(&shape, source, link, cache);
      break;
    }
    default: bad << "unknown geometry type " << static_cast<int>(g.type);
  }
  if (!bad.str().empty()) throw FileError(source, "link '" + link + "' has bad collision geometry: " + bad.str());
  return shape;
}

RobotModel BuildModel(const urdf::ModelInterface& urdf, const std::string& source, const std::string& urdf_dir,
                      const UrdfOptions& options) {
  // Parents of every link, from the joints (urdfdom keeps only the last one when there are several).
  std::map<std::string, std::vector<std::string>> parent_joints;  // child link -> joints
  std::map<std::string, std::vector<std::string>> child_joints;   // parent link -> joints (sorted by name)
  for (const auto& [name, joint] : urdf.joints_) {
    if (!urdf.getLink(joint->parent_link_name))
      throw FileError(source, "joint '" + name + "' names unknown parent link '" + joint->parent_link_name + "'");
    if (!urdf.getLink(joint->child_link_name))
      throw FileError(source, "joint '" + name + "' names unknown child link '" + joint->child_link_name + "'");
    if (joint->type == urdf::Joint::FLOATING || joint->type == urdf::Joint::PLANAR) {
      throw FileError(source, "joint '" + name + "' is of type " +
                                  (joint->type == urdf::Joint::FLOATING ? "floating" : "planar") +
                                  ", which dishload does not support (use fixed, revolute, continuous or "
                                  "prismatic joints; give a floating base as the base pose X_WB instead)");
    }
    if (joint->type == urdf::Joint::UNKNOWN) throw FileError(source, "joint '" + name + "' has an unknown type");
    parent_joints[joint->child_link_name].push_back(name);
    child_joints[joint->parent_link_name].push_back(name);
  }
  for (const auto& [link, joints] : parent_joints) {
    if (joints.size() > 1) {
      throw FileError(source, "link '" + link + "' has several parent joints (" + Join(joints, ", ") +
                                  "); a URDF must be a tree");
    }
  }
  std::vector<std::string> roots;
  for (const auto& [name, link] : urdf.links_)
    if (parent_joints.count(name) == 0) roots.push_back(name);
  if (roots.empty()) throw FileError(source, "no root link: every link has a parent joint (the joints form a cycle)");
  if (roots.size() > 1) {
    throw FileError(source, "several root links (" + Join(roots, ", ") +
                                "); connect them with joints so that the links form one tree");
  }

  // Depth-first order from the root; children in order of joint names.
  std::vector<Link> links;
  std::vector<Joint> joints;
  std::map<std::string, int> link_index, joint_index;
  MeshCache mesh_cache;
  std::vector<std::string> stack_links = {roots[0]};
  std::vector<std::string> via_joint = {""};
  while (!stack_links.empty()) {
    const std::string link_name = stack_links.back();
    const std::string joint_name = via_joint.back();
    stack_links.pop_back();
    via_joint.pop_back();
    const int l = static_cast<int>(links.size());
    link_index[link_name] = l;
    Link link;
    link.name = link_name;
    if (!joint_name.empty()) {
      const urdf::Joint& uj = *urdf.joints_.at(joint_name);
      Joint joint;
      joint.name = joint_name;
      joint.parent_link = link_index.at(uj.parent_link_name);
      joint.child_link = l;
      joint.X_PJ = ToIsometry(uj.parent_to_joint_origin_transform);
      switch (uj.type) {
        case urdf::Joint::REVOLUTE: joint.type = JointType::kRevolute; break;
        case urdf::Joint::CONTINUOUS: joint.type = JointType::kContinuous; break;
        case urdf::Joint::PRISMATIC: joint.type = JointType::kPrismatic; break;
        default: joint.type = JointType::kFixed; break;
      }
      if (joint.is_moving()) {
        const Eigen::Vector3d axis(uj.axis.x, uj.axis.y, uj.axis.z);
        if (!(axis.norm() > 1e-12) || !axis.allFinite()) {
          std::ostringstream os;
          os << "joint '" << joint_name << "' has a zero or non-finite axis (" << axis.transpose() << ")";
          throw FileError(source, os.str());
        }
        joint.axis_J = axis.normalized();
        if (uj.limits) {
          if (joint.type != JointType::kContinuous) {
            joint.limits.lower = uj.limits->lower;
            joint.limits.upper = uj.limits->upper;
          }
          if (uj.limits->velocity > 0) joint.limits.velocity = uj.limits->velocity;
          if (uj.limits->effort > 0) joint.limits.effort = uj.limits->effort;
        } else if (joint.type != JointType::kContinuous) {
          throw FileError(source, "joint '" + joint_name + "' of type " + JointTypeName(joint.type) +
                                      " has no <limit>");
        }
        if (!(joint.limits.lower <= joint.limits.upper)) {
          std::ostringstream os;
          os << "joint '" << joint_name << "' has lower limit " << joint.limits.lower << " above upper limit "
             << joint.limits.upper;
          throw FileError(source, os.str());
        }
        if (uj.mimic) {
          joint.mimic_joint = uj.mimic->joint_name;
          joint.mimic_multiplier = uj.mimic->multiplier;
          joint.mimic_offset = uj.mimic->offset;
        }
      }
      link.parent_joint = static_cast<int>(joints.size());
      links[static_cast<std::size_t>(joint.parent_link)].child_joints.push_back(link.parent_joint);
      joint_index[joint_name] = link.parent_joint;
      joints.push_back(joint);
    }
    const urdf::Link& ul = *urdf.links_.at(link_name);
    std::vector<urdf::CollisionSharedPtr> collisions = ul.collision_array;
    if (collisions.empty() && ul.collision) collisions.push_back(ul.collision);
    for (const auto& c : collisions)
      if (c) link.collision.push_back(ConvertCollision(*c, source, link_name, urdf_dir, options, &mesh_cache));
    links.push_back(std::move(link));
    // Push children in reverse name order so that they pop in name order.
    auto it = child_joints.find(link_name);
    if (it != child_joints.end()) {
      std::vector<std::string> names = it->second;
      std::sort(names.begin(), names.end());
      for (auto n = names.rbegin(); n != names.rend(); ++n) {
        stack_links.push_back(urdf.joints_.at(*n)->child_link_name);
        via_joint.push_back(*n);
      }
    }
  }
  if (links.size() != urdf.links_.size()) {
    std::vector<std::string> unreached;
    for (const auto& [name, link] : urdf.links_)
      if (link_index.count(name) == 0) unreached.push_back("'" + name + "'");
    throw FileError(source, "links " + Join(unreached, ", ") + " are not reached from the root link '" +
                                roots[0] + "': their joints form a cycle");
  }

  // Configuration indices for independent joints, in depth-first order; then resolve mimic chains.
  int nq = 0;
  for (Joint& joint : joints)
    if (joint.is_moving() && joint.mimic_joint.empty()) joint.q_index = nq++;
  for (Joint& joint : joints) {
    if (joint.mimic_joint.empty()) continue;
    double multiplier = joint.mimic_multiplier, offset = joint.mimic_offset;
    std::string target = joint.mimic_joint;
    std::set<std::string> seen = {joint.name};
    std::string chain = "'" + joint.name + "'";
    for (;;) {
      const auto it = joint_index.find(target);
      if (it == joint_index.end()) {
        throw FileError(source, "joint '" + joint.name + "' mimics unknown joint '" + target + "'");
      }
      const Joint& t = joints[static_cast<std::size_t>(it->second)];
      if (!t.is_moving()) {
        throw FileError(source, "joint '" + joint.name + "' mimics fixed joint '" + target + "'");
      }
      if (t.mimic_joint.empty()) {
        joint.mimic_q_index = t.q_index;
        break;
      }
      chain += " -> '" + target + "'";
      if (!seen.insert(t.mimic_joint).second) {
        throw FileError(source, "joint '" + joint.name + "' is part of a cycle of mimic joints (" + chain +
                                    " -> '" + t.mimic_joint + "')");
      }
      // value = m * (m_t * q + o_t) + o
      offset = multiplier * t.mimic_offset + offset;
      multiplier = multiplier * t.mimic_multiplier;
      target = t.mimic_joint;
    }
    joint.mimic_multiplier = multiplier;
    joint.mimic_offset = offset;
  }
  // A mimic joint's own limits are not enforced (q holds only the source joint); say so when the source's
  // range drives it outside them.
  std::vector<const Joint*> q_joint(static_cast<std::size_t>(nq), nullptr);
  for (const Joint& joint : joints)
    if (joint.q_index >= 0) q_joint[static_cast<std::size_t>(joint.q_index)] = &joint;
  for (const Joint& joint : joints) {
    if (!joint.is_mimic() || !joint.limits.has_position_limits()) continue;
    const JointLimits& src = q_joint[static_cast<std::size_t>(joint.mimic_q_index)]->limits;
    const double a = joint.mimic_multiplier * src.lower + joint.mimic_offset;
    const double b = joint.mimic_multiplier * src.upper + joint.mimic_offset;
    const double lo = std::min(a, b), hi = std::max(a, b);
    if (!(lo >= joint.limits.lower - 1e-9 && hi <= joint.limits.upper + 1e-9)) {
      std::ostringstream os;
      os << source << ": mimic joint '" << joint.name << "' reaches [" << lo << ", " << hi
         << "] over its source's limits, outside its own limits [" << joint.limits.lower << ", "
         << joint.limits.upper << "], which are not enforced";
      Warn(os.str());
    }
  }
  return RobotModel(urdf.getName(), source, std::move(links), std::move(joints));
}

}  // namespace

std::string ResolveUrdfUri(const std::string& uri, const std::string& urdf_dir, const UrdfOptions& options) {
  fs::path path;
  if (StartsWith(uri, "package://")) {
    const std::string rest = uri.substr(10);
    const auto slash = rest.find('/');
    const std::string package = rest.substr(0, slash);
    const std::string relative = slash == std::string::npos ? std::string() : rest.substr(slash + 1);
    DISHLOAD_THROW_UNLESS(!package.empty(), "URI '" << uri << "' names no package");
    const std::vector<std::string> dirs = SearchPath(options);
    for (const std::string& dir : dirs) {
      const fs::path package_dir = FindPackage(dir, package);
      if (!package_dir.empty()) {
        path = package_dir / relative;
        break;
      }
    }
    DISHLOAD_THROW_UNLESS(!path.empty(), "package '" << package << "' of URI '" << uri
                                                     << "' is not in the search path ["
                                                     << Join(dirs, ", ") << "] (UrdfOptions::package_path and "
                                                     << "ROS_PACKAGE_PATH)");
  } else if (StartsWith(uri, "file://")) {
    path = uri.substr(7);
  } else {
    DISHLOAD_THROW_UNLESS(uri.find("://") == std::string::npos, "URI scheme of '" << uri << "' is not supported "
                                                                             << "(use package://, file:// or a path)");
    path = fs::path(uri);
    if (path.is_relative()) path = fs::path(urdf_dir.empty() ? fs::current_path() : fs::path(urdf_dir)) / path;
  }
  return fs::absolute(path).lexically_normal().string();
}

RobotModel LoadUrdfString(const std::string& xml, const UrdfOptions& options, const std::string& source_name) {
  const UrdfModelGuard urdf{ParseWithUrdfdom(xml, source_name)};
  const std::string dir = options.base_directory.empty() ? fs::current_path().string() : options.base_directory;
  return BuildModel(*urdf.model, source_name, dir, options);
}

RobotModel LoadUrdfFile(const std::string& path, const UrdfOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open URDF file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw FileError(path, "cannot read URDF file");
  const UrdfModelGuard urdf{ParseWithUrdfdom(ss.str(), path)};
  const std::string dir = fs::absolute(fs::path(path)).parent_path().string();
  return BuildModel(*urdf.model, path, dir, options);
}

RobotModel LoadCollisionMeshes(const RobotModel& model) {
  std::vector<Link> links = model.links();
  MeshCache cache;
  for (Link& link : links)
    for (CollisionShape& shape : link.collision)
      if (shape.type == CollisionShape::Type::kMesh && !shape.mesh)
        LoadShapeMesh(&shape, model.source(), link.name, &cache);
  return RobotModel(model.name(), model.source(), std::move(links), model.joints());
}

}  // namespace dishload
