#include "dishload/robot/ik.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Cholesky>

#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/robot/kinematics.h"
#include "robot/kinematics_internal.h"

namespace dishload {
namespace {

struct Problem {
  const RobotModel& model;
  int link;
  std::vector<int> path;
  std::vector<int> active;  // q indices that move the link
  Eigen::Isometry3d X_WT;
  const IkOptions& options;
  Eigen::VectorXd lo, hi, mid;
  Eigen::VectorXd has_mid;  // 1 where the joint has finite limits (null-space pull applies)
};

struct Evaluation {
  Eigen::VectorXd e;  // weighted error, rows: [rotation;] position
  Eigen::MatrixXd J;  // weighted Jacobian, same rows
  double position_error = 0.0;
  double angle_error = 0.0;
  double merit = 0.0;
};

void Evaluate(const Problem& p, const Eigen::VectorXd& q, internal::KinematicsCache* cache, Evaluation* ev,
              bool with_jacobian) {
  internal::CalcKinematics(p.model, q, p.options.X_WB, cache);
  const Eigen::Isometry3d& X_WL = cache->X_WL[static_cast<std::size_t>(p.link)];
  const Eigen::Vector3d p_WQ = X_WL * p.options.p_LQ;
  const Eigen::Vector3d e_p = p.X_WT.translation() - p_WQ;
  const Eigen::Vector3d e_R = RotationLog(p.X_WT.linear() * X_WL.linear().transpose());
  ev->position_error = e_p.norm();
  ev->angle_error = e_R.norm();
  const double wp = p.options.position_weight, wr = p.options.orientation_weight;
  if (p.options.position_only) {
    ev->e = wp * e_p;
  } else {
    ev->e.resize(6);
    ev->e << wr * e_R, wp * e_p;
  }
  ev->merit = ev->e.norm();
  if (!with_jacobian) return;
  Eigen::MatrixXd J;
  internal::CalcJacobianFromCache(p.model, *cache, p.path, p_WQ, &J);
  if (p.options.position_only) {
    ev->J = wp * J.bottomRows<3>();
  } else {
    ev->J.resize(6, J.cols());
    ev->J << wr * J.topRows<3>(), wp * J.bottomRows<3>();
  }
}

bool Converged(const Problem& p, const Evaluation& ev) {
  return ev.position_error <= p.options.position_tolerance &&
         (p.options.position_only || ev.angle_error <= p.options.angle_tolerance);
}

// One damped least-squares step over the free columns, with the null-space pull and the step clamp.
Eigen::VectorXd Step(const Problem& p, const Evaluation& ev, const Eigen::VectorXd& q, const std::vector<int>& free,
                     double lambda, bool null_space) {
  const int m = static_cast<int>(ev.e.size());
  const int n = static_cast<int>(free.size());
  Eigen::MatrixXd Jf(m, n);
  for (int k = 0; k < n; ++k) Jf.col(k) = ev.J.col(free[static_cast<std::size_t>(k)]);
  Eigen::MatrixXd A = Jf * Jf.transpose();
  A.diagonal().array() += lambda * lambda;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
  Eigen::VectorXd dq_f = Jf.transpose() * ldlt.solve(ev.e);
  if (null_space && n > m && p.options.null_space_gain > 0) {
    Eigen::VectorXd z(n);
    for (int k = 0; k < n; ++k) {
      const int i = free[static_cast<std::size_t>(k)];
      z[k] = p.has_mid[i] > 0 ? p.options.null_space_gain * (p.mid[i] - q[i]) : 0.0;
    }
    dq_f += z - Jf.transpose() * ldlt.solve(Jf * z);
  }
  const double biggest = dq_f.cwiseAbs().maxCoeff();
  if (biggest > p.options.max_step) dq_f *= p.options.max_step / biggest;
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(q.size());
  for (int k = 0; k < n; ++k) dq[free[static_cast<std::size_t>(k)]] = dq_f[k];
  return dq;
}

// The null-space pull is switched off once the weighted error is below this (about a millimetre), so that
// the last iterations converge at the full Levenberg-Marquardt rate.
constexpr double kNullSpaceMerit = 1e-3;

struct Attempt {
  Eigen::VectorXd q;
  Evaluation ev;
  int iterations = 0;
  bool success = false;
};

Attempt RunAttempt(const Problem& p, Eigen::VectorXd q, internal::KinematicsCache* cache) {
  Attempt a;
  Evaluation ev, trial;
  Evaluate(p, q, cache, &ev, true);
  double lambda = p.options.initial_damping;
  int slow = 0;
  bool null_space = true;
  for (; a.iterations < p.options.max_iterations; ++a.iterations) {
    if (Converged(p, ev)) {
      a.success = true;
      break;
    }
    // Freeze joints at a limit that the step would push further out, and re-solve without them.
    std::vector<int> free = p.active;
    Eigen::VectorXd dq;
    for (;;) {
      dq = Step(p, ev, q, free, lambda, null_space && ev.merit > kNullSpaceMerit);
      std::vector<int> keep;
      for (int i : free) {
        const bool at_lo = q[i] <= p.lo[i] && dq[i] < 0, at_hi = q[i] >= p.hi[i] && dq[i] > 0;
        if (!(at_lo || at_hi)) keep.push_back(i);
      }
      if (keep.size() == free.size() || keep.empty()) break;
      free.swap(keep);
    }
    const Eigen::VectorXd q_new = (q + dq).cwiseMax(p.lo).cwiseMin(p.hi);
    Evaluate(p, q_new, cache, &trial, false);
    if (trial.merit < ev.merit) {
      slow = (ev.merit - trial.merit < 1e-4 * ev.merit) ? slow + 1 : 0;
      q = q_new;
      Evaluate(p, q, cache, &ev, true);
      lambda = std::max(0.5 * lambda, p.options.min_damping);
      null_space = true;
      if (slow > 10) break;  // crawling: likely a local minimum or a limit; restart
    } else if (null_space) {
      null_space = false;  // retry the same damping without the null-space pull first
    } else {
      lambda *= 4.0;
      if (lambda > 1e3) break;  // no descent direction left
    }
  }
  a.q = q;
  a.ev = ev;
  if (!a.success) a.success = Converged(p, ev);
  return a;
}

}  // namespace

IkResult SolveIk(const RobotModel& model, const std::string& link, const Eigen::Isometry3d& X_WT,
                 const Eigen::Ref<const Eigen::VectorXd>& q_seed, const IkOptions& options) {
  const int l = model.GetLinkIndex(link);
  model.CheckConfiguration(q_seed);
  DISHLOAD_THROW_UNLESS(X_WT.matrix().allFinite(), model.source() << ": IK target for link '" << link
                                                                  << "' is not finite");
  DISHLOAD_THROW_UNLESS(options.p_LQ.allFinite() && options.X_WB.matrix().allFinite(),
                        "IK options: p_LQ or X_WB is not finite");
  DISHLOAD_THROW_UNLESS(options.position_weight > 0 && options.orientation_weight > 0,
                        "IK options: weights must be positive, got position " << options.position_weight
                                                                              << ", orientation "
                                                                              << options.orientation_weight);
  DISHLOAD_THROW_UNLESS(options.position_tolerance > 0 && options.angle_tolerance > 0,
                        "IK options: tolerances must be positive, got " << options.position_tolerance << " m, "
                                                                        << options.angle_tolerance << " rad");
  DISHLOAD_THROW_UNLESS(options.initial_damping > 0 && options.min_damping > 0 && options.max_step > 0 &&
                            options.null_space_gain >= 0 && options.max_iterations > 0 && options.max_restarts >= 0,
                        "IK options: damping " << options.initial_damping << "/" << options.min_damping
                                               << ", max_step " << options.max_step << ", null_space_gain "
                                               << options.null_space_gain << ", max_iterations "
                                               << options.max_iterations << ", max_restarts "
                                               << options.max_restarts << " out of range");

  Problem p{model, l, model.JointPath(l), {}, X_WT, options, model.lower_limits(), model.upper_limits(), {}, {}};
  {
    std::vector<bool> moves(static_cast<std::size_t>(model.num_positions()), false);
    for (int j : p.path) {
      const Joint& joint = model.joints()[static_cast<std::size_t>(j)];
      if (joint.q_index >= 0) moves[static_cast<std::size_t>(joint.q_index)] = true;
      if (joint.is_mimic()) moves[static_cast<std::size_t>(joint.mimic_q_index)] = true;
    }
    for (int i = 0; i < model.num_positions(); ++i)
      if (moves[static_cast<std::size_t>(i)]) p.active.push_back(i);
  }
  const int nq = model.num_positions();
  p.mid = Eigen::VectorXd::Zero(nq);
  p.has_mid = Eigen::VectorXd::Zero(nq);
  for (int i = 0; i < nq; ++i) {
    if (std::isfinite(p.lo[i]) && std::isfinite(p.hi[i])) {
      p.mid[i] = 0.5 * (p.lo[i] + p.hi[i]);
      p.has_mid[i] = 1.0;
    }
  }

  IkResult result;
  const Eigen::VectorXd q0 = q_seed.cwiseMax(p.lo).cwiseMin(p.hi);
  result.q = q0;
  if (p.active.empty()) {  // the root or a link welded to it: nothing to solve
    internal::KinematicsCache cache;
    Evaluation ev;
    Evaluate(p, q0, &cache, &ev, false);
    result.position_error = ev.position_error;
    result.angle_error = ev.angle_error;
    result.success = Converged(p, ev);
    return result;
  }

  Pcg32 rng(options.seed);
  internal::KinematicsCache cache;
  double best_merit = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt <= options.max_restarts; ++attempt) {
    Eigen::VectorXd q = q0;
    if (attempt > 0) {
      for (int i : p.active) {
        const bool finite = std::isfinite(p.lo[i]) && std::isfinite(p.hi[i]);
        q[i] = finite ? rng.Uniform(p.lo[i], p.hi[i]) : rng.Uniform(-M_PI, M_PI);
      }
    }
    const Attempt a = RunAttempt(p, q, &cache);
    result.iterations += a.iterations;
    result.restarts = attempt;
    if (a.success || a.ev.merit < best_merit) {
      best_merit = a.ev.merit;
      result.q = a.q;
      result.position_error = a.ev.position_error;
      result.angle_error = a.ev.angle_error;
      result.success = a.success;
    }
    if (a.success) break;
  }
  return result;
}

}  // namespace dishload
