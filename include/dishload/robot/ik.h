#pragma once
/// @file
/// Damped-least-squares (Levenberg-Marquardt) inverse kinematics for the pose of one link frame.
///
/// Each iteration takes dq = J^T (J J^T + lambda^2 I)^-1 e (the damped least-squares step, equal to
/// (J^T J + lambda^2 I)^-1 J^T e), J and e weighted, for the 6-vector error
/// e = [w_R * log(R_WT * R_WQ^T); w_p * (p_WT - p_WQ)] (or the position rows alone), adapting lambda
/// (halved after a step that lowers |e|, multiplied by 4 and the step rejected otherwise). Joint limits are
/// respected by clamping, and joints clamped at a limit that the step pushes further out are frozen and the
/// step re-solved without them. On a redundant chain a null-space term pulls the joints towards the middle
/// of their ranges. An attempt that stalls is restarted from a random configuration within the limits,
/// drawn from Pcg32(seed): the result is a function of (model, target, seed, options) only.

#include <cstdint>
#include <limits>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dishload/robot/robot_model.h"

namespace dishload {

struct IkOptions {
  /// Point Q on the link whose frame is driven to the target, in the link frame L.
  Eigen::Vector3d p_LQ = Eigen::Vector3d::Zero();
  /// Base pose of the robot (see kinematics.h).
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  /// Ignore the target orientation.
  bool position_only = false;
  /// Weights of the position error (per m) and of the orientation error (per rad) in the merit |e|.
  double position_weight = 1.0;
  double orientation_weight = 0.3;
  /// Success when both errors are within these (m, rad). The angle is ignored when position_only.
  double position_tolerance = 1e-5;
  double angle_tolerance = 1e-4;
  /// Initial and smallest damping lambda (in units of the weighted error).
  double initial_damping = 1e-2;
  double min_damping = 1e-6;
  /// Largest joint step per iteration (infinity norm, rad or m).
  double max_step = 0.4;
  /// Gain of the null-space pull towards mid-range (0 disables it).
  double null_space_gain = 0.2;
  /// Iterations per attempt, and attempts after the first (random restarts).
  int max_iterations = 150;
  int max_restarts = 100;
  /// Seed of the restart configurations.
  std::uint64_t seed = 1;
};

struct IkResult {
  bool success = false;
  /// Best configuration found (within the joint limits), num_positions() entries.
  Eigen::VectorXd q{};
  /// |p_WT - p_WQ| in m and the rotation angle between the target and the achieved frame in rad, for q.
  double position_error = std::numeric_limits<double>::infinity();
  double angle_error = std::numeric_limits<double>::infinity();
  /// Iterations over all attempts, and random restarts used (0 when the first attempt succeeded).
  int iterations = 0;
  int restarts = 0;
};

/// Solves for q such that the frame of link `link`, shifted to Q, has pose X_WT; starts from `q_seed`
/// (clamped into the limits). Joints that do not move the link keep their seed values.
/// Throws InvalidInput for an unknown link, a wrong-sized or non-finite seed, a non-finite target or bad
/// options; an unreachable target is not an error (success = false, best q returned).
IkResult SolveIk(const RobotModel& model, const std::string& link, const Eigen::Isometry3d& X_WT,
                 const Eigen::Ref<const Eigen::VectorXd>& q_seed, const IkOptions& options = {});

}  // namespace dishload
