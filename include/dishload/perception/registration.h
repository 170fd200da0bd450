#pragma once
/// @file
/// Registration of several range views into one cloud in the world W, seeded by the kinematic (believed)
/// sensor poses; segmentation of an object from its support surface by a RANSAC plane fit; and a pose
/// perturbation helper that simulates kinematic error for tests and tools. PCL (ICP, GICP, statistical
/// outlier removal, SACSegmentation) stays inside src/perception/registration.cpp.
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dishload/core/random.h"
#include "dishload/geometry/point_cloud.h"

namespace dishload {

// ---------------------------------------------------------------------------------------------------------
/// @name View registration
/// @{

enum class RegistrationMethod {
  kIcp,   ///< point-to-point ICP (pcl::IterativeClosestPoint)
  kGicp,  ///< generalized ICP, plane-to-plane (pcl::GeneralizedIterativeClosestPoint)
};

/// Statistical outlier removal (pcl::StatisticalOutlierRemoval): a point whose mean distance to its k
/// nearest neighbours exceeds mean + std_multiplier * stddev of that statistic over the cloud is dropped.
struct OutlierRemovalConfig {
  bool enabled = true;
  int k = 16;                   ///< neighbours (>= 1)
  double std_multiplier = 2.0;  ///< (> 0)
};

struct RegistrationConfig {
  /// kGicp for scenes dominated by one plane (an object on a table): point-to-point ICP slides along it
  /// (tests/perception/test_registration.cpp measures both).
  RegistrationMethod method = RegistrationMethod::kIcp;
  /// Coarse to fine: `stages` ICP runs, the correspondence distance going geometrically from
  /// max_correspondence_distance to final_correspondence_distance (m, 0 < final <= max). The first must
  /// cover the kinematic error at the scene (a few cm plus angle error times range).
  double max_correspondence_distance = 0.15;
  double final_correspondence_distance = 0.01;
  int stages = 4;             ///< (>= 1)
  int max_iterations = 50;    ///< per stage (>= 1)
  double voxel_size = 0.005;  ///< m (> 0): views and the model are downsampled to it for ICP and the merge
  OutlierRemovalConfig outlier_removal{};
};

struct RegistrationResult {
  /// Refined sensor poses X_WS_k, one per view. View 0 is the anchor: its initial pose is kept.
  std::vector<Eigen::Isometry3d> X_WS;
  /// All views (outliers removed) in W by the refined poses, voxel-downsampled to config.voxel_size.
  PointCloud merged_W;
  /// Per view: PCL's getFitnessScore (mean squared distance, m^2, from the aligned view's points to the
  /// model, over pairs within final_correspondence_distance) of the last stage; 0 for view 0.
  std::vector<double> fitness;
  std::vector<bool> converged;     ///< per view: PCL's hasConverged of the last stage; true for view 0
  std::vector<int> num_outliers;   ///< per view: points dropped by the outlier removal
};

/// Registers `views_S` (view k's points in its own sensor frame S_k, finite, non-empty) given the initial
/// (believed, e.g. kinematic) poses X_WS_init[k]. Sequential: view 0 is the anchor and forms the model;
/// each following view k, placed in W by X_WS_init[k], is aligned against the model of every view already
/// registered (voxel-downsampled), and then added to it. The refined pose is X_WS_k = T X_WS_init[k], T the
/// correction ICP finds in W. Deterministic. Throws InvalidInput for no views, a size mismatch between
/// views and poses, an empty view, a non-finite point, a non-rigid or non-finite pose, a bad config, or a
/// view that outlier removal or downsampling leaves with fewer than 3 points.
RegistrationResult RegisterViews(const std::vector<PointCloud>& views_S,
                                 const std::vector<Eigen::Isometry3d>& X_WS_init,
                                 const RegistrationConfig& config = {});

/// Statistical outlier removal of `cloud` (points finite) per `config` (enabled is ignored). Returns the
/// kept points (normals kept with them) in input order; if `removed` is not null it receives the indices
/// of the dropped points, ascending. Throws InvalidInput for a bad config or a non-finite point.
PointCloud RemoveStatisticalOutliers(const PointCloud& cloud, const OutlierRemovalConfig& config,
                                     std::vector<int>* removed = nullptr);

/// A pose with simulated error: translation offset drawn from N(0, translation_sigma^2 I) (m), and a
/// rotation by an angle drawn from N(0, angle_sigma^2) (radians) about a uniform random axis, applied in
/// W about the frame's origin: X' = (p + dp, R_delta R). Sigmas >= 0 and finite, else InvalidInput.
Eigen::Isometry3d PerturbPose(const Eigen::Isometry3d& X, double translation_sigma, double angle_sigma,
                              Pcg32* rng);

/// @}
// ---------------------------------------------------------------------------------------------------------
/// @name Segmentation from the support surface
/// @{

struct SupportSegmentationConfig {
  double distance_threshold = 0.01;  ///< m (> 0): RANSAC inlier distance to the plane
  int max_iterations = 1000;         ///< RANSAC iterations (>= 1)
  int min_inliers = 50;              ///< fewer plane inliers than this: no plane (error)
  /// The plane's normal n is oriented so that n . up >= 0; h(p) = n . p + d is a point's height above it.
  /// Every point with h > min_height (m, > distance_threshold recommended; 3 sigma of the sensor's noise)
  /// and, if max_height > 0, h < max_height is object (a "seed").
  Eigen::Vector3d up{Eigen::Vector3d::UnitZ()};
  double min_height = 0.015;
  double max_height = 0.0;
  /// Footprint rule (on when footprint_margin >= 0): the seeds that have at least footprint_min_neighbors
  /// other seeds within footprint_radius (m, > 0; isolated noise above the table does not count) are
  /// clustered (single linkage, footprint_cluster_distance m, > 0); the object's footprint is the union of
  /// the clusters' 2D convex hulls of their projections onto the plane, dilated by footprint_margin (m).
  /// With the footprint, the plane (n, d) is refitted (twice, least squares) to its inliers outside it
  /// (the object's low parts bias RANSAC's plane), and the heights below are measured from that plane.
  /// A point whose projection lies in the footprint, with -footprint_below <= h (m, >= 0; about 2 sigma)
  /// (and h < max_height if set) and, if h <= min_height, whose neighbours within footprint_radius have a
  /// mean height above footprint_min_mean_height (m; half a plate floor's 6 mm by default) is object,
  /// however close to the plane: the noise of one point hides a 6 mm floor, the mean of ~20 does not, and
  /// the table seen inside the footprint (under a bowl's overhanging rim) has a mean height of ~0.
  /// Points outside the footprint are not object, seeds included (isolated noise). The table between the
  /// clusters stays table, but a concave part's hull takes the visible table in its concavity (e.g. between
  /// a mug's handle and body, a few points). footprint_margin < 0: the height rule alone.
  double footprint_margin = 0.005;
  double footprint_below = 0.005;
  double footprint_radius = 0.012;
  int footprint_min_neighbors = 4;  ///< >= 0
  double footprint_cluster_distance = 0.02;
  double footprint_min_mean_height = 0.003;
};

struct SupportSegmentation {
  Eigen::Vector3d n{Eigen::Vector3d::UnitZ()};  ///< unit plane normal in the cloud's frame, n . up >= 0
  double d{0.0};                                 ///< plane: n . p + d = 0
  std::vector<int> plane_inliers;                ///< RANSAC's inliers: indices into the input, ascending
  PointCloud object;                             ///< the object's points (normals kept), input order
  std::vector<int> object_indices;               ///< their indices into the input, ascending
  std::vector<int> footprint_indices;            ///< those with h <= min_height (footprint rule), ascending
  /// The footprint: one convex hull per cluster (before the dilation), counter-clockwise about n, its
  /// vertices points of the plane in the cloud's frame; empty when the rule is off.
  std::vector<std::vector<Eigen::Vector3d>> footprint_hulls;
};

/// Fits the dominant plane of `cloud` (finite points, >= 3; any frame, results in the same frame) by RANSAC
/// (pcl::SACSegmentation, fixed seed, so deterministic) and returns the object on it: the points above it
/// and, with the footprint rule, the low points within the object's footprint. Throws InvalidInput for a
/// bad config, a non-finite point or too few points, when no plane with min_inliers inliers is found, when
/// no point is higher than min_height above it, and (footprint rule) when no seed has enough neighbours.
SupportSegmentation SegmentFromSupport(const PointCloud& cloud, const SupportSegmentationConfig& config = {});

/// @}

}  // namespace dishload
