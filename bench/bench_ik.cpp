// IK benchmark: FK of random configurations within the limits gives reachable targets; IK starts from
// another random configuration with another seed. Single thread. Prints a table and one JSON line.
//   bench_ik [--count N] [--seed S] [--position-only]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "dishload/core/random.h"
#include "dishload/robot/ik.h"
#include "dishload/robot/kinematics.h"
#include "dishload/robot/urdf.h"

using namespace dishload;

namespace {

Eigen::VectorXd RandomQ(const RobotModel& model, Pcg32* rng) {
  const Eigen::VectorXd lo = model.lower_limits(), hi = model.upper_limits();
  Eigen::VectorXd q(model.num_positions());
  for (int i = 0; i < q.size(); ++i) q[i] = std::isfinite(lo[i]) ? rng->Uniform(lo[i], hi[i]) : rng->Uniform(-M_PI, M_PI);
  return q;
}

struct Row {
  std::string robot;
  int solved = 0, total = 0;
  double mean_ms = 0, median_ms = 0, p95_ms = 0, max_ms = 0, restarts = 0;
};

Row Run(const std::string& path, const std::string& link, int count, std::uint64_t seed, bool position_only) {
  const RobotModel model = LoadUrdfFile(path);
  Pcg32 rng(seed);
  Row row;
  row.robot = model.name();
  std::vector<double> ms;
  for (int k = 0; k < count; ++k) {
    const Eigen::VectorXd q_true = RandomQ(model, &rng), q_seed = RandomQ(model, &rng);
    const Eigen::Isometry3d X_WT = CalcLinkPose(model, q_true, link);
    IkOptions options;
    options.position_only = position_only;
    options.seed = seed + 1000003u * static_cast<std::uint64_t>(k + 1);
    const auto t0 = std::chrono::steady_clock::now();
    const IkResult r = SolveIk(model, link, X_WT, q_seed, options);
    ms.push_back(1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    const bool ok = r.success && r.position_error <= 1e-4 && (position_only || r.angle_error <= 1e-3);
    row.solved += ok ? 1 : 0;
    row.restarts += r.restarts;
    ++row.total;
  }
  std::sort(ms.begin(), ms.end());
  for (double m : ms) row.mean_ms += m / count;
  row.median_ms = ms[ms.size() / 2];
  row.p95_ms = ms[static_cast<std::size_t>(0.95 * static_cast<double>(ms.size() - 1))];
  row.max_ms = ms.back();
  row.restarts /= count;
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  int count = 1000;
  std::uint64_t seed = 1;
  bool position_only = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--count") && i + 1 < argc) count = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc) seed = std::strtoull(argv[++i], nullptr, 10);
    else if (!std::strcmp(argv[i], "--position-only")) position_only = true;
    else {
      std::fprintf(stderr, "usage: bench_ik [--count N] [--seed S] [--position-only]\n");
      return 2;
    }
  }
  if (count <= 0) return 2;
  const std::string dir = std::string(DISHLOAD_SOURCE_DIR) + "/assets/robots/";
  std::vector<Row> rows = {Run(dir + "dishload_arm7.urdf", "tool_frame", count, seed, position_only),
                           Run(dir + "dishload_arm5.urdf", "tool_frame", count, seed, position_only)};
  std::printf("%-16s %9s %9s %9s %9s %9s %9s\n", "robot", "success", "mean_ms", "median", "p95", "max", "restarts");
  for (const Row& r : rows)
    std::printf("%-16s %8.2f%% %9.3f %9.3f %9.3f %9.3f %9.2f\n", r.robot.c_str(), 100.0 * r.solved / r.total,
                r.mean_ms, r.median_ms, r.p95_ms, r.max_ms, r.restarts);
  std::printf("{\"bench\":\"ik\",\"count\":%d,\"seed\":%llu,\"position_only\":%s", count,
              static_cast<unsigned long long>(seed), position_only ? "true" : "false");
  for (const Row& r : rows)
    std::printf(",\"%s\":{\"success\":%.4f,\"mean_ms\":%.4f,\"p95_ms\":%.4f,\"restarts\":%.3f}", r.robot.c_str(),
                static_cast<double>(r.solved) / r.total, r.mean_ms, r.p95_ms, r.restarts);
  std::printf("}\n");
  return 0;
}
