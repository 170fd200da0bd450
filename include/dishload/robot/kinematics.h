#pragma once
/// @file
/// Forward kinematics and geometric Jacobians of a RobotModel.
///
/// World W: the root link frame B moved by the base pose X_WB (identity by default, then W = B).
/// Spatial velocities and Jacobian rows are ordered angular first, then translational (drake's order):
/// V_WQ = [w_WL; v_WQ] = J_WQ * qdot, both expressed in W.
/// Every function checks q (size num_positions(), finite) and the link name, and throws InvalidInput
/// naming the model's source and the offending value.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dishload/robot/robot_model.h"

namespace dishload {

/// Poses X_WL of every link, indexed like model.links().
std::vector<Eigen::Isometry3d> CalcLinkPoses(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                                             const Eigen::Isometry3d& X_WB = Eigen::Isometry3d::Identity());

/// Pose X_WL of one link, by index or by name.
Eigen::Isometry3d CalcLinkPose(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q, int link,
                               const Eigen::Isometry3d& X_WB = Eigen::Isometry3d::Identity());
Eigen::Isometry3d CalcLinkPose(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                               const std::string& link,
                               const Eigen::Isometry3d& X_WB = Eigen::Isometry3d::Identity());

/// Geometric Jacobian J_WQ (6 x num_positions()) of the frame of link L shifted to the point Q, given as
/// p_LQ in L (the link origin by default). Column i is the spatial velocity of that frame per unit qdot_i;
/// a mimic joint contributes to its source column times its multiplier. Columns of joints not between the
/// root and L are zero.
Eigen::MatrixXd CalcJacobian(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q, int link,
                             const Eigen::Vector3d& p_LQ = Eigen::Vector3d::Zero(),
                             const Eigen::Isometry3d& X_WB = Eigen::Isometry3d::Identity());
Eigen::MatrixXd CalcJacobian(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                             const std::string& link, const Eigen::Vector3d& p_LQ = Eigen::Vector3d::Zero(),
                             const Eigen::Isometry3d& X_WB = Eigen::Isometry3d::Identity());

/// The collision shapes of every link posed in W: for link index l and shape k, X_WS = X_WL * X_LS.
/// Returned as one list per link, indexed like model.links().
std::vector<std::vector<Eigen::Isometry3d>> CalcCollisionPoses(
    const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
    const Eigen::Isometry3d& X_WB = Eigen::Isometry3d::Identity());

/// Rotation error as a rotation vector: log(R_AB) (axis times angle, angle in [0, pi]).
Eigen::Vector3d RotationLog(const Eigen::Matrix3d& R_AB);

}  // namespace dishload
