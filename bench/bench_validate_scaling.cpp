// How one placement validation's time grows with the container cloud's size and with the object mesh's size.
// The dinner plate in dishwasher 1's lower rack, on one thread, over `count` candidates that every configuration
// simulates alike: drawn (alternately near a slot centre between the tines of a plate section, jittered by up to
// 5 mm, and uniform over the rack floor as in bench_validate; the paper's four orientations of the standing
// plate in turn) and kept when they are not blocked in the base configuration:
//  - cloud sweep: the rack resampled by the asset generator's sampler (SampleRackCloud) at 25k, 100k and 400k
//    points, against the bundled plate mesh (4992 triangles);
//  - mesh sweep: the plate's profile revolved at 13, 64 (the bundled mesh) and 256 slices (~1k, 5k, 20k
//    triangles), against the 100k-point cloud.
// Per configuration: setup (environment tree + curvature, or shape tree + level set), median and p90 wall time
// per validation over the kept candidates (and over those simulated there: a few may be blocked in another
// cloud), time per simulated step, valid count; the same in thread CPU time (which other jobs sharing the
// cores do not inflate).
// Ratios are against the 100k cloud with the bundled 64-slice plate, measured in the same run.
// Usage: bench_validate_scaling [count=32] [seed=1]
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <map>

#include "bench_util.h"
#include "dishload/assets/dishwasher.h"
#include "dishload/assets/kitchen.h"
#include "dishload/core/random.h"
#include "dishload/geometry/primitives.h"
#include "dishload/sim/placement.h"

using namespace dishload;

namespace {

/// CPU time of the calling thread, s (not inflated by other jobs sharing the cores, unlike wall time).
double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

struct Row {
  std::string name;
  int cloud_points{0};
  int triangles{0};
  double setup_s{0.0};
  double median{0.0}, p90{0.0}, sim_median{0.0}, sim_p90{0.0}, us_per_step{0.0}, cpu_median{0.0}, cpu_us_per_step{0.0};
  int simulated{0}, valid{0};
};

Row Run(const std::string& name, const std::shared_ptr<const StaticCloud>& env, int cloud_points,
        const std::shared_ptr<const RigidShape>& shape, double setup_s, const std::vector<Eigen::Vector3d>& points,
        const std::vector<Eigen::Matrix3d>& R) {
  const PlacementObject plate{shape, {2400, 0.4, 0.0}};
  const PlacementValidator validator(env, {2400, 0.4, 0.0});
  Row row{name, cloud_points, static_cast<int>(shape->mesh().triangles.size()), setup_s};
  std::vector<double> all, simulated, cpu;
  double sim_total = 0.0, cpu_total = 0.0;
  long steps = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double s = bench::NowSeconds(), c = ThreadCpuSeconds();
    const PlacementResult r = validator.Validate(plate, points[i], R[i]);
    const double t = bench::NowSeconds() - s, tc = ThreadCpuSeconds() - c;
    all.push_back(t);
    if (r.reason != PlacementReason::kBlocked) {
      simulated.push_back(t);
      cpu.push_back(tc);
      sim_total += t;
      cpu_total += tc;
      steps += r.steps;
    }
    row.valid += r.valid;
  }
  row.median = bench::Quantile(all, 0.5);
  row.p90 = bench::Quantile(all, 0.9);
  row.sim_median = bench::Quantile(simulated, 0.5);
  row.sim_p90 = bench::Quantile(simulated, 0.9);
  row.simulated = static_cast<int>(simulated.size());
  row.us_per_step = steps > 0 ? 1e6 * sim_total / steps : 0.0;
  row.cpu_median = bench::Quantile(cpu, 0.5);
  row.cpu_us_per_step = steps > 0 ? 1e6 * cpu_total / steps : 0.0;
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  const int count = argc > 1 ? std::atoi(argv[1]) : 32;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
  if (count < 1) {
    std::fprintf(stderr, "bench_validate_scaling: count must be >= 1, got %d\n", count);
    return 2;
  }
  const Rack rack = MakeDishwasher1().racks.at(0);
  const KitchenItem item = MakeKitchenItem("dinner_plate");

  // The candidates of bench_validate: the standing plate (axis along the rows) at 0, 45, 90, 135 degrees.
  const Eigen::Matrix3d R_WP = CalcSlotFrame(rack);  // x along the tine rows
  const auto orientations = DefaultOrientations(R_WP * CalcPlacingRotation(ItemClass::kPlate).toRotationMatrix());
  Pcg32 rng(seed);
  std::vector<Eigen::Vector3d> slots;  // between tines j, j+1 of the rows of each section (0-1, 2-3)
  for (size_t a = 0; a + 1 < rack.rows.size(); a += 2)
    for (int j = 0; j + 1 < rack.rows[a].count; ++j)
      slots.push_back(0.25 * (rack.rows[a].CalcFoot(j) + rack.rows[a].CalcFoot(j + 1) + rack.rows[a + 1].CalcFoot(j) +
                              rack.rows[a + 1].CalcFoot(j + 1)));
  std::vector<Eigen::Vector3d> pool_points;
  std::vector<Eigen::Matrix3d> pool_R;
  for (int i = 0; i < 50 * count; ++i) {
    if (i % 2 == 0) {
      const Eigen::Vector3d& s = slots[rng.Below(static_cast<std::uint32_t>(slots.size()))];
      pool_points.emplace_back(s.x() + rng.Uniform(-0.005, 0.005), s.y() + rng.Uniform(-0.005, 0.005), rack.floor_top_z);
    } else {
      pool_points.emplace_back(rng.Uniform(-0.2, 0.2), rng.Uniform(-0.2, 0.2), rack.floor_top_z);
    }
    pool_R.push_back(orientations[(i / 2) % 4]);
  }

  std::map<int, std::shared_ptr<const StaticCloud>> clouds;
  std::map<int, double> cloud_setup;
  for (int n : {25000, 100000, 400000}) {
    const PointCloud cloud = SampleRackCloud(rack, n, 7);
    const double t0 = bench::NowSeconds();
    clouds[n] = StaticCloud::Create(cloud);
    cloud_setup[n] = bench::NowSeconds() - t0;
  }
  std::map<int, std::shared_ptr<const RigidShape>> shapes;
  std::map<int, double> shape_setup;
  for (int slices : {13, 64, 256}) {
    const TriangleMesh mesh = slices == 64 ? item.mesh : MakeRevolved(item.profile, slices);
    const double t0 = bench::NowSeconds();
    shapes[slices] = RigidShape::Create(mesh);
    shape_setup[slices] = bench::NowSeconds() - t0;
  }

  // Keep the first `count` candidates that the base configuration (100k cloud, bundled plate) simulates.
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Matrix3d> R;
  {
    const PlacementValidator base(clouds[100000], {2400, 0.4, 0.0});
    for (size_t i = 0; i < pool_points.size() && static_cast<int>(points.size()) < count; ++i) {
      if (base.Validate({shapes[64], {2400, 0.4, 0.0}}, pool_points[i], pool_R[i]).reason == PlacementReason::kBlocked)
        continue;
      points.push_back(pool_points[i]);
      R.push_back(pool_R[i]);
    }
  }
  std::vector<Row> rows;
  for (int n : {25000, 100000, 400000})
    rows.push_back(Run("cloud " + std::to_string(n / 1000) + "k", clouds[n], n, shapes[64], cloud_setup[n], points, R));
  for (int slices : {13, 256})
    rows.push_back(Run("plate " + std::to_string(slices) + " slices", clouds[100000], 100000, shapes[slices],
                       shape_setup[slices], points, R));
  const Row& base = rows[1];  // 100k cloud, bundled plate

  std::printf("bench_validate_scaling: dinner plate in dw1 lower rack, %zu candidates per configuration (not blocked in"
              " the base one), 1 thread\n", points.size());
  std::printf("  %-18s %8s %6s %8s %8s %8s %8s %8s %5s %5s %8s %8s %8s %8s %8s\n", "configuration", "points", "tris",
              "setup_s", "med_ms", "p90_ms", "sim_med", "sim_p90", "simd", "valid", "us/step", "x_base", "cpu_med",
              "cpu_us/st", "x_cpu");
  for (const Row& r : rows) {
    std::printf("  %-18s %8d %6d %8.3f %8.2f %8.2f %8.2f %8.2f %5d %5d %8.1f %8.2f %8.2f %8.1f %8.2f\n", r.name.c_str(),
                r.cloud_points, r.triangles, r.setup_s, 1e3 * r.median, 1e3 * r.p90, 1e3 * r.sim_median,
                1e3 * r.sim_p90, r.simulated, r.valid, r.us_per_step, r.sim_median / base.sim_median,
                1e3 * r.cpu_median, r.cpu_us_per_step, r.cpu_median / base.cpu_median);
  }
  std::printf("  setup_s: environment tree + curvature (cloud rows) or shape tree + level set + samples (plate rows);"
              " x_base: simulated median / that of the 100k cloud with the 64-slice plate (%d tris, setup %.3f s);"
              " cpu_*: thread CPU time of the simulated ones, x_cpu its ratio\n",
              base.triangles, shape_setup[64]);
  bench::JsonLine json("validate_scaling");
  json.Add("candidates", static_cast<int>(points.size()));
  for (const Row& r : rows) {
    std::string key = r.name;
    for (char& c : key)
      if (c == ' ') c = '_';
    json.Add(key + "_points", r.cloud_points);
    json.Add(key + "_triangles", r.triangles);
    json.Add(key + "_setup_s", r.setup_s);
    json.Add(key + "_median_ms", 1e3 * r.median);
    json.Add(key + "_sim_median_ms", 1e3 * r.sim_median);
    json.Add(key + "_sim_p90_ms", 1e3 * r.sim_p90);
    json.Add(key + "_simulated", r.simulated);
    json.Add(key + "_us_per_step", r.us_per_step);
    json.Add(key + "_cpu_median_ms", 1e3 * r.cpu_median);
    json.Add(key + "_cpu_us_per_step", r.cpu_us_per_step);
  }
  json.Add("plate_64_slices_setup_s", shape_setup[64]);
  json.Print();
  return 0;
}
