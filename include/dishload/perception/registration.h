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
  /// The plane's normal n is oriented so that n . up >= 0; the object is every point with
  /// n . p + d > min_height (m, > distance_threshold recommended) and, if max_height > 0, < max_height.
  Eigen::Vector3d up{Eigen::Vector3d::UnitZ()};
  double min_height = 0.015;
  double max_height = 0.0;
};

struct SupportSegmentation {
  Eigen::Vector3d n{Eigen::Vector3d::UnitZ()};  ///< unit plane normal in the cloud's frame, n . up >= 0
  double d{0.0};                                 ///< plane: n . p + d = 0
  std::vector<int> plane_inliers;                ///< indices into the input, ascending
  PointCloud object;                             ///< points above the plane (normals kept), input order
  std::vector<int> object_indices;               ///< their indices into the input, ascending
};

/// Fits the dominant plane of `cloud` (finite points, >= 3) by RANSAC (pcl::SACSegmentation, fixed seed,
/// so deterministic) and returns the points above it. Throws InvalidInput for a bad config, a non-finite
/// point or too few points, and when no plane with min_inliers inliers is found.
SupportSegmentation SegmentFromSupport(const PointCloud& cloud, const SupportSegmentationConfig& config = {});

/// @}

}  // namespace dishload
