#pragma once
// Scenes for the simulator tests: plane clouds, boxes, balls.
#include <memory>

#include "dishload/geometry/cloud_tree.h"
#include "dishload/geometry/point_cloud.h"
#include "dishload/geometry/primitives.h"
#include "dishload/sim/environment.h"
#include "dishload/sim/rigid_body.h"

namespace dishload::test {

/// A square grid of points on the plane z = height, side `size`, spacing `spacing`, normals +z.
inline PointCloud PlaneCloud(double size, double spacing, double height = 0.0) {
  PointCloud c;
  const int n = static_cast<int>(size / spacing) + 1;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      c.points.emplace_back(-0.5 * size + i * spacing, -0.5 * size + j * spacing, height);
      c.normals.emplace_back(0.0, 0.0, 1.0);
    }
  return c;
}

inline std::shared_ptr<const StaticCloud> PlaneTree(double size = 0.6, double spacing = 0.004, double height = 0.0) {
  return StaticCloud::Create(PlaneCloud(size, spacing, height));
}

}  // namespace dishload::test
