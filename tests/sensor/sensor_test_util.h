#pragma once
// Shared scenes for the sensor tests: meshes posed in W, and a sensor looking straight down at them.
#include <memory>

#include "dishload/geometry/mesh_tree.h"
#include "dishload/geometry/primitives.h"
#include "dishload/sensor/range_sensor.h"

namespace dishload::test {

inline SceneMesh MakeSceneMesh(const TriangleMesh& mesh, const Eigen::Vector3d& p_WM,
                               const Eigen::Matrix3d& R_WM = Eigen::Matrix3d::Identity()) {
  SceneMesh s;
  s.tree = std::make_shared<const MeshTree>(MeshTree::Build(mesh));
  s.X_WM.linear() = R_WM;
  s.X_WM.translation() = p_WM;
  return s;
}

/// A 40 m x 40 m slab whose top face is the plane z = 0 of W.
inline SceneMesh MakeFloor() { return MakeSceneMesh(MakeBox({40.0, 40.0, 0.2}), {0.0, 0.0, -0.1}); }

/// A sensor at height d above p_WC = (x, y, 0) looking straight down (-z_W); its x axis is W's x.
inline Eigen::Isometry3d LookDown(double d, double x = 0.0, double y = 0.0) {
  return CalcLookAtPose({x, y, d}, {x, y, 0.0});
}

}  // namespace dishload::test
