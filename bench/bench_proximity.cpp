// FindPointsNearMesh on the simulator's hot path: the bundled dishwasher 1 lower-rack cloud (120k points)
// against the bundled dinner plate at random poses in the rack, vs a brute-force baseline (every point
// within the plate's bounding sphere + margin, by CloudTree radius search, then MeshTree::SignedDistance).
// Seeded; prints a table and one JSON line.
// Usage: bench_proximity [poses=1000] [baseline_poses=100] [seed=1] [margin_m=0.005]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <time.h>

#include "dishload/core/random.h"
#include "dishload/geometry/cloud_io.h"
#include "dishload/geometry/cloud_tree.h"
#include "dishload/geometry/mesh_io.h"
#include "dishload/geometry/mesh_tree.h"
#include "dishload/geometry/proximity.h"

using namespace dishload;
using Clock = std::chrono::steady_clock;

namespace {

// CPU time of this thread in microseconds: robust to the machine being shared (wall time is also shown).
double ThreadMicros() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * (v.size() - 1) + 0.5)];
}

}  // namespace

int main(int argc, char** argv) {
  const int poses = argc > 1 ? std::atoi(argv[1]) : 1000;
  const int baseline_poses = std::max(1, std::min(poses, argc > 2 ? std::atoi(argv[2]) : 100));
  const std::uint64_t seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1;
  const double margin = argc > 4 ? std::atof(argv[4]) : 0.005;

  // The bundled scene: dishwasher 1's lower rack as its 120k-point merged-scan cloud, and the dinner plate.
  const std::string root = DISHLOAD_SOURCE_DIR;
  auto t0 = Clock::now();
  const PointCloud cloud = LoadPointCloud(root + "/assets/dishwashers/dw1/lower_cloud.pcd");
  const double sample_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  t0 = Clock::now();
  const CloudTree cloud_tree = CloudTree::Build(cloud);
  const double cloud_build_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  const TriangleMesh plate = LoadMesh(root + "/assets/objects/dinner_plate.obj");
  const MeshTree plate_tree = MeshTree::Build(plate);
  Eigen::Vector3d lo, hi;
  plate.CalcBounds(&lo, &hi);
  const Eigen::Vector3d centre_M = 0.5 * (lo + hi);
  double bound_radius = 0.0;
  for (const auto& v : plate.vertices) bound_radius = std::max(bound_radius, (v - centre_M).norm());

  // Poses: plates standing in the rack's slots (axis near y, tilted), about a third lying at random
  // orientations; all overlapping the tines' region, so many touch or penetrate tines.
  Pcg32 rng(seed, 77);
  std::vector<Eigen::Isometry3d> X_WMs;
  for (int k = 0; k < poses; ++k) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    if (k % 3 == 2) {
      X.linear() = rng.Rotation().toRotationMatrix();
    } else {
      const Eigen::Matrix3d upright = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
      X.linear() = Eigen::AngleAxisd(rng.Uniform(-0.35, 0.35), rng.UnitVector()).toRotationMatrix() * upright;
    }
    X.translation() = rng.UniformInBox({-0.15, -0.2, 0.02}, {0.15, 0.2, 0.16}) - X.linear() * centre_M;
    X_WMs.push_back(X);
  }

  std::vector<PointMeshProximity> out;
  out.reserve(1 << 16);
  for (int k = 0; k < std::min(poses, 20); ++k) FindPointsNearMesh(cloud_tree, plate_tree, X_WMs[k], margin, &out);
  std::vector<double> times_us, wall_us;
  std::vector<double> found, inside;
  for (int k = 0; k < poses; ++k) {
    const auto a = Clock::now();
    const double c = ThreadMicros();
    FindPointsNearMesh(cloud_tree, plate_tree, X_WMs[k], margin, &out);
    times_us.push_back(ThreadMicros() - c);
    wall_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - a).count());
    found.push_back(static_cast<double>(out.size()));
    int in = 0;
    for (const auto& h : out) in += h.signed_distance < 0.0;
    inside.push_back(in);
  }

  // Tighter margins, as a contact model with a thin skin would use (fast method only).
  struct MarginRow {
    double margin, median, p90, points;
  };
  std::vector<MarginRow> rows;
  for (double m : {0.002, 0.0005}) {
    std::vector<double> t, n;
    for (int k = 0; k < poses; ++k) {
      const double c = ThreadMicros();
      FindPointsNearMesh(cloud_tree, plate_tree, X_WMs[k], m, &out);
      t.push_back(ThreadMicros() - c);
      n.push_back(static_cast<double>(out.size()));
    }
    rows.push_back({m, Percentile(t, 0.5), Percentile(t, 0.9), Percentile(n, 0.5)});
  }

  // Baseline on a subset; also checks the answers agree.
  std::vector<double> base_us, fast_us_subset, candidates;
  int mismatches = 0;
  for (int k = 0; k < baseline_poses; ++k) {
    const Eigen::Isometry3d& X_WM = X_WMs[k];
    const double a = ThreadMicros();
    const Eigen::Isometry3d X_MW = X_WM.inverse();
    const std::vector<int> cand = cloud_tree.PointsWithin(X_WM * centre_M, bound_radius + margin);
    std::vector<int> hits;
    for (int i : cand) {
      if (plate_tree.SignedDistance(X_MW * cloud.points[i]).signed_distance < margin) hits.push_back(i);
    }
    base_us.push_back(ThreadMicros() - a);
    candidates.push_back(static_cast<double>(cand.size()));
    fast_us_subset.push_back(times_us[k]);
    FindPointsNearMesh(cloud_tree, plate_tree, X_WM, margin, &out);
    std::vector<int> got;
    for (const auto& h : out) got.push_back(h.point);
    if (got != hits) ++mismatches;
  }

  const double med = Percentile(times_us, 0.5), p90 = Percentile(times_us, 0.9);
  const double base_med = Percentile(base_us, 0.5), base_p90 = Percentile(base_us, 0.9);
  const double sub_med = Percentile(fast_us_subset, 0.5);
  std::printf("cloud: %d points (loaded in %.1f ms, tree built in %.1f ms); plate: %d triangles, margin %.1f mm\n",
              cloud.size(), sample_ms, cloud_build_ms, plate.num_triangles(), margin * 1e3);
  std::printf("times are thread CPU time per query (wall-clock median of the fast query: %.1f us)\n",
              Percentile(wall_us, 0.5));
  std::printf("%-36s %10s %10s %12s %12s\n", "method", "median us", "p90 us", "points/query", "inside/query");
  char main_label[64];
  std::snprintf(main_label, sizeof main_label, "FindPointsNearMesh, %.1f mm", margin * 1e3);
  std::printf("%-36s %10.1f %10.1f %12.1f %12.1f\n", main_label, med, p90, Percentile(found, 0.5),
              Percentile(inside, 0.5));
  for (const MarginRow& r : rows) {
    char label[64];
    std::snprintf(label, sizeof label, "FindPointsNearMesh, %.1f mm", r.margin * 1e3);
    std::printf("%-36s %10.1f %10.1f %12.1f %12s\n", label, r.median, r.p90, r.points, "");
  }
  char base_label[64];
  std::snprintf(base_label, sizeof base_label, "brute force, %.1f mm (%d poses)", margin * 1e3, baseline_poses);
  std::printf("%-36s %10.1f %10.1f %12.1f %12s\n", base_label, base_med, base_p90,
              Percentile(candidates, 0.5), "(cands)");
  std::printf("poses %d, baseline poses %d, speed-up (median, same subset) %.1fx, mismatches %d\n", poses,
              baseline_poses, base_med / sub_med, mismatches);
  std::string others;
  for (const MarginRow& r : rows) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s{\"margin_m\":%.4f,\"median_us\":%.2f,\"p90_us\":%.2f,\"median_points\":%.1f}",
                  others.empty() ? "" : ",", r.margin, r.median, r.p90, r.points);
    others += buf;
  }
  std::printf(
      "{\"bench\":\"proximity\",\"cloud_points\":%d,\"mesh_triangles\":%d,\"margin_m\":%.4f,\"poses\":%d,"
      "\"timing\":\"thread_cpu\",\"median_us\":%.2f,\"p90_us\":%.2f,\"median_wall_us\":%.2f,"
      "\"median_points\":%.1f,\"median_inside\":%.1f,\"baseline_poses\":%d,\"baseline_median_us\":%.2f,"
      "\"baseline_p90_us\":%.2f,\"baseline_median_candidates\":%.1f,\"speedup_median\":%.2f,\"mismatches\":%d,"
      "\"other_margins\":[%s],\"seed\":%llu}\n",
      cloud.size(), plate.num_triangles(), margin, poses, med, p90, Percentile(wall_us, 0.5), Percentile(found, 0.5),
      Percentile(inside, 0.5), baseline_poses, base_med, base_p90, Percentile(candidates, 0.5), base_med / sub_med,
      mismatches, others.c_str(), static_cast<unsigned long long>(seed));
  return mismatches == 0 ? 0 : 1;
}
