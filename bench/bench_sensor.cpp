// Ray-cast throughput of RangeSensor::Scan: a 640 x 480 image (the bumblebee preset, noise on) of
// dishwasher 1's lower rack (assets/dishwashers/dw1/lower_rack.ply) with a dinner plate standing in it,
// seen from above the front, on 1 and 2 threads. Rays per second count every pixel's primary ray (each
// tested against both meshes' OBB trees) plus the noise pass. Wall time, the fastest of `repeats` runs.
// Prints a table, then one JSON line. Build in Release.
//
//   bench_sensor [repeats=5]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <omp.h>

#include "bench_util.h"
#include "dishload/geometry/mesh_io.h"
#include "dishload/sensor/range_sensor.h"

using namespace dishload;

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const std::string root = DISHLOAD_SOURCE_DIR;
  const TriangleMesh rack = LoadMesh(root + "/assets/dishwashers/dw1/lower_rack.ply");
  const TriangleMesh plate = LoadMesh(root + "/assets/objects/dinner_plate.obj");
  Eigen::Vector3d lo, hi, plo, phi;
  rack.CalcBounds(&lo, &hi);
  plate.CalcBounds(&plo, &phi);
  const Eigen::Vector3d p_WC = 0.5 * (lo + hi);
  const double build_t0 = bench::NowSeconds();
  std::vector<SceneMesh> scene(2);
  scene[0].tree = std::make_shared<const MeshTree>(MeshTree::Build(rack));
  scene[1].tree = std::make_shared<const MeshTree>(MeshTree::Build(plate));
  const double build_s = bench::NowSeconds() - build_t0;
  // The plate upright (its axis, z in its frame, turned to W's y), its rim resting a little above the
  // rack's floor at the centre.
  scene[1].X_WM.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  scene[1].X_WM.translation() = Eigen::Vector3d(p_WC.x(), p_WC.y(), lo.z() + 0.5 * (phi.x() - plo.x()) + 0.02);
  const double size = (hi - lo).norm();
  const Eigen::Isometry3d X_WS = CalcLookAtPose(p_WC + Eigen::Vector3d(0, -0.45 * size, 0.5 * size), p_WC);
  const RangeSensor sensor(RangeSensorPreset("bumblebee"));
  const int rays = sensor.config().width * sensor.config().height;

  std::printf("bench_sensor: %d x %d image, rack %d triangles + plate %d triangles, trees built in %.1f ms\n",
              sensor.config().width, sensor.config().height, rack.num_triangles(), plate.num_triangles(),
              1e3 * build_s);
  std::printf("%8s %10s %10s %12s %8s %9s\n", "threads", "best_ms", "median_ms", "Mrays/s", "speedup", "returns");
  bench::JsonLine json("bench_sensor");
  json.Add("width", sensor.config().width);
  json.Add("height", sensor.config().height);
  json.Add("rack_triangles", rack.num_triangles());
  json.Add("plate_triangles", plate.num_triangles());
  double best1 = 0;
  int returns = 0;
  std::vector<double> first_depth;
  for (const int threads : {1, 2}) {
    std::vector<double> times;
    int valid = 0;
    for (int r = 0; r < repeats; ++r) {
      const double t0 = omp_get_wtime();
      const RangeScan scan = sensor.Scan(scene, X_WS, 0, threads);
      times.push_back(omp_get_wtime() - t0);
      valid = scan.num_valid;
      if (first_depth.empty()) first_depth = scan.depth;
      if (scan.depth.size() != first_depth.size() ||
          std::memcmp(scan.depth.data(), first_depth.data(), first_depth.size() * sizeof(double)) != 0) {
        std::fprintf(stderr, "bench_sensor: scan on %d threads differs from the first scan\n", threads);
        return 1;
      }
    }
    const double best = bench::Quantile(times, 0.0), median = bench::Quantile(times, 0.5);
    if (threads == 1) best1 = best;
    std::printf("%8d %10.2f %10.2f %12.3f %8.2f %9d\n", threads, 1e3 * best, 1e3 * median, rays / best / 1e6,
                best1 / best, valid);
    const std::string t = std::to_string(threads);
    json.Add("rays_per_s_" + t + "t", rays / best);
    json.Add("ms_" + t + "t", 1e3 * best);
    returns = valid;
  }
  json.Add("returns", returns);
  json.Print();
  return 0;
}
