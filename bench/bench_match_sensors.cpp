// Database matching (paper IV.A) on ray-cast range images of the three sensor presets (issue 4's benchmark):
// top-1 identification over the whole 11-item database, pose and scale errors, and times on one thread,
// with 1 view and with 3 merged views, against PCL's scaled ICP from the same starts (same run, subset).
//
//   bench_match_sensors [scans_per_sensor=100] [out_dir=match_sensor_scans]
//
// Environment: BENCH_SENSORS=swissranger,bumblebee,laser_line (a comma-separated subset);
// BENCH_BASELINE_SCANS=N (default 10): the first N scans of each sensor also run the PCL baseline (0: none);
// BENCH_SEG_HEIGHT_ONLY=1: the segmentation's height rule alone (no footprint rule, the
// segmentation before the footprint rule); BENCH_REGISTER=1: the 3 views are merged by RegisterViews (GICP seeded by believed poses with 30 mm RMS /
// 5 deg error) instead of by their true poses; BENCH_NOISE_FREE=1 turns the sensors' noise and flying pixels
// off (a check of the pipeline); BENCH_NO_TABLE=1 scans the item alone (no table, no plane segmentation: the
// matcher's accuracy without the segmentation's losses); BENCH_VERBOSE=1 prints every scan (with the RMS
// residual of the true item's fit and the winner's); BENCH_FIRST_SCAN=K runs scenes K .. K + scans - 1 (a
// fresh set for a held-out check); BENCH_ONLY=3,17 runs only those scenes (diagnosis); BENCH_LEVEL_SET_VOXEL
// (m, default 0.002) the level sets' grid (cached per voxel size). out_dir/rankings.csv holds every item's
// fit to every scan (mean squared residual and scale), for offline analysis of ranking rules.
//
// Scene of scan n (the same for every sensor; the sensor's noise seed is 1 + 1000 k + n for sensor k in the
// list): Pcg32(1000, n) draws a database item, a scale a in [0.8, 1.2] (the mesh
// is scaled by a), upright or upside down (probability 1/2 each), a yaw in [0, 2 pi), a position within 5 cm
// of the centre of a 0.4 m x 0.4 m table (top at z = 0 of W), and a sensor 0.6-0.8 m from the item's middle
// at 30-60 deg elevation, any azimuth. The 3 views are turntable views 45 deg apart about the vertical axis
// through the item (view 0 is the 1-view scan). Our matcher gets the points with their normals (match.h,
// default MatchConfig). Each view: voxel 4 mm, statistical outlier removal,
// normals toward its sensor; the views merged (4 mm), the table plane segmented (SegmentFromSupport:
// inliers within max(2 mm, 2.5 sigma), seeds more than max(3 mm, 3 sigma) above it, and by the footprint
// rule the lower points inside the seeds' footprint down to max(2 mm, 2 sigma) below it, sigma the
// sensor's noise at the item's range, which a robot knows), outliers removed again. Level sets (2 mm) are cached in
// ./bench_match_cache (run from the build tree, shared with bench_match).
//
// Baseline: pcl::IterativeClosestPoint with TransformationEstimationSVDScale, scan (source) against each
// item's surface samples (target, 250k per m^2), from the matcher's 36 starting rotations (principal axes
// with 4 sign flips + 32 super-Fibonacci rotations, same translation and scale seeds), coarse to fine like
// the matcher (all starts 15 iterations on a 12 mm downsample, the best 3 20 iterations on 4 mm, the best
// 15 on the full scan); the item with the smallest mean squared nearest-sample distance over the full scan,
// divided by s^2 (scan units), wins.
//
// Files for bench/match_open3d.py in out_dir: scans/<sensor>_v<views>_<n>.xyz (object points and normals in
// W), items/<name>.xyz (the same surface samples with normals, in M), items.csv, uniform_rotations.csv and
// scans.csv (truth, seeds of the starts, and our and PCL's per-scan results).
// GCC 12 reports a false -Warray-bounds inside Eigen's Umeyama (a packet load of a 3-float vector) when PCL's
// ICP instantiates it for float, as in src/perception/registration.cpp; off for the whole file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <omp.h>

#include <Eigen/Eigenvalues>
#include <pcl/console/print.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation_svd_scale.h>
#include <pcl/search/kdtree.h>

#include "bench_util.h"
#include "dishload/assets/scene.h"
#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/geometry/cloud_io.h"
#include "dishload/geometry/cloud_ops.h"
#include "dishload/geometry/mesh_io.h"
#include "dishload/geometry/mesh_tree.h"
#include "dishload/geometry/primitives.h"
#include "dishload/perception/free_space.h"
#include "dishload/perception/match.h"
#include "dishload/perception/registration.h"
#include "dishload/sensor/range_sensor.h"

using dishload::MatchResult;
using dishload::PointCloud;
using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Matrix4d;
using Eigen::Vector3d;

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kVoxel = 0.004;  // m: views and their merge are downsampled to it (the matcher's fine_voxel)

struct Errors {
  double rotation_deg, translation_mm, scale_pct;
};

// Errors of `est` (p_M = s R_MS p_W + p_MS) against the truth p_W = a R_WO p_O + t_WO (O = M, so s = 1/a).
// For a revolved item only the direction of its axis (z of M) and the position of M's origin count.
Errors PoseErrors(const MatchResult& est, double a, const Matrix3d& R_WO, const Vector3d& t_WO, bool revolved) {
  Errors e{};
  const Matrix3d R_WO_est = est.R_MS.transpose();
  const double c = revolved ? R_WO_est.col(2).dot(R_WO.col(2)) : ((R_WO_est.transpose() * R_WO).trace() - 1.0) / 2.0;
  e.rotation_deg = std::acos(std::clamp(c, -1.0, 1.0)) / kDeg;
  const Vector3d origin_W_est = R_WO_est * (-est.p_MS) / est.scale;
  e.translation_mm = (origin_W_est - t_WO).norm() * 1000.0;
  e.scale_pct = std::abs(est.scale * a - 1.0) * 100.0;
  return e;
}

// Principal axes (columns, decreasing variance, det +1), centroid and RMS radius of points, as the matcher
// computes them for its starts.
struct Moments {
  Vector3d centroid{Vector3d::Zero()};
  Matrix3d axes{Matrix3d::Identity()};
  double rms_radius{0.0};
};

Moments CalcMoments(const std::vector<Vector3d>& p) {
  Moments m;
  for (const Vector3d& x : p) m.centroid += x;
  m.centroid /= static_cast<double>(p.size());
  Matrix3d cov = Matrix3d::Zero();
  for (const Vector3d& x : p) cov += (x - m.centroid) * (x - m.centroid).transpose();
  cov /= static_cast<double>(p.size());
  Eigen::SelfAdjointEigenSolver<Matrix3d> eig(cov);
  for (int k = 0; k < 3; ++k) m.axes.col(k) = eig.eigenvectors().col(2 - k);
  if (m.axes.determinant() < 0.0) m.axes.col(2) = -m.axes.col(2);
  m.rms_radius = std::sqrt(cov.trace());
  return m;
}

// The matcher's spread starts (match.h: super-Fibonacci spiral, Alexa 2022), regenerated here.
std::vector<Matrix3d> SpreadRotations(int n) {
  std::vector<Matrix3d> out;
  const double phi = std::sqrt(2.0), psi = 1.533751168755204288118041;
  for (int i = 0; i < n; ++i) {
    const double s = i + 0.5, r = std::sqrt(s / n), R = std::sqrt(1.0 - s / n);
    const double alpha = 2.0 * M_PI * s / phi, beta = 2.0 * M_PI * s / psi;
    const Eigen::Quaterniond q(r * std::sin(alpha), r * std::cos(alpha), R * std::sin(beta), R * std::cos(beta));
    out.push_back(q.normalized().toRotationMatrix());
  }
  return out;
}

// The matcher's starting rotations R_MS for a scan against an item.
std::vector<Matrix3d> StartRotations(const Matrix3d& axes_M, const Matrix3d& axes_S,
                                     const std::vector<Matrix3d>& spread) {
  std::vector<Matrix3d> out;
  for (const Vector3d& f : {Vector3d(1, 1, 1), Vector3d(1, -1, -1), Vector3d(-1, 1, -1), Vector3d(-1, -1, 1)}) {
    out.push_back(axes_M * f.asDiagonal() * axes_S.transpose());
  }
  out.insert(out.end(), spread.begin(), spread.end());
  return out;
}

using PclCloud = pcl::PointCloud<pcl::PointXYZ>;

PclCloud::Ptr ToPcl(const std::vector<Vector3d>& p) {
  PclCloud::Ptr c(new PclCloud);
  c->reserve(p.size());
  for (const Vector3d& x : p) {
    c->push_back(pcl::PointXYZ(static_cast<float>(x.x()), static_cast<float>(x.y()), static_cast<float>(x.z())));
  }
  return c;
}

// One item as the PCL baseline's target.
struct PclTarget {
  PclCloud::Ptr cloud;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree;
};

// Mean squared nearest-sample distance of T p over `p`, divided by s^2 (scan units).
double MeanSqResidual(const PclTarget& target, const std::vector<Vector3d>& p, const Matrix4d& T) {
  const double s = std::cbrt(T.topLeftCorner<3, 3>().determinant());
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  double sum = 0.0;
  for (const Vector3d& x : p) {
    const Vector3d y = T.topLeftCorner<3, 3>() * x + T.topRightCorner<3, 1>();
    pcl::PointXYZ q(static_cast<float>(y.x()), static_cast<float>(y.y()), static_cast<float>(y.z()));
    target.tree->nearestKSearch(q, 1, idx, d2);
    sum += d2[0];
  }
  return sum / static_cast<double>(p.size()) / (s * s);
}

struct PclFit {
  Matrix4d T{Matrix4d::Identity()};  // p_M = T p_W (scaled rotation)
  double mean_sq_residual{0.0};
};

Matrix4d RunPclIcp(const PclTarget& target, const PclCloud::Ptr& source, const Matrix4d& guess, double max_dist,
                   int iterations) {
  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
  icp.setTransformationEstimation(
      std::make_shared<pcl::registration::TransformationEstimationSVDScale<pcl::PointXYZ, pcl::PointXYZ>>());
  icp.setInputTarget(target.cloud);
  icp.setSearchMethodTarget(target.tree, /*force_no_recompute=*/true);  // after setInputTarget, which resets it
  icp.setInputSource(source);
  icp.setMaxCorrespondenceDistance(max_dist);
  icp.setMaximumIterations(iterations);
  icp.setTransformationEpsilon(1e-10);
  icp.setEuclideanFitnessEpsilon(1e-12);
  PclCloud aligned;
  icp.align(aligned, guess.cast<float>());
  return icp.getFinalTransformation().cast<double>();
}

// The baseline's best fit of the scan to one item from the matcher's starts, coarse to fine.
PclFit FitPcl(const PclTarget& target, const dishload::LevelSetShape& shape, const std::vector<Vector3d>& full,
              const std::vector<Vector3d>& fine, const std::vector<Vector3d>& coarse, const Moments& scan,
              const std::vector<Matrix3d>& spread) {
  const double s0 = std::clamp(shape.rms_radius / scan.rms_radius, 0.5, 2.0);
  const PclCloud::Ptr coarse_pcl = ToPcl(coarse), fine_pcl = ToPcl(fine), full_pcl = ToPcl(full);
  std::vector<PclFit> fits;
  for (const Matrix3d& R : StartRotations(shape.axes_M, scan.axes, spread)) {
    Matrix4d guess = Matrix4d::Identity();
    guess.topLeftCorner<3, 3>() = s0 * R;
    guess.topRightCorner<3, 1>() = shape.centroid_M - s0 * R * scan.centroid;
    PclFit f;
    f.T = RunPclIcp(target, coarse_pcl, guess, 0.05, 15);
    f.mean_sq_residual = MeanSqResidual(target, coarse, f.T);
    fits.push_back(f);
  }
  std::stable_sort(fits.begin(), fits.end(), [](const PclFit& a, const PclFit& b) {
    return a.mean_sq_residual < b.mean_sq_residual;
  });
  PclFit best;
  best.mean_sq_residual = INFINITY;
  for (size_t i = 0; i < std::min<size_t>(3, fits.size()); ++i) {
    PclFit f;
    f.T = RunPclIcp(target, fine_pcl, fits[i].T, 0.02, 20);
    f.mean_sq_residual = MeanSqResidual(target, fine, f.T);
    if (f.mean_sq_residual < best.mean_sq_residual) best = f;
  }
  best.T = RunPclIcp(target, full_pcl, best.T, 0.01, 15);
  best.mean_sq_residual = MeanSqResidual(target, full, best.T);
  return best;
}

MatchResult ToMatchResult(const Matrix4d& T) {
  MatchResult r;
  r.scale = std::cbrt(T.topLeftCorner<3, 3>().determinant());
  Eigen::JacobiSVD<Matrix3d> svd(T.topLeftCorner<3, 3>() / r.scale, Eigen::ComputeFullU | Eigen::ComputeFullV);
  r.R_MS = svd.matrixU() * svd.matrixV().transpose();
  r.p_MS = T.topRightCorner<3, 1>();
  return r;
}

double EnvDouble(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::atof(v) : fallback;
}

// "3,17,40" -> {3, 17, 40}; empty -> {}.
std::vector<int> ParseIndexList(const std::string& text) {
  std::vector<int> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(std::atoi(item.c_str()));
  }
  return out;
}

int EnvInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : fallback;
}

// The object's points in W from views_S[k] (sensor frame) placed by X_WS[k]: per view a kVoxel
// downsample, statistical outlier removal and normals toward its sensor; the views merged (kVoxel), the table
// plane segmented and outliers removed again. `sigma`: the sensor's depth noise at the item's range; the
// plane's RANSAC inliers are within max(2 mm, 2.5 sigma) of it, the seeds every point more than
// max(3 mm, 3 sigma) above it; the footprint rule keeps the lower points inside the seeds' footprint (an
// upright plate's floor is 6 mm high, under 3 sigma at SwissRanger noise) down to max(2 mm, 2 sigma) below.
PointCloud SegmentObject(const std::vector<PointCloud>& views_S, const std::vector<Isometry3d>& X_WS,
                         double sigma, bool no_table) {
  PointCloud merged_W;
  for (size_t k = 0; k < views_S.size(); ++k) {
    PointCloud v;
    for (const Vector3d& p : views_S[k].points) v.points.push_back(X_WS[k] * p);
    v = dishload::RemoveStatisticalOutliers(dishload::VoxelDownsample(v, kVoxel), {});
    dishload::NormalEstimationConfig ne;
    ne.k = 12;
    ne.viewpoint = X_WS[k].translation();
    dishload::EstimateNormals(&v, ne);
    merged_W.points.insert(merged_W.points.end(), v.points.begin(), v.points.end());
    merged_W.normals.insert(merged_W.normals.end(), v.normals.begin(), v.normals.end());
  }
  merged_W = dishload::VoxelDownsample(merged_W, kVoxel);
  if (no_table) return dishload::RemoveStatisticalOutliers(merged_W, {});
  dishload::SupportSegmentationConfig seg;
  seg.distance_threshold = std::max(0.002, 2.5 * sigma);
  seg.min_height = std::max(0.003, 3.0 * sigma);
  seg.footprint_below = std::max(0.002, 2.0 * sigma);
  if (EnvInt("BENCH_SEG_HEIGHT_ONLY", 0) != 0) seg.footprint_margin = -1;  // the height rule alone
  return dishload::RemoveStatisticalOutliers(dishload::SegmentFromSupport(merged_W, seg).object, {});
}

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}


// Per-scan results of one method.
struct Outcome {
  bool ran{false};
  int winner{-1};
  Errors e{};
  double object_ms{0.0}, database_ms{0.0};
  double true_rms_mm{0.0}, winner_rms_mm{0.0};  // sqrt(mean_sq_residual) of the true item's and the winner's fit
};

struct Stats {
  int n{0}, correct{0};
  std::vector<double> rot, trn, scl, obj_ms, db_ms;
  void Add(const Outcome& o, int item) {
    ++n;
    correct += o.winner == item;
    rot.push_back(o.e.rotation_deg);
    trn.push_back(o.e.translation_mm);
    scl.push_back(o.e.scale_pct);
    obj_ms.push_back(o.object_ms);
    db_ms.push_back(o.database_ms);
  }
  double top1() const { return n ? 100.0 * correct / n : 0.0; }
};

void PrintRow(const std::string& sensor, int views, const char* method, const Stats& s) {
  using dishload::bench::Quantile;
  std::printf("%-12s %5d %-11s %5d %7.1f %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f %9.1f %9.0f\n", sensor.c_str(), views,
              method, s.n, s.top1(), Quantile(s.rot, 0.5), Quantile(s.rot, 0.9), Quantile(s.trn, 0.5),
              Quantile(s.trn, 0.9), Quantile(s.scl, 0.5), Quantile(s.scl, 0.9), Quantile(s.obj_ms, 0.5),
              Quantile(s.db_ms, 0.5));
}

void AddJson(dishload::bench::JsonLine* json, const std::string& key, const Stats& s) {
  using dishload::bench::Quantile;
  json->Add(key + "_n", s.n);
  json->Add(key + "_top1_pct", s.top1());
  json->Add(key + "_rot_med_deg", Quantile(s.rot, 0.5));
  json->Add(key + "_trans_med_mm", Quantile(s.trn, 0.5));
  json->Add(key + "_scale_med_pct", Quantile(s.scl, 0.5));
  json->Add(key + "_scale_p90_pct", Quantile(s.scl, 0.9));
  json->Add(key + "_object_ms_med", Quantile(s.obj_ms, 0.5));
  json->Add(key + "_database_ms_med", Quantile(s.db_ms, 0.5));
}

std::string Row(const Matrix3d& R) {
  std::ostringstream os;
  os.precision(17);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) os << (i || j ? "," : "") << R(i, j);
  }
  return os.str();
}

std::string Row(const Vector3d& v) {
  std::ostringstream os;
  os.precision(17);
  os << v.x() << "," << v.y() << "," << v.z();
  return os.str();
}

}  // namespace

int main(int argc, char** argv) {
  const int num_scans = argc > 1 ? std::atoi(argv[1]) : 100;
  const std::string out_dir = argc > 2 ? argv[2] : "match_sensor_scans";
  const int baseline_scans = EnvInt("BENCH_BASELINE_SCANS", 10);
  const int first_scan = EnvInt("BENCH_FIRST_SCAN", 0);
  const bool free_space = EnvInt("BENCH_FREE_SPACE", 1) != 0;
  const double free_space_weight = EnvDouble("BENCH_FREE_SPACE_WEIGHT", -1.0);  // < 0: MatchConfig's default  // scenes first_scan .. first_scan + scans - 1
  const bool register_views = EnvInt("BENCH_REGISTER", 0) != 0;
  const bool noise_free = EnvInt("BENCH_NOISE_FREE", 0) != 0;
  const bool no_table = EnvInt("BENCH_NO_TABLE", 0) != 0;
  const bool verbose = std::getenv("BENCH_VERBOSE") != nullptr;
  const std::vector<std::string> sensors =
      Split(std::getenv("BENCH_SENSORS") ? std::getenv("BENCH_SENSORS") : "swissranger,bumblebee,laser_line");
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  omp_set_num_threads(1);  // every match on one thread; the ray casts ask for 2 explicitly

  const std::string manifest = std::string(DISHLOAD_SOURCE_DIR) + "/assets/objects/manifest.csv";
  dishload::LevelSetConfig ls;
  ls.voxel_size = EnvDouble("BENCH_LEVEL_SET_VOXEL", 0.002);
  ls.padding = 0.02;
  const std::string cache_dir =
      ls.voxel_size == 0.002 ? std::string("bench_match_cache")
                             : "bench_match_cache_" + std::to_string(static_cast<int>(std::lround(ls.voxel_size * 1e5))) + "e-5";
  const std::vector<int> only = ParseIndexList(std::getenv("BENCH_ONLY") ? std::getenv("BENCH_ONLY") : "");
  const double t_db0 = dishload::bench::NowSeconds();
  const auto database = dishload::BuildMatchDatabase(manifest, cache_dir, ls);
  const double t_db = dishload::bench::NowSeconds() - t_db0;
  const auto objects = dishload::LoadManifest(manifest);
  const int num_items = static_cast<int>(objects.size());

  namespace fs = std::filesystem;
  fs::create_directories(out_dir + "/scans");
  fs::create_directories(out_dir + "/items");
  const std::vector<Matrix3d> spread = SpreadRotations(dishload::MatchConfig{}.num_uniform_starts);
  {
    std::ofstream f(out_dir + "/uniform_rotations.csv");
    f << "r00,r01,r02,r10,r11,r12,r20,r21,r22\n";
    for (const Matrix3d& R : spread) f << Row(R) << "\n";
  }
  std::vector<dishload::TriangleMesh> meshes;
  std::vector<PclTarget> targets;
  std::vector<bool> revolved;
  {
    std::ofstream f(out_dir + "/items.csv");
    f << "index,name,mesh,samples,revolved,cx,cy,cz,a00,a01,a02,a10,a11,a12,a20,a21,a22,rms_radius\n";
    for (int j = 0; j < num_items; ++j) {
      meshes.push_back(dishload::LoadMesh(objects[j].mesh_path));
      dishload::SurfaceSamplingConfig sc;
      sc.points_per_m2 = 250e3;
      sc.seed = 7 + j;
      const PointCloud samples = dishload::SampleMeshSurface(meshes.back(), sc);
      const std::string path = fs::absolute(out_dir + "/items/" + objects[j].name + ".xyz").string();
      dishload::SavePointCloud(path, samples);
      PclTarget t;
      t.cloud = ToPcl(samples.points);
      t.tree.reset(new pcl::search::KdTree<pcl::PointXYZ>);
      t.tree->setInputCloud(t.cloud);
      targets.push_back(t);
      revolved.push_back(objects[j].item_class != dishload::ItemClass::kMug);
      const auto& sh = database[j].shape;
      f << j << "," << objects[j].name << "," << fs::absolute(objects[j].mesh_path).string() << "," << path << ","
        << int(revolved.back()) << "," << Row(sh.centroid_M) << "," << Row(sh.axes_M) << "," << sh.rms_radius
        << "\n";
    }
  }
  std::ofstream truth(out_dir + "/scans.csv");
  truth << "sensor,views,n,file,item,item_name,scale_a,R00,R01,R02,R10,R11,R12,R20,R21,R22,tx,ty,tz,revolved,"
           "num_points,sx,sy,sz,s00,s01,s02,s10,s11,s12,s20,s21,s22,scan_rms,baseline,"
           "ours_winner,ours_rot_deg,ours_trans_mm,ours_scale_pct,ours_object_ms,ours_database_ms,"
           "pcl_winner,pcl_rot_deg,pcl_trans_mm,pcl_scale_pct,pcl_object_ms,pcl_database_ms\n";
  truth.precision(17);
  // Every item's fit to every scan: the whole ranking, for offline analysis of ranking rules.
  std::ofstream rankings(out_dir + "/rankings.csv");
  rankings << "sensor,views,n,item,object,mean_sq_residual,scale,seen_through,score\n";
  rankings.precision(17);

  const auto table_tree = std::make_shared<const dishload::MeshTree>(
      dishload::MeshTree::Build(dishload::MakeBox({0.4, 0.4, 0.05})));
  const dishload::MatchConfig config;
  dishload::bench::JsonLine json("match_sensors");
  json.Add("scans_per_sensor", num_scans);
  json.Add("baseline_scans_per_sensor", baseline_scans);
  json.Add("views_merged_by", register_views ? "RegisterViews_gicp" : "true_poses");
  json.Add("noise_free", noise_free ? 1 : 0);
  json.Add("no_table", no_table ? 1 : 0);
  json.Add("free_space", free_space ? 1 : 0);
  json.Add("free_space_weight", free_space_weight >= 0.0 ? free_space_weight : config.free_space_weight);
  json.Add("database_load_s", t_db);
  std::printf("database: %d items, level sets at %.1f mm, loaded/built in %.2f s; %d scans per sensor, PCL baseline "
              "on the first %d; views merged by %s\n",
              num_items, ls.voxel_size * 1e3, t_db, num_scans, baseline_scans, register_views ? "RegisterViews (GICP)" : "true poses");
  struct Row3 {
    std::string sensor;
    int views;
    Stats ours, ours_sub, pcl;
  };
  std::vector<Row3> results;
  const double t_start = dishload::bench::NowSeconds();
  int num_failures = 0;  // scans whose registration or segmentation threw (counted as misses)
  for (size_t si = 0; si < sensors.size(); ++si) {
    const dishload::RangeSensorConfig preset = dishload::RangeSensorPreset(sensors[si]);
    Row3 r1{sensors[si], 1, {}, {}, {}}, r3{sensors[si], 3, {}, {}, {}};
    for (int n = first_scan; n < first_scan + num_scans; ++n) {
      if (!only.empty() && std::find(only.begin(), only.end(), n) == only.end()) continue;
      dishload::Pcg32 rng(1000, static_cast<std::uint64_t>(n));  // the same scenes for every sensor
      const int item = static_cast<int>(rng.Below(static_cast<std::uint32_t>(num_items)));
      const double a = rng.Uniform(0.8, 1.2);
      const bool flip = rng.Uniform() < 0.5;
      const double yaw = rng.Uniform(0.0, 2.0 * M_PI);
      const Vector3d xy = rng.UniformInBox(Vector3d(-0.05, -0.05, 0), Vector3d(0.05, 0.05, 0));
      const double az = rng.Uniform(0.0, 2.0 * M_PI), el = rng.Uniform(30.0, 60.0) * kDeg;
      const double dist = rng.Uniform(0.6, 0.8);
      // The item scaled by a in its frame O (= M), posed on the table.
      dishload::TriangleMesh mesh = meshes[item];
      for (Vector3d& v : mesh.vertices) v *= a;
      Isometry3d X_WO = Isometry3d::Identity();
      X_WO.linear() = (Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) *
                       Eigen::AngleAxisd(flip ? M_PI : 0.0, Vector3d::UnitX())).toRotationMatrix();
      double z_min = INFINITY, z_max = -INFINITY;
      for (const Vector3d& v : mesh.vertices) {
        z_min = std::min(z_min, (X_WO.linear() * v).z());
        z_max = std::max(z_max, (X_WO.linear() * v).z());
      }
      X_WO.translation() = Vector3d(xy.x(), xy.y(), -z_min);
      std::vector<dishload::SceneMesh> scene(2);
      scene[0].tree = table_tree;
      scene[0].X_WM.translation() = Vector3d(0, 0, -0.025);
      scene[1].tree = std::make_shared<const dishload::MeshTree>(dishload::MeshTree::Build(mesh));
      scene[1].X_WM = X_WO;
      if (no_table) scene.erase(scene.begin());
      const Vector3d middle(xy.x(), xy.y(), 0.5 * (z_max - z_min));
      const Vector3d eye =
          middle + dist * Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const std::vector<Isometry3d> X_WS_true = dishload::CalcTurntablePoses(
          dishload::CalcLookAtPose(eye, middle), middle, {0.0, 45.0 * kDeg, 90.0 * kDeg});
      dishload::RangeSensorConfig sensor_config = noise_free ? preset.WithoutNoise() : preset;
      sensor_config.seed = 1 + 1000 * si + static_cast<std::uint64_t>(n);
      const dishload::RangeSensor sensor(sensor_config);
      const std::vector<dishload::RangeScan> scans = sensor.ScanViews(scene, X_WS_true, /*num_threads=*/2);

      for (const int views : {1, 3}) {
        // The poses the views are merged by: the truth, or registration seeded by perturbed poses.
        std::vector<Isometry3d> X_WS_used(X_WS_true.begin(), X_WS_true.begin() + views);
        std::vector<PointCloud> views_S(views);
        for (int k = 0; k < views; ++k) {
          for (const Vector3d& p : scans[k].CalcValidCloud().points) {
            views_S[k].points.push_back(X_WS_true[k].inverse() * p);
          }
        }
        PointCloud object;
        try {
          if (register_views && views > 1) {
            dishload::Pcg32 pose_rng(77, static_cast<std::uint64_t>(n));
            std::vector<Isometry3d> X_WS_init{X_WS_true[0]};
            for (int k = 1; k < views; ++k) {
              X_WS_init.push_back(dishload::PerturbPose(X_WS_true[k], 0.03 / std::sqrt(3.0), 5.0 * kDeg, &pose_rng));
            }
            dishload::RegistrationConfig reg;
            reg.method = dishload::RegistrationMethod::kGicp;
            X_WS_used = dishload::RegisterViews(views_S, X_WS_init, reg).X_WS;
          }
          object = SegmentObject(views_S, X_WS_used, sensor_config.CalcNoiseStd(dist), no_table);
        } catch (const dishload::Error& e) {
          ++num_failures;
          std::printf("  %s v%d #%d: %s\n", sensors[si].c_str(), views, n, e.what());
          object = PointCloud();
        }
        const std::string file =
            out_dir + "/scans/" + sensors[si] + "_v" + std::to_string(views) + "_" + std::to_string(n) + ".xyz";
        if (!object.empty()) dishload::SavePointCloud(file, object);
        const bool baseline = n - first_scan < baseline_scans;
        Outcome ours, pcl;
        Moments moments;
        if (object.size() >= 30) {
          moments = CalcMoments(object.points);
          // The views this scan came from, for the free-space check (margin: 3 sigma of the sensor's noise).
          std::vector<dishload::FreeSpaceView> free_views;
          if (free_space) {
            for (int k = 0; k < views; ++k) free_views.emplace_back(sensor, scans[k], X_WS_used[static_cast<size_t>(k)]);
          }
          dishload::MatchConfig match_config = config;
          match_config.free_space.margin = std::max(0.01, 3.0 * sensor_config.CalcNoiseStd(dist));
          if (free_space_weight >= 0.0) match_config.free_space_weight = free_space_weight;
          const double t0 = dishload::bench::NowSeconds();
          const MatchResult own = dishload::MatchToObject(object, database[item], free_views, match_config);
          const double t1 = dishload::bench::NowSeconds();
          const auto ranked = dishload::MatchToDatabase(object, database, free_views, match_config);
          const double t2 = dishload::bench::NowSeconds();
          ours = {true, ranked.winner, PoseErrors(own, a, X_WO.linear(), X_WO.translation(), revolved[item]),
                  (t1 - t0) * 1e3, (t2 - t1) * 1e3};
          for (const auto& m : ranked.ranking) {
            rankings << sensors[si] << "," << views << "," << n << "," << item << "," << m.object << ","
                     << m.result.mean_sq_residual << "," << m.result.scale << "," << m.result.seen_through << ","
                     << m.result.score << "\n";
            if (m.object == item) ours.true_rms_mm = std::sqrt(m.result.mean_sq_residual) * 1e3;
            if (m.object == ranked.winner) ours.winner_rms_mm = std::sqrt(m.result.mean_sq_residual) * 1e3;
          }
          if (baseline) {
            const std::vector<Vector3d> fine = dishload::VoxelDownsample(object, config.fine_voxel).points;
            const std::vector<Vector3d> coarse = dishload::VoxelDownsample(object, config.coarse_voxel).points;
            double best = INFINITY, total_ms = 0.0;
            for (int j = 0; j < num_items; ++j) {
              const double s0 = dishload::bench::NowSeconds();
              const PclFit f = FitPcl(targets[j], database[j].shape, object.points, fine, coarse, moments, spread);
              const double ms = (dishload::bench::NowSeconds() - s0) * 1e3;
              total_ms += ms;
              if (f.mean_sq_residual < best) {
                best = f.mean_sq_residual;
                pcl.winner = j;
              }
              if (j == item) {
                pcl.object_ms = ms;
                pcl.e = PoseErrors(ToMatchResult(f.T), a, X_WO.linear(), X_WO.translation(), revolved[item]);
              }
            }
            pcl.ran = true;
            pcl.database_ms = total_ms;
          }
        } else {
          ours.ran = true;  // too few points: a miss with no pose
          ours.e = {180.0, 1e3, 100.0};
          pcl = ours;
          pcl.ran = baseline;
        }
        Row3& r = views == 1 ? r1 : r3;
        r.ours.Add(ours, item);
        if (pcl.ran) {
          r.ours_sub.Add(ours, item);
          r.pcl.Add(pcl, item);
        }
        if (verbose) {
          std::printf("  %-11s v%d #%-3d %-20s a %.3f %s pts %5d -> %-20s rot %6.2f trn %6.2f scl %5.2f%% %6.1f ms rms %.3f/%.3f mm%s\n",
                      sensors[si].c_str(), views, n, objects[item].name.c_str(), a, flip ? "down" : "up  ",
                      object.size(), ours.winner >= 0 ? objects[ours.winner].name.c_str() : "-", ours.e.rotation_deg,
                      ours.e.translation_mm, ours.e.scale_pct, ours.database_ms, ours.true_rms_mm, ours.winner_rms_mm,
                      pcl.ran ? (" | pcl -> " + (pcl.winner >= 0 ? objects[pcl.winner].name : std::string("-"))).c_str()
                              : "");
        }
        truth << sensors[si] << "," << views << "," << n << "," << fs::absolute(file).string() << "," << item << ","
              << objects[item].name << "," << a << "," << Row(Matrix3d(X_WO.linear())) << ","
              << Row(Vector3d(X_WO.translation())) << "," << int(revolved[item]) << "," << object.size() << ","
              << Row(moments.centroid) << "," << Row(moments.axes) << "," << moments.rms_radius << "," << int(pcl.ran)
              << "," << ours.winner << "," << ours.e.rotation_deg << "," << ours.e.translation_mm << ","
              << ours.e.scale_pct << "," << ours.object_ms << "," << ours.database_ms << "," << pcl.winner << ","
              << pcl.e.rotation_deg << "," << pcl.e.translation_mm << "," << pcl.e.scale_pct << "," << pcl.object_ms
              << "," << pcl.database_ms << "\n";
      }
    }
    results.push_back(r1);
    results.push_back(r3);
  }
  truth.close();
  const double t_total = dishload::bench::NowSeconds() - t_start;

  std::printf("\n%-12s %5s %-11s %5s %7s %8s %8s %8s %8s %8s %8s %9s %9s\n", "sensor", "views", "method", "scans",
              "top1%", "rot_med", "rot_p90", "trn_med", "trn_p90", "scl_med%", "scl_p90%", "obj_ms", "db_ms");
  for (const Row3& r : results) {
    PrintRow(r.sensor, r.views, "ours", r.ours);
    if (r.pcl.n > 0) {
      PrintRow(r.sensor, r.views, "ours(sub)", r.ours_sub);
      PrintRow(r.sensor, r.views, "pcl_icp", r.pcl);
      const double ratio =
          dishload::bench::Quantile(r.pcl.obj_ms, 0.5) / dishload::bench::Quantile(r.ours_sub.obj_ms, 0.5);
      std::printf("%-12s %5d pcl/ours object-match time %.1fx\n", r.sensor.c_str(), r.views, ratio);
      json.Add(r.sensor + "_v" + std::to_string(r.views) + "_pcl_over_ours_object_time", ratio);
    }
    const std::string key = r.sensor + "_v" + std::to_string(r.views);
    AddJson(&json, key + "_ours", r.ours);
    if (r.pcl.n > 0) {
      AddJson(&json, key + "_ours_sub", r.ours_sub);
      AddJson(&json, key + "_pcl", r.pcl);
    }
  }
  std::printf("scans and truths for bench/match_open3d.py in %s (scans.csv); %d scans failed before matching; "
              "total %.0f s\n",
              out_dir.c_str(), num_failures, t_total);
  json.Add("total_s", t_total);
  json.Add("failed_scans", num_failures);
  json.Print();
  return 0;
}
