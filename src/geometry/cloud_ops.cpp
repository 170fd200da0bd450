// Normal estimation, voxel downsampling and surface sampling, all our own code on top of CloudTree (no PCL
// here: these need double precision, determinism and no int-overflow limits).
#include "dishload/geometry/cloud_ops.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <queue>
#include <tuple>

#include <Eigen/Eigenvalues>

#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/geometry/cloud_tree.h"

namespace dishload {
namespace {

void CheckFinite(const PointCloud& cloud, const char* who) {
  for (int i = 0; i < cloud.size(); ++i) {
    DISHLOAD_THROW_UNLESS(cloud.points[i].allFinite(),
                          who << ": point " << i << " is not finite: " << cloud.points[i].transpose());
  }
}

// Unit normal of the neighbourhood `nbr` of cloud points by PCA; returns false if degenerate.
bool PcaNormal(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& nbr, Eigen::Vector3d* normal) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int j : nbr) mean += points[j];
  mean /= static_cast<double>(nbr.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int j : nbr) {
    const Eigen::Vector3d d = points[j] - mean;
    cov.noalias() += d * d.transpose();
  }
  const double scale = cov.trace();
  if (!(scale > 0.0)) {
    *normal = Eigen::Vector3d::UnitZ();
    return false;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov / scale);
  *normal = eig.eigenvectors().col(0).normalized();  // eigenvalues ascending
  // Collinear: the two smallest eigenvalues are both (near) zero, the normal is any orthogonal direction.
  return eig.eigenvalues()(1) > 1e-12;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------

int EstimateNormals(PointCloud* cloud, const NormalEstimationConfig& config) {
  DISHLOAD_THROW_UNLESS(cloud != nullptr, "EstimateNormals: cloud is null");
  DISHLOAD_THROW_UNLESS(cloud->size() >= 3, "EstimateNormals: need at least 3 points, got " << cloud->size());
  DISHLOAD_THROW_UNLESS(config.k >= 3 || config.radius > 0.0,
                        "EstimateNormals: k must be >= 3 (or radius > 0), got k = " << config.k);
  DISHLOAD_THROW_UNLESS(std::isfinite(config.radius) && config.radius >= 0.0,
                        "EstimateNormals: radius must be finite and >= 0, got " << config.radius);
  DISHLOAD_THROW_UNLESS(config.viewpoint.allFinite(),
                        "EstimateNormals: viewpoint must be finite, got " << config.viewpoint.transpose());
  CheckFinite(*cloud, "EstimateNormals");
  const int n = cloud->size();
  const CloudTree tree = CloudTree::Build(PointCloud{cloud->points, {}});
  const std::vector<Eigen::Vector3d>& points = cloud->points;
  std::vector<Eigen::Vector3d> normals(n);
  const bool consistent = config.orientation == NormalOrientation::kConsistent;
  std::vector<std::vector<int>> graph(consistent ? n : 0);
  int degenerate = 0;
#pragma omp parallel for schedule(dynamic, 256) reduction(+ : degenerate)
  for (int i = 0; i < n; ++i) {
    thread_local std::vector<int> nbr;
    if (config.radius > 0.0) {
      nbr = tree.PointsWithin(points[i], config.radius);
      if (nbr.size() < 3) tree.KNearest(points[i], 3, &nbr, nullptr);
    } else {
      tree.KNearest(points[i], config.k, &nbr, nullptr);
    }
    Eigen::Vector3d normal;
    if (!PcaNormal(points, nbr, &normal)) ++degenerate;
    if (config.orientation == NormalOrientation::kTowardViewpoint && normal.dot(config.viewpoint - points[i]) < 0.0) {
      normal = -normal;
    }
    normals[i] = normal;
    if (consistent) graph[i] = nbr;
  }
  if (consistent) {
    // Symmetrise the k-NN graph.
    std::vector<std::vector<int>> adj(n);
    for (int i = 0; i < n; ++i) {
      for (int j : graph[i]) {
        if (j == i) continue;
        adj[i].push_back(j);
        adj[j].push_back(i);
      }
    }
    graph.clear();
    // Components and their highest points (ties by index).
    std::vector<int> component(n, -1);
    std::vector<int> seeds;
    std::vector<int> stack;
    for (int s = 0; s < n; ++s) {
      if (component[s] >= 0) continue;
      const int c = static_cast<int>(seeds.size());
      int top = s;
      component[s] = c;
      stack.assign(1, s);
      while (!stack.empty()) {
        const int u = stack.back();
        stack.pop_back();
        if (points[u].z() > points[top].z() || (points[u].z() == points[top].z() && u < top)) top = u;
        for (int v : adj[u]) {
          if (component[v] < 0) {
            component[v] = c;
            stack.push_back(v);
          }
        }
      }
      seeds.push_back(top);
    }
    // Prim's algorithm from each seed; flipping each newly reached normal to agree with its tree parent.
    std::vector<char> done(n, 0);
    using Edge = std::tuple<double, int, int>;  // weight, to, from: ties broken by index, deterministic
    std::priority_queue<Edge, std::vector<Edge>, std::greater<Edge>> heap;
    for (int seed : seeds) {
      if (normals[seed].z() < 0.0) normals[seed] = -normals[seed];
      heap.emplace(0.0, seed, seed);
      while (!heap.empty()) {
        const auto [w, v, u] = heap.top();
        heap.pop();
        (void)w;
        if (done[v]) continue;
        done[v] = 1;
        if (v != u && normals[u].dot(normals[v]) < 0.0) normals[v] = -normals[v];
        for (int x : adj[v]) {
          if (!done[x]) heap.emplace(1.0 - std::abs(normals[v].dot(normals[x])), x, v);
        }
      }
    }
  }
  cloud->normals = std::move(normals);
  return degenerate;
}

// ---------------------------------------------------------------------------------------------------------

PointCloud VoxelDownsample(const PointCloud& cloud, double voxel_size, const Eigen::Vector3d& origin) {
  DISHLOAD_THROW_UNLESS(std::isfinite(voxel_size) && voxel_size > 0.0,
                        "VoxelDownsample: voxel_size must be positive and finite, got " << voxel_size);
  DISHLOAD_THROW_UNLESS(origin.allFinite(), "VoxelDownsample: origin must be finite, got " << origin.transpose());
  DISHLOAD_THROW_UNLESS(cloud.normals.empty() || cloud.normals.size() == cloud.points.size(),
                        "VoxelDownsample: the cloud has " << cloud.normals.size() << " normals for "
                                                          << cloud.points.size() << " points");
  CheckFinite(cloud, "VoxelDownsample");
  const int n = cloud.size();
  struct Key {
    std::array<std::int64_t, 3> v;
    int index;
  };
  std::vector<Key> keys(n);
  constexpr double kMaxIndex = 4.0e18;  // well inside int64
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d q = ((cloud.points[i] - origin) / voxel_size).array().floor();
    DISHLOAD_THROW_UNLESS(q.cwiseAbs().maxCoeff() < kMaxIndex,
                          "VoxelDownsample: point " << i << " = " << cloud.points[i].transpose()
                                                    << " is too far from the origin for voxel size " << voxel_size);
    keys[i] = {{static_cast<std::int64_t>(q.x()), static_cast<std::int64_t>(q.y()), static_cast<std::int64_t>(q.z())}, i};
  }
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
    return a.v < b.v || (a.v == b.v && a.index < b.index);
  });
  PointCloud out;
  const bool normals = cloud.has_normals();
  for (int a = 0; a < n;) {
    int b = a + 1;
    while (b < n && keys[b].v == keys[a].v) ++b;
    // Sum offsets from the voxel's first point: keeps precision far from the origin.
    const Eigen::Vector3d& base = cloud.points[keys[a].index];
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), nsum = Eigen::Vector3d::Zero();
    for (int j = a; j < b; ++j) {
      sum += cloud.points[keys[j].index] - base;
      if (normals) nsum += cloud.normals[keys[j].index];
    }
    out.points.push_back(base + sum / static_cast<double>(b - a));
    if (normals) {
      const double len = nsum.norm();
      out.normals.push_back(len > 0.0 ? Eigen::Vector3d(nsum / len) : cloud.normals[keys[a].index]);
    }
    a = b;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------------------

PointCloud SampleMeshSurface(const TriangleMesh& mesh, const SurfaceSamplingConfig& config) {
  DISHLOAD_THROW_UNLESS(!mesh.empty(), "SampleMeshSurface: the mesh has no triangles");
  const int nv = mesh.num_vertices(), nf = mesh.num_triangles();
  for (int v = 0; v < nv; ++v) {
    DISHLOAD_THROW_UNLESS(mesh.vertices[v].allFinite(),
                          "SampleMeshSurface: vertex " << v << " is not finite: " << mesh.vertices[v].transpose());
  }
  std::vector<double> cumulative(nf + 1, 0.0);
  std::vector<Eigen::Vector3d> face_normals(nf);
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3i& t = mesh.triangles[f];
    DISHLOAD_THROW_UNLESS((t.array() >= 0).all() && (t.array() < nv).all(),
                          "SampleMeshSurface: triangle " << f << " = (" << t.transpose() << ") indexes outside "
                                                         << nv << " vertices");
    const Eigen::Vector3d c = (mesh.corner(f, 1) - mesh.corner(f, 0)).cross(mesh.corner(f, 2) - mesh.corner(f, 0));
    const double twice_area = c.norm();
    face_normals[f] = twice_area > 0.0 ? Eigen::Vector3d(c / twice_area) : Eigen::Vector3d::Zero();
    cumulative[f + 1] = cumulative[f] + 0.5 * twice_area;
  }
  const double area = cumulative[nf];
  DISHLOAD_THROW_UNLESS(area > 0.0, "SampleMeshSurface: the mesh has zero area");
  DISHLOAD_THROW_UNLESS(std::isfinite(config.points_per_m2) && config.points_per_m2 >= 0.0,
                        "SampleMeshSurface: points_per_m2 must be finite and >= 0, got " << config.points_per_m2);
  double wanted = config.points_per_m2 > 0.0 ? std::round(area * config.points_per_m2) : config.count;
  DISHLOAD_THROW_UNLESS(wanted >= 1.0 && wanted < 2.0e9,
                        "SampleMeshSurface: asks for " << wanted << " points (area " << area << " m^2, points_per_m2 "
                                                       << config.points_per_m2 << ", count " << config.count
                                                       << "); need 1 .. 2e9");
  const int count = static_cast<int>(wanted);
  Pcg32 rng(config.seed);
  PointCloud out;
  out.points.resize(count);
  out.normals.resize(count);
  auto place = [&](int i, int f) {
    // Uniform in the triangle (Osada et al. 2002): sqrt of one uniform for the distance from vertex 0.
    const double s = std::sqrt(rng.Uniform()), r = rng.Uniform();
    out.points[i] = (1.0 - s) * mesh.corner(f, 0) + s * (1.0 - r) * mesh.corner(f, 1) + s * r * mesh.corner(f, 2);
    out.normals[i] = face_normals[f];
  };
  if (config.stratified) {
    // Systematic sampling: targets (i + u) area / count walk the cumulative areas once.
    const double step = area / count;
    const double u = rng.Uniform();
    int f = 0;
    for (int i = 0; i < count; ++i) {
      const double target = std::min((i + u) * step, std::nextafter(area, 0.0));
      while (f < nf - 1 && !(target < cumulative[f + 1])) ++f;
      while (f > 0 && cumulative[f + 1] == cumulative[f]) --f;  // never land on a zero-area triangle
      place(i, f);
    }
  } else {
    for (int i = 0; i < count; ++i) {
      const double target = rng.Uniform() * area;
      int f = static_cast<int>(std::upper_bound(cumulative.begin() + 1, cumulative.end(), target) - cumulative.begin()) - 1;
      f = std::clamp(f, 0, nf - 1);
      while (f > 0 && cumulative[f + 1] == cumulative[f]) --f;
      place(i, f);
    }
  }
  return out;
}

}  // namespace dishload
