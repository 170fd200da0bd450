// Synthetic partial scans: surface samples, visibility by back-face culling and ray casting, noise.
#include "dishload/perception/synthetic_scan.h"

#include <cmath>

#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/geometry/cloud_ops.h"

namespace dishload {

std::vector<Eigen::Vector3d> SimulatePartialScan(const MeshTree& tree, const std::vector<Eigen::Vector3d>& viewpoints_M,
                                                 const SyntheticScanConfig& config) {
  DISHLOAD_THROW_UNLESS(!viewpoints_M.empty(), "SimulatePartialScan needs at least one viewpoint");
  DISHLOAD_THROW_UNLESS(config.samples_per_view >= 1, "samples_per_view must be >= 1, got " << config.samples_per_view);
  DISHLOAD_THROW_UNLESS(std::isfinite(config.noise_sigma) && config.noise_sigma >= 0.0,
                        "noise_sigma must be >= 0, got " << config.noise_sigma);
  Pcg32 noise(config.seed, 0x5ca11ab1eULL);
  std::vector<Eigen::Vector3d> out;
  for (size_t v = 0; v < viewpoints_M.size(); ++v) {
    const Eigen::Vector3d& eye = viewpoints_M[v];
    DISHLOAD_THROW_UNLESS(eye.allFinite(), "viewpoint " << v << " is not finite");
    SurfaceSamplingConfig sampling;
    sampling.count = config.samples_per_view;
    sampling.seed = config.seed + v;
    const PointCloud samples = SampleMeshSurface(tree.mesh(), sampling);
    for (int i = 0; i < samples.size(); ++i) {
      const Eigen::Vector3d& p = samples.points[static_cast<size_t>(i)];
      const Eigen::Vector3d& n = samples.normals[static_cast<size_t>(i)];
      const Eigen::Vector3d to_eye = eye - p;
      if (n.dot(to_eye) <= 0.0) continue;  // back face
      if (config.occlusion) {
        // Start just off the surface so the ray does not hit its own triangle.
        const Eigen::Vector3d origin = p + 1e-6 * n + 1e-6 * to_eye.normalized();
        if (tree.Raycast(origin, eye - origin, 1.0)) continue;
      }
      out.push_back(p + config.noise_sigma * Eigen::Vector3d(noise.Normal(), noise.Normal(), noise.Normal()));
    }
  }
  return out;
}

}  // namespace dishload
