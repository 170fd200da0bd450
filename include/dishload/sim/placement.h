#pragma once
/// @file
/// The placement validator of the paper's section IV.B: release the object slightly above a placing point
/// at an orientation, simulate it against the container until it rests (or leaves, or time runs out), and
/// accept the placement when the rigid motion from start to rest is small.
///
/// Geometry of a candidate: the object's mesh is rotated by R_WM; its lowest point is put `clearance` above
/// the placing point p_WX and the centre of its horizontal footprint (the box of the rotated vertices
/// projected on the plane orthogonal to `up`) straight above p_WX. That start pose is S0 = X_WM0.
///
/// Deviation (the paper's weighted norm of R_s - I, with S_n = R_s S0): with R_rel = R_n R_0^T the
/// rotation and dp the displacement of the centre of mass,
///   D = sqrt( (|R_rel - I|_F / (2 sqrt(2) sin(rotation_tolerance / 2)))^2 + (|dp| / translation_tolerance)^2 )
/// i.e. weights w_R = 1 / (8 sin^2(rotation_tolerance / 2)) and w_t = 1 / translation_tolerance^2 on the
/// rotation and translation parts, and threshold T_s = 1: a pure rotation of rotation_tolerance, or a pure
/// displacement of translation_tolerance, sits exactly on the threshold. The displacement is measured at
/// the centre of mass so that D does not depend on where W's origin is.

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dishload/geometry/cloud_tree.h"
#include "dishload/geometry/mesh_tree.h"
#include "dishload/sim/environment.h"
#include "dishload/sim/rigid_body.h"
#include "dishload/sim/world.h"

namespace dishload {

struct ValidatorConfig {
  Eigen::Vector3d up{Eigen::Vector3d::UnitZ()};  ///< unit vertical of W (opposite to gravity)
  double clearance = 0.005;            ///< m between the placing point and the object's lowest point at release
  double rest_speed = 0.005;           ///< m/s: the fastest point of the body (|v| + |w| r) below this ...
  double rest_energy_delta = 1e-6;     ///< J: ... and |E(t_n) - E(t_n-1)| below this (the paper's delta) ...
  double rest_window = 0.2;            ///< s: ... at every step for this long means "at rest"
  double max_time = 3.0;               ///< s of simulated time before giving up
  double max_travel = 0.10;            ///< m: the centre of mass farther than this from its start ends the run
  double rotation_tolerance = 15.0 * M_PI / 180.0;  ///< rad, see the deviation above
  double translation_tolerance = 0.03;               ///< m, see the deviation above
  /// m: a start pose that penetrates the container deeper than this is kBlocked without simulating (the
  /// arm would have to push the object through the wires to get it there).
  double max_start_penetration = 0.001;
  /// m: when finite, a body that comes to rest (deviation below 1) with a mesh vertex outside the
  /// container's horizontal bounding box (the extent of its cloud points or mesh vertices orthogonal to
  /// `up`) grown by this margin is kOutside: it hangs over the rack's walls, where the tub walls or the door
  /// would hit it (for example a bowl balanced on a wall's top wire). Infinity (the default) disables it.
  double containment_margin = std::numeric_limits<double>::infinity();
};

enum class PlacementReason {
  kStable,       ///< came to rest with deviation below 1: valid
  kDeviated,     ///< came to rest, but too far from the start pose
  kLeft,         ///< moved farther than max_travel from the placing point
  kTimeout,      ///< not at rest within max_time
  kDiverged,     ///< the simulation produced a non-finite state or an energy blow-up
  kBlocked,      ///< the object already cuts into the container at its start pose: it cannot be put there
  kOutside,      ///< came to rest within the deviation threshold but sticking out of the container's horizontal
                 ///< bounding box by more than containment_margin
};

/// Human-readable name of a reason ("stable", "deviated", ...).
const char* ToString(PlacementReason reason);

struct PlacementResult {
  bool valid{false};
  PlacementReason reason{PlacementReason::kTimeout};
  Eigen::Isometry3d X_WM_start{Eigen::Isometry3d::Identity()};  ///< S0, mesh frame in W
  Eigen::Isometry3d X_WM_final{Eigen::Isometry3d::Identity()};  ///< S_n
  double deviation{0.0};            ///< D above (1 is the threshold)
  double rotation_angle{0.0};       ///< rad, angle of R_rel
  double translation{0.0};          ///< m, |dp|
  int steps{0};
  double sim_time{0.0};             ///< s
  double max_penetration{0.0};      ///< m, largest over the run
};

/// The object to place: shape (shared), material.
struct PlacementObject {
  std::shared_ptr<const RigidShape> shape;
  PhysicalMaterial material;
};

/// Validates placements against one container. Thread-safe: each call runs its own World.
class PlacementValidator {
 public:
  /// @param container_W  hierarchy over the container's cloud, world frame (shared, immutable).
  PlacementValidator(std::shared_ptr<const StaticCloud> container_W, const PhysicalMaterial& container_material,
                     const SimConfig& sim = {}, const ValidatorConfig& config = {});
  /// The same against a container mesh (vertices in W).
  PlacementValidator(std::shared_ptr<const MeshTree> container_W, const PhysicalMaterial& container_material,
                     const SimConfig& sim = {}, const ValidatorConfig& config = {});

  /// The start pose S0 for a placing point p_WX and orientation R_WM (see the file comment).
  Eigen::Isometry3d StartPose(const RigidShape& shape, const Eigen::Vector3d& p_WX, const Eigen::Matrix3d& R_WM) const;

  /// Simulates one candidate. Throws InvalidInput for a NaN point or a non-rotation R_WM.
  PlacementResult Validate(const PlacementObject& object, const Eigen::Vector3d& p_WX,
                           const Eigen::Matrix3d& R_WM) const;

  /// Deepest penetration (m, >= 0) of the object at its start pose S0 into the container, by exactly the
  /// contact query Validate's first step runs (the same World setup and margin, StepReport::max_penetration
  /// of step 0) but without the step's reduction, solves and integration: one contact query, about a
  /// step's cost. So StartPenetration(...) > config().max_start_penetration exactly when Validate returns
  /// kBlocked (bit for bit; tests/sim/test_placement.cpp checks it on random candidates). Throws
  /// InvalidInput for a null shape, a NaN point or a non-rotation R_WM (as Validate), and where the contact
  /// query itself throws (a cloud tree deeper than 128 levels), which Validate reports as kDiverged.
  double StartPenetration(const PlacementObject& object, const Eigen::Vector3d& p_WX,
                          const Eigen::Matrix3d& R_WM) const;
  /// StartPenetration(...) > config().max_start_penetration: Validate would return kBlocked without
  /// simulating. The cheap feasibility check ahead of the classifier (training_data.h, CandidateSet).
  bool IsBlocked(const PlacementObject& object, const Eigen::Vector3d& p_WX, const Eigen::Matrix3d& R_WM) const;

  /// Many candidates in parallel with OpenMP (`threads` <= 0: all). Results are in input order and do not
  /// depend on the thread count.
  std::vector<PlacementResult> ValidateMany(const PlacementObject& object, const std::vector<Eigen::Vector3d>& p_WX,
                                            const std::vector<Eigen::Matrix3d>& R_WM, int threads = 0) const;

  const SimConfig& sim_config() const { return sim_; }
  const ValidatorConfig& config() const { return config_; }

 private:
  std::shared_ptr<const StaticCloud> cloud_;
  std::shared_ptr<const MeshTree> mesh_;
  PhysicalMaterial material_;
  SimConfig sim_;
  ValidatorConfig config_;
  Eigen::Vector2d box_lo_H_{Eigen::Vector2d::Zero()}, box_hi_H_{Eigen::Vector2d::Zero()};  ///< container, (e1, e2)
  void ComputeHorizontalBox(const std::vector<Eigen::Vector3d>& p_W);
};

/// The paper's four orientations: R_base followed by rotations of 0, 45, 90 and 135 degrees about `up`
/// (R = R_up(yaw) R_base).
std::vector<Eigen::Matrix3d> DefaultOrientations(const Eigen::Matrix3d& R_base,
                                                 const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

}  // namespace dishload
