#pragma once
// Shared by kinematics.cpp and ik.cpp: one forward pass that keeps the joint frames, and the Jacobian
// assembled from it, so that IK does not repeat the pass per quantity.

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dishload/robot/robot_model.h"

namespace dishload::internal {

struct KinematicsCache {
  std::vector<Eigen::Isometry3d> X_WL;  // per link
  std::vector<Eigen::Vector3d> a_W;     // per joint: unit axis in W
  std::vector<Eigen::Vector3d> p_WJ;    // per joint: joint frame origin in W
};

/// q must already be checked.
void CalcKinematics(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                    const Eigen::Isometry3d& X_WB, KinematicsCache* cache);

/// J (6 x nq, angular rows first) of the point p_WQ moving with the last link of `path` (joint indices,
/// from JointPath()).
void CalcJacobianFromCache(const RobotModel& model, const KinematicsCache& cache, const std::vector<int>& path,
                           const Eigen::Vector3d& p_WQ, Eigen::MatrixXd* J);

}  // namespace dishload::internal
