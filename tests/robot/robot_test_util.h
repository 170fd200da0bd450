#pragma once
// Helpers shared by the robot tests: asset paths, thrown-message capture, random configurations.

#include <cmath>
#include <functional>
#include <string>

#include <Eigen/Core>

#include "common/test_util.h"
#include "dishload/core/random.h"
#include "dishload/robot/robot_model.h"
#include "dishload/robot/urdf.h"

namespace dishload::test {

inline std::string Arm7Path() { return SourcePath("assets/robots/dishload_arm7.urdf"); }
inline std::string Arm5Path() { return SourcePath("assets/robots/dishload_arm5.urdf"); }
inline std::string RosPackagesDir() { return SourcePath("tests/data/ros_pkgs"); }
inline std::string Ur5LikePath() { return SourcePath("tests/data/ros_pkgs/ur_like_description/urdf/ur5_like.urdf"); }

inline UrdfOptions Ur5Options(bool load_meshes = true) {
  UrdfOptions options;
  options.package_path = {RosPackagesDir()};
  options.use_ros_package_path = false;
  options.load_meshes = load_meshes;
  return options;
}

/// The what() of the exception of type E thrown by f, or "<no exception>" / "<other exception: ...>".
template <typename E>
std::string ThrownMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("<other exception: ") + e.what() + ">";
  }
  return "<no exception>";
}

/// Uniform configuration within the limits (continuous joints in [-pi, pi]).
inline Eigen::VectorXd RandomConfiguration(const RobotModel& model, Pcg32* rng) {
  const Eigen::VectorXd lo = model.lower_limits(), hi = model.upper_limits();
  Eigen::VectorXd q(model.num_positions());
  for (int i = 0; i < q.size(); ++i) {
    q[i] = std::isfinite(lo[i]) ? rng->Uniform(lo[i], hi[i]) : rng->Uniform(-M_PI, M_PI);
  }
  return q;
}

/// A planar chain for hand-computed checks: three revolute joints about z with links of length
/// 0.5, 0.3 and 0.2 m along x, then a fixed "tip" link at the end, and a prismatic joint "slide"
/// along z at the root (base_link -> carriage), so the chain is base -> carriage -> l1 -> l2 -> l3 -> tip.
inline std::string PlanarChainUrdf() {
  return R"(<?xml version="1.0"?>
<robot name="planar3">
  <link name="base_link"/>
  <link name="carriage"/>
  <link name="l1"/>
  <link name="l2"/>
  <link name="l3"/>
  <link name="tip"/>
  <joint name="slide" type="prismatic">
    <parent link="base_link"/><child link="carriage"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.2" upper="0.4" velocity="0.5" effort="100"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="carriage"/><child link="l1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="2" effort="10"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="2" effort="10"/>
  </joint>
  <joint name="j3" type="continuous">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="l3"/><child link="tip"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
  </joint>
</robot>)";
}

}  // namespace dishload::test
