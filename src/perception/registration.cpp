// View registration (PCL ICP / GICP, seeded by the believed poses), statistical outlier removal and support
// plane segmentation (PCL SACSegmentation). The only translation unit of perception that includes PCL's
// registration, filters and segmentation headers. PCL works in float: points are converted at the boundary.
// GCC 12 reports a false -Warray-bounds inside Eigen's Umeyama (a packet load of a 3-float vector) when PCL's
// ICP instantiates it for float; the location is Eigen's header, so it must be off for the whole file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif

#include "dishload/perception/registration.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>

#include <Eigen/Eigenvalues>
#include <pcl/console/print.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include "dishload/core/error.h"
#include "dishload/geometry/cloud_ops.h"
#include "geometry/pcl_quiet.h"

namespace dishload {
namespace {

using PclCloud = pcl::PointCloud<pcl::PointXYZ>;

// PCL's console verbosity is process-wide; keep it quiet while one of our calls runs.
using internal::QuietPcl;

void CheckFinite(const PointCloud& cloud, const char* what) {
  for (int i = 0; i < cloud.size(); ++i) {
    DISHLOAD_THROW_UNLESS(cloud.points[i].allFinite(),
                          what << ": point " << i << " is not finite: " << cloud.points[i].transpose());
  }
}

void CheckPose(const Eigen::Isometry3d& X, int k) {
  const Eigen::Matrix3d R = X.linear();
  DISHLOAD_THROW_UNLESS(X.matrix().allFinite(), "initial pose " << k << " is not finite:\n" << X.matrix());
  DISHLOAD_THROW_UNLESS((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 && R.determinant() > 0,
                        "initial pose " << k << " is not rigid:\n" << X.matrix());
}

PclCloud::Ptr ToPcl(const PointCloud& cloud) {
  auto out = std::make_shared<PclCloud>();
  out->resize(cloud.points.size());
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    (*out)[i] = pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
  return out;
}

PointCloud Transform(const PointCloud& cloud, const Eigen::Isometry3d& X) {
  PointCloud out;
  out.points.reserve(cloud.points.size());
  for (const Eigen::Vector3d& p : cloud.points) out.points.push_back(X * p);
  if (cloud.has_normals()) {
    out.normals.reserve(cloud.normals.size());
    for (const Eigen::Vector3d& n : cloud.normals) out.normals.push_back(X.linear() * n);
  }
  return out;
}

void Append(const PointCloud& src, PointCloud* dst) {
  const bool normals = dst->has_normals() || dst->empty();
  dst->points.insert(dst->points.end(), src.points.begin(), src.points.end());
  if (normals && src.has_normals()) {
    dst->normals.insert(dst->normals.end(), src.normals.begin(), src.normals.end());
  } else {
    dst->normals.clear();
  }
}

// Andrew's monotone chain: the convex hull of `pts`, counter-clockwise, no collinear vertices (1 or 2
// vertices when the points are all equal or collinear).
std::vector<Eigen::Vector2d> ConvexHull2d(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {  // lower chain
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {  // upper chain
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k - 1);  // the last point is the first
  return hull;
}

// Whether q lies within `margin` (>= 0) of the convex polygon `hull` (counter-clockwise, as above) or in it.
bool InDilatedHull(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& q, double margin) {
  const size_t m = hull.size();
  if (m == 0) return false;
  if (m == 1) return (q - hull[0]).norm() <= margin;
  bool inside = m >= 3;
  for (size_t i = 0; i < m; ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % m];
    const Eigen::Vector2d ab = b - a;
    const double cr = ab.x() * (q.y() - a.y()) - ab.y() * (q.x() - a.x());
    if (cr < 0) inside = false;
    const double t = std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    if ((q - (a + t * ab)).norm() <= margin) return true;
  }
  return inside;
}

PointCloud Select(const PointCloud& cloud, const std::vector<int>& indices) {
  PointCloud out;
  out.points.reserve(indices.size());
  for (int i : indices) out.points.push_back(cloud.points[i]);
  if (cloud.has_normals()) {
    for (int i : indices) out.normals.push_back(cloud.normals[i]);
  }
  return out;
}

void ValidateConfig(const RegistrationConfig& c) {
  DISHLOAD_THROW_UNLESS(std::isfinite(c.max_correspondence_distance) && std::isfinite(c.final_correspondence_distance) &&
                            c.final_correspondence_distance > 0 &&
                            c.final_correspondence_distance <= c.max_correspondence_distance,
                        "correspondence distances must satisfy 0 < final <= max, got max "
                            << c.max_correspondence_distance << ", final " << c.final_correspondence_distance);
  DISHLOAD_THROW_UNLESS(c.stages >= 1, "stages must be >= 1, got " << c.stages);
  DISHLOAD_THROW_UNLESS(c.max_iterations >= 1, "max_iterations must be >= 1, got " << c.max_iterations);
  DISHLOAD_THROW_UNLESS(std::isfinite(c.voxel_size) && c.voxel_size > 0,
                        "voxel_size must be > 0, got " << c.voxel_size);
}

void ValidateOutlierConfig(const OutlierRemovalConfig& c) {
  DISHLOAD_THROW_UNLESS(c.k >= 1, "outlier removal k must be >= 1, got " << c.k);
  DISHLOAD_THROW_UNLESS(std::isfinite(c.std_multiplier) && c.std_multiplier > 0,
                        "outlier removal std_multiplier must be > 0, got " << c.std_multiplier);
}

// One ICP / GICP run of `source_W` against `target_W`; returns the correction T (in W) and sets fitness and
// convergence.
Eigen::Isometry3d Align(const PclCloud::Ptr& source, const PclCloud::Ptr& target, RegistrationMethod method,
                        double max_distance, int max_iterations, double* fitness, bool* converged) {
  std::unique_ptr<pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>> icp;
  if (method == RegistrationMethod::kGicp) {
    icp = std::make_unique<pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>>();
  } else {
    icp = std::make_unique<pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>>();
  }
  icp->setInputSource(source);
  icp->setInputTarget(target);
  icp->setMaxCorrespondenceDistance(max_distance);
  icp->setMaximumIterations(max_iterations);
  icp->setTransformationEpsilon(1e-10);
  icp->setEuclideanFitnessEpsilon(1e-12);
  PclCloud aligned;
  icp->align(aligned);
  *converged = icp->hasConverged();
  // PCL compares its max_range with squared nearest-neighbour distances: pass the square.
  *fitness = icp->getFitnessScore(max_distance * max_distance);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Matrix4d M = icp->getFinalTransformation().cast<double>();
  // Re-orthonormalise the float rotation.
  const Eigen::Quaterniond q(Eigen::Matrix3d(M.topLeftCorner<3, 3>()));
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

}  // namespace

PointCloud RemoveStatisticalOutliers(const PointCloud& cloud, const OutlierRemovalConfig& config,
                                     std::vector<int>* removed) {
  ValidateOutlierConfig(config);
  CheckFinite(cloud, "outlier removal");
  if (removed) removed->clear();
  if (cloud.size() <= config.k) return cloud;  // too few points for the statistic: keep all
  const QuietPcl quiet;
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor(/*extract_removed_indices=*/true);
  sor.setInputCloud(ToPcl(cloud));
  sor.setMeanK(config.k);
  sor.setStddevMulThresh(config.std_multiplier);
  pcl::Indices kept;
  sor.filter(kept);
  std::vector<int> keep(kept.begin(), kept.end());
  std::sort(keep.begin(), keep.end());
  if (removed) {
    const pcl::IndicesConstPtr r = sor.getRemovedIndices();
    removed->assign(r->begin(), r->end());
    std::sort(removed->begin(), removed->end());
  }
  return Select(cloud, keep);
}

RegistrationResult RegisterViews(const std::vector<PointCloud>& views_S,
                                 const std::vector<Eigen::Isometry3d>& X_WS_init, const RegistrationConfig& config) {
  ValidateConfig(config);
  if (config.outlier_removal.enabled) ValidateOutlierConfig(config.outlier_removal);
  DISHLOAD_THROW_UNLESS(!views_S.empty(), "RegisterViews needs at least one view");
  DISHLOAD_THROW_UNLESS(views_S.size() == X_WS_init.size(), "RegisterViews: " << views_S.size() << " views but "
                                                                                << X_WS_init.size() << " poses");
  const int n = static_cast<int>(views_S.size());
  for (int k = 0; k < n; ++k) {
    DISHLOAD_THROW_UNLESS(!views_S[k].empty(), "RegisterViews: view " << k << " is empty");
    for (int i = 0; i < views_S[k].size(); ++i) {
      DISHLOAD_THROW_UNLESS(views_S[k].points[i].allFinite(), "RegisterViews: view " << k << ", point " << i
                                                                  << " is not finite: "
                                                                  << views_S[k].points[i].transpose());
    }
    CheckPose(X_WS_init[k], k);
  }

  RegistrationResult result;
  result.X_WS.resize(n);
  result.fitness.assign(n, 0.0);
  result.converged.assign(n, true);
  result.num_outliers.assign(n, 0);
  PointCloud all_W;  // every registered view's cleaned points in W
  for (int k = 0; k < n; ++k) {
    PointCloud clean = views_S[k];
    if (config.outlier_removal.enabled) {
      std::vector<int> removed;
      clean = RemoveStatisticalOutliers(views_S[k], config.outlier_removal, &removed);
      result.num_outliers[k] = static_cast<int>(removed.size());
    }
    const PointCloud down_S = VoxelDownsample(clean, config.voxel_size);
    DISHLOAD_THROW_UNLESS(down_S.size() >= 3, "RegisterViews: view " << k << " has " << down_S.size()
                                                                     << " points after outlier removal and "
                                                                        "downsampling; need >= 3");
    Eigen::Isometry3d X_WS = X_WS_init[k];
    if (k > 0) {
      const QuietPcl quiet;
      const PclCloud::Ptr target = ToPcl(VoxelDownsample(all_W, config.voxel_size));
      const double ratio =
          config.stages > 1 ? std::pow(config.final_correspondence_distance / config.max_correspondence_distance,
                                       1.0 / (config.stages - 1))
                            : 1.0;
      double distance = config.stages > 1 ? config.max_correspondence_distance : config.final_correspondence_distance;
      for (int s = 0; s < config.stages; ++s) {
        const PclCloud::Ptr source = ToPcl(Transform(down_S, X_WS));
        double fitness = 0;
        bool converged = false;
        const Eigen::Isometry3d T =
            Align(source, target, config.method, distance, config.max_iterations, &fitness, &converged);
        X_WS = T * X_WS;
        result.fitness[k] = fitness;
        result.converged[k] = converged;
        distance *= ratio;
      }
    }
    result.X_WS[k] = X_WS;
    Append(Transform(clean, X_WS), &all_W);
  }
  result.merged_W = VoxelDownsample(all_W, config.voxel_size);
  return result;
}

Eigen::Isometry3d PerturbPose(const Eigen::Isometry3d& X, double translation_sigma, double angle_sigma, Pcg32* rng) {
  DISHLOAD_THROW_UNLESS(rng != nullptr, "PerturbPose: rng is null");
  DISHLOAD_THROW_UNLESS(std::isfinite(translation_sigma) && translation_sigma >= 0 && std::isfinite(angle_sigma) &&
                            angle_sigma >= 0,
                        "PerturbPose: sigmas must be finite and >= 0, got " << translation_sigma << ", "
                                                                            << angle_sigma);
  const Eigen::Vector3d dp(rng->Normal(0, translation_sigma), rng->Normal(0, translation_sigma),
                           rng->Normal(0, translation_sigma));
  const Eigen::Vector3d axis = rng->UnitVector();
  const double angle = rng->Normal(0, angle_sigma);
  Eigen::Isometry3d out = X;
  out.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix() * X.linear();
  out.translation() = X.translation() + dp;
  return out;
}

SupportSegmentation SegmentFromSupport(const PointCloud& cloud, const SupportSegmentationConfig& config) {
  DISHLOAD_THROW_UNLESS(std::isfinite(config.distance_threshold) && config.distance_threshold > 0,
                        "SegmentFromSupport: distance_threshold must be > 0, got " << config.distance_threshold);
  DISHLOAD_THROW_UNLESS(config.max_iterations >= 1,
                        "SegmentFromSupport: max_iterations must be >= 1, got " << config.max_iterations);
  DISHLOAD_THROW_UNLESS(config.min_inliers >= 3,
                        "SegmentFromSupport: min_inliers must be >= 3, got " << config.min_inliers);
  DISHLOAD_THROW_UNLESS(config.up.allFinite() && config.up.norm() > 0,
                        "SegmentFromSupport: up must be a finite non-zero vector, got " << config.up.transpose());
  DISHLOAD_THROW_UNLESS(std::isfinite(config.min_height) && std::isfinite(config.max_height) &&
                            (config.max_height <= 0 || config.max_height > config.min_height),
                        "SegmentFromSupport: bad heights min " << config.min_height << ", max " << config.max_height);
  DISHLOAD_THROW_UNLESS(std::isfinite(config.footprint_margin) && std::isfinite(config.footprint_below) &&
                            config.footprint_below >= 0 && std::isfinite(config.footprint_radius) &&
                            config.footprint_radius > 0 && config.footprint_min_neighbors >= 0 &&
                            std::isfinite(config.footprint_cluster_distance) &&
                            std::isfinite(config.footprint_min_mean_height) &&
                            config.footprint_cluster_distance > 0,
                        "SegmentFromSupport: bad footprint parameters: margin "
                            << config.footprint_margin << ", below " << config.footprint_below << ", radius "
                            << config.footprint_radius << ", min_neighbors " << config.footprint_min_neighbors
                            << ", cluster_distance " << config.footprint_cluster_distance << ", min_mean_height "
                            << config.footprint_min_mean_height
                            << " (need below >= 0, radius > 0, min_neighbors >= 0, cluster_distance > 0)");
  DISHLOAD_THROW_UNLESS(cloud.size() >= 3, "SegmentFromSupport: need >= 3 points, got " << cloud.size());
  CheckFinite(cloud, "SegmentFromSupport");

  const QuietPcl quiet;
  pcl::SACSegmentation<pcl::PointXYZ> seg(/*random=*/false);  // fixed seed: deterministic
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(config.distance_threshold);
  seg.setMaxIterations(config.max_iterations);
  seg.setInputCloud(ToPcl(cloud));
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coefficients;
  seg.segment(inliers, coefficients);
  const int num_inliers = static_cast<int>(inliers.indices.size());
  DISHLOAD_THROW_UNLESS(num_inliers >= config.min_inliers && coefficients.values.size() == 4,
                        "SegmentFromSupport: no support plane found in " << cloud.size() << " points: best plane has "
                                                                         << num_inliers << " inliers within "
                                                                         << config.distance_threshold
                                                                         << " m, need " << config.min_inliers);
  SupportSegmentation out;
  Eigen::Vector3d n(coefficients.values[0], coefficients.values[1], coefficients.values[2]);
  double d = coefficients.values[3];
  const double norm = n.norm();
  DISHLOAD_THROW_UNLESS(norm > 0, "SegmentFromSupport: degenerate plane coefficients");
  n /= norm;
  d /= norm;
  if (n.dot(config.up) < 0) {
    n = -n;
    d = -d;
  }
  out.n = n;
  out.d = d;
  out.plane_inliers.assign(inliers.indices.begin(), inliers.indices.end());
  std::sort(out.plane_inliers.begin(), out.plane_inliers.end());
  std::vector<double> h(cloud.size());
  std::vector<int> seeds;
  for (int i = 0; i < cloud.size(); ++i) {
    h[i] = n.dot(cloud.points[i]) + d;
    if (h[i] > config.min_height && (config.max_height <= 0 || h[i] < config.max_height)) seeds.push_back(i);
  }
  DISHLOAD_THROW_UNLESS(!seeds.empty(), "SegmentFromSupport: no object on the plane: none of "
                                            << cloud.size() << " points is more than " << config.min_height
                                            << " m above it"
                                            << (config.max_height > 0 ? " and below max_height" : ""));
  if (config.footprint_margin < 0) {
    out.object_indices = seeds;
    out.object = Select(cloud, out.object_indices);
    return out;
  }
  // The plane's frame P: origin -d n (the foot of the cloud frame's origin), axes e1, e2 in the plane.
  Eigen::Vector3d e1, e2;
  const auto in_plane = [&](const Eigen::Vector3d& p) { return Eigen::Vector2d(e1.dot(p), e2.dot(p)); };
  std::vector<std::vector<Eigen::Vector2d>> hulls;
  const auto in_footprint = [&](const Eigen::Vector2d& q) {
    for (const std::vector<Eigen::Vector2d>& hull : hulls) {
      if (InDilatedHull(hull, q, config.footprint_margin)) return true;
    }
    return false;
  };
  // Three passes: the footprint from RANSAC's plane; then twice the plane refitted (least squares) to its
  // inliers (within distance_threshold) outside the footprint (the object's low parts, a plate's floor,
  // bias and tilt RANSAC's refit by mm), and the seeds and the footprint again from the refitted plane.
  for (int pass = 0; pass < 3; ++pass) {
    if (pass >= 1) {
      std::vector<int> table;
      for (int i = 0; i < cloud.size(); ++i) {
        if (std::abs(h[i]) <= config.distance_threshold && !in_footprint(in_plane(cloud.points[i]))) {
          table.push_back(i);
        }
      }
      if (static_cast<int>(table.size()) < config.min_inliers) break;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int i : table) mean += cloud.points[i];
      mean /= static_cast<double>(table.size());
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (int i : table) cov += (cloud.points[i] - mean) * (cloud.points[i] - mean).transpose();
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
      Eigen::Vector3d n2 = eig.eigenvectors().col(0);
      if (n2.dot(config.up) < 0) n2 = -n2;
      out.n = n2;
      out.d = -n2.dot(mean);
      seeds.clear();
      for (int i = 0; i < cloud.size(); ++i) {
        h[i] = out.n.dot(cloud.points[i]) + out.d;
        if (h[i] > config.min_height && (config.max_height <= 0 || h[i] < config.max_height)) seeds.push_back(i);
      }
      if (seeds.empty()) break;  // keep the first pass's footprint
    }
    e1 = out.n.unitOrthogonal();
    e2 = out.n.cross(e1);
    // The counted seeds (enough seed neighbours), then their clusters (single linkage within
    // footprint_cluster_distance), one hull per cluster: the table between two separate parts stays table.
    std::vector<std::vector<Eigen::Vector2d>> new_hulls;
    PointCloud seed_cloud = Select(cloud, seeds);
    seed_cloud.normals.clear();
    const PclCloud::Ptr pcl_seeds = ToPcl(seed_cloud);
    pcl::KdTreeFLANN<pcl::PointXYZ> tree;
    tree.setInputCloud(pcl_seeds);
    std::vector<int> nn;
    std::vector<float> nn_d2;
    std::vector<char> counted(seeds.size(), 0);
    for (size_t k = 0; k < seeds.size(); ++k) {
      const int count = tree.radiusSearch(pcl_seeds->points[k], static_cast<float>(config.footprint_radius), nn,
                                          nn_d2, config.footprint_min_neighbors + 1);
      counted[k] = count >= config.footprint_min_neighbors + 1;
    }
    std::vector<char> visited(seeds.size(), 0);
    for (size_t k0 = 0; k0 < seeds.size(); ++k0) {
      if (!counted[k0] || visited[k0]) continue;
      std::vector<Eigen::Vector2d> cluster;
      std::vector<int> queue{static_cast<int>(k0)};
      visited[k0] = 1;
      while (!queue.empty()) {
        const int k = queue.back();
        queue.pop_back();
        cluster.push_back(in_plane(cloud.points[seeds[k]]));
        tree.radiusSearch(pcl_seeds->points[k], static_cast<float>(config.footprint_cluster_distance), nn, nn_d2);
        for (int j : nn) {
          if (counted[j] && !visited[j]) {
            visited[j] = 1;
            queue.push_back(j);
          }
        }
      }
      new_hulls.push_back(ConvexHull2d(std::move(cluster)));
    }
    if (pass == 0) {
      DISHLOAD_THROW_UNLESS(!new_hulls.empty(),
                            "SegmentFromSupport: no object footprint: none of the "
                                << seeds.size() << " points more than " << config.min_height
                                << " m above the plane has " << config.footprint_min_neighbors << " others within "
                                << config.footprint_radius << " m");
    } else if (new_hulls.empty()) {
      break;
    }
    hulls = std::move(new_hulls);
    out.footprint_hulls.clear();
    const Eigen::Vector3d p_origin = -out.d * out.n;
    for (const std::vector<Eigen::Vector2d>& hull : hulls) {
      out.footprint_hulls.emplace_back();
      for (const Eigen::Vector2d& q : hull) out.footprint_hulls.back().push_back(p_origin + q.x() * e1 + q.y() * e2);
    }
  }
  // A low point in the footprint must also lie on a raised patch: the mean height of the cloud's points
  // within footprint_radius of it above footprint_min_mean_height (the table seen under an overhang, e.g. a
  // bowl's rim, is inside the footprint but its local mean is ~0).
  pcl::KdTreeFLANN<pcl::PointXYZ> all_tree;
  const PclCloud::Ptr pcl_all = ToPcl(cloud);
  all_tree.setInputCloud(pcl_all);
  std::vector<int> nn;
  std::vector<float> nn_d2;
  for (int i = 0; i < cloud.size(); ++i) {
    if (h[i] < -config.footprint_below || (config.max_height > 0 && h[i] >= config.max_height)) continue;
    if (!in_footprint(in_plane(cloud.points[i]))) continue;
    if (h[i] <= config.min_height) {
      all_tree.radiusSearch(pcl_all->points[i], static_cast<float>(config.footprint_radius), nn, nn_d2);
      double sum = 0;
      for (int j : nn) sum += h[j];
      if (nn.empty() || !(sum / static_cast<double>(nn.size()) > config.footprint_min_mean_height)) continue;
      out.footprint_indices.push_back(i);
    }
    out.object_indices.push_back(i);
  }
  out.object = Select(cloud, out.object_indices);
  return out;
}

}  // namespace dishload
