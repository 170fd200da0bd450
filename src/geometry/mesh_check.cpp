#include "dishload/geometry/mesh_check.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <sstream>
#include <unordered_map>

#include <Eigen/Geometry>

namespace dishload {
namespace {

// Union-find with path halving and union by size, over triangle indices.
class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(n), size_(n, 1) { std::iota(parent_.begin(), parent_.end(), 0); }
  int Find(int x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
  }

 private:
  std::vector<int> parent_;
  std::vector<int> size_;
};

// Use of one undirected edge (a < b): how many triangles traverse it a->b and b->a, and the first user.
struct EdgeUse {
  int forward{0};
  int backward{0};
  int first_triangle{-1};
};

std::uint64_t EdgeKey(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

template <typename T>
void PrintExamples(std::ostream& os, const std::vector<T>& items);

template <>
void PrintExamples(std::ostream& os, const std::vector<int>& items) {
  const std::size_t n = std::min<std::size_t>(items.size(), 8);
  for (std::size_t i = 0; i < n; ++i) os << (i ? ", " : " ") << items[i];
  if (items.size() > n) os << ", ...";
}

template <>
void PrintExamples(std::ostream& os, const std::vector<std::pair<int, int>>& items) {
  const std::size_t n = std::min<std::size_t>(items.size(), 8);
  for (std::size_t i = 0; i < n; ++i) os << (i ? ", " : " ") << "(" << items[i].first << ", " << items[i].second << ")";
  if (items.size() > n) os << ", ...";
}

}  // namespace

std::string MeshReport::Summary() const {
  std::ostringstream os;
  if (num_triangles == 0) os << "no triangles (" << num_vertices << " vertices)\n";
  if (!nonfinite_vertices.empty()) {
    os << nonfinite_vertices.size() << " vertices with NaN or infinite coordinates:";
    PrintExamples(os, nonfinite_vertices);
    os << "\n";
  }
  if (!bad_index_triangles.empty()) {
    os << bad_index_triangles.size() << " triangles with an out-of-range or repeated vertex index (of "
       << num_vertices << " vertices):";
    PrintExamples(os, bad_index_triangles);
    os << "\n";
  }
  if (!degenerate_triangles.empty()) {
    os << degenerate_triangles.size() << " degenerate (zero-area) triangles:";
    PrintExamples(os, degenerate_triangles);
    os << "\n";
  }
  if (!boundary_edges.empty()) {
    os << boundary_edges.size() << " boundary edges (used by one triangle; the mesh is open):";
    PrintExamples(os, boundary_edges);
    os << "\n";
  }
  if (!nonmanifold_edges.empty()) {
    os << nonmanifold_edges.size() << " non-manifold edges (used by more than two triangles):";
    PrintExamples(os, nonmanifold_edges);
    os << "\n";
  }
  if (!misoriented_edges.empty()) {
    os << misoriented_edges.size()
       << " misoriented edges (two triangles traverse them the same way; inconsistent winding):";
    PrintExamples(os, misoriented_edges);
    os << "\n";
  }
  return os.str();
}

MeshReport CheckMesh(const TriangleMesh& mesh, double area_tolerance) {
  MeshReport r;
  r.num_vertices = mesh.num_vertices();
  r.num_triangles = mesh.num_triangles();
  const int nv = r.num_vertices;
  std::vector<bool> finite(nv);
  for (int v = 0; v < nv; ++v) {
    finite[v] = mesh.vertices[v].allFinite();
    if (!finite[v]) r.nonfinite_vertices.push_back(v);
  }

  std::unordered_map<std::uint64_t, EdgeUse> edges;
  edges.reserve(static_cast<std::size_t>(r.num_triangles) * 2);
  DisjointSets sets(r.num_triangles);
  std::vector<bool> valid(r.num_triangles, false);
  double six_volume = 0.0;
  for (int f = 0; f < r.num_triangles; ++f) {
    const Eigen::Vector3i& t = mesh.triangles[f];
    const bool in_range = (t.array() >= 0).all() && (t.array() < nv).all();
    if (!in_range || t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) {
      r.bad_index_triangles.push_back(f);
      continue;
    }
    valid[f] = true;
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d& b = mesh.vertices[t[1]];
    const Eigen::Vector3d& c = mesh.vertices[t[2]];
    if (finite[t[0]] && finite[t[1]] && finite[t[2]]) {
      // Area test on the cross product; NaN areas (non-finite corners) are not degenerate, they are
      // reported as non-finite vertices.
      if (0.5 * (b - a).cross(c - a).norm() <= area_tolerance) r.degenerate_triangles.push_back(f);
      six_volume += a.dot(b.cross(c));
    }
    for (int k = 0; k < 3; ++k) {
      const int i = t[k], j = t[(k + 1) % 3];
      EdgeUse& use = edges[EdgeKey(std::min(i, j), std::max(i, j))];
      (i < j ? use.forward : use.backward) += 1;
      if (use.first_triangle < 0) {
        use.first_triangle = f;
      } else {
        sets.Union(use.first_triangle, f);
      }
    }
  }
  r.signed_volume = six_volume / 6.0;

  for (const auto& [key, use] : edges) {
    const std::pair<int, int> e{static_cast<int>(key >> 32), static_cast<int>(key & 0xffffffffu)};
    const int count = use.forward + use.backward;
    if (count == 1) {
      r.boundary_edges.push_back(e);
    } else if (count > 2) {
      r.nonmanifold_edges.push_back(e);
    } else if (use.forward != 1) {
      r.misoriented_edges.push_back(e);
    }
  }
  // The hash map's order is unspecified: sort so that reports are deterministic.
  std::sort(r.boundary_edges.begin(), r.boundary_edges.end());
  std::sort(r.nonmanifold_edges.begin(), r.nonmanifold_edges.end());
  std::sort(r.misoriented_edges.begin(), r.misoriented_edges.end());

  for (int f = 0; f < r.num_triangles; ++f) {
    if (valid[f] && sets.Find(f) == f) ++r.num_components;
  }
  return r;
}

}  // namespace dishload
