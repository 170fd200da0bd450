#include "dishload/sim/environment.h"

#include <algorithm>
#include <cmath>

#include "dishload/core/error.h"

namespace dishload {

std::shared_ptr<const StaticCloud> StaticCloud::Create(const PointCloud& cloud_W, const StaticCloudConfig& config) {
  DISHLOAD_THROW_UNLESS(std::isfinite(config.curvature_radius) && config.curvature_radius > 0.0 &&
                            std::isfinite(config.flat_curvature) && config.flat_curvature > 0.0,
                        "StaticCloudConfig: curvature_radius " << config.curvature_radius << " m, flat_curvature "
                                                               << config.flat_curvature << " 1/m");
  CloudTree tree = CloudTree::Build(cloud_W, config.tree);
  std::vector<float> curvature;
  const PointCloud& c = tree.cloud();
  if (c.has_normals()) {
    const int n = c.size();
    for (int i = 0; i < n; ++i) {
      DISHLOAD_THROW_UNLESS(c.normals[i].allFinite() && c.normals[i].norm() > 0.5,
                            "StaticCloud: normal " << i << " is not a unit vector: " << c.normals[i].transpose());
    }
    curvature.assign(n, 0.0f);
#pragma omp parallel for schedule(dynamic, 256)
    for (int i = 0; i < n; ++i) {
      const std::vector<int> near = tree.PointsWithin(c.points[i], config.curvature_radius);
      double k = 0.0;
      for (int j : near) {
        const double d = (c.points[j] - c.points[i]).norm();
        if (d > 1e-9) k = std::max(k, (c.normals[j] - c.normals[i]).norm() / d);
      }
      curvature[i] = static_cast<float>(k);
    }
  }
  return std::shared_ptr<const StaticCloud>(new StaticCloud(std::move(tree), std::move(curvature), config.flat_curvature));
}

}  // namespace dishload
