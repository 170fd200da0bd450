#include "dishload/robot/kinematics.h"

#include <cmath>

#include "dishload/core/error.h"
#include "robot/kinematics_internal.h"

namespace dishload {
namespace internal {

void CalcKinematics(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                    const Eigen::Isometry3d& X_WB, KinematicsCache* cache) {
  cache->X_WL.resize(static_cast<std::size_t>(model.num_links()));
  cache->a_W.resize(static_cast<std::size_t>(model.num_joints()));
  cache->p_WJ.resize(static_cast<std::size_t>(model.num_joints()));
  cache->X_WL[0] = X_WB;
  const std::vector<Joint>& joints = model.joints();
  for (int j = 0; j < model.num_joints(); ++j) {
    const Joint& joint = joints[static_cast<std::size_t>(j)];
    const Eigen::Isometry3d X_WJ = cache->X_WL[static_cast<std::size_t>(joint.parent_link)] * joint.X_PJ;
    cache->a_W[static_cast<std::size_t>(j)] = X_WJ.linear() * joint.axis_J;
    cache->p_WJ[static_cast<std::size_t>(j)] = X_WJ.translation();
    Eigen::Isometry3d X_WC = X_WJ;
    const double value = model.JointValue(j, q);
    switch (joint.type) {
      case JointType::kFixed: break;
      case JointType::kRevolute:
      case JointType::kContinuous: X_WC.linear() = X_WJ.linear() * Eigen::AngleAxisd(value, joint.axis_J).toRotationMatrix(); break;
      case JointType::kPrismatic: X_WC.translation() += cache->a_W[static_cast<std::size_t>(j)] * value; break;
    }
    cache->X_WL[static_cast<std::size_t>(joint.child_link)] = X_WC;
  }
}

void CalcJacobianFromCache(const RobotModel& model, const KinematicsCache& cache, const std::vector<int>& path,
                           const Eigen::Vector3d& p_WQ, Eigen::MatrixXd* J) {
  J->setZero(6, model.num_positions());
  for (int j : path) {
    const Joint& joint = model.joints()[static_cast<std::size_t>(j)];
    int column = joint.q_index;
    double rate = 1.0;  // d(joint value) / d(q[column])
    if (joint.is_mimic()) {
      column = joint.mimic_q_index;
      rate = joint.mimic_multiplier;
    }
    if (column < 0) continue;
    const Eigen::Vector3d& a_W = cache.a_W[static_cast<std::size_t>(j)];
    if (joint.type == JointType::kPrismatic) {
      J->block<3, 1>(3, column) += rate * a_W;
    } else {
      J->block<3, 1>(0, column) += rate * a_W;
      J->block<3, 1>(3, column) += rate * a_W.cross(p_WQ - cache.p_WJ[static_cast<std::size_t>(j)]);
    }
  }
}

}  // namespace internal

std::vector<Eigen::Isometry3d> CalcLinkPoses(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                                             const Eigen::Isometry3d& X_WB) {
  model.CheckConfiguration(q);
  internal::KinematicsCache cache;
  internal::CalcKinematics(model, q, X_WB, &cache);
  return cache.X_WL;
}

Eigen::Isometry3d CalcLinkPose(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q, int link,
                               const Eigen::Isometry3d& X_WB) {
  DISHLOAD_THROW_UNLESS(link >= 0 && link < model.num_links(), model.source() << ": link index " << link
                                                                              << " out of range [0, "
                                                                              << model.num_links() << ")");
  model.CheckConfiguration(q);
  // Walk the path only.
  Eigen::Isometry3d X_WL = X_WB;
  for (int j : model.JointPath(link)) {
    const Joint& joint = model.joints()[static_cast<std::size_t>(j)];
    X_WL = X_WL * joint.X_PJ;
    const double value = model.JointValue(j, q);
    switch (joint.type) {
      case JointType::kFixed: break;
      case JointType::kRevolute:
      case JointType::kContinuous: X_WL.rotate(Eigen::AngleAxisd(value, joint.axis_J)); break;
      case JointType::kPrismatic: X_WL.translate(joint.axis_J * value); break;
    }
  }
  return X_WL;
}

Eigen::Isometry3d CalcLinkPose(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                               const std::string& link, const Eigen::Isometry3d& X_WB) {
  return CalcLinkPose(model, q, model.GetLinkIndex(link), X_WB);
}

Eigen::MatrixXd CalcJacobian(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q, int link,
                             const Eigen::Vector3d& p_LQ, const Eigen::Isometry3d& X_WB) {
  DISHLOAD_THROW_UNLESS(link >= 0 && link < model.num_links(), model.source() << ": link index " << link
                                                                              << " out of range [0, "
                                                                              << model.num_links() << ")");
  DISHLOAD_THROW_UNLESS(p_LQ.allFinite(), model.source() << ": Jacobian point p_LQ is not finite: "
                                                         << p_LQ.transpose());
  model.CheckConfiguration(q);
  internal::KinematicsCache cache;
  internal::CalcKinematics(model, q, X_WB, &cache);
  Eigen::MatrixXd J;
  internal::CalcJacobianFromCache(model, cache, model.JointPath(link),
                                  cache.X_WL[static_cast<std::size_t>(link)] * p_LQ, &J);
  return J;
}

Eigen::MatrixXd CalcJacobian(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                             const std::string& link, const Eigen::Vector3d& p_LQ, const Eigen::Isometry3d& X_WB) {
  return CalcJacobian(model, q, model.GetLinkIndex(link), p_LQ, X_WB);
}

std::vector<std::vector<Eigen::Isometry3d>> CalcCollisionPoses(const RobotModel& model,
                                                               const Eigen::Ref<const Eigen::VectorXd>& q,
                                                               const Eigen::Isometry3d& X_WB) {
  const std::vector<Eigen::Isometry3d> X_WL = CalcLinkPoses(model, q, X_WB);
  std::vector<std::vector<Eigen::Isometry3d>> out(X_WL.size());
  for (std::size_t l = 0; l < X_WL.size(); ++l)
    for (const CollisionShape& shape : model.links()[l].collision) out[l].push_back(X_WL[l] * shape.X_LS);
  return out;
}

Eigen::Vector3d RotationLog(const Eigen::Matrix3d& R_AB) {
  const Eigen::AngleAxisd aa(R_AB);
  double angle = aa.angle();
  Eigen::Vector3d axis = aa.axis();
  if (angle > M_PI) {  // Eigen returns angles in [0, 2 pi)... keep in [0, pi]
    angle = 2 * M_PI - angle;
    axis = -axis;
  }
  return axis * angle;
}

}  // namespace dishload
