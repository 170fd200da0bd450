// Database matching (paper section IV.A): scaled rigid ICP of a scan against a level-set field by robust
// Levenberg-Marquardt, multi-start and coarse to fine; database ranking. See match.h for the maths.
#include "dishload/perception/match.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <system_error>
#include <utility>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "dishload/assets/scene.h"
#include "dishload/core/error.h"
#include "dishload/geometry/cloud_ops.h"
#include "dishload/geometry/mesh_io.h"
#include "dishload/geometry/point_cloud.h"

namespace dishload {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Matrix7d = Eigen::Matrix<double, 7, 7>;
using Vector7d = Eigen::Matrix<double, 7, 1>;

void CheckConfig(const MatchConfig& c) {
  DISHLOAD_THROW_UNLESS(std::isfinite(c.scale_min) && std::isfinite(c.scale_max) && c.scale_min > 0.0 &&
                            c.scale_max >= c.scale_min,
                        "scale range must satisfy 0 < scale_min <= scale_max, got [" << c.scale_min << ", "
                                                                                      << c.scale_max << "]");
  DISHLOAD_THROW_UNLESS(std::isfinite(c.huber_delta) && c.huber_delta > 0.0,
                        "huber_delta must be positive and finite, got " << c.huber_delta);
  DISHLOAD_THROW_UNLESS(std::isfinite(c.coarse_voxel) && c.coarse_voxel > 0.0 && std::isfinite(c.fine_voxel) &&
                            c.fine_voxel > 0.0,
                        "coarse_voxel and fine_voxel must be positive, got " << c.coarse_voxel << ", "
                                                                             << c.fine_voxel);
  DISHLOAD_THROW_UNLESS(c.num_uniform_starts >= 0 && c.num_refine >= 1 && c.coarse_iterations >= 1 &&
                            c.fine_iterations >= 1 && c.full_iterations >= 0,
                        "bad counts: num_uniform_starts = " << c.num_uniform_starts << ", num_refine = "
                                                            << c.num_refine << ", iterations = "
                                                            << c.coarse_iterations << "/" << c.fine_iterations
                                                            << "/" << c.full_iterations);
  DISHLOAD_THROW_UNLESS(std::isfinite(c.free_space_weight) && c.free_space_weight >= 0.0,
                        "free_space_weight must be >= 0, got " << c.free_space_weight);
  DISHLOAD_THROW_UNLESS(std::isfinite(c.tolerance) && c.tolerance >= 0.0,
                        "tolerance must be >= 0, got " << c.tolerance);
}

// Principal axes (columns, decreasing variance, det +1) of a symmetric covariance.
void PrincipalAxes(const Matrix3d& cov, Matrix3d* axes, Vector3d* variances) {
  Eigen::SelfAdjointEigenSolver<Matrix3d> eig(cov);
  for (int k = 0; k < 3; ++k) {
    axes->col(k) = eig.eigenvectors().col(2 - k);
    (*variances)(k) = std::max(0.0, eig.eigenvalues()(2 - k));
  }
  if (axes->determinant() < 0.0) axes->col(2) = -axes->col(2);
}

// The scan centred on its centroid, at three resolutions, with its principal axes.
struct Points {
  std::vector<Vector3d> q;  // q_i = p_i - centroid
  std::vector<Vector3d> n;  // unit normals toward the sensor, or empty
  size_t size() const { return q.size(); }
};

struct PreparedScan {
  Vector3d centroid{Vector3d::Zero()};
  Points full, fine, coarse;
  Matrix3d axes{Matrix3d::Identity()};
  double rms_radius{0.0};
};

Points Downsample(const Points& in, double voxel) {
  PointCloud cloud;
  cloud.points = in.q;
  cloud.normals = in.n;
  PointCloud out = VoxelDownsample(cloud, voxel);
  return Points{std::move(out.points), std::move(out.normals)};
}

PreparedScan PrepareScan(const PointCloud& cloud_S, const MatchConfig& config) {
  const std::vector<Vector3d>& p_S = cloud_S.points;
  DISHLOAD_THROW_UNLESS(p_S.size() >= 3, "a scan needs at least 3 points, got " << p_S.size());
  DISHLOAD_THROW_UNLESS(cloud_S.normals.empty() || cloud_S.normals.size() == p_S.size(),
                        "the scan has " << cloud_S.normals.size() << " normals for " << p_S.size() << " points");
  for (size_t i = 0; i < cloud_S.normals.size(); ++i) {
    DISHLOAD_THROW_UNLESS(cloud_S.normals[i].allFinite() && std::abs(cloud_S.normals[i].norm() - 1.0) < 1e-6,
                          "scan normal " << i << " is not a unit vector: " << cloud_S.normals[i].transpose());
  }
  PreparedScan scan;
  for (size_t i = 0; i < p_S.size(); ++i) {
    DISHLOAD_THROW_UNLESS(p_S[i].allFinite(), "scan point " << i << " is not finite: " << p_S[i].transpose());
    scan.centroid += p_S[i];
  }
  scan.centroid /= static_cast<double>(p_S.size());
  scan.full.q.reserve(p_S.size());
  scan.full.n = cloud_S.normals;
  Matrix3d cov = Matrix3d::Zero();
  for (const Vector3d& p : p_S) {
    scan.full.q.push_back(p - scan.centroid);
    cov += scan.full.q.back() * scan.full.q.back().transpose();
  }
  cov /= static_cast<double>(p_S.size());
  Vector3d variances;
  PrincipalAxes(cov, &scan.axes, &variances);
  scan.rms_radius = std::sqrt(cov.trace());
  DISHLOAD_THROW_UNLESS(scan.rms_radius > 0.0, "the scan's points all coincide");
  // A downsample with too few points cannot fix 7 parameters: fall back to the finer level.
  constexpr size_t kMinPoints = 24;
  scan.fine = Downsample(scan.full, config.fine_voxel);
  if (scan.fine.size() < kMinPoints) scan.fine = scan.full;
  scan.coarse = Downsample(scan.full, config.coarse_voxel);
  if (scan.coarse.size() < kMinPoints) scan.coarse = scan.fine;
  scan.coarse.n.clear();  // the side correction needs a pose near the optimum
  return scan;
}

// The pose in the centred parametrisation: x = s R q + t.
struct Pose {
  double log_scale{0.0};
  Matrix3d R{Matrix3d::Identity()};
  Vector3d t{Vector3d::Zero()};
};

double Huber(double r, double delta) {
  const double a = std::abs(r);
  return a <= delta ? r * r : 2.0 * delta * a - delta * delta;
}

// Robust cost (1/N sum Huber(r_i)) and, if H and b are given, the IRLS normal equations
// H = sum w J^T J, b = sum w J^T r (both divided by N).
// Side correction (match.h): a point inside the object (v < 0) whose sensor-side normal m_M opposes the
// gradient has crossed the mid-plane of a thin wall; its residual is the distance to its own face, found by
// marching along m_M to the zero crossing (up to 10 mm), with gradient m_M. Returns whether it applied.
// Through-wall correction (match.h): a point outside the object (v >= 0) whose sensor-side normal opposes
// the gradient lies behind the far face of a wall that noise pushed it through; marching along m_M (up to
// 10 mm) it enters the wall and leaves it at its own face, whose distance is its residual (negative: the
// point is behind its face), with gradient m_M.
bool CorrectSideThrough(const LevelSetField& psi, const Vector3d& x, const Vector3d& m_M, double* v, Vector3d* g) {
  const double h = 0.5 * psi.voxel_size();
  bool inside = false;
  double u_prev = 0.0, v_prev = *v;
  for (double u = h; u <= 0.010 + 1e-12; u += h) {
    const double vu = psi.Value(x + u * m_M);
    if (!inside && vu < 0.0) inside = true;
    if (inside && vu >= 0.0) {
      const double u0 = u_prev + (u - u_prev) * (-v_prev) / (vu - v_prev);
      *v = -u0;
      *g = m_M;
      return true;
    }
    u_prev = u;
    v_prev = vu;
  }
  return false;
}

bool CorrectSide(const LevelSetField& psi, const Vector3d& x, const Vector3d& m_M, bool through, double* v,
                 Vector3d* g) {
  if (*v >= 0.0 && through && g->dot(m_M) < -0.3 * g->norm()) return CorrectSideThrough(psi, x, m_M, v, g);
  if (*v >= 0.0 || g->dot(m_M) >= -0.3 * g->norm()) return false;
  const double h = 0.5 * psi.voxel_size();
  double u_prev = 0.0, v_prev = *v;
  for (double u = h; u <= 0.010 + 1e-12; u += h) {
    const double vu = psi.Value(x + u * m_M);
    if (vu >= 0.0) {
      const double u0 = u_prev + (u - u_prev) * (-v_prev) / (vu - v_prev);  // linear zero crossing
      *v = -u0;
      *g = m_M;
      return true;
    }
    u_prev = u;
    v_prev = vu;
  }
  return false;
}

double Linearize(const Points& pts, const LevelSetField& psi, const Pose& pose, double delta, bool through, Matrix7d* H,
                 Vector7d* b) {
  const std::vector<Vector3d>& q = pts.q;
  const bool normals = !pts.n.empty();
  const double s = std::exp(pose.log_scale);
  const double inv_s = 1.0 / s;
  double cost = 0.0;
  if (H != nullptr) {
    H->setZero();
    b->setZero();
  }
  Vector3d g;
  Vector7d J;
  for (size_t i = 0; i < q.size(); ++i) {
    const Vector3d Rq = pose.R * q[i];
    const Vector3d x = s * Rq + pose.t;
    double v = H != nullptr || normals ? psi.ValueAndGradient(x, &g) : psi.Value(x);
    if (normals) CorrectSide(psi, x, pose.R * pts.n[i], through, &v, &g);
    const double r = v * inv_s;
    cost += Huber(r, delta);
    if (H == nullptr) continue;
    const double w = std::abs(r) <= delta ? 1.0 : delta / std::abs(r);
    // Equation (match.h): dr/dsigma = g.Rq - r, dr/dw = Rq x g, dr/dt = g / s.
    J(0) = g.dot(Rq) - r;
    J.segment<3>(1) = Rq.cross(g);
    J.segment<3>(4) = g * inv_s;
    H->selfadjointView<Eigen::Lower>().rankUpdate(J, w);
    *b += (w * r) * J;
  }
  const double n = static_cast<double>(q.size());
  if (H != nullptr) {
    *H = H->selfadjointView<Eigen::Lower>();
    *H /= n;
    *b /= n;
  }
  return cost / n;
}

Matrix3d ExpSo3(const Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

struct StageResult {
  Pose pose;
  double cost{0.0};
  int iterations{0};
  bool converged{false};
};

// Levenberg-Marquardt on the robust cost, log-scale projected onto [lo, hi].
StageResult RunLm(const Points& q, const LevelSetField& psi, Pose pose, int max_iterations,
                  double lo, double hi, const MatchConfig& config) {
  Matrix7d H;
  Vector7d b;
  StageResult out;
  double cost = Linearize(q, psi, pose, config.huber_delta, config.through_wall_correction, &H, &b);
  double lambda = 1e-3;
  Matrix7d H_trial;
  Vector7d b_trial;
  for (int it = 0; it < max_iterations; ++it) {
    out.iterations = it + 1;
    bool accepted = false;
    // A few damping increases per iteration before giving up on it.
    for (int attempt = 0; attempt < 8 && !accepted; ++attempt) {
      Matrix7d A = H;
      for (int k = 0; k < 7; ++k) A(k, k) += lambda * H(k, k) + 1e-12;
      const Vector7d dx = A.ldlt().solve(-b);
      if (!dx.allFinite()) {
        lambda *= 10.0;
        continue;
      }
      Pose trial;
      trial.log_scale = std::clamp(pose.log_scale + dx(0), lo, hi);
      trial.R = ExpSo3(dx.segment<3>(1)) * pose.R;
      trial.t = pose.t + dx.segment<3>(4);
      const double trial_cost = Linearize(q, psi, trial, config.huber_delta, config.through_wall_correction, &H_trial, &b_trial);
      if (trial_cost < cost) {
        const double decrease = (cost - trial_cost) / std::max(cost, 1e-300);
        pose = trial;
        cost = trial_cost;
        H = H_trial;
        b = b_trial;
        lambda = std::max(lambda / 3.0, 1e-9);
        accepted = true;
        if (decrease < config.tolerance) out.converged = true;
      } else {
        lambda *= 4.0;
      }
    }
    if (!accepted) out.converged = true;  // no descent direction left at this damping: a minimum
    if (out.converged) break;
  }
  // Re-orthonormalise the rotation (products of exponentials drift by rounding).
  Eigen::JacobiSVD<Matrix3d> svd(pose.R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  pose.R = svd.matrixU() * svd.matrixV().transpose();
  out.pose = pose;
  out.cost = cost;
  return out;
}

// Super-Fibonacci spiral (Alexa 2022): n deterministic, near-uniform rotations.
std::vector<Matrix3d> UniformRotations(int n) {
  std::vector<Matrix3d> out;
  out.reserve(static_cast<size_t>(n));
  const double phi = std::sqrt(2.0);
  const double psi = 1.533751168755204288118041;
  for (int i = 0; i < n; ++i) {
    const double s = i + 0.5;
    const double r = std::sqrt(s / n);
    const double R = std::sqrt(1.0 - s / n);
    const double alpha = 2.0 * M_PI * s / phi;
    const double beta = 2.0 * M_PI * s / psi;
    Eigen::Quaterniond quat(r * std::sin(alpha), r * std::cos(alpha), R * std::sin(beta), R * std::cos(beta));
    out.push_back(quat.normalized().toRotationMatrix());
  }
  return out;
}

double RotationAngle(const Matrix3d& A, const Matrix3d& B) {
  const double c = std::clamp(((A.transpose() * B).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

MatchResult Evaluate(const PreparedScan& scan, const LevelSetField& psi, const Pose& pose,
                     const MatchConfig& config) {
  MatchResult out;
  out.scale = std::exp(pose.log_scale);
  out.R_MS = pose.R;
  out.p_MS = pose.t - out.scale * (pose.R * scan.centroid);
  double sum_sq = 0.0, sum_huber = 0.0;
  Vector3d g;
  for (size_t i = 0; i < scan.full.size(); ++i) {
    const Vector3d x = out.scale * (pose.R * scan.full.q[i]) + pose.t;
    double v = psi.ValueAndGradient(x, &g);
    if (!scan.full.n.empty()) CorrectSide(psi, x, pose.R * scan.full.n[i], config.through_wall_correction, &v, &g);
    const double r = v / out.scale;
    out.D += v * v;
    sum_sq += r * r;
    sum_huber += Huber(r, config.huber_delta);
  }
  const double n = static_cast<double>(scan.full.size());
  out.mean_sq_residual = sum_sq / n;
  out.robust_cost = sum_huber / n;
  out.score = out.mean_sq_residual;
  return out;
}

// Free space of a fit: the object's samples in M mapped into S by the inverse of p_M = s R (p_S - c) + t.
struct FreeSpaceInput {
  const std::vector<Vector3d>* surface_M{nullptr};
  const std::vector<FreeSpaceView>* views{nullptr};
  bool active() const { return surface_M != nullptr && views != nullptr && !views->empty(); }
};

// `stride` > 1 takes every stride-th sample (the coarse stage's quick look).
double SeenThrough(const PreparedScan& scan, const Pose& pose, const FreeSpaceInput& fs, const MatchConfig& config,
                   size_t stride = 1) {
  const double s = std::exp(pose.log_scale);
  const Matrix3d R_SM = pose.R.transpose();
  std::vector<Vector3d> p_S;
  p_S.reserve(fs.surface_M->size() / stride + 1);
  for (size_t i = 0; i < fs.surface_M->size(); i += stride) {
    p_S.push_back(R_SM * ((*fs.surface_M)[i] - pose.t) / s + scan.centroid);
  }
  return CalcSeenThroughFraction(p_S, *fs.views, config.free_space);
}

MatchResult MatchPrepared(const PreparedScan& scan, const LevelSetField& psi, const LevelSetShape& shape,
                          const MatchConfig& config, const FreeSpaceInput& fs = {}) {
  const double lo = std::log(config.scale_min), hi = std::log(config.scale_max);
  const double s0 = std::clamp(shape.rms_radius / scan.rms_radius, config.scale_min, config.scale_max);

  // Starts: principal axes with the 4 proper sign flips, then the uniform set.
  std::vector<Matrix3d> rotations;
  const std::array<Vector3d, 4> flips = {Vector3d(1, 1, 1), Vector3d(1, -1, -1), Vector3d(-1, 1, -1),
                                         Vector3d(-1, -1, 1)};
  for (const Vector3d& f : flips) rotations.push_back(shape.axes_M * f.asDiagonal() * scan.axes.transpose());
  for (const Matrix3d& U : UniformRotations(config.num_uniform_starts)) rotations.push_back(U);

  std::vector<StageResult> coarse;
  coarse.reserve(rotations.size());
  for (const Matrix3d& R : rotations) {
    Pose start;
    start.log_scale = std::log(s0);
    start.R = R;
    start.t = shape.centroid_M;
    coarse.push_back(RunLm(scan.coarse, psi, start, config.coarse_iterations, lo, hi, config));
  }
  // With views, the coarse results compete on cost (1 + w f) too, f from every 4th surface sample.
  if (fs.active() && config.free_space_weight > 0.0) {
    for (StageResult& c : coarse) c.cost *= 1.0 + config.free_space_weight * SeenThrough(scan, c.pose, fs, config, 4);
  }
  // Stable sort: ties keep start order, so the choice is deterministic.
  std::vector<int> order(coarse.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return coarse[a].cost < coarse[b].cost; });

  // The best distinct coarse results (another rotation by > 10 deg, or another position by > 1 cm).
  std::vector<int> chosen;
  for (int i : order) {
    bool distinct = true;
    for (int j : chosen) {
      if (RotationAngle(coarse[i].pose.R, coarse[j].pose.R) < 10.0 * M_PI / 180.0 &&
          (coarse[i].pose.t - coarse[j].pose.t).norm() < 0.01) {
        distinct = false;
        break;
      }
    }
    if (distinct) chosen.push_back(i);
    if (static_cast<int>(chosen.size()) >= config.num_refine) break;
  }

  StageResult best;
  best.cost = std::numeric_limits<double>::infinity();
  int best_iterations = 0;
  for (int i : chosen) {
    StageResult fine = RunLm(scan.fine, psi, coarse[i].pose, config.fine_iterations, lo, hi, config);
    // With views, the refined starts compete on cost (1 + w f): a fit through seen free space loses.
    if (fs.active() && config.free_space_weight > 0.0) {
      fine.cost *= 1.0 + config.free_space_weight * SeenThrough(scan, fine.pose, fs, config);
    }
    if (fine.cost < best.cost) {
      best = fine;
      best_iterations = coarse[i].iterations + fine.iterations;
    }
  }
  if (config.full_iterations > 0 && scan.full.size() != scan.fine.size()) {
    StageResult full = RunLm(scan.full, psi, best.pose, config.full_iterations, lo, hi, config);
    best_iterations += full.iterations;
    best.pose = full.pose;
    best.converged = full.converged;
  }
  MatchResult out = Evaluate(scan, psi, best.pose, config);
  out.iterations = best_iterations;
  out.converged = best.converged;
  if (fs.active()) {
    out.seen_through = SeenThrough(scan, best.pose, fs, config);
    out.score = out.mean_sq_residual * (1.0 + config.free_space_weight * out.seen_through);
  }
  return out;
}

}  // namespace

LevelSetShape CalcLevelSetShape(const LevelSetField& psi) {
  const double h = psi.voxel_size();
  const Eigen::Vector3i& dims = psi.dims();
  const Vector3d shift = psi.bounds().center();  // accumulate about the box centre for accuracy
  double wsum = 0.0;
  Vector3d sum = Vector3d::Zero();
  Matrix3d sum2 = Matrix3d::Zero();
  for (int k = 0; k < dims.z(); ++k) {
    for (int j = 0; j < dims.y(); ++j) {
      for (int i = 0; i < dims.x(); ++i) {
        const double v = std::abs(static_cast<double>(psi.node_value(i, j, k)));
        if (v > 0.87 * h) continue;
        const double w = 1.0 - v / h;
        const Vector3d d = psi.node_position(i, j, k) - shift;
        wsum += w;
        sum += w * d;
        sum2 += w * d * d.transpose();
      }
    }
  }
  DISHLOAD_THROW_UNLESS(wsum > 0.0, "the level set has no node near its zero level set (dims "
                                        << dims.transpose() << ", voxel " << h << ")");
  LevelSetShape shape;
  const Vector3d mean = sum / wsum;
  shape.centroid_M = mean + shift;
  const Matrix3d cov = sum2 / wsum - mean * mean.transpose();
  PrincipalAxes(cov, &shape.axes_M, &shape.variances);
  shape.rms_radius = std::sqrt(shape.variances.sum());
  return shape;
}

MatchResult MatchToObject(const PointCloud& scan_S, const LevelSetField& psi, const LevelSetShape& shape,
                          const MatchConfig& config) {
  CheckConfig(config);
  const PreparedScan scan = PrepareScan(scan_S, config);
  return MatchPrepared(scan, psi, shape, config);
}

MatchResult MatchToObject(const std::vector<Vector3d>& p_S, const LevelSetField& psi, const LevelSetShape& shape,
                          const MatchConfig& config) {
  PointCloud cloud;
  cloud.points = p_S;
  return MatchToObject(cloud, psi, shape, config);
}

MatchResult MatchToObject(const std::vector<Vector3d>& p_S, const LevelSetField& psi, const MatchConfig& config) {
  CheckConfig(config);
  return MatchToObject(p_S, psi, CalcLevelSetShape(psi), config);
}

MatchResult EvaluateMatch(const std::vector<Vector3d>& p_S, const LevelSetField& psi, const MatchResult& pose,
                          const MatchConfig& config) {
  CheckConfig(config);
  DISHLOAD_THROW_UNLESS(!p_S.empty(), "EvaluateMatch needs a non-empty scan");
  DISHLOAD_THROW_UNLESS(std::isfinite(pose.scale) && pose.scale > 0.0, "pose scale must be > 0, got " << pose.scale);
  MatchResult out = pose;
  out.D = 0.0;
  double sum_sq = 0.0, sum_huber = 0.0;
  for (size_t i = 0; i < p_S.size(); ++i) {
    DISHLOAD_THROW_UNLESS(p_S[i].allFinite(), "scan point " << i << " is not finite");
    const double v = psi.Value(pose.ToObject(p_S[i]));
    const double r = v / pose.scale;
    out.D += v * v;
    sum_sq += r * r;
    sum_huber += Huber(r, config.huber_delta);
  }
  out.mean_sq_residual = sum_sq / static_cast<double>(p_S.size());
  out.robust_cost = sum_huber / static_cast<double>(p_S.size());
  out.score = out.mean_sq_residual;
  out.seen_through = 0.0;
  return out;
}

MatchObject MakeMatchObject(std::string name, LevelSetField psi) {
  LevelSetShape shape = CalcLevelSetShape(psi);
  std::vector<Vector3d> surface_M = CalcLevelSetSurfaceSamples(psi, 0.004);
  return MatchObject{std::move(name), std::move(psi), shape, std::move(surface_M)};
}

std::vector<MatchObject> BuildMatchDatabase(const std::string& manifest_path, const std::string& cache_dir,
                                            const LevelSetConfig& config) {
  const std::vector<ObjectInfo> objects = LoadManifest(manifest_path);
  std::error_code ec;
  std::filesystem::create_directories(cache_dir, ec);
  if (ec) throw FileError(cache_dir, "cannot create the level-set cache directory: " + ec.message());
  std::vector<MatchObject> database;
  database.reserve(objects.size());
  for (const ObjectInfo& info : objects) {
    const TriangleMesh mesh = LoadMesh(info.mesh_path);
    LevelSetField psi = LoadOrBuildLevelSet(mesh, config, cache_dir + "/" + info.name + ".levelset");
    database.push_back(MakeMatchObject(info.name, std::move(psi)));
  }
  return database;
}

DatabaseMatchResult MatchToDatabase(const std::vector<Vector3d>& p_S, const std::vector<MatchObject>& database,
                                    const MatchConfig& config) {
  PointCloud cloud;
  cloud.points = p_S;
  return MatchToDatabase(cloud, database, config);
}

DatabaseMatchResult MatchToDatabase(const PointCloud& scan_S, const std::vector<MatchObject>& database,
                                    const MatchConfig& config) {
  return MatchToDatabase(scan_S, database, std::vector<FreeSpaceView>{}, config);
}

MatchResult MatchToObject(const PointCloud& scan_S, const MatchObject& object, const std::vector<FreeSpaceView>& views,
                          const MatchConfig& config) {
  CheckConfig(config);
  DISHLOAD_THROW_UNLESS(views.empty() || !object.surface_M.empty(),
                        "object '" << object.name << "' has no surface samples for the free-space check");
  const PreparedScan scan = PrepareScan(scan_S, config);
  return MatchPrepared(scan, object.psi, object.shape, config, FreeSpaceInput{&object.surface_M, &views});
}

DatabaseMatchResult MatchToDatabase(const PointCloud& scan_S, const std::vector<MatchObject>& database,
                                    const std::vector<FreeSpaceView>& views, const MatchConfig& config) {
  CheckConfig(config);
  for (const MatchObject& object : database) {
    DISHLOAD_THROW_UNLESS(views.empty() || !object.surface_M.empty(),
                          "object '" << object.name << "' has no surface samples for the free-space check");
  }
  DISHLOAD_THROW_UNLESS(!database.empty(), "MatchToDatabase needs a non-empty database");
  const PreparedScan scan = PrepareScan(scan_S, config);
  const int n = static_cast<int>(database.size());
  std::vector<MatchResult> results(static_cast<size_t>(n));
  // Each object's fit is sequential and independent of the others: the thread count changes nothing.
  // Exceptions cannot leave an OpenMP region, so they are caught and rethrown after it.
  std::vector<std::string> errors(static_cast<size_t>(n));
#pragma omp parallel for schedule(dynamic, 1)
  for (int i = 0; i < n; ++i) {
    try {
      const MatchObject& object = database[static_cast<size_t>(i)];
      results[static_cast<size_t>(i)] =
          MatchPrepared(scan, object.psi, object.shape, config, FreeSpaceInput{&object.surface_M, &views});
    } catch (const std::exception& e) {
      errors[static_cast<size_t>(i)] = e.what();
    }
  }
  for (int i = 0; i < n; ++i) {
    if (!errors[static_cast<size_t>(i)].empty()) {
      throw InvalidInput("matching '" + database[static_cast<size_t>(i)].name + "': " + errors[static_cast<size_t>(i)]);
    }
  }
  DatabaseMatchResult out;
  for (int i = 0; i < n; ++i) {
    out.ranking.push_back(DatabaseMatch{i, database[static_cast<size_t>(i)].name, results[static_cast<size_t>(i)]});
  }
  std::stable_sort(out.ranking.begin(), out.ranking.end(), [](const DatabaseMatch& a, const DatabaseMatch& b) {
    return a.result.score < b.result.score;
  });
  out.winner = out.ranking[0].object;
  if (n > 1) {
    const double best = out.ranking[0].result.score, second = out.ranking[1].result.score;
    out.margin = second > 0.0 ? (second - best) / second : 0.0;
  }
  return out;
}

}  // namespace dishload
