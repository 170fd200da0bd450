// Database matching (paper IV.A) on synthetic partial scans of the kitchen database: top-1 accuracy, pose
// errors (modulo the rotational symmetry of revolved items) and times, for 1 and 3 merged views, on one
// thread. Usage: bench_match [num_scans=50] [voxel_mm=2] [samples_per_view=3000]. Environment:
// BENCH_VERBOSE=1 prints every scan; BENCH_NOISE=<m> fixes the noise sigma (default uniform in 1-3 mm);
// BENCH_SEED=<k> draws another scan set (default 0, the set of the figures in BENCHMARKS.md);
// BENCH_THROUGH_WALL=0 turns MatchConfig::through_wall_correction off (the figures before it).
// The noise is added to the object before scaling, so it is a * sigma in the scan (a in [0.8, 1.2]).
// Level sets are cached in ./bench_match_cache (run from the build tree).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include <omp.h>

#include "bench_util.h"
#include "dishload/assets/scene.h"
#include "dishload/core/random.h"
#include "dishload/geometry/cloud_ops.h"
#include "dishload/geometry/mesh_io.h"
#include "dishload/geometry/mesh_tree.h"
#include "dishload/perception/match.h"
#include "dishload/perception/synthetic_scan.h"

using dishload::MatchConfig;
using dishload::MatchResult;
using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

struct Errors {
  double rotation_deg, translation_mm, scale_pct;
};

// Errors of `est` against the truth p_S = a R_SM p_M + t_SM (so s = 1/a, R_MS = R_SM^T). For a revolved
// item only the direction of the axis (z of M) and the position of M's origin count.
Errors PoseErrors(const MatchResult& est, double a, const Matrix3d& R_SM, const Vector3d& t_SM, bool revolved) {
  Errors e{};
  const Matrix3d R_SM_est = est.R_MS.transpose();
  if (revolved) {
    const double c = std::clamp((R_SM_est.col(2)).dot(R_SM.col(2)), -1.0, 1.0);
    e.rotation_deg = std::acos(c) * 180.0 / M_PI;
  } else {
    const double c = std::clamp(((R_SM_est.transpose() * R_SM).trace() - 1.0) / 2.0, -1.0, 1.0);
    e.rotation_deg = std::acos(c) * 180.0 / M_PI;
  }
  const Vector3d origin_S_est = R_SM_est * (-est.p_MS) / est.scale;
  e.translation_mm = (origin_S_est - t_SM).norm() * 1000.0;
  e.scale_pct = std::abs(est.scale * a - 1.0) * 100.0;
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  const int num_scans = argc > 1 ? std::atoi(argv[1]) : 50;
  const double voxel_mm = argc > 2 ? std::atof(argv[2]) : 2.0;
  const int samples = argc > 3 ? std::atoi(argv[3]) : 3000;  // surface samples per view, before culling
  omp_set_num_threads(1);
  const bool verbose = std::getenv("BENCH_VERBOSE") != nullptr;
  const std::uint64_t seed = std::getenv("BENCH_SEED") != nullptr ? std::strtoull(std::getenv("BENCH_SEED"), nullptr, 10) : 0;
  const std::string manifest = std::string(DISHLOAD_SOURCE_DIR) + "/assets/objects/manifest.csv";
  dishload::LevelSetConfig ls;
  ls.voxel_size = voxel_mm * 1e-3;
  ls.padding = 0.02;
  const double t_db0 = dishload::bench::NowSeconds();
  const auto database = dishload::BuildMatchDatabase(manifest, "bench_match_cache", ls);
  const double t_db = dishload::bench::NowSeconds() - t_db0;
  const auto objects = dishload::LoadManifest(manifest);
  std::vector<dishload::MeshTree> trees;
  for (const auto& o : objects) trees.push_back(dishload::MeshTree::Build(dishload::LoadMesh(o.mesh_path)));

  MatchConfig config;
  // BENCH_THROUGH_WALL=0 turns the through-wall correction off (MatchConfig::through_wall_correction).
  if (const char* e = std::getenv("BENCH_THROUGH_WALL")) config.through_wall_correction = std::atoi(e) != 0;
  dishload::bench::JsonLine json("match");
  json.Add("num_scans", num_scans);
  json.Add("voxel_mm", voxel_mm);
  json.Add("seed", static_cast<double>(seed));
  json.Add("database_load_s", t_db);
  std::printf("database: %zu objects, level sets at %.1f mm, loaded/built in %.2f s\n", database.size(), voxel_mm,
              t_db);
  std::printf("%-6s %-7s %7s %9s %9s %9s %9s %9s %9s %10s %10s\n", "views", "normals", "top1%", "rot_med",
              "rot_p90", "trn_med", "trn_p90", "scl_med%", "scl_p90%", "obj_ms", "db_ms");
  for (const auto& [views, normals] : {std::pair{1, false}, std::pair{1, true}, std::pair{3, false}, std::pair{3, true}}) {
    dishload::Pcg32 rng(1234 + views + 1000 * seed);  // the same scans with and without normals
    int correct = 0;
    std::vector<double> rot, trn, scl, obj_ms, db_ms;
    for (int n = 0; n < num_scans; ++n) {
      const int item = static_cast<int>(rng.Below(static_cast<std::uint32_t>(objects.size())));
      const Vector3d centre = database[item].shape.centroid_M;
      std::vector<Vector3d> eyes;
      for (int v = 0; v < views; ++v) eyes.push_back(centre + 0.6 * rng.UnitVector());
      dishload::SyntheticScanConfig sc;
      sc.samples_per_view = samples;
      sc.noise_sigma = rng.Uniform(0.001, 0.003);
      if (const char* e = std::getenv("BENCH_NOISE")) sc.noise_sigma = std::atof(e);
      dishload::PointCloud scan_M;  // per view: points, and normals toward that view's sensor
      for (int v = 0; v < views; ++v) {
        sc.seed = 100 + 7 * n + v + 100000 * seed;
        dishload::PointCloud view;
        view.points = dishload::SimulatePartialScan(trees[item], {eyes[v]}, sc);
        if (view.size() < 3) continue;
        dishload::NormalEstimationConfig ne;
        ne.k = 12;
        ne.viewpoint = eyes[v];
        dishload::EstimateNormals(&view, ne);
        scan_M.points.insert(scan_M.points.end(), view.points.begin(), view.points.end());
        scan_M.normals.insert(scan_M.normals.end(), view.normals.begin(), view.normals.end());
      }
      const std::vector<Vector3d>& p_M = scan_M.points;
      const double a = rng.Uniform(0.8, 1.2);
      const Matrix3d R_SM = rng.Rotation().toRotationMatrix();
      const Vector3d t_SM = rng.UniformInBox(Vector3d(-0.5, -0.5, 0.0), Vector3d(0.5, 0.5, 1.0));
      dishload::PointCloud scan_S;
      for (const Vector3d& p : p_M) scan_S.points.push_back(a * (R_SM * p) + t_SM);
      if (normals) {
        for (const Vector3d& nm : scan_M.normals) scan_S.normals.push_back(R_SM * nm);
      }
      const std::vector<Vector3d>& p_S = scan_S.points;
      if (p_S.size() < 10) {
        --n;
        continue;
      }
      const double t0 = dishload::bench::NowSeconds();
      const MatchResult own = dishload::MatchToObject(scan_S, database[item].psi, database[item].shape, config);
      const double t1 = dishload::bench::NowSeconds();
      const auto ranked = dishload::MatchToDatabase(scan_S, database, config);
      const double t2 = dishload::bench::NowSeconds();
      obj_ms.push_back((t1 - t0) * 1e3);
      db_ms.push_back((t2 - t1) * 1e3);
      if (ranked.winner == item) ++correct;
      const Errors e = PoseErrors(own, a, R_SM, t_SM, objects[item].item_class != dishload::ItemClass::kMug);
      if (verbose) {
        std::printf("  %-20s pts %5zu a %.3f  scale err %+6.2f%%  rot %6.2f deg  trn %6.2f mm  msr %.2e  it %d  -> %s (margin %.3f)\n",
                    objects[item].name.c_str(), p_S.size(), a, (own.scale * a - 1.0) * 100.0, e.rotation_deg,
                    e.translation_mm, own.mean_sq_residual, own.iterations, database[ranked.winner].name.c_str(),
                    ranked.margin);
      }
      rot.push_back(e.rotation_deg);
      trn.push_back(e.translation_mm);
      scl.push_back(e.scale_pct);
    }
    using dishload::bench::Quantile;
    const double top1 = 100.0 * correct / num_scans;
    std::printf("%-6d %-7s %7.1f %9.2f %9.2f %9.2f %9.2f %9.2f %9.2f %10.1f %10.1f\n", views, normals ? "yes" : "no", top1, Quantile(rot, 0.5),
                Quantile(rot, 0.9), Quantile(trn, 0.5), Quantile(trn, 0.9), Quantile(scl, 0.5), Quantile(scl, 0.9),
                Quantile(obj_ms, 0.5), Quantile(db_ms, 0.5));
    const std::string k = "v" + std::to_string(views) + (normals ? "n_" : "_");
    json.Add(k + "top1_pct", top1);
    json.Add(k + "rot_med_deg", Quantile(rot, 0.5));
    json.Add(k + "rot_p90_deg", Quantile(rot, 0.9));
    json.Add(k + "trans_med_mm", Quantile(trn, 0.5));
    json.Add(k + "trans_p90_mm", Quantile(trn, 0.9));
    json.Add(k + "scale_med_pct", Quantile(scl, 0.5));
    json.Add(k + "scale_p90_pct", Quantile(scl, 0.9));
    json.Add(k + "object_match_ms_med", Quantile(obj_ms, 0.5));
    json.Add(k + "database_match_ms_med", Quantile(db_ms, 0.5));
  }
  json.Print();
  return 0;
}
