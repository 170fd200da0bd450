#include "dishload/sim/placement.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <omp.h>

#include "dishload/core/error.h"

namespace dishload {

const char* ToString(PlacementReason reason) {
  switch (reason) {
    case PlacementReason::kStable: return "stable";
    case PlacementReason::kDeviated: return "deviated";
    case PlacementReason::kLeft: return "left";
    case PlacementReason::kTimeout: return "timeout";
    case PlacementReason::kDiverged: return "diverged";
    case PlacementReason::kBlocked: return "blocked";
    case PlacementReason::kOutside: return "outside";
  }
  return "unknown";
}

namespace {
void CheckConfig(const ValidatorConfig& c) {
  DISHLOAD_THROW_UNLESS(c.up.allFinite() && std::abs(c.up.norm() - 1.0) < 1e-9,
                        "ValidatorConfig: up must be a unit vector, got " << c.up.transpose());
  DISHLOAD_THROW_UNLESS(std::isfinite(c.clearance) && c.clearance >= 0.0,
                        "ValidatorConfig: clearance must be >= 0, got " << c.clearance);
  DISHLOAD_THROW_UNLESS(c.rest_speed > 0.0 && c.rest_energy_delta > 0.0 && c.rest_window >= 0.0,
                        "ValidatorConfig: rest_speed " << c.rest_speed << ", rest_energy_delta "
                                                       << c.rest_energy_delta << ", rest_window " << c.rest_window);
  DISHLOAD_THROW_UNLESS(c.max_time > 0.0 && std::isfinite(c.max_time),
                        "ValidatorConfig: max_time must be positive, got " << c.max_time);
  DISHLOAD_THROW_UNLESS(c.max_travel > 0.0, "ValidatorConfig: max_travel must be positive, got " << c.max_travel);
  DISHLOAD_THROW_UNLESS(c.containment_margin >= 0.0,
                        "ValidatorConfig: containment_margin must be >= 0 (or infinity), got " << c.containment_margin);
  DISHLOAD_THROW_UNLESS(c.max_start_penetration >= 0.0,
                        "ValidatorConfig: max_start_penetration must be >= 0, got " << c.max_start_penetration);
  DISHLOAD_THROW_UNLESS(c.rotation_tolerance > 0.0 && c.rotation_tolerance < M_PI && c.translation_tolerance > 0.0,
                        "ValidatorConfig: rotation_tolerance " << c.rotation_tolerance
                                                               << " rad, translation_tolerance "
                                                               << c.translation_tolerance << " m");
}

void CheckRotation(const Eigen::Matrix3d& R) {
  DISHLOAD_THROW_UNLESS(R.allFinite() && (R * R.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
                            R.determinant() > 0.0,
                        "orientation is not a rotation matrix:\n" << R);
}
}  // namespace

PlacementValidator::PlacementValidator(std::shared_ptr<const StaticCloud> container_W, const PhysicalMaterial& material,
                                       const SimConfig& sim, const ValidatorConfig& config)
    : cloud_(std::move(container_W)), material_(material), sim_(sim), config_(config) {
  DISHLOAD_THROW_UNLESS(cloud_ != nullptr, "PlacementValidator: null container cloud");
  CheckConfig(config_);
  World probe(sim_);  // validates the sim config now rather than at the first call
  probe.SetEnvironment(cloud_, material_);
  if (std::isfinite(config_.containment_margin)) ComputeHorizontalBox(cloud_->cloud().points);
}

// The horizontal frame of StartPose: e1 = up.unitOrthogonal(), e2 = up x e1.
void PlacementValidator::ComputeHorizontalBox(const std::vector<Eigen::Vector3d>& p_W) {
  const Eigen::Vector3d e1 = config_.up.unitOrthogonal(), e2 = config_.up.cross(e1);
  box_lo_H_ = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  box_hi_H_ = -box_lo_H_;
  for (const Eigen::Vector3d& p : p_W) {
    const Eigen::Vector2d h(p.dot(e1), p.dot(e2));
    box_lo_H_ = box_lo_H_.cwiseMin(h);
    box_hi_H_ = box_hi_H_.cwiseMax(h);
  }
}

PlacementValidator::PlacementValidator(std::shared_ptr<const MeshTree> container_W, const PhysicalMaterial& material,
                                       const SimConfig& sim, const ValidatorConfig& config)
    : mesh_(std::move(container_W)), material_(material), sim_(sim), config_(config) {
  DISHLOAD_THROW_UNLESS(mesh_ != nullptr, "PlacementValidator: null container mesh");
  CheckConfig(config_);
  World probe(sim_);
  probe.SetEnvironment(mesh_, material_);
  if (std::isfinite(config_.containment_margin)) ComputeHorizontalBox(mesh_->mesh().vertices);
}

Eigen::Isometry3d PlacementValidator::StartPose(const RigidShape& shape, const Eigen::Vector3d& p_WX,
                                                const Eigen::Matrix3d& R_WM) const {
  DISHLOAD_THROW_UNLESS(p_WX.allFinite(), "placing point is not finite: " << p_WX.transpose());
  CheckRotation(R_WM);
  // A horizontal frame H: columns e1, e2 span the plane orthogonal to up, e3 = up.
  const Eigen::Vector3d up = config_.up;
  const Eigen::Vector3d e1 = up.unitOrthogonal(), e2 = up.cross(e1);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const Eigen::Vector3d& v : shape.mesh().vertices) {
    const Eigen::Vector3d r = R_WM * v;
    const Eigen::Vector3d h(r.dot(e1), r.dot(e2), r.dot(up));
    lo = lo.cwiseMin(h);
    hi = hi.cwiseMax(h);
  }
  const Eigen::Vector3d centre_H(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), lo.z());
  const Eigen::Vector3d centre_W = centre_H.x() * e1 + centre_H.y() * e2 + centre_H.z() * up;
  Eigen::Isometry3d X_WM = Eigen::Isometry3d::Identity();
  X_WM.linear() = R_WM;
  X_WM.translation() = p_WX + config_.clearance * up - centre_W;
  return X_WM;
}

double PlacementValidator::StartPenetration(const PlacementObject& object, const Eigen::Vector3d& p_WX,
                                            const Eigen::Matrix3d& R_WM) const {
  DISHLOAD_THROW_UNLESS(object.shape != nullptr, "PlacementValidator::StartPenetration: null shape");
  // The same world as Validate's, up to its first step's contact query.
  const Eigen::Isometry3d X_WM0 = StartPose(*object.shape, p_WX, R_WM);
  World world(sim_);
  if (cloud_) world.SetEnvironment(cloud_, material_);
  if (mesh_) world.SetEnvironment(mesh_, material_);
  const int body = world.AddBody(object.shape, object.material, BodyState::FromMeshPose(X_WM0, object.shape->p_MBcm()));
  return world.EnvironmentPenetration(body);
}

bool PlacementValidator::IsBlocked(const PlacementObject& object, const Eigen::Vector3d& p_WX,
                                   const Eigen::Matrix3d& R_WM) const {
  return StartPenetration(object, p_WX, R_WM) > config_.max_start_penetration;
}

PlacementResult PlacementValidator::Validate(const PlacementObject& object, const Eigen::Vector3d& p_WX,
                                             const Eigen::Matrix3d& R_WM) const {
  DISHLOAD_THROW_UNLESS(object.shape != nullptr, "PlacementValidator::Validate: null shape");
  PlacementResult result;
  result.X_WM_start = StartPose(*object.shape, p_WX, R_WM);
  World world(sim_);
  if (cloud_) world.SetEnvironment(cloud_, material_);
  if (mesh_) world.SetEnvironment(mesh_, material_);
  const int body = world.AddBody(object.shape, object.material,
                                 BodyState::FromMeshPose(result.X_WM_start, object.shape->p_MBcm()));
  const Eigen::Vector3d p0 = world.state(body).p_WB;
  const Eigen::Matrix3d R0 = world.state(body).q_WB.toRotationMatrix();
  const double radius = object.shape->bounding_radius();
  const double h = sim_.time_step;
  const int max_steps = static_cast<int>(std::ceil(config_.max_time / h));
  const int window_steps = std::max(1, static_cast<int>(std::ceil(config_.rest_window / h)));
  // Energy bound for divergence: all potential energy the body could release within max_travel, plenty over.
  const double energy_cap = 10.0 * world.mass(body) * sim_.gravity.norm() * (config_.max_travel + radius) + 1.0;
  double previous_energy = world.kinetic_energy(body);
  int quiet_steps = 0;
  result.reason = PlacementReason::kTimeout;
  try {
    for (int step = 0; step < max_steps; ++step) {
      const StepReport report = world.Step();
      result.steps = step + 1;
      result.max_penetration = std::max(result.max_penetration, report.max_penetration);
      // The first step's contacts are those of the start pose.
      if (step == 0 && report.max_penetration > config_.max_start_penetration) {
        result.reason = PlacementReason::kBlocked;
        break;
      }
      const BodyState& s = world.state(body);
      const double energy = world.kinetic_energy(body);
      if (!(energy < energy_cap)) {
        result.reason = PlacementReason::kDiverged;
        break;
      }
      if ((s.p_WB - p0).norm() > config_.max_travel) {
        result.reason = PlacementReason::kLeft;
        break;
      }
      const double speed = s.v_WB.norm() + s.w_WB.norm() * radius;
      const bool quiet = speed < config_.rest_speed && std::abs(energy - previous_energy) < config_.rest_energy_delta;
      previous_energy = energy;
      quiet_steps = quiet ? quiet_steps + 1 : 0;
      if (quiet_steps >= window_steps) {
        result.reason = PlacementReason::kStable;  // provisional: judged by the deviation below
        break;
      }
    }
  } catch (const InvalidInput&) {
    result.reason = PlacementReason::kDiverged;
  }
  result.sim_time = world.time();
  result.X_WM_final = world.X_WM(body);
  const BodyState& s = world.state(body);
  if (s.p_WB.allFinite() && s.q_WB.coeffs().allFinite()) {
    const Eigen::Matrix3d R_rel = s.q_WB.toRotationMatrix() * R0.transpose();
    result.rotation_angle = Eigen::AngleAxisd(R_rel).angle();
    result.translation = (s.p_WB - p0).norm();
    const double rot_part = (R_rel - Eigen::Matrix3d::Identity()).norm() /
                            (2.0 * std::sqrt(2.0) * std::sin(0.5 * config_.rotation_tolerance));
    const double trans_part = result.translation / config_.translation_tolerance;
    result.deviation = std::sqrt(rot_part * rot_part + trans_part * trans_part);
  } else {
    result.reason = PlacementReason::kDiverged;
    result.deviation = std::numeric_limits<double>::infinity();
  }
  if (result.reason == PlacementReason::kStable && !(result.deviation < 1.0)) result.reason = PlacementReason::kDeviated;
  if (result.reason == PlacementReason::kStable && std::isfinite(config_.containment_margin)) {
    const Eigen::Vector3d e1 = config_.up.unitOrthogonal(), e2 = config_.up.cross(e1);
    const Eigen::Vector2d lo = box_lo_H_.array() - config_.containment_margin;
    const Eigen::Vector2d hi = box_hi_H_.array() + config_.containment_margin;
    for (const Eigen::Vector3d& v : object.shape->mesh().vertices) {
      const Eigen::Vector3d p = result.X_WM_final * v;
      const Eigen::Vector2d h(p.dot(e1), p.dot(e2));
      if ((h.array() < lo.array()).any() || (h.array() > hi.array()).any()) {
        result.reason = PlacementReason::kOutside;
        break;
      }
    }
  }
  result.valid = result.reason == PlacementReason::kStable;
  return result;
}

std::vector<PlacementResult> PlacementValidator::ValidateMany(const PlacementObject& object,
                                                              const std::vector<Eigen::Vector3d>& p_WX,
                                                              const std::vector<Eigen::Matrix3d>& R_WM,
                                                              int threads) const {
  DISHLOAD_THROW_UNLESS(p_WX.size() == R_WM.size(), "ValidateMany: " << p_WX.size() << " points but "
                                                                     << R_WM.size() << " orientations");
  for (size_t i = 0; i < p_WX.size(); ++i) {
    DISHLOAD_THROW_UNLESS(p_WX[i].allFinite(), "ValidateMany: placing point " << i << " is not finite");
    CheckRotation(R_WM[i]);
  }
  std::vector<PlacementResult> results(p_WX.size());
  const int n = static_cast<int>(p_WX.size());
  const int nthreads = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads)
  for (int i = 0; i < n; ++i) results[i] = Validate(object, p_WX[i], R_WM[i]);
  return results;
}

std::vector<Eigen::Matrix3d> DefaultOrientations(const Eigen::Matrix3d& R_base, const Eigen::Vector3d& up) {
  std::vector<Eigen::Matrix3d> out;
  for (double deg : {0.0, 45.0, 90.0, 135.0}) {
    out.push_back(Eigen::AngleAxisd(deg * M_PI / 180.0, up.normalized()).toRotationMatrix() * R_base);
  }
  return out;
}

}  // namespace dishload
