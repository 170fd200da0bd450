// Point-distance throughput of MeshTree vs FCL 0.7 (BVHModel<OBBRSS> + fcl::distance against a tiny
// sphere) vs brute force, on closed meshes of >= 20k triangles, with the same seeded query points in and
// around each mesh. Prints a table, then one JSON line. Build in Release. Times are thread CPU time, the
// fastest of 5 interleaved runs of each method.
//
//   bench_mesh_tree [num_queries=20000] [seed=7]
#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <fcl/fcl.h>

#include "dishload/core/random.h"
#include "dishload/geometry/mesh_tree.h"
#include "dishload/geometry/primitives.h"

using dishload::MeshTree;
using dishload::Pcg32;
using dishload::TriangleMesh;
using Eigen::Vector3d;

namespace {

// Thread CPU time: the machine is shared, and wall time would charge us for other processes' slices.
struct Clock {
  using time_point = double;
  static double now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }
};
double Seconds(double a, double b) { return b - a; }

// Brute force: Ericson-free closest point on each triangle (plane projection, else nearest edge).
double BruteDistance(const TriangleMesh& m, const Vector3d& p) {
  double best = INFINITY;
  for (int f = 0; f < m.num_triangles(); ++f) {
    const Vector3d a = m.corner(f, 0), b = m.corner(f, 1), c = m.corner(f, 2);
    const Vector3d n = (b - a).cross(c - a);
    const double n2 = n.squaredNorm();
    if (!(n2 > 0)) continue;
    const double s = n.dot(p - a);
    const Vector3d q = p - n * (s / n2);
    if ((b - a).cross(q - a).dot(n) >= 0 && (c - b).cross(q - b).dot(n) >= 0 && (a - c).cross(q - c).dot(n) >= 0) {
      best = std::min(best, s * s / n2);
      continue;
    }
    const Vector3d v[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
      const Vector3d e = v[(k + 1) % 3] - v[k];
      const double t = std::clamp(e.dot(p - v[k]) / e.squaredNorm(), 0.0, 1.0);
      best = std::min(best, (p - v[k] - t * e).squaredNorm());
    }
  }
  return std::sqrt(best);
}

struct Row {
  std::string mesh;
  int triangles{0};
  double build_ours_ms{0}, build_fcl_ms{0};
  double us_closest{0}, us_signed{0}, us_fcl{0}, us_brute{0};
  double max_err_fcl{0}, max_err_brute{0};
  int queries{0}, brute_queries{0};
};

Row Run(const std::string& name, const TriangleMesh& mesh, int n, std::uint64_t seed) {
  Row row;
  row.mesh = name;
  row.triangles = mesh.num_triangles();
  row.queries = n;
  // Query points: half uniform in the bounds enlarged by 1.5 (many inside, some deep), half within 5% of
  // the size from a random surface point (the simulator's typical case).
  Pcg32 rng(seed, 99);
  Vector3d lo, hi;
  mesh.CalcBounds(&lo, &hi);
  const Vector3d mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  const double size = (hi - lo).norm();
  std::vector<Vector3d> q;
  for (int i = 0; i < n; ++i) {
    if (i % 2 == 0) {
      q.push_back(rng.UniformInBox(mid - 1.5 * half, mid + 1.5 * half));
    } else {
      const int f = static_cast<int>(rng.Below(static_cast<std::uint32_t>(mesh.num_triangles())));
      q.push_back((mesh.corner(f, 0) + mesh.corner(f, 1) + mesh.corner(f, 2)) / 3.0 +
                  0.05 * size * rng.Uniform(-1, 1) * rng.UnitVector());
    }
  }

  auto t0 = Clock::now();
  const MeshTree tree = MeshTree::Build(mesh);
  auto t1 = Clock::now();
  row.build_ours_ms = 1e3 * Seconds(t0, t1);

  t0 = Clock::now();
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Vector3d> verts(mesh.vertices.begin(), mesh.vertices.end());
  std::vector<fcl::Triangle> tris;
  tris.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) tris.emplace_back(t[0], t[1], t[2]);
  model->beginModel();
  model->addSubModel(verts, tris);
  model->endModel();
  t1 = Clock::now();
  row.build_fcl_ms = 1e3 * Seconds(t0, t1);

  std::vector<double> d_ours(n), d_fcl(n);
  fcl::CollisionObjectd mesh_obj(model);
  constexpr double kRadius = 1e-9;
  auto sphere = std::make_shared<fcl::Sphered>(kRadius);
  fcl::CollisionObjectd point_obj(sphere);
  fcl::DistanceRequestd request;
  double checksum = 0.0;
  auto run_closest = [&] {
    const double a = Clock::now();
    for (int i = 0; i < n; ++i) d_ours[i] = tree.ClosestPoint(q[i])->distance;
    return 1e6 * Seconds(a, Clock::now()) / n;
  };
  auto run_signed = [&] {
    const double a = Clock::now();
    for (int i = 0; i < n; ++i) checksum += tree.SignedDistance(q[i]).signed_distance;
    return 1e6 * Seconds(a, Clock::now()) / n;
  };
  auto run_fcl = [&] {
    const double a = Clock::now();
    for (int i = 0; i < n; ++i) {
      point_obj.setTranslation(q[i]);
      fcl::DistanceResultd result;
      fcl::distance(&mesh_obj, &point_obj, request, result);
      d_fcl[i] = result.min_distance + kRadius;
    }
    return 1e6 * Seconds(a, Clock::now()) / n;
  };
  // The machine is shared: each method runs kReps times, interleaved, and the fastest run counts (the
  // one least disturbed by other processes). The first round also warms the caches.
  constexpr int kReps = 5;
  row.us_closest = row.us_signed = row.us_fcl = INFINITY;
  for (int rep = 0; rep < kReps; ++rep) {
    row.us_closest = std::min(row.us_closest, run_closest());
    row.us_signed = std::min(row.us_signed, run_signed());
    row.us_fcl = std::min(row.us_fcl, run_fcl());
  }
  for (int i = 0; i < n; ++i) {
    // FCL reports 0 once the sphere touches; compare only clear of contact.
    if (d_ours[i] > 1e-6 * size) row.max_err_fcl = std::max(row.max_err_fcl, std::abs(d_ours[i] - d_fcl[i]));
  }

  row.brute_queries = std::min(n, 200);
  t0 = Clock::now();
  std::vector<double> d_brute(row.brute_queries);
  for (int i = 0; i < row.brute_queries; ++i) d_brute[i] = BruteDistance(mesh, q[i]);
  t1 = Clock::now();
  row.us_brute = 1e6 * Seconds(t0, t1) / row.brute_queries;
  for (int i = 0; i < row.brute_queries; ++i) row.max_err_brute = std::max(row.max_err_brute, std::abs(d_brute[i] - d_ours[i]));
  if (!std::isfinite(checksum)) std::printf("(checksum %g)\n", checksum);
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::max(1, std::atoi(argv[1])) : 20000;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 7;

  std::vector<Row> rows;
  {
    // Finely tessellated torus, 200 x 50 x 2 = 20000 triangles, rotated off the axes.
    TriangleMesh torus = dishload::MakeTorus(0.1, 0.03, 200, 50);
    Pcg32 rng(seed, 1);
    torus.Transform(rng.Rotation().toRotationMatrix(), Vector3d(0.1, -0.2, 0.3));
    rows.push_back(Run("torus", torus, n, seed));
  }
  {
    // Radially perturbed UV sphere, 160 x 64 (20160 triangles): bumpy, with points deep inside.
    TriangleMesh sphere = dishload::MakeSphere(0.1, 160, 64);
    Pcg32 rng(seed, 2);
    for (Vector3d& v : sphere.vertices) v *= 1.0 + 0.02 * rng.Uniform(-1.0, 1.0);
    rows.push_back(Run("bumpy_sphere", sphere, n, seed));
  }

  std::printf("%-13s %7s %9s | %11s %11s %11s %11s | %10s %9s | %8s %8s\n", "mesh", "tris", "queries",
              "ours CP", "ours SD", "FCL", "brute", "build ours", "build FCL", "x FCL", "x brute");
  std::printf("%-13s %7s %9s | %11s %11s %11s %11s | %10s %9s | %8s %8s\n", "", "", "", "us/query", "us/query",
              "us/query", "us/query", "ms", "ms", "(CP)", "(CP)");
  for (const Row& r : rows) {
    std::printf("%-13s %7d %9d | %11.3f %11.3f %11.3f %11.1f | %10.2f %9.2f | %8.1f %8.0f\n", r.mesh.c_str(), r.triangles,
                r.queries, r.us_closest, r.us_signed, r.us_fcl, r.us_brute, r.build_ours_ms, r.build_fcl_ms,
                r.us_fcl / r.us_closest, r.us_brute / r.us_closest);
  }
  for (const Row& r : rows) {
    std::printf("%-13s queries/s: ours CP %.0f, ours SD %.0f, FCL %.0f, brute %.0f; max |ours - FCL| %.2e, max |ours - brute| %.2e (brute on %d)\n",
                r.mesh.c_str(), 1e6 / r.us_closest, 1e6 / r.us_signed, 1e6 / r.us_fcl, 1e6 / r.us_brute,
                r.max_err_fcl, r.max_err_brute, r.brute_queries);
  }
  std::printf("{\"bench\":\"mesh_tree\",\"seed\":%llu,\"queries\":%d", static_cast<unsigned long long>(seed), n);
  for (const Row& r : rows) {
    std::printf(",\"%s\":{\"triangles\":%d,\"us_per_query\":{\"closest_point\":%.4f,\"signed_distance\":%.4f,"
                "\"fcl_obbrss\":%.4f,\"brute_force\":%.2f},\"speedup_vs_fcl\":{\"closest_point\":%.2f,"
                "\"signed_distance\":%.2f},\"speedup_vs_brute\":%.1f,\"build_ms\":{\"ours\":%.3f,\"fcl\":%.3f},"
                "\"max_abs_diff\":{\"fcl\":%.3g,\"brute\":%.3g}}",
                r.mesh.c_str(), r.triangles, r.us_closest, r.us_signed, r.us_fcl, r.us_brute, r.us_fcl / r.us_closest,
                r.us_fcl / r.us_signed, r.us_brute / r.us_closest, r.build_ours_ms, r.build_fcl_ms, r.max_err_fcl,
                r.max_err_brute);
  }
  std::printf("}\n");
  return 0;
}
