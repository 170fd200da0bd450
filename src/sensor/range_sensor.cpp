// Range images by ray casting posed OBB trees, seeded per-pixel noise and flying pixels, back-projection.
#include "dishload/sensor/range_sensor.h"

#include <cmath>
#include <limits>

#include <omp.h>

#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/robot/kinematics.h"

namespace dishload {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void CheckPose(const Eigen::Isometry3d& X, const char* what) {
  DISHLOAD_THROW_UNLESS(X.matrix().allFinite(), what << " is not finite:\n" << X.matrix());
  const double err = (X.linear().transpose() * X.linear() - Eigen::Matrix3d::Identity()).norm();
  DISHLOAD_THROW_UNLESS(err < 1e-6 && X.linear().determinant() > 0,
                        what << " is not a rigid transform (|R^T R - I| = " << err << "):\n"
                             << X.matrix());
}

}  // namespace

PointCloud RangeScan::CalcValidCloud() const {
  PointCloud out;
  out.points.reserve(static_cast<std::size_t>(num_valid));
  for (std::size_t i = 0; i < depth.size(); ++i) {
    if (std::isfinite(depth[i])) out.points.push_back(cloud_W.points[i]);
  }
  return out;
}

RangeSensor::RangeSensor(const RangeSensorConfig& config) : config_(config) {
  ValidateRangeSensorConfig(config_);
  intrinsics_.width = config_.width;
  intrinsics_.height = config_.height;
  intrinsics_.cx = 0.5 * config_.width;
  intrinsics_.cy = 0.5 * config_.height;
  intrinsics_.fx = intrinsics_.cx / std::tan(0.5 * config_.hfov_deg * M_PI / 180.0);
  intrinsics_.fy = intrinsics_.cy / std::tan(0.5 * config_.vfov_deg * M_PI / 180.0);
}

Eigen::Vector3d RangeSensor::CalcPixelRay(int u, int v) const {
  const PinholeIntrinsics& k = intrinsics_;
  const double x = (u + 0.5 - k.cx) / k.fx;
  if (config_.kind == RangeSensorKind::kLaserLine) {
    // The sheet of line v: S's x axis and the direction (0, sin phi, cos phi), phi in equal steps.
    const double phi = (v + 0.5 - 0.5 * k.height) * (config_.vfov_deg * M_PI / 180.0) / k.height;
    return {x / std::cos(phi), std::tan(phi), 1.0};
  }
  return {x, (v + 0.5 - k.cy) / k.fy, 1.0};
}

bool RangeSensor::ProjectToPixel(const Eigen::Vector3d& p_SQ, int* u, int* v) const {
  if (!(p_SQ.z() > 0.0)) return false;
  const PinholeIntrinsics& k = intrinsics_;
  double x = p_SQ.x() / p_SQ.z(), row = 0.0;
  if (config_.kind == RangeSensorKind::kLaserLine) {
    const double phi = std::atan2(p_SQ.y(), p_SQ.z());
    row = phi * k.height / (config_.vfov_deg * M_PI / 180.0) + 0.5 * k.height;
    x *= std::cos(phi);
  } else {
    row = k.fy * p_SQ.y() / p_SQ.z() + k.cy;
  }
  const double col = k.fx * x + k.cx;
  if (!(col >= 0.0 && col < k.width && row >= 0.0 && row < k.height)) return false;
  *u = static_cast<int>(col);
  *v = static_cast<int>(row);
  return true;
}

RangeScan RangeSensor::Scan(const std::vector<SceneMesh>& scene, const Eigen::Isometry3d& X_WS, int view,
                            int num_threads) const {
  CheckPose(X_WS, "sensor pose X_WS");
  DISHLOAD_THROW_UNLESS(num_threads >= 0, "num_threads must be >= 0, got " << num_threads);
  // The sensor in each mesh's frame: rays are cast in M, where t (the depth, since d_S.z = 1) is unchanged.
  struct Posed {
    const MeshTree* tree;
    Eigen::Matrix3d R_MS;
    Eigen::Vector3d p_MS;
  };
  std::vector<Posed> posed;
  for (std::size_t m = 0; m < scene.size(); ++m) {
    DISHLOAD_THROW_UNLESS(scene[m].tree != nullptr, "scene mesh " << m << " has a null tree");
    CheckPose(scene[m].X_WM, "scene mesh pose X_WM");
    const Eigen::Isometry3d X_MS = scene[m].X_WM.inverse() * X_WS;
    posed.push_back({scene[m].tree.get(), X_MS.linear(), X_MS.translation()});
  }
  const int w = config_.width, h = config_.height;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  const int threads = num_threads > 0 ? num_threads : omp_get_max_threads();

  // Pass 1: true depths.
  std::vector<double> z_true(n, kNaN);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d d_S = CalcPixelRay(u, v);
      const double length = d_S.norm();
      double best = config_.max_range / length;
      bool hit = false;
      for (const Posed& p : posed) {
        const auto r = p.tree->Raycast(p.p_MS, p.R_MS * d_S, best);
        if (r && r->t <= best) {
          best = r->t;
          hit = true;
        }
      }
      if (hit && best * length >= config_.min_range) z_true[static_cast<std::size_t>(v) * w + u] = best;
    }
  }

  // Pass 2: flying pixels and noise, each pixel from its own seeded stream.
  RangeScan scan;
  scan.width = w;
  scan.height = h;
  scan.X_WS = X_WS;
  scan.depth.assign(n, kNaN);
  scan.cloud_W.points.assign(n, Eigen::Vector3d::Constant(kNaN));
  const std::uint64_t view_seed = config_.seed + static_cast<std::uint64_t>(view) * 0x9E3779B97F4A7C15ULL;
  const bool flying = config_.flying_pixel_probability > 0;
  int num_valid = 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) reduction(+ : num_valid)
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      double z = z_true[i];
      if (!std::isfinite(z)) continue;
      Pcg32 rng(view_seed, i);
      const double u_flying = rng.Uniform(), u_mix = rng.Uniform(), normal = rng.Normal();
      if (flying) {
        // The farthest-in-depth 4-neighbour beyond the threshold, if any.
        double jump = 0;
        const int du[4] = {-1, 1, 0, 0}, dv[4] = {0, 0, -1, 1};
        for (int k = 0; k < 4; ++k) {
          const int uu = u + du[k], vv = v + dv[k];
          if (uu < 0 || uu >= w || vv < 0 || vv >= h) continue;
          const double zn = z_true[static_cast<std::size_t>(vv) * w + uu];
          if (std::isfinite(zn) && std::abs(zn - z) > config_.flying_pixel_threshold &&
              std::abs(zn - z) > std::abs(jump)) {
            jump = zn - z;
          }
        }
        if (jump != 0 && u_flying < config_.flying_pixel_probability) z += u_mix * jump;
      }
      z += config_.CalcNoiseStd(z) * normal;
      if (!(z > 0)) continue;
      scan.depth[i] = z;
      scan.cloud_W.points[i] = X_WS * (CalcPixelRay(u, v) * z);
      ++num_valid;
    }
  }
  scan.num_valid = num_valid;
  return scan;
}

std::vector<RangeScan> RangeSensor::ScanViews(const std::vector<SceneMesh>& scene,
                                              const std::vector<Eigen::Isometry3d>& X_WS, int num_threads) const {
  std::vector<RangeScan> scans;
  scans.reserve(X_WS.size());
  for (std::size_t k = 0; k < X_WS.size(); ++k) scans.push_back(Scan(scene, X_WS[k], static_cast<int>(k), num_threads));
  return scans;
}

Eigen::Isometry3d CalcSensorPose(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const std::string& sensor_link, const Eigen::Isometry3d& X_WB) {
  int link = -1;
  try {
    link = model.GetLinkIndex(sensor_link);
  } catch (const InvalidInput& e) {
    throw InvalidInput("sensor link '" + sensor_link + "' not found: " + e.what());
  }
  return CalcLinkPose(model, q, link, X_WB);
}

std::vector<Eigen::Isometry3d> CalcSensorPoses(const RobotModel& model, const std::vector<Eigen::VectorXd>& q,
                                               const std::string& sensor_link, const Eigen::Isometry3d& X_WB) {
  std::vector<Eigen::Isometry3d> poses;
  poses.reserve(q.size());
  for (const Eigen::VectorXd& qk : q) poses.push_back(CalcSensorPose(model, qk, sensor_link, X_WB));
  return poses;
}

std::vector<Eigen::Isometry3d> CalcTurntablePoses(const Eigen::Isometry3d& X_WS0, const Eigen::Vector3d& p_WC,
                                                  const std::vector<double>& theta) {
  DISHLOAD_THROW_UNLESS(p_WC.allFinite(), "turntable centre is not finite: " << p_WC.transpose());
  std::vector<Eigen::Isometry3d> poses;
  poses.reserve(theta.size());
  for (const double t : theta) {
    DISHLOAD_THROW_UNLESS(std::isfinite(t), "turntable angle is not finite: " << t);
    Eigen::Isometry3d X_turn = Eigen::Isometry3d::Identity();
    X_turn.linear() = Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X_turn.translation() = p_WC - X_turn.linear() * p_WC;
    poses.push_back(X_turn * X_WS0);
  }
  return poses;
}

Eigen::Isometry3d CalcLookAtPose(const Eigen::Vector3d& p_WS, const Eigen::Vector3d& p_WT) {
  DISHLOAD_THROW_UNLESS(p_WS.allFinite() && p_WT.allFinite(),
                        "look-at points are not finite: " << p_WS.transpose() << " -> " << p_WT.transpose());
  const Eigen::Vector3d dir = p_WT - p_WS;
  DISHLOAD_THROW_UNLESS(dir.norm() > 0, "look-at points coincide: " << p_WS.transpose());
  const Eigen::Vector3d z = dir.normalized();
  Eigen::Vector3d x = (-Eigen::Vector3d::UnitZ()).cross(z);
  x = x.norm() > 1e-9 ? x.normalized() : Eigen::Vector3d::UnitX();
  x = (x - x.dot(z) * z).normalized();
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  X_WS.linear().col(0) = x;
  X_WS.linear().col(1) = z.cross(x);
  X_WS.linear().col(2) = z;
  X_WS.translation() = p_WS;
  return X_WS;
}

}  // namespace dishload
