// Level-set fields of a coffee mug: build time of a 128^3-voxel grid on 1 and 2 threads, query throughput
// of Value and ValueAndGradient against the exact MeshTree::SignedDistance on the same points, accuracy,
// file size and load time; and the trilinear error of a sphere's distance against the voxel size.
// Prints a table, then one JSON line.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "dishload/core/random.h"
#include "dishload/geometry/level_set.h"
#include "dishload/geometry/mesh_tree.h"
#include "dishload/geometry/primitives.h"

using Eigen::Vector3d;

namespace {

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A mug: revolved body (outer radius 40 mm, 4 mm wall, 6 mm bottom, 95 mm tall) and a handle swept along
// a half ellipse whose ends are buried in the wall.
dishload::TriangleMesh MakeMug() {
  const double ro = 0.040, ri = 0.036, height = 0.095, bottom = 0.006;
  dishload::TriangleMesh mug =
      dishload::MakeRevolved({{0.0, 0.0}, {ro, 0.0}, {ro, height}, {ri, height}, {ri, bottom}, {0.0, bottom}}, 96);
  std::vector<Vector3d> path;
  const int n = 24;
  for (int i = 0; i <= n; ++i) {
    const double a = -M_PI / 2 + M_PI * i / n;
    path.emplace_back(0.038 + 0.030 * std::cos(a), 0.0, 0.050 + 0.028 * std::sin(a));
  }
  mug.Append(dishload::MakeSweptTube(path, 0.006, 20));
  return mug;
}

}  // namespace

// The 1-minute load average, to read the thread speedup against (the machine is shared).
double LoadAverage() {
  std::ifstream in("/proc/loadavg");
  double load = -1.0;
  in >> load;
  return load;
}

int main() {
  const double load_before = LoadAverage();
  const dishload::TriangleMesh mug = MakeMug();
  const dishload::MeshTree tree = dishload::MeshTree::Build(mug);
  Vector3d lo, hi;
  mug.CalcBounds(&lo, &hi);
  // A cube around the mug, so that the grid is 128^3 voxels (129^3 nodes).
  const double side = (hi - lo).maxCoeff();
  const Vector3d c = 0.5 * (lo + hi);
  const Eigen::AlignedBox3d cube(c.array() - 0.5 * side, c.array() + 0.5 * side);
  dishload::LevelSetConfig config;
  config.resolution = 128;
  config.padding = 0.0;
  const auto exact = [&tree](const Vector3d& p) { return tree.SignedDistance(p).signed_distance; };
  const std::uint64_t fingerprint = dishload::CalcMeshFingerprint(mug);

  // Every timing is the best of kReps runs: the machine is shared, and the minimum is the least disturbed.
  constexpr int kReps = 3;
  // Also the process CPU time of the fastest run: on a loaded machine the wall-clock speedup says little,
  // but CPU(1 thread) / CPU(2 threads) still shows how much work the parallel build wastes.
  double last_cpu = 0.0;
  const auto best_of = [&last_cpu](auto&& run) {
    double best = INFINITY;
    for (int r = 0; r < kReps; ++r) {
      const std::clock_t c0 = std::clock();
      const auto t0 = std::chrono::steady_clock::now();
      run();
      const double wall = Seconds(t0);
      if (wall < best) {
        best = wall;
        last_cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
      }
    }
    return best;
  };
  const int saved_threads = omp_get_max_threads();
  std::vector<dishload::LevelSetField> fields;
  omp_set_num_threads(1);
  const double build1 = best_of([&] { fields.push_back(dishload::BuildLevelSet(exact, cube, config, fingerprint)); });
  const double cpu1 = last_cpu;
  omp_set_num_threads(2);
  const double build2 = best_of([&] { fields.push_back(dishload::BuildLevelSet(exact, cube, config, fingerprint)); });
  const double cpu2 = last_cpu;
  bool identical = true;
  for (const dishload::LevelSetField& f : fields) {
    identical = identical &&
                std::memcmp(f.values().data(), fields[0].values().data(), f.values().size() * sizeof(float)) == 0;
  }
  const dishload::LevelSetField field = fields.back();
  fields.clear();
  dishload::LevelSetConfig banded_config = config;
  banded_config.narrow_band = 5 * field.voxel_size();
  const double build_band2 =
      best_of([&] { fields.push_back(dishload::BuildLevelSet(exact, cube, banded_config, fingerprint)); });
  const dishload::LevelSetField banded = fields.back();
  fields.clear();
  omp_set_num_threads(saved_threads);

  // Queries on points uniform in the grid box, single thread (the matcher's inner loop), and one batch.
  dishload::Pcg32 rng(20261212);
  const int n = 1000000, n_exact = 100000;
  const Eigen::AlignedBox3d box = field.bounds();
  Eigen::Matrix3Xd points(3, n);
  for (int q = 0; q < n; ++q) points.col(q) = rng.UniformInBox(box.min(), box.max());
  double sink = 0.0;
  const double ns_value = best_of([&] {
    for (int q = 0; q < n; ++q) sink += field.Value(points.col(q));
  }) / n * 1e9;
  const double ns_value_grad = best_of([&] {
    for (int q = 0; q < n; ++q) {
      Vector3d g;
      sink += field.ValueAndGradient(points.col(q), &g) + g.x();
    }
  }) / n * 1e9;
  Eigen::VectorXd values;
  Eigen::Matrix3Xd grads;
  omp_set_num_threads(2);
  const double ns_batch2 = best_of([&] { field.ValuesAndGradients(points, &values, &grads); }) / n * 1e9;
  omp_set_num_threads(saved_threads);
  sink += values.sum();
  std::vector<double> exact_values(n_exact);
  const double ns_exact = best_of([&] {
    for (int q = 0; q < n_exact; ++q) exact_values[q] = exact(points.col(q));
  }) / n_exact * 1e9;
  // Accuracy of the field against the exact distance on the same points. The handle's ends are buried in
  // the wall: the two overlapping closed surfaces make the pseudonormal sign, hence the exact value, jump
  // inside the wall near them, which no interpolant follows; the errors away from them are reported apart.
  const Vector3d end_a(0.038, 0.0, 0.022), end_b(0.038, 0.0, 0.078);
  std::vector<double> errors(n_exact);
  double max_err = 0.0, sum_err = 0.0, max_err_clean = 0.0;
  for (int q = 0; q < n_exact; ++q) {
    const double e = std::abs(values[q] - exact_values[q]);
    errors[q] = e;
    max_err = std::max(max_err, e);
    sum_err += e;
    const Vector3d p = points.col(q);
    if ((p - end_a).norm() > 0.015 && (p - end_b).norm() > 0.015) max_err_clean = std::max(max_err_clean, e);
  }
  std::sort(errors.begin(), errors.end());
  const double p99 = errors[static_cast<std::size_t>(0.99 * (n_exact - 1))];
  const double p999 = errors[static_cast<std::size_t>(0.999 * (n_exact - 1))];

  // File size, save and load times.
  const std::string path = (std::filesystem::temp_directory_path() / "bench_level_set_mug.dlls").string();
  const double save_ms = best_of([&] { field.Save(path); }) * 1e3;
  const auto file_bytes = static_cast<double>(std::filesystem::file_size(path));
  const double load_ms = best_of([&] { sink += dishload::LevelSetField::Load(path).values()[0]; }) * 1e3;
  std::filesystem::remove(path);

  // Sphere (R = 0.1 m): worst trilinear error near the surface (0.75 R < r < 1.15 R) against h, and its
  // ratio to the a-priori bound 3 h^2 / (8 r_min).
  struct SphereRow {
    int resolution;
    double h, max_err, ratio;
  };
  std::vector<SphereRow> sphere_rows;
  const double radius = 0.1;
  const auto sphere = [radius](const Vector3d& p) { return p.norm() - radius; };
  for (int res : {16, 32, 64, 128}) {
    dishload::LevelSetConfig sc;
    sc.resolution = res;
    sc.padding = 0.02;
    const dishload::LevelSetField s =
        dishload::BuildLevelSet(sphere, Eigen::AlignedBox3d(Vector3d::Constant(-radius), Vector3d::Constant(radius)), sc);
    SphereRow row{res, s.voxel_size(), 0.0, 0.0};
    dishload::Pcg32 srng(7);
    for (int q = 0; q < 200000; ++q) {
      const Vector3d p = srng.UnitVector() * srng.Uniform(0.75 * radius, 1.15 * radius);  // inside the grid
      const double e = std::abs(s.Value(p) - sphere(p));
      row.max_err = std::max(row.max_err, e);
      row.ratio = std::max(row.ratio, e / (3 * s.voxel_size() * s.voxel_size() / (8 * (p.norm() - std::sqrt(3.0) * s.voxel_size()))));
    }
    sphere_rows.push_back(row);
  }

  const Eigen::Vector3i d = field.dims();
  std::printf("level set of a mug (%d triangles), grid %d x %d x %d nodes, h = %.3f mm\n", mug.num_triangles(), d.x(),
              d.y(), d.z(), field.voxel_size() * 1e3);
  std::printf("  %-44s %12s\n", "quantity (every timing: best of 3 runs)", "value");
  std::printf("  %-44s %12.3f\n", "build, 1 thread [s]", build1);
  std::printf("  %-44s %12.3f\n", "build, 2 threads [s]", build2);
  std::printf("  %-44s %12.2f\n", "speedup 2 vs 1 threads", build1 / build2);
  std::printf("  %-44s %12.2f\n", "load average before the builds (2 cores)", load_before);
  std::printf("  %-44s %12.3f\n", "CPU time of the 1-thread build [s]", cpu1);
  std::printf("  %-44s %12.3f\n", "CPU time of the 2-thread build [s]", cpu2);
  std::printf("  %-44s %12.2f\n", "work efficiency CPU(1) / CPU(2)", cpu1 / cpu2);
  std::printf("  %-44s %12s\n", "1- and 2-thread grids bitwise identical", identical ? "yes" : "NO");
  std::printf("  %-44s %12.3f\n", "build, 2 threads, narrow band 5 h [s]", build_band2);
  std::printf("  %-44s %12.1f\n", "Value, 1 thread [ns/query]", ns_value);
  std::printf("  %-44s %12.1f\n", "ValueAndGradient, 1 thread [ns/query]", ns_value_grad);
  std::printf("  %-44s %12.1f\n", "ValuesAndGradients batch, 2 threads [ns/q]", ns_batch2);
  std::printf("  %-44s %12.1f\n", "MeshTree::SignedDistance, 1 thread [ns/q]", ns_exact);
  std::printf("  %-44s %12.1f\n", "speedup Value vs exact", ns_exact / ns_value);
  std::printf("  %-44s %12.1f\n", "speedup ValueAndGradient vs exact", ns_exact / ns_value_grad);
  std::printf("  %-44s %12.4f\n", "max |field - exact| [mm]", max_err * 1e3);
  std::printf("  %-44s %12.4f\n", "mean |field - exact| [mm]", sum_err / n_exact * 1e3);
  std::printf("  %-44s %12.4f\n", "99th percentile |field - exact| [mm]", p99 * 1e3);
  std::printf("  %-44s %12.4f\n", "99.9th percentile |field - exact| [mm]", p999 * 1e3);
  std::printf("  %-44s %12.4f\n", "max |field - exact|, 15 mm off handle ends [mm]", max_err_clean * 1e3);
  std::printf("  %-44s %12.2f\n", "file size [MB]", file_bytes / 1e6);
  std::printf("  %-44s %12.1f\n", "save (atomic, fsync) [ms]", save_ms);
  std::printf("  %-44s %12.1f\n", "load (with checksum) [ms]", load_ms);
  std::printf("sphere R = 0.1 m, trilinear error near the surface vs voxel size:\n");
  std::printf("  %10s %10s %16s %14s\n", "resolution", "h [mm]", "max error [um]", "error/bound");
  for (const SphereRow& r : sphere_rows) {
    std::printf("  %10d %10.3f %16.3f %14.3f\n", r.resolution, r.h * 1e3, r.max_err * 1e6, r.ratio);
  }
  std::printf(
      "{\"bench\":\"level_set\",\"triangles\":%d,\"dims\":[%d,%d,%d],\"voxel_size_m\":%.6g,"
      "\"build_s_1thread\":%.4f,\"build_s_2threads\":%.4f,\"speedup\":%.3f,\"load_average\":%.2f,\"cpu_s_1thread\":%.4f,\"cpu_s_2threads\":%.4f,\"threads_identical\":%s,"
      "\"build_s_2threads_band5h\":%.4f,\"value_ns\":%.2f,\"value_and_gradient_ns\":%.2f,\"batch_2threads_ns\":%.2f,"
      "\"exact_signed_distance_ns\":%.2f,\"max_error_m\":%.4g,\"mean_error_m\":%.4g,\"p99_error_m\":%.4g,\"p999_error_m\":%.4g,\"max_error_off_handle_ends_m\":%.4g,"
      "\"file_bytes\":%.0f,\"save_ms\":%.2f,\"load_ms\":%.2f,\"sphere_max_error_m\":[",
      mug.num_triangles(), d.x(), d.y(), d.z(), field.voxel_size(), build1, build2, build1 / build2, load_before, cpu1, cpu2,
      identical ? "true" : "false", build_band2, ns_value, ns_value_grad, ns_batch2, ns_exact, max_err,
      sum_err / n_exact, p99, p999, max_err_clean, file_bytes, save_ms, load_ms);
  for (std::size_t i = 0; i < sphere_rows.size(); ++i) {
    std::printf("%s[%.6g,%.4g]", i ? "," : "", sphere_rows[i].h, sphere_rows[i].max_err);
  }
  std::printf("],\"sink\":%.6g}\n", sink + banded.values()[0]);
  return identical ? 0 : 1;
}
