#pragma once
/// @file
/// Synthetic range images: a RangeSensor (sensor_config.h gives its model) ray casts a scene of posed
/// meshes through their OBB trees from the sensor's optical frame S (z forward, x right, y down), adds its
/// seeded noise and flying pixels, and back-projects the result into an organised cloud in the world W.
/// The sensor pose X_WS comes directly or from forward kinematics of a robot configuration; several views
/// (poses, configurations, or turntable angles) give one scan each.
///
/// No return. A pixel whose ray hits nothing within [min_range, max_range] (Euclidean distance along the
/// ray, before noise), or whose noisy depth is not positive, has depth NaN and point (NaN, NaN, NaN). A scan
/// in which no pixel returns is not an error: it is the documented empty result (num_valid == 0, every
/// depth NaN); callers that need points check num_valid.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dishload/geometry/mesh_tree.h"
#include "dishload/geometry/point_cloud.h"
#include "dishload/robot/robot_model.h"
#include "dishload/sensor/sensor_config.h"

namespace dishload {

/// One mesh of the scene: its OBB tree (shared, never null) and its pose X_WM in the world.
struct SceneMesh {
  std::shared_ptr<const MeshTree> tree;
  Eigen::Isometry3d X_WM = Eigen::Isometry3d::Identity();
};

/// Pinhole intrinsics in pixels (see sensor_config.h): pixel centres at u + 0.5, v + 0.5. For a swept laser
/// line (RangeSensorKind::kLaserLine) fx and cx hold along each line; fy and cy do not apply.
struct PinholeIntrinsics {
  int width{0}, height{0};
  double fx{0}, fy{0}, cx{0}, cy{0};
};

/// One view.
struct RangeScan {
  int width{0}, height{0};
  /// width * height depths along S's z axis in metres, row-major (index v * width + u); NaN: no return.
  std::vector<double> depth;
  /// The organised cloud in W: width * height points, same order as `depth`, NaN where there is no return.
  PointCloud cloud_W;
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();  ///< the true sensor pose of this view
  int num_valid{0};                                         ///< pixels with a return

  double depth_at(int u, int v) const { return depth[static_cast<std::size_t>(v) * width + u]; }
  /// The returned points only (num_valid of them, in pixel order), in W.
  PointCloud CalcValidCloud() const;
};

class RangeSensor {
 public:
  /// Validates the config (ValidateRangeSensorConfig: throws InvalidInput).
  explicit RangeSensor(const RangeSensorConfig& config);

  const RangeSensorConfig& config() const { return config_; }
  const PinholeIntrinsics& intrinsics() const { return intrinsics_; }

  /// Direction d_S of pixel (u, v) in S, scaled so that its z component is 1 (depth = ray parameter); pinhole
  /// or swept line as sensor_config.h describes.
  Eigen::Vector3d CalcPixelRay(int u, int v) const;

  /// The inverse of CalcPixelRay: the pixel (u, v) whose ray passes through p_SQ (a point in S). False when
  /// the point is not in front of the sensor (z <= 0) or falls outside the image.
  bool ProjectToPixel(const Eigen::Vector3d& p_SQ, int* u, int* v) const;

  /// Ray casts `scene` from X_WS. `view` selects the noise stream (see sensor_config.h), so repeated views
  /// of one scan sequence have independent noise. `num_threads` OpenMP threads over rows (0: the OpenMP
  /// default); the result is identical for every thread count. Throws InvalidInput for a null tree or a
  /// non-finite or non-rigid pose.
  RangeScan Scan(const std::vector<SceneMesh>& scene, const Eigen::Isometry3d& X_WS, int view = 0,
                 int num_threads = 0) const;

  /// One scan per pose, view k with noise stream k.
  std::vector<RangeScan> ScanViews(const std::vector<SceneMesh>& scene, const std::vector<Eigen::Isometry3d>& X_WS,
                                   int num_threads = 0) const;

 private:
  RangeSensorConfig config_;
  PinholeIntrinsics intrinsics_;
};

/// The sensor pose X_WS of link `sensor_link` (for example "camera_depth_optical_frame", whose frame must
/// be the optical frame) by forward kinematics of q, with the robot base at X_WB. Throws InvalidInput
/// naming the link and the model's links when there is no such link, or for a bad q.
Eigen::Isometry3d CalcSensorPose(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const std::string& sensor_link,
                                 const Eigen::Isometry3d& X_WB = Eigen::Isometry3d::Identity());

/// CalcSensorPose for each configuration in `q`.
std::vector<Eigen::Isometry3d> CalcSensorPoses(const RobotModel& model, const std::vector<Eigen::VectorXd>& q,
                                               const std::string& sensor_link,
                                               const Eigen::Isometry3d& X_WB = Eigen::Isometry3d::Identity());

/// Turntable views: X_WS_k = T(p_WC) Rz(theta_k) T(-p_WC) X_WS0, the sensor swung by theta_k (radians)
/// about the vertical axis (W's z) through p_WC. Scanning these is the same as turning the scene by
/// -theta_k on a turntable and keeping the sensor still, except that every cloud stays in the scene's W.
std::vector<Eigen::Isometry3d> CalcTurntablePoses(const Eigen::Isometry3d& X_WS0, const Eigen::Vector3d& p_WC,
                                                  const std::vector<double>& theta);

/// A sensor pose looking from p_WS at p_WT: z along the view direction, x = (-z_W) x z normalised
/// (horizontal, to the right), y = z x x (as far down as possible). When the view is (within 1e-9 of)
/// vertical, x is W's x axis instead. Throws InvalidInput if the points coincide or are not finite.
Eigen::Isometry3d CalcLookAtPose(const Eigen::Vector3d& p_WS, const Eigen::Vector3d& p_WT);

}  // namespace dishload
