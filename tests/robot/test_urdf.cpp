// URDF loading: our two arms, a third-party ROS-style description, URI resolution, and every bad input the
// loader must turn into a FileError naming the file and the link or joint.
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>

#include "dishload/core/error.h"
#include "dishload/core/log.h"
#include "dishload/geometry/mesh_io.h"
#include "dishload/robot/kinematics.h"
#include "dishload/robot/urdf.h"
#include "robot/robot_test_util.h"

using namespace dishload;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

// A minimal valid robot with `body` inserted before </robot>.
std::string Robot(const std::string& body) {
  return "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n  <link name=\"base\"/>\n" + body + "</robot>\n";
}

std::string RevoluteJoint(const std::string& name, const std::string& parent, const std::string& child,
                          const std::string& extra = "") {
  return "  <joint name=\"" + name + "\" type=\"revolute\"><parent link=\"" + parent + "\"/><child link=\"" + child +
         "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/>" + extra +
         "</joint>\n";
}

std::string LoadError(const std::string& xml, const std::string& source = "bad_robot.urdf",
                      const UrdfOptions& options = {}) {
  return test::ThrownMessage<FileError>([&] { LoadUrdfString(xml, options, source); });
}

}  // namespace

TEST_CASE("urdf: dishload_arm7 has 7 arm joints, a mimic-driven three-finger gripper and a wrist camera",
          "[robot][urdf]") {
  const RobotModel arm = LoadUrdfFile(test::Arm7Path());
  CHECK(arm.name() == "dishload_arm7");
  CHECK(arm.num_links() == 18);
  CHECK(arm.num_joints() == 17);
  REQUIRE(arm.num_positions() == 8);
  const std::vector<std::string> expected = {"shoulder_pan_joint", "shoulder_lift_joint", "upper_arm_roll_joint",
                                             "elbow_joint",        "forearm_roll_joint",  "wrist_pitch_joint",
                                             "wrist_roll_joint",   "gripper_joint"};
  CHECK(arm.position_names() == expected);
  CHECK(arm.root_link().name == "base_link");

  const Joint& pan = arm.joints()[static_cast<std::size_t>(arm.GetJointIndex("shoulder_pan_joint"))];
  CHECK(pan.type == JointType::kRevolute);
  CHECK(pan.limits.lower == -3.05);
  CHECK(pan.limits.upper == 3.05);
  CHECK(pan.limits.velocity == 1.39);
  CHECK(pan.limits.effort == 39);
  CHECK(pan.axis_J.isApprox(Eigen::Vector3d::UnitZ()));
  CHECK(pan.X_PJ.translation().isApprox(Eigen::Vector3d(0, 0, 0.1564)));

  const Joint& roll = arm.joints()[static_cast<std::size_t>(arm.GetJointIndex("wrist_roll_joint"))];
  CHECK(roll.type == JointType::kContinuous);
  CHECK_FALSE(roll.limits.has_position_limits());
  CHECK(std::isinf(arm.upper_limits()[6]));
  CHECK(roll.limits.velocity == 1.22);

  // Mimic chains resolve to the one actuated gripper joint: finger_2_distal -> finger_2_proximal -> gripper.
  for (const char* name : {"finger_2_proximal_joint", "finger_3_proximal_joint"}) {
    const Joint& j = arm.joints()[static_cast<std::size_t>(arm.GetJointIndex(name))];
    CAPTURE(name);
    CHECK(j.mimic_q_index == 7);
    CHECK(j.mimic_multiplier == 1.0);
    CHECK(j.q_index == -1);
  }
  for (const char* name : {"finger_1_distal_joint", "finger_2_distal_joint", "finger_3_distal_joint"}) {
    const Joint& j = arm.joints()[static_cast<std::size_t>(arm.GetJointIndex(name))];
    CAPTURE(name);
    CHECK(j.mimic_q_index == 7);
    CHECK(j.mimic_multiplier == 0.5);
    CHECK(j.mimic_offset == 0.0);
  }

  // Collision geometry: primitives only, a cylinder per arm link.
  int shapes = 0;
  for (const Link& link : arm.links()) {
    for (const CollisionShape& s : link.collision) {
      ++shapes;
      CHECK(s.type != CollisionShape::Type::kMesh);
    }
  }
  CHECK(shapes == 16);
  const Link& base = arm.links()[static_cast<std::size_t>(arm.GetLinkIndex("base_link"))];
  REQUIRE(base.collision.size() == 1);
  CHECK(base.collision[0].type == CollisionShape::Type::kCylinder);
  CHECK(base.collision[0].radius == 0.06);
  CHECK(base.collision[0].length == 0.1564);
  CHECK(base.collision[0].name == "base");
  CHECK(base.collision[0].X_LS.translation().isApprox(Eigen::Vector3d(0, 0, 0.0782)));

  // Reach: straight up at q = 0, shoulder axis to flange face 0.9025 m (Gen3-like 0.90 m).
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(8);
  const double z_shoulder = CalcLinkPose(arm, q0, "upper_arm_link").translation().z();
  const double z_flange = CalcLinkPose(arm, q0, "gripper_base_link").translation().z();
  CHECK(z_flange - z_shoulder == Approx(0.9025).margin(1e-9));
  CHECK(CalcLinkPose(arm, q0, "tool_frame").translation().isApprox(Eigen::Vector3d(0, 0, 1.3273), 1e-12));
}

TEST_CASE("urdf: dishload_arm5 has 5 arm joints, a mimic parallel gripper and a mast camera", "[robot][urdf]") {
  const RobotModel arm = LoadUrdfFile(test::Arm5Path());
  CHECK(arm.name() == "dishload_arm5");
  REQUIRE(arm.num_positions() == 6);
  const std::vector<std::string> expected = {"waist_joint",       "shoulder_joint",   "elbow_joint",
                                             "wrist_pitch_joint", "wrist_roll_joint", "left_finger_joint"};
  CHECK(arm.position_names() == expected);
  const Joint& right = arm.joints()[static_cast<std::size_t>(arm.GetJointIndex("right_finger_joint"))];
  CHECK(right.type == JointType::kPrismatic);
  CHECK(right.mimic_q_index == 5);
  CHECK(right.mimic_multiplier == -1.0);
  CHECK(arm.lower_limits()[5] == 0.015);
  CHECK(arm.upper_limits()[5] == 0.037);
  // The mast camera does not move with the arm.
  Pcg32 rng(test::TestSeed());
  const Eigen::Isometry3d X_WC0 = CalcLinkPose(arm, arm.default_positions(), "camera_depth_optical_frame");
  const Eigen::Isometry3d X_WC1 = CalcLinkPose(arm, test::RandomConfiguration(arm, &rng), "camera_depth_optical_frame");
  CHECK(X_WC0.isApprox(X_WC1, 1e-12));
  // It looks down at the workspace in front of the arm: the optical axis passes near (0.35, 0, 0.1).
  const Eigen::Vector3d z_W = X_WC0.linear().col(2);
  const Eigen::Vector3d to_target = Eigen::Vector3d(0.35, 0, 0.1) - X_WC0.translation();
  CHECK(z_W.z() < -0.5);
  CHECK(z_W.cross(to_target).norm() < 0.02);
  // Reach: shoulder axis to tool_frame stretched forward along x (shoulder -pi/2 + ... at q=0 the forearm
  // is horizontal): |elbow - shoulder| + forearm + wrist + tool = 0.255 + 0.25 + 0.065 + 0.085 ~ 0.655 m.
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  const double reach_upper = (CalcLinkPose(arm, q, "forearm_link").translation() -
                              CalcLinkPose(arm, q, "upper_arm_link").translation()).norm();
  const double reach_rest = (CalcLinkPose(arm, q, "tool_frame").translation() -
                             CalcLinkPose(arm, q, "forearm_link").translation()).norm();
  CHECK(reach_upper + reach_rest == Approx(0.655).margin(0.001));
}

TEST_CASE("urdf: optical frames follow REP 103/105 (z forward, x right, y down of camera_link)", "[robot][urdf]") {
  for (const std::string& path : {test::Arm7Path(), test::Arm5Path()}) {
    CAPTURE(path);
    const RobotModel arm = LoadUrdfFile(path);
    const Eigen::VectorXd q = arm.default_positions();
    const Eigen::Isometry3d X_WC = CalcLinkPose(arm, q, "camera_link");
    const Eigen::Isometry3d X_WO = CalcLinkPose(arm, q, "camera_depth_optical_frame");
    const Eigen::Matrix3d R_CO = X_WC.linear().transpose() * X_WO.linear();
    CHECK(R_CO.col(2).isApprox(Eigen::Vector3d::UnitX(), 1e-12));   // optical z = camera forward
    CHECK(R_CO.col(0).isApprox(-Eigen::Vector3d::UnitY(), 1e-12));  // optical x = camera right
    CHECK(R_CO.col(1).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));  // optical y = camera down
    CHECK((X_WC.translation() - X_WO.translation()).norm() < 1e-12);
  }
  // On the 7-DOF the camera is wrist-mounted and looks along the tool axis.
  const RobotModel arm7 = LoadUrdfFile(test::Arm7Path());
  Pcg32 rng(test::TestSeed() + 1);
  for (int k = 0; k < 5; ++k) {
    const Eigen::VectorXd q = test::RandomConfiguration(arm7, &rng);
    const Eigen::Vector3d z_optical = CalcLinkPose(arm7, q, "camera_depth_optical_frame").linear().col(2);
    const Eigen::Vector3d z_tool = CalcLinkPose(arm7, q, "tool_frame").linear().col(2);
    CHECK(z_optical.isApprox(z_tool, 1e-9));
  }
}

TEST_CASE("urdf: a third-party ROS-style UR5-like description loads with package:// and relative meshes",
          "[robot][urdf]") {
  const RobotModel ur = LoadUrdfFile(test::Ur5LikePath(), test::Ur5Options());
  CHECK(ur.name() == "ur5_like");
  CHECK(ur.root_link().name == "world");
  REQUIRE(ur.num_positions() == 6);
  CHECK(ur.position_names() == std::vector<std::string>{"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                                         "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"});
  const std::string pkg = fs::weakly_canonical(test::RosPackagesDir() + "/ur_like_description").string();
  int meshes = 0;
  for (const Link& link : ur.links()) {
    for (const CollisionShape& s : link.collision) {
      if (s.type != CollisionShape::Type::kMesh) continue;
      ++meshes;
      CAPTURE(link.name, s.mesh_uri, s.mesh_path);
      CHECK(fs::exists(s.mesh_path));
      CHECK(s.mesh_path.rfind(pkg + "/meshes/collision/", 0) == 0);
      REQUIRE(s.mesh);
      CHECK(s.mesh->num_triangles() == 48);  // 12-slice closed cylinders
    }
  }
  CHECK(meshes == 7);
  // base.stl is in millimetres, scaled by 0.001 in the URDF: radius 0.075 m, height 0.09 m.
  const CollisionShape& base = ur.links()[static_cast<std::size_t>(ur.GetLinkIndex("base_link"))].collision.at(0);
  CHECK(base.mesh_scale.isApprox(Eigen::Vector3d::Constant(0.001)));
  Eigen::Vector3d lo, hi;
  base.mesh->CalcBounds(&lo, &hi);
  CHECK(hi.x() == Approx(0.075).margin(1e-6));
  CHECK(hi.z() == Approx(0.09).margin(1e-6));
  CHECK(lo.z() == Approx(0.0).margin(1e-6));
  // The relative path ../meshes/collision/upperarm.obj resolves against the URDF's directory.
  const CollisionShape& upper =
      ur.links()[static_cast<std::size_t>(ur.GetLinkIndex("upper_arm_link"))].collision.at(0);
  CHECK(upper.mesh_uri == "../meshes/collision/upperarm.obj");
  upper.mesh->CalcBounds(&lo, &hi);
  CHECK(hi.z() == Approx(0.425).margin(1e-6));
  // COLLADA keeps its coordinates (Y_UP file: no axis conversion).
  const CollisionShape& shoulder =
      ur.links()[static_cast<std::size_t>(ur.GetLinkIndex("shoulder_link"))].collision.at(0);
  shoulder.mesh->CalcBounds(&lo, &hi);
  CHECK(hi.z() == Approx(0.07).margin(1e-6));
  CHECK(hi.x() == Approx(0.06).margin(1e-6));

  // UR5 at q = 0 (this URDF's convention): tool0 at x = 0.10915 + ..., the textbook straight-arm pose.
  const Eigen::Isometry3d X_WT = CalcLinkPose(ur, Eigen::VectorXd::Zero(6), "tool0");
  CHECK(X_WT.translation().isApprox(Eigen::Vector3d(0.81725, 0.19145, -0.005491), 1e-4));
}

TEST_CASE("urdf: meshes can be loaded later and ROS_PACKAGE_PATH is searched", "[robot][urdf]") {
  UrdfOptions options = test::Ur5Options(/*load_meshes=*/false);
  const RobotModel lazy = LoadUrdfFile(test::Ur5LikePath(), options);
  for (const Link& link : lazy.links())
    for (const CollisionShape& s : link.collision)
      if (s.type == CollisionShape::Type::kMesh) CHECK_FALSE(s.mesh);
  const RobotModel loaded = LoadCollisionMeshes(lazy);
  for (const Link& link : loaded.links())
    for (const CollisionShape& s : link.collision)
      if (s.type == CollisionShape::Type::kMesh) CHECK(s.mesh);

  // Without a package path the package is not found...
  UrdfOptions none;
  none.use_ros_package_path = false;
  const std::string msg = test::ThrownMessage<FileError>([&] { LoadUrdfFile(test::Ur5LikePath(), none); });
  CHECK_THAT(msg, Contains("ur5_like.urdf") && Contains("base_link") && Contains("ur_like_description"));
  // ...but it is through ROS_PACKAGE_PATH (entries separated by ':', empty ones ignored).
  const char* old = std::getenv("ROS_PACKAGE_PATH");
  const std::string saved = old ? old : "";
  ::setenv("ROS_PACKAGE_PATH", ("/nonexistent::" + test::RosPackagesDir()).c_str(), 1);
  UrdfOptions ros;
  ros.load_meshes = false;
  CHECK_NOTHROW(LoadUrdfFile(test::Ur5LikePath(), ros));
  if (old) ::setenv("ROS_PACKAGE_PATH", saved.c_str(), 1); else ::unsetenv("ROS_PACKAGE_PATH");
}

TEST_CASE("urdf: resource URIs resolve to normalised absolute paths", "[robot][urdf]") {
  UrdfOptions options;
  options.use_ros_package_path = false;
  options.package_path = {"/nonexistent", test::RosPackagesDir()};
  const std::string pkg = fs::absolute(test::RosPackagesDir()).lexically_normal().string() + "/ur_like_description";
  CHECK(ResolveUrdfUri("package://ur_like_description/meshes/a.stl", "/x", options) == pkg + "/meshes/a.stl");
  // A search-path entry that is the package directory itself.
  options.package_path = {test::RosPackagesDir() + "/ur_like_description"};
  CHECK(ResolveUrdfUri("package://ur_like_description/meshes/a.stl", "/x", options) == pkg + "/meshes/a.stl");
  // A workspace directory a few levels above the package (found by its package.xml, as rospack does).
  options.package_path = {test::SourcePath("tests")};
  CHECK(ResolveUrdfUri("package://ur_like_description/meshes/a.stl", "/x", options) == pkg + "/meshes/a.stl");
  CHECK(ResolveUrdfUri("file:///tmp/m/../mesh.obj", "/x", options) == "/tmp/mesh.obj");
  CHECK(ResolveUrdfUri("meshes/b.dae", "/robots/urdf", options) == "/robots/urdf/meshes/b.dae");
  CHECK(ResolveUrdfUri("../meshes/b.dae", "/robots/urdf", options) == "/robots/meshes/b.dae");
  CHECK(ResolveUrdfUri("/abs/c.obj", "/robots/urdf", options) == "/abs/c.obj");
  const std::string msg = test::ThrownMessage<InvalidInput>(
      [&] { ResolveUrdfUri("package://no_such_pkg/m.stl", "/x", options); });
  CHECK_THAT(msg, Contains("no_such_pkg") && Contains(test::SourcePath("tests")));
  CHECK_THAT(test::ThrownMessage<InvalidInput>([&] { ResolveUrdfUri("http://x/m.stl", "/x", options); }),
             Contains("http://x/m.stl"));
}

TEST_CASE("urdf: file:// meshes and non-uniform mesh scale", "[robot][urdf]") {
  const std::string mesh = fs::absolute(test::RosPackagesDir() + "/ur_like_description/meshes/collision/wrist2.obj")
                               .lexically_normal().string();
  const std::string xml = Robot("  <link name=\"l\"><collision><geometry><mesh filename=\"file://" + mesh +
                                "\" scale=\"2 1 -1\"/></geometry></collision>\n"
                                "    <collision><geometry><mesh filename=\"wrist2.obj\" scale=\"2 1 -1\"/></geometry>"
                                "</collision></link>\n" + RevoluteJoint("j", "base", "l"));
  UrdfOptions options;
  options.base_directory = fs::path(mesh).parent_path().string();  // for the relative "wrist2.obj"
  const RobotModel model = LoadUrdfString(xml, options);
  REQUIRE(model.links()[1].collision.size() == 2);
  const CollisionShape& s = model.links()[1].collision.at(0);
  CHECK(model.links()[1].collision.at(1).mesh_path == mesh);
  CHECK(model.links()[1].collision.at(1).mesh == s.mesh);  // the same file and scale is loaded once
  CHECK(s.mesh_path == mesh);
  REQUIRE(s.mesh);
  Eigen::Vector3d lo, hi;
  s.mesh->CalcBounds(&lo, &hi);
  CHECK(hi.x() == Approx(0.08).margin(1e-6));  // radius 0.04 doubled along x
  CHECK(hi.y() == Approx(0.04).margin(1e-6));
  CHECK(hi.z() == Approx(0.05).margin(1e-6));
  // A mirroring scale keeps the winding outward: the signed volume stays positive.
  double volume = 0;
  for (int f = 0; f < s.mesh->num_triangles(); ++f)
    volume += s.mesh->corner(f, 0).dot(s.mesh->corner(f, 1).cross(s.mesh->corner(f, 2))) / 6.0;
  CHECK(volume > 0);
}

TEST_CASE("urdf: primitives and multiple collisions per link keep their origins", "[robot][urdf]") {
  const std::string xml = Robot(
      "  <link name=\"l\">\n"
      "    <collision name=\"a\"><origin xyz=\"1 2 3\" rpy=\"0 0 1.5707963267948966\"/>"
      "<geometry><box size=\"0.1 0.2 0.3\"/></geometry></collision>\n"
      "    <collision name=\"b\"><geometry><sphere radius=\"0.05\"/></geometry></collision>\n"
      "    <collision name=\"c\"><geometry><cylinder radius=\"0.02\" length=\"0.4\"/></geometry></collision>\n"
      "    <visual><geometry><mesh filename=\"package://not_needed/visual.dae\"/></geometry></visual>\n"
      "  </link>\n" +
      RevoluteJoint("j", "base", "l"));
  const RobotModel model = LoadUrdfString(xml);
  const Link& l = model.links()[1];
  REQUIRE(l.collision.size() == 3);
  CHECK(l.collision[0].type == CollisionShape::Type::kBox);
  CHECK(l.collision[0].box_size.isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  CHECK(l.collision[0].X_LS.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  CHECK((l.collision[0].X_LS.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  CHECK(l.collision[1].type == CollisionShape::Type::kSphere);
  CHECK(l.collision[1].radius == 0.05);
  CHECK(l.collision[2].type == CollisionShape::Type::kCylinder);
  CHECK(l.collision[2].length == 0.4);
  // Collision poses in W follow the link.
  Eigen::VectorXd q(1);
  q << 0.7;
  const auto X_WS = CalcCollisionPoses(model, q);
  const Eigen::Isometry3d X_WL = CalcLinkPose(model, q, "l");
  CHECK(X_WS[1][0].isApprox(X_WL * l.collision[0].X_LS));
  CHECK(X_WS[0].empty());
}

TEST_CASE("urdf: every collision shape is available as a closed mesh in its frame", "[robot][urdf]") {
  const RobotModel arm = LoadUrdfFile(test::Arm7Path());
  int shapes = 0;
  for (const Link& link : arm.links()) {
    for (const CollisionShape& s : link.collision) {
      CAPTURE(link.name);
      const TriangleMesh mesh = MakeShapeMesh(s);
      REQUIRE_FALSE(mesh.empty());
      Eigen::Vector3d lo, hi;
      mesh.CalcBounds(&lo, &hi);
      Eigen::Vector3d half = 0.5 * s.box_size;
      if (s.type == CollisionShape::Type::kCylinder) half = Eigen::Vector3d(s.radius, s.radius, 0.5 * s.length);
      CHECK((hi - half).cwiseAbs().maxCoeff() < 1e-12);
      CHECK((lo + half).cwiseAbs().maxCoeff() < 1e-12);
      ++shapes;
    }
  }
  CHECK(shapes == 16);
  CollisionShape sphere;
  sphere.type = CollisionShape::Type::kSphere;
  sphere.radius = 0.1;
  Eigen::Vector3d lo, hi;
  MakeShapeMesh(sphere, 16).CalcBounds(&lo, &hi);
  CHECK(hi.z() == Approx(0.1));
  // Mesh shapes give the loaded mesh, or say that it was not loaded.
  const RobotModel ur = LoadUrdfFile(test::Ur5LikePath(), test::Ur5Options(true));
  const CollisionShape& base = ur.links()[static_cast<std::size_t>(ur.GetLinkIndex("base_link"))].collision.at(0);
  CHECK(MakeShapeMesh(base).num_triangles() == base.mesh->num_triangles());
  const RobotModel lazy = LoadUrdfFile(test::Ur5LikePath(), test::Ur5Options(false));
  CHECK_THAT(test::ThrownMessage<InvalidInput>([&] {
               MakeShapeMesh(lazy.links()[static_cast<std::size_t>(lazy.GetLinkIndex("base_link"))].collision.at(0));
             }),
             Contains("base.stl") && Contains("not loaded"));
}

// ---------------------------------------------------------------------------------------------------------
// Bad input: each case names the file and the joint or link concerned, and never crashes.

TEST_CASE("urdf errors: missing or unreadable files", "[robot][urdf][errors]") {
  const std::string path = test::ScratchDir() + "/no_such_robot.urdf";
  const std::string msg = test::ThrownMessage<FileError>([&] { LoadUrdfFile(path); });
  CHECK_THAT(msg, Contains("no_such_robot.urdf") && Contains("cannot open"));
}

TEST_CASE("urdf errors: malformed XML and a missing <robot>", "[robot][urdf][errors]") {
  CHECK_THAT(LoadError("<robot name=\"r\"><link name=\"a\"></robot>"),
             Contains("bad_robot.urdf") && Contains("cannot parse URDF"));
  CHECK_THAT(LoadError("<robt name=\"r\"/>"), Contains("bad_robot.urdf") && Contains("robot"));
  CHECK_THAT(LoadError(""), Contains("bad_robot.urdf"));
  // Numbers that are not numbers, in an origin and in a limit.
  CHECK_THAT(LoadError(Robot("  <link name=\"a\"/>\n  <joint name=\"j\" type=\"fixed\"><parent link=\"base\"/>"
                             "<child link=\"a\"/><origin xyz=\"1 two 3\"/></joint>\n")),
             Contains("bad_robot.urdf") && Contains("cannot parse URDF"));
  CHECK_THAT(LoadError(Robot("  <link name=\"a\"/>\n" + std::string("  <joint name=\"j\" type=\"revolute\">"
                             "<parent link=\"base\"/><child link=\"a\"/><limit lower=\"abc\" upper=\"1\" "
                             "velocity=\"1\" effort=\"1\"/></joint>\n"))),
             Contains("bad_robot.urdf"));
  // Through a file too: the path leads the message.
  const std::string path = test::ScratchDir() + "/malformed.urdf";
  std::ofstream(path) << "<robot name=\"r\"><link name=\"a\">";
  CHECK_THAT(test::ThrownMessage<FileError>([&] { LoadUrdfFile(path); }),
             Contains("malformed.urdf") && Contains("cannot parse URDF"));
}

TEST_CASE("urdf errors: missing links and joints naming unknown links", "[robot][urdf][errors]") {
  CHECK_THAT(LoadError("<robot name=\"r\"></robot>"), Contains("bad_robot.urdf") && Contains("link"));
  // Child link never declared.
  CHECK_THAT(LoadError(Robot(RevoluteJoint("elbow", "base", "forearm"))),
             Contains("bad_robot.urdf") && Contains("elbow") && Contains("forearm"));
  // Parent link never declared.
  CHECK_THAT(LoadError(Robot("  <link name=\"hand\"/>\n" + RevoluteJoint("wrist", "ghost_link", "hand"))),
             Contains("wrist") && Contains("ghost_link"));
  // Duplicate link.
  CHECK_THAT(LoadError(Robot("  <link name=\"base\"/>\n")), Contains("base"));
}

TEST_CASE("urdf errors: unknown and unsupported joint types", "[robot][urdf][errors]") {
  CHECK_THAT(LoadError(Robot("  <link name=\"a\"/>\n  <joint name=\"ball\" type=\"spherical\"><parent link=\"base\"/>"
                             "<child link=\"a\"/></joint>\n")),
             Contains("bad_robot.urdf") && Contains("ball") && Contains("spherical"));
  CHECK_THAT(LoadError(Robot("  <link name=\"a\"/>\n  <joint name=\"free\" type=\"floating\"><parent link=\"base\"/>"
                             "<child link=\"a\"/></joint>\n")),
             Contains("bad_robot.urdf") && Contains("free") && Contains("floating"));
  CHECK_THAT(LoadError(Robot("  <link name=\"a\"/>\n  <joint name=\"table\" type=\"planar\"><parent link=\"base\"/>"
                             "<child link=\"a\"/><axis xyz=\"0 0 1\"/></joint>\n")),
             Contains("table") && Contains("planar"));
  // A revolute joint needs limits (urdfdom's rule), and lower <= upper (ours).
  CHECK_THAT(LoadError(Robot("  <link name=\"a\"/>\n  <joint name=\"nolimit\" type=\"revolute\"><parent link=\"base\"/>"
                             "<child link=\"a\"/></joint>\n")),
             Contains("nolimit"));
  CHECK_THAT(LoadError(Robot("  <link name=\"a\"/>\n  <joint name=\"inverted\" type=\"prismatic\"><parent link=\"base\"/>"
                             "<child link=\"a\"/><limit lower=\"1\" upper=\"-1\" velocity=\"1\" effort=\"1\"/>"
                             "</joint>\n")),
             Contains("inverted") && Contains("lower limit 1"));
  CHECK_THAT(LoadError(Robot("  <link name=\"a\"/>\n  <joint name=\"zero_axis\" type=\"continuous\"><parent link=\"base\"/>"
                             "<child link=\"a\"/><axis xyz=\"0 0 0\"/></joint>\n")),
             Contains("zero_axis"));
}

TEST_CASE("urdf errors: several roots, two parents, cycles", "[robot][urdf][errors]") {
  // Two roots: "base" and "island".
  CHECK_THAT(LoadError(Robot("  <link name=\"a\"/>\n  <link name=\"island\"/>\n" + RevoluteJoint("j", "base", "a"))),
             Contains("bad_robot.urdf") && Contains("base") && Contains("island"));
  // A link with two parent joints (a closed loop base -> a -> c, base -> b -> c).
  CHECK_THAT(LoadError(Robot("  <link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>\n" +
                             RevoluteJoint("ja", "base", "a") + RevoluteJoint("jb", "base", "b") +
                             RevoluteJoint("jac", "a", "c") + RevoluteJoint("jbc", "b", "c"))),
             Contains("bad_robot.urdf") && Contains("'c'") && Contains("jac") && Contains("jbc"));
  // A cycle detached from the root: base alone, a -> b -> a.
  CHECK_THAT(LoadError(Robot("  <link name=\"a\"/><link name=\"b\"/>\n" + RevoluteJoint("jab", "a", "b") +
                             RevoluteJoint("jba", "b", "a"))),
             Contains("bad_robot.urdf") && (Contains("'a'") || Contains("[a]")));
  // Every link in a cycle: no root at all.
  CHECK_THAT(LoadError("<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>" + RevoluteJoint("jab", "a", "b") +
                       RevoluteJoint("jba", "b", "a") + "</robot>"),
             Contains("bad_robot.urdf") && Contains("root"));
}

TEST_CASE("urdf errors: mimic joints naming unknown, fixed or cyclic sources", "[robot][urdf][errors]") {
  CHECK_THAT(LoadError(Robot("  <link name=\"a\"/>\n" + RevoluteJoint("follower", "base", "a",
                                                                       "<mimic joint=\"leader\"/>"))),
             Contains("bad_robot.urdf") && Contains("follower") && Contains("leader"));
  CHECK_THAT(LoadError(Robot("  <link name=\"a\"/><link name=\"b\"/>\n"
                             "  <joint name=\"weld\" type=\"fixed\"><parent link=\"base\"/><child link=\"a\"/></joint>\n" +
                             RevoluteJoint("follower", "a", "b", "<mimic joint=\"weld\"/>"))),
             Contains("follower") && Contains("weld"));
  CHECK_THAT(LoadError(Robot("  <link name=\"a\"/><link name=\"b\"/>\n" +
                             RevoluteJoint("m1", "base", "a", "<mimic joint=\"m2\"/>") +
                             RevoluteJoint("m2", "a", "b", "<mimic joint=\"m1\"/>"))),
             Contains("cycle") && Contains("m1") && Contains("m2"));
}

TEST_CASE("urdf errors: missing and unloadable mesh files, bad primitive sizes", "[robot][urdf][errors]") {
  const std::string missing = Robot(
      "  <link name=\"gripper\"><collision><geometry><mesh filename=\"meshes/no_such_mesh.stl\"/></geometry>"
      "</collision></link>\n" + RevoluteJoint("j", "base", "gripper"));
  CHECK_THAT(LoadError(missing, "arm.urdf"),
             Contains("arm.urdf") && Contains("gripper") && Contains("no_such_mesh.stl") && Contains("does not exist"));
  // Also when meshes are loaded lazily: the file must exist at load time.
  UrdfOptions lazy;
  lazy.load_meshes = false;
  CHECK_THAT(LoadError(missing, "arm.urdf", lazy), Contains("no_such_mesh.stl"));
  // An unknown package.
  UrdfOptions no_ros;
  no_ros.use_ros_package_path = false;
  CHECK_THAT(LoadError(Robot("  <link name=\"cam\"><collision><geometry><mesh filename=\"package://ghost_pkg/m.stl\"/>"
                             "</geometry></collision></link>\n" + RevoluteJoint("j", "base", "cam")),
                       "arm.urdf", no_ros),
             Contains("arm.urdf") && Contains("cam") && Contains("ghost_pkg"));
  // A file that exists but is not a mesh.
  const std::string junk = test::ScratchDir() + "/junk_mesh.stl";
  std::ofstream(junk) << "this is not an STL file\n";
  CHECK_THAT(LoadError(Robot("  <link name=\"cup\"><collision><geometry><mesh filename=\"file://" + junk +
                             "\"/></geometry></collision></link>\n" + RevoluteJoint("j", "base", "cup")),
                       "arm.urdf"),
             Contains("arm.urdf") && Contains("cup") && Contains("junk_mesh.stl"));
  // Non-positive primitive sizes.
  CHECK_THAT(LoadError(Robot("  <link name=\"flat\"><collision><geometry><box size=\"0.1 0 0.1\"/></geometry>"
                             "</collision></link>\n" + RevoluteJoint("j", "base", "flat"))),
             Contains("flat") && Contains("box"));
}

TEST_CASE("urdf: our robots load without warnings and inconsistent mimic limits warn", "[robot][urdf]") {
  std::vector<std::string> warnings;
  const WarningSink previous = SetWarningSink([&](const std::string& m) { warnings.push_back(m); });
  LoadUrdfFile(test::Arm7Path());
  LoadUrdfFile(test::Arm5Path());
  LoadUrdfFile(test::Ur5LikePath(), test::Ur5Options(false));
  CHECK(warnings.empty());
  LoadUrdfString(Robot("  <link name=\"a\"/><link name=\"b\"/>\n" + RevoluteJoint("lead", "base", "a") +
                       "  <joint name=\"narrow\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>"
                       "<axis xyz=\"0 0 1\"/><limit lower=\"0\" upper=\"0.5\" velocity=\"1\" effort=\"1\"/>"
                       "<mimic joint=\"lead\" multiplier=\"2\"/></joint>\n"),
                 {}, "mimic.urdf");
  SetWarningSink(previous);
  REQUIRE(warnings.size() == 1);
  CHECK_THAT(warnings[0], Contains("mimic.urdf") && Contains("narrow") && Contains("[-2, 2]"));
}

TEST_CASE("urdf errors: unknown link and joint names in lookups", "[robot][urdf][errors]") {
  const RobotModel arm = LoadUrdfFile(test::Arm7Path());
  CHECK(arm.FindLink("no_such_link") == -1);
  CHECK_THAT(test::ThrownMessage<InvalidInput>([&] { arm.GetLinkIndex("no_such_link"); }),
             Contains("dishload_arm7.urdf") && Contains("no_such_link") && Contains("tool_frame"));
  CHECK_THAT(test::ThrownMessage<InvalidInput>([&] { arm.GetJointIndex("no_such_joint"); }),
             Contains("no_such_joint") && Contains("elbow_joint"));
}
