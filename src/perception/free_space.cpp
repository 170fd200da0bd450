#include "dishload/perception/free_space.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_set>

#include "dishload/core/error.h"

namespace dishload {

std::vector<Eigen::Vector3d> CalcLevelSetSurfaceSamples(const LevelSetField& psi, double spacing) {
  DISHLOAD_THROW_UNLESS(spacing > 0.0 && std::isfinite(spacing),
                        "CalcLevelSetSurfaceSamples: spacing must be > 0, got " << spacing);
  const Eigen::Vector3i& dims = psi.dims();
  const double h = psi.voxel_size();
  std::vector<Eigen::Vector3d> out;
  std::unordered_set<std::int64_t> cells;
  for (int k = 0; k < dims.z(); ++k) {
    for (int j = 0; j < dims.y(); ++j) {
      for (int i = 0; i < dims.x(); ++i) {
        const Eigen::Vector3d p = psi.origin() + h * Eigen::Vector3d(i, j, k);
        Eigen::Vector3d g;
        const double value = psi.ValueAndGradient(p, &g);
        if (!(std::abs(value) <= 0.5 * h) || !(g.norm() > 1e-9)) continue;
        const Eigen::Vector3d q = p - value * g.normalized();
        const Eigen::Vector3d c = ((q - psi.origin()) / spacing).array().floor();
        const std::int64_t key = (static_cast<std::int64_t>(c.x()) * 100003 + static_cast<std::int64_t>(c.y())) *
                                     100019 + static_cast<std::int64_t>(c.z());
        if (cells.insert(key).second) out.push_back(q);
      }
    }
  }
  return out;
}

double CalcSeenThroughFraction(const std::vector<Eigen::Vector3d>& p_W, const std::vector<FreeSpaceView>& views,
                               const FreeSpaceConfig& config) {
  DISHLOAD_THROW_UNLESS(config.margin >= 0.0 && std::isfinite(config.margin),
                        "FreeSpaceConfig::margin must be >= 0, got " << config.margin);
  DISHLOAD_THROW_UNLESS(config.window >= 0, "FreeSpaceConfig::window must be >= 0, got " << config.window);
  for (const FreeSpaceView& view : views) {
    DISHLOAD_THROW_UNLESS(view.X_WS.matrix().allFinite(), "FreeSpaceView: non-finite pose X_WS\n"
                                                              << view.X_WS.matrix());
    const PinholeIntrinsics& k = view.sensor->intrinsics();
    DISHLOAD_THROW_UNLESS(view.scan->width == k.width && view.scan->height == k.height &&
                              view.scan->depth.size() == static_cast<std::size_t>(k.width) * k.height,
                          "FreeSpaceView: a " << view.scan->width << " x " << view.scan->height
                                              << " image for a " << k.width << " x " << k.height << " sensor");
  }
  std::vector<Eigen::Isometry3d> X_SW;
  for (const FreeSpaceView& view : views) X_SW.push_back(view.X_WS.inverse());
  std::size_t observable = 0, seen_through = 0;
  for (const Eigen::Vector3d& p : p_W) {
    bool observed = false, through = false;
    for (std::size_t k = 0; k < views.size(); ++k) {
      const FreeSpaceView& view = views[k];
      const RangeScan& scan = *view.scan;
      const Eigen::Vector3d p_S = X_SW[k] * p;
      int u = 0, v = 0;
      if (!view.sensor->ProjectToPixel(p_S, &u, &v)) continue;
      double nearest = std::numeric_limits<double>::infinity();
      for (int dv = -config.window; dv <= config.window; ++dv) {
        for (int du = -config.window; du <= config.window; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= scan.width || vv >= scan.height) continue;
          const double d = scan.depth_at(uu, vv);
          if (std::isfinite(d)) nearest = std::min(nearest, d);
        }
      }
      if (!std::isfinite(nearest)) continue;
      observed = true;
      if (p_S.z() < nearest - config.margin) {
        through = true;
        break;
      }
    }
    observable += observed ? 1 : 0;
    seen_through += through ? 1 : 0;
  }
  return observable == 0 ? 0.0 : static_cast<double>(seen_through) / static_cast<double>(observable);
}

}  // namespace dishload
