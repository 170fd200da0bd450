// One placement validation of the dinner plate in dishwasher 1's lower rack (a 120k-point cloud), over
// random candidate points and the paper's four orientations: median and p90 wall time per validation on one
// thread, throughput on all threads, the outcome mix, and time per simulated step; and the start-pose check
// (PlacementValidator::IsBlocked, one contact query) per call beside a validation, over the same candidates.
// Usage: bench_validate [count=64] [seed=1]
#include <cstdio>
#include <cstdlib>
#include <map>

#include <omp.h>

#include "bench_util.h"
#include "dishload/assets/dishwasher.h"
#include "dishload/core/random.h"
#include "dishload/assets/kitchen.h"
#include "dishload/geometry/cloud_io.h"
#include "dishload/geometry/mesh_io.h"
#include "dishload/sim/placement.h"

using namespace dishload;

int main(int argc, char** argv) {
  const int count = argc > 1 ? std::atoi(argv[1]) : 64;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
  const std::string root = DISHLOAD_SOURCE_DIR;
  const Rack rack = MakeDishwasher1().racks.at(0);
  double t0 = bench::NowSeconds();
  const PointCloud cloud = LoadPointCloud(root + "/assets/dishwashers/dw1/lower_cloud.pcd");
  const auto env = StaticCloud::Create(cloud);
  const double t_env = bench::NowSeconds() - t0;
  t0 = bench::NowSeconds();
  const auto shape = RigidShape::Create(LoadMesh(root + "/assets/objects/dinner_plate.obj"));
  const double t_shape = bench::NowSeconds() - t0;
  const PlacementObject plate{shape, {2400, 0.4, 0.0}};
  const PlacementValidator validator(env, {2400, 0.4, 0.0});

  // Candidates: uniform over the rack floor, orientations the plate's standing pose (axis along the rows)
  // turned by 0, 45, 90, 135 degrees.
  const Eigen::Matrix3d R_WP = CalcSlotFrame(rack);  // x along the tine rows
  const auto orientations = DefaultOrientations(R_WP * CalcPlacingRotation(ItemClass::kPlate).toRotationMatrix());
  Pcg32 rng(seed);
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Matrix3d> R;
  for (int i = 0; i < count; ++i) {
    points.emplace_back(rng.Uniform(-0.2, 0.2), rng.Uniform(-0.2, 0.2), rack.floor_top_z);
    R.push_back(orientations[i % 4]);
  }
  std::vector<double> times, simulated_times;
  std::vector<bool> was_blocked;
  std::map<std::string, int> reasons;
  long steps = 0;
  for (int i = 0; i < count; ++i) {
    const double s = bench::NowSeconds();
    const PlacementResult r = validator.Validate(plate, points[i], R[i]);
    times.push_back(bench::NowSeconds() - s);
    if (r.reason != PlacementReason::kBlocked) simulated_times.push_back(times.back());
    was_blocked.push_back(r.reason == PlacementReason::kBlocked);
    ++reasons[ToString(r.reason)];
    steps += r.steps;
  }
  double total_one = 0;
  for (double t : times) total_one += t;
  // The start-pose check on the same candidates: per call (mean of 5 calls each), and its agreement with
  // Validate's kBlocked (it must agree on every candidate).
  std::vector<double> check_times, blocked_times;
  int disagree = 0;
  for (int i = 0; i < count; ++i) {
    constexpr int kReps = 5;
    bool blocked = false;
    const double s = bench::NowSeconds();
    for (int k = 0; k < kReps; ++k) blocked = validator.IsBlocked(plate, points[i], R[i]);
    check_times.push_back((bench::NowSeconds() - s) / kReps);
    const bool validated_blocked = was_blocked[static_cast<std::size_t>(i)];
    disagree += blocked != validated_blocked;
    if (validated_blocked) blocked_times.push_back(times[static_cast<std::size_t>(i)]);
  }
  const double check_median = bench::Quantile(check_times, 0.5);
  const int threads = omp_get_max_threads();
  const double s = bench::NowSeconds();
  const auto parallel = validator.ValidateMany(plate, points, R, threads);
  const double t_parallel = bench::NowSeconds() - s;
  (void)parallel;

  const double median = bench::Quantile(times, 0.5), p90 = bench::Quantile(times, 0.9);
  std::printf("bench_validate: dinner plate in dw1 lower rack, %d points in the cloud, %d candidates\n", cloud.size(),
              count);
  std::printf("  setup: environment (tree + curvature) %.3f s, plate shape (tree + level set) %.3f s\n", t_env, t_shape);
  std::printf("  %-34s %10s\n", "figure", "value");
  std::printf("  %-34s %10.2f\n", "median ms / validation (1 thread)", 1e3 * median);
  std::printf("  %-34s %10.2f\n", "p90 ms / validation (1 thread)", 1e3 * p90);
  std::printf("  %-34s %10.2f\n", "mean ms / validation (1 thread)", 1e3 * total_one / count);
  const double sim_median = bench::Quantile(simulated_times, 0.5), sim_p90 = bench::Quantile(simulated_times, 0.9);
  std::printf("  %-34s %10.2f\n", "median ms, simulated ones only", 1e3 * sim_median);
  std::printf("  %-34s %10.2f\n", "p90 ms, simulated ones only", 1e3 * sim_p90);
  std::printf("  %-34s %10.1f\n", "us / step (1 thread)", 1e6 * total_one / steps);
  std::printf("  %-34s %10.1f\n", "validations / s (1 thread)", count / total_one);
  std::printf("  %-34s %10.1f\n", ("validations / s (" + std::to_string(threads) + " threads)").c_str(),
              count / t_parallel);
  std::printf("  %-34s %10.3f\n", "median ms / IsBlocked check", 1e3 * check_median);
  std::printf("  %-34s %10.3f\n", "median ms, blocked validations", blocked_times.empty() ? 0.0 : 1e3 * bench::Quantile(blocked_times, 0.5));
  std::printf("  %-34s %10.1f\n", "validation / check (medians)", median / check_median);
  std::printf("  %-34s %10.1f\n", "simulated validation / check", sim_median / check_median);
  std::printf("  %-34s %10d\n", "check != Validate's kBlocked", disagree);
  std::printf("  %-34s %10.1f\n", "paper: s / example", 21.2);
  std::printf("  outcomes:");
  for (const auto& [k, v] : reasons) std::printf(" %s %d", k.c_str(), v);
  std::printf("\n");
  bench::JsonLine json("validate");
  json.Add("candidates", count);
  json.Add("cloud_points", cloud.size());
  json.Add("median_ms", 1e3 * median);
  json.Add("p90_ms", 1e3 * p90);
  json.Add("simulated", static_cast<int>(simulated_times.size()));
  json.Add("simulated_median_ms", 1e3 * sim_median);
  json.Add("simulated_p90_ms", 1e3 * sim_p90);
  json.Add("us_per_step", 1e6 * total_one / steps);
  json.Add("per_s_1thread", count / total_one);
  json.Add("per_s_all_threads", count / t_parallel);
  json.Add("threads", threads);
  json.Add("valid", reasons["stable"]);
  json.Add("check_median_ms", 1e3 * check_median);
  json.Add("blocked_validation_median_ms", blocked_times.empty() ? 0.0 : 1e3 * bench::Quantile(blocked_times, 0.5));
  json.Add("validation_over_check", median / check_median);
  json.Add("simulated_validation_over_check", sim_median / check_median);
  json.Add("check_disagreements", disagree);
  json.Add("paper_s_per_example", 21.2);
  json.Print();
  return 0;
}
