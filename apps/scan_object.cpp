// scan_object: scan a database object standing on a table, register the views, segment the object from
// the table and match it against the database.
//
//   scan_object [--object dinner_plate] [--sensor swissranger] [--views 3] [--step 35] [--pose-error 0.03,5] [--seed S]
//               [--manifest FILE] [--cache-dir DIR] [--method gicp|icp] [--free-space on|off] --out PREFIX
//
// The object (from the manifest, its frame O: base centre, z up) stands at the centre of a 0.5 m x 0.5 m
// table box whose top is z = 0 of W, turned 30 degrees about z. The sensor looks at it from 0.8 m away and
// 0.6 m up; N turntable views swing it about the vertical axis through the object, --step degrees apart (35). The
// believed (kinematic) pose of every view but the first is perturbed by PerturbPose: translation sigma
// T / sqrt(3) per axis (so the RMS offset is T metres), angle sigma A degrees, from Pcg32(seed). The views
// are registered (RegisterViews, view 0 the anchor), the table plane is found and the object segmented
// (SegmentFromSupport with thresholds from the sensor's noise sigma at the aimed range: seeds above 3 sigma,
// or --min-height, and the footprint rule for the lower points) and the object's points are matched against every manifest object (MatchToDatabase with
// the views at their registered poses for the free-space check, unless --free-space off; level sets cached in
// --cache-dir, default PREFIX_cache). Prints the registration errors against the true poses, the winner,
// its scale, the pose error against the truth and the margin. Writes PREFIX_view_k.pcd (view k's points
// in W by its believed pose), PREFIX_merged.pcd and PREFIX_object.pcd (in W).
// Exit 1 with the message for a bad file (manifest, mesh, cache), 2 for bad usage.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <vector>

#include "common/cli.h"
#include "dishload/assets/scene.h"
#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/geometry/cloud_io.h"
#include "dishload/geometry/level_set.h"
#include "dishload/geometry/mesh_io.h"
#include "dishload/geometry/primitives.h"
#include "dishload/perception/match.h"
#include "dishload/perception/registration.h"
#include "dishload/sensor/range_sensor.h"

using namespace dishload;

namespace {

constexpr double kDeg = M_PI / 180.0;

double RotationAngle(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle(); }

int Main(int argc, char** argv) {
  cli::CommandLine cl("scan_object",
                      "Scans an object on a table from several views, registers them, segments and matches it.");
  cl.AddString("object", "dinner_plate", "manifest object to scan");
  cl.AddString("manifest", std::string(DISHLOAD_SOURCE_DIR) + "/assets/objects/manifest.csv", "object manifest");
  cl.AddString("sensor", "swissranger", "preset: swissranger, bumblebee or laser_line");
  cl.AddInt("views", 3, "turntable views (>= 1)");
  cl.AddDouble("step", 35.0, "turntable step between views (degrees, > 0)");
  cl.AddString("pose-error", "0.03,5", "kinematic pose error T,A: RMS offset T (m), angle sigma A (degrees)");
  cl.AddInt("seed", 1, "seed of the pose error and the sensor noise (>= 0)");
  cl.AddString("method", "gicp", "registration: gicp or icp (point to point; slides on the table plane)");
  cl.AddDouble("level-set-voxel", 0.003, "voxel of the database level sets (m)");
  cl.AddDouble("min-height", 0.0,
               "object seeds: higher than this above the table plane (m; 0: 3 sigma of the sensor's noise at the "
               "aimed range)");
  cl.AddString("cache-dir", "", "level-set cache directory (default PREFIX_cache)");
  cl.AddString("free-space", "on",
               "on: rank the fits also by how much of each object the range images saw through (match.h, "
               "free_space.h); off: the paper's D alone");
  cl.AddString("out", "", "output prefix");
  if (!cl.Parse(argc, argv)) return 0;
  const std::string prefix = cl.GetString("out");
  if (prefix.empty()) throw cli::UsageError("--out is required");
  const long long views = cl.GetInt("views");
  if (views < 1 || views > 36) throw cli::UsageError("--views must be in [1, 36], got " + std::to_string(views));
  const double step = cl.GetDouble("step");
  if (!(step > 0 && step <= 360)) throw cli::UsageError("--step must be in (0, 360] degrees");
  if (cl.GetInt("seed") < 0) throw cli::UsageError("--seed must be >= 0");
  const auto seed = static_cast<std::uint64_t>(cl.GetInt("seed"));
  const std::vector<double> pose_error = cli::ParseNumberList("pose-error", cl.GetString("pose-error"), 2);
  if (pose_error[0] < 0 || pose_error[1] < 0) throw cli::UsageError("--pose-error values must be >= 0");
  RegistrationConfig reg;
  reg.method = RegistrationMethod::kIcp;
  reg.voxel_size = 0.005;
  if (cl.GetString("method") == "gicp") {
    reg.method = RegistrationMethod::kGicp;
  } else if (cl.GetString("method") != "icp") {
    throw cli::UsageError("--method must be icp or gicp, got '" + cl.GetString("method") + "'");
  }
  const std::string free_space = cl.GetString("free-space");
  if (free_space != "on" && free_space != "off") {
    throw cli::UsageError("--free-space must be on or off, got '" + free_space + "'");
  }
  const double ls_voxel = cl.GetDouble("level-set-voxel");
  if (!(ls_voxel > 0 && ls_voxel < 0.1)) throw cli::UsageError("--level-set-voxel must be in (0, 0.1)");
  RangeSensorConfig sensor_config;
  try {
    sensor_config = RangeSensorPreset(cl.GetString("sensor"));
  } catch (const InvalidInput& e) {
    throw cli::UsageError(std::string("--sensor: ") + e.what());
  }
  sensor_config.seed = seed;
  const RangeSensor sensor(sensor_config);

  const std::vector<ObjectInfo> manifest = LoadManifest(cl.GetString("manifest"));
  const ObjectInfo* object = nullptr;
  std::string names;
  for (const ObjectInfo& o : manifest) {
    if (o.name == cl.GetString("object")) object = &o;
    names += (names.empty() ? "" : ", ") + o.name;
  }
  if (!object) throw cli::UsageError("--object: no '" + cl.GetString("object") + "' in the manifest (" + names + ")");

  // The scene: the table and the object on it.
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::AngleAxisd(30 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::vector<SceneMesh> scene(2);
  scene[0].tree = std::make_shared<const MeshTree>(MeshTree::Build(MakeBox({0.5, 0.5, 0.05})));
  scene[0].X_WM.translation() = Eigen::Vector3d(0, 0, -0.025);
  scene[1].tree = std::make_shared<const MeshTree>(MeshTree::Build(LoadMesh(object->mesh_path)));
  scene[1].X_WM = X_WO;

  const Eigen::Vector3d p_W_aim(0.0, 0.0, 0.03);
  const Eigen::Isometry3d X_WS0 = CalcLookAtPose({0.8, 0.0, 0.6}, p_W_aim);
  std::vector<double> theta;
  for (long long k = 0; k < views; ++k) theta.push_back(step * kDeg * static_cast<double>(k));
  const std::vector<Eigen::Isometry3d> X_WS_true = CalcTurntablePoses(X_WS0, Eigen::Vector3d::Zero(), theta);
  const std::vector<RangeScan> scans = sensor.ScanViews(scene, X_WS_true);
  Pcg32 rng(seed, 0x5ca7);
  std::vector<Eigen::Isometry3d> X_WS_init;
  std::vector<PointCloud> views_S;
  for (long long k = 0; k < views; ++k) {
    X_WS_init.push_back(k == 0 ? X_WS_true[k]
                               : PerturbPose(X_WS_true[k], pose_error[0] / std::sqrt(3.0), pose_error[1] * kDeg, &rng));
    PointCloud view_S;
    for (const Eigen::Vector3d& p : scans[k].CalcValidCloud().points) view_S.points.push_back(X_WS_true[k].inverse() * p);
    if (view_S.empty()) throw InvalidInput("view " + std::to_string(k) + " has no return: the object is out of view");
    PointCloud believed_W;
    for (const Eigen::Vector3d& p : view_S.points) believed_W.points.push_back(X_WS_init[k] * p);
    SavePointCloud(prefix + "_view_" + std::to_string(k) + ".pcd", believed_W);
    views_S.push_back(std::move(view_S));
  }
  std::printf("object %s on a table, sensor %s, %lld views, pose error %.3f m / %.1f deg, seed %llu\n",
              object->name.c_str(), sensor_config.name.c_str(), views, pose_error[0], pose_error[1],
              static_cast<unsigned long long>(seed));

  const RegistrationResult r = RegisterViews(views_S, X_WS_init, reg);
  for (long long k = 0; k < views; ++k) {
    const double dt0 = (X_WS_init[k].translation() - X_WS_true[k].translation()).norm();
    const double da0 = RotationAngle(X_WS_init[k].linear().transpose() * X_WS_true[k].linear());
    const double dt = (r.X_WS[k].translation() - X_WS_true[k].translation()).norm();
    const double da = RotationAngle(r.X_WS[k].linear().transpose() * X_WS_true[k].linear());
    std::printf("view %lld: %d points, %d outliers; pose error %.1f mm / %.2f deg -> %.1f mm / %.2f deg; fitness "
                "%.3g m^2%s\n",
                k, views_S[k].size(), r.num_outliers[k], dt0 * 1e3, da0 / kDeg, dt * 1e3, da / kDeg, r.fitness[k],
                r.converged[k] ? "" : " (not converged)");
  }
  SavePointCloud(prefix + "_merged.pcd", r.merged_W);
  // The segmentation's thresholds from the sensor's noise sigma at the aimed range (the robot knows both):
  // plane inliers within 2.5 sigma, object seeds above 3 sigma, and the footprint rule keeps the object's
  // points down to 2 sigma below the plane inside the seeds' footprint (a plate's 6 mm floor).
  const double sigma = sensor_config.CalcNoiseStd((X_WS0.translation() - p_W_aim).norm());
  SupportSegmentationConfig seg_config;
  seg_config.distance_threshold = std::max(0.002, 2.5 * sigma);
  seg_config.min_height = cl.GetDouble("min-height");
  if (!(seg_config.min_height >= 0)) throw cli::UsageError("--min-height must be >= 0");
  if (seg_config.min_height == 0) seg_config.min_height = std::max(0.003, 3.0 * sigma);
  seg_config.footprint_below = std::max(0.002, 2.0 * sigma);
  const SupportSegmentation seg = SegmentFromSupport(r.merged_W, seg_config);
  std::printf("table plane n = (%.4f, %.4f, %.4f), d = %.4f m; %d object points of %d (seeds above %.1f mm, %zu "
              "lower ones inside their footprint)\n",
              seg.n.x(), seg.n.y(), seg.n.z(), seg.d, seg.object.size(), r.merged_W.size(),
              seg_config.min_height * 1e3, seg.footprint_indices.size());
  SavePointCloud(prefix + "_object.pcd", seg.object);
  if (seg.object.size() < 3) throw InvalidInput("too few points above the table to match");

  LevelSetConfig ls;
  ls.voxel_size = ls_voxel;
  ls.padding = 0.02;
  const std::string cache = cl.Given("cache-dir") ? cl.GetString("cache-dir") : prefix + "_cache";
  const std::vector<MatchObject> database = BuildMatchDatabase(cl.GetString("manifest"), cache, ls);
  // Free space: the views at their registered poses, margin 3 sigma of the sensor's noise (at least 1 cm).
  std::vector<FreeSpaceView> free_views;
  if (free_space == "on") {
    for (size_t k = 0; k < scans.size(); ++k) free_views.emplace_back(sensor, scans[k], r.X_WS[k]);
  }
  MatchConfig match_config;
  match_config.free_space.margin = std::max(0.01, 3.0 * sigma);
  PointCloud object_points;
  object_points.points = seg.object.points;
  const DatabaseMatchResult m = MatchToDatabase(object_points, database, free_views, match_config);
  const MatchResult& best = m.ranking[0].result;
  // Truth: p_O = X_WO^-1 p_W, scale 1. The estimate maps W into the winner's frame: p_M = s R_MS p_W + p_MS.
  const Eigen::Vector3d p_WO_est = best.R_MS.transpose() * (-best.p_MS) / best.scale;
  const Eigen::Vector3d z_W_est = best.R_MS.transpose() * Eigen::Vector3d::UnitZ();
  const double axis_error = std::acos(std::min(1.0, z_W_est.dot(X_WO.linear().col(2))));
  const double rotation_error = RotationAngle(best.R_MS * X_WO.linear());
  std::printf("winner %s (%s), scale %.4f, margin %.3f, mean sq residual %.3g m^2, seen through %.1f%%%s\n",
              m.ranking[0].name.c_str(), m.ranking[0].name == object->name ? "correct" : "WRONG", best.scale, m.margin,
              best.mean_sq_residual, 100.0 * best.seen_through, free_views.empty() ? " (free space off)" : "");
  std::printf("pose error vs truth: origin %.1f mm, z axis %.2f deg, rotation %.2f deg (about z meaningless "
              "for revolved items)\n",
              (p_WO_est - X_WO.translation()).norm() * 1e3, axis_error / kDeg, rotation_error / kDeg);
  std::printf("wrote %s_view_0..%lld.pcd, %s_merged.pcd, %s_object.pcd\n", prefix.c_str(), views - 1, prefix.c_str(),
              prefix.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::Run("scan_object", [&] { return Main(argc, argv); });
}
