#include "dishload/geometry/mesh_tree.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <utility>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "dishload/core/error.h"

namespace dishload {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A triangle is degenerate when twice its area is below this fraction of its longest edge squared: then
// its height is below 1e-12 of its length and its normal is dominated by rounding.
constexpr double kDegenerateRelArea = 1e-12;

// Above this depth the build splits at the median only, so the depth (and the query stack) stays bounded
// by kMedianDepth + log2(#triangles) whatever the triangle distribution.
constexpr int kMedianDepth = 40;

// Query stacks are fixed arrays of this size; the build guarantees depth + 2 <= kStackSize.
constexpr int kStackSize = 128;

// A node laid out for the queries: 128 bytes, two cache lines. Nodes are in depth-first preorder, so an
// internal node's first child is the next node.
struct PackedNode {
  Eigen::Matrix3d R_BM;           // rows are the box axes (transpose of Obb::axes)
  Eigen::Vector3d p_MC;           // box centre
  Eigen::Vector3d half_extents;   // padded slightly (see Build)
  int second_or_first{0};         // internal: index of the second child; leaf: first ordered triangle
  int count{0};                   // leaf: number of triangles (> 0); internal: 0
};
static_assert(sizeof(PackedNode) == 128, "PackedNode should be two cache lines");

// A triangle laid out for the queries, in leaf order.
struct PackedTri {
  Eigen::Vector3d a, b, c;  // corners
  Eigen::Vector3d n;        // unit normal
};

// Squared distance from p_MQ to the box: the lower bound the traversals prune with.
inline double BoxDistanceSquared(const PackedNode& node, const Eigen::Vector3d& p_MQ) {
  const Eigen::Vector3d p_BQ = node.R_BM * (p_MQ - node.p_MC);
  const Eigen::Vector3d excess = (p_BQ.cwiseAbs() - node.half_extents).cwiseMax(0.0);
  return excess.squaredNorm();
}

// Closest point on a triangle, Ericson, Real-Time Collision Detection, section 5.1.5 (Voronoi regions of
// the features, tested in order). Region codes: 0 face, 1..3 vertex A, B, C, 4 edge AB, 5 edge BC,
// 6 edge CA. Returns the squared distance; fills the point and the barycentric coordinates (v, w) of B, C.
struct TriPoint {
  Eigen::Vector3d p{Eigen::Vector3d::Zero()};
  double v{0.0}, w{0.0};
  int region{0};
};

inline double ClosestOnTriangle(const PackedTri& t, const Eigen::Vector3d& p, TriPoint* out) {
  const Eigen::Vector3d ab = t.b - t.a, ac = t.c - t.a, ap = p - t.a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) {
    out->p = t.a;
    out->v = out->w = 0.0;
    out->region = 1;
    return ap.squaredNorm();
  }
  const Eigen::Vector3d bp = p - t.b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) {
    out->p = t.b;
    out->v = 1.0;
    out->w = 0.0;
    out->region = 2;
    return bp.squaredNorm();
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    out->p = t.a + v * ab;
    out->v = v;
    out->w = 0.0;
    out->region = 4;
    return (p - out->p).squaredNorm();
  }
  const Eigen::Vector3d cp = p - t.c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) {
    out->p = t.c;
    out->v = 0.0;
    out->w = 1.0;
    out->region = 3;
    return cp.squaredNorm();
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    out->p = t.a + w * ac;
    out->v = 0.0;
    out->w = w;
    out->region = 6;
    return (p - out->p).squaredNorm();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    out->p = t.b + w * (t.c - t.b);
    out->v = 1.0 - w;
    out->w = w;
    out->region = 5;
    return (p - out->p).squaredNorm();
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  out->p = t.a + v * ab + w * ac;
  out->v = v;
  out->w = w;
  out->region = 0;
  // In the face region the distance is the plane distance; computing it so is exact to rounding even
  // when the barycentric coordinates suffer cancellation for far points.
  const double pd = t.n.dot(ap);
  return pd * pd;
}

struct StackEntry {
  int node;
  double bound;  // squared distance lower bound (closest point) or entry t (ray)
};

// Ray-box slab test in the box frame. Returns the entry parameter in [t_lo, t_hi] or +inf for a miss.
inline double RayBoxEntry(const PackedNode& node, const Eigen::Vector3d& p_MO, const Eigen::Vector3d& dir_M,
                          double t_lo, double t_hi) {
  const Eigen::Vector3d o = node.R_BM * (p_MO - node.p_MC);
  const Eigen::Vector3d d = node.R_BM * dir_M;
  for (int i = 0; i < 3; ++i) {
    const double h = node.half_extents[i];
    if (d[i] == 0.0) {
      if (std::abs(o[i]) > h) return kInf;
      continue;
    }
    const double inv = 1.0 / d[i];
    double t0 = (-h - o[i]) * inv, t1 = (h - o[i]) * inv;
    if (t0 > t1) std::swap(t0, t1);
    t_lo = std::max(t_lo, t0);
    t_hi = std::min(t_hi, t1);
    if (t_lo > t_hi) return kInf;
  }
  return t_lo;
}

// Exact-position welding: canonical id per vertex (the smallest index with identical coordinates), so that
// pseudonormals are right on meshes whose duplicated vertices were never merged.
std::vector<int> WeldExact(const std::vector<Eigen::Vector3d>& v) {
  std::vector<int> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int i, int j) {
    if (v[i].x() != v[j].x()) return v[i].x() < v[j].x();
    if (v[i].y() != v[j].y()) return v[i].y() < v[j].y();
    if (v[i].z() != v[j].z()) return v[i].z() < v[j].z();
    return i < j;
  });
  std::vector<int> canon(v.size());
  for (std::size_t k = 0; k < order.size();) {
    std::size_t e = k + 1;
    while (e < order.size() && v[order[e]] == v[order[k]]) ++e;
    for (std::size_t m = k; m < e; ++m) canon[order[m]] = order[k];
    k = e;
  }
  return canon;
}

}  // namespace

struct MeshTree::Impl {
  TriangleMesh mesh;
  MeshTreeConfig config;
  std::vector<MeshTreeNode> nodes;
  std::vector<PackedNode> packed;
  std::vector<int> ordered;     // original triangle index of each leaf slot
  std::vector<PackedTri> tris;  // in leaf order
  std::vector<int> degenerate;
  std::vector<Eigen::Vector3d> face_normals;          // per original triangle, unit or zero
  std::vector<Eigen::Vector3d> vertex_pseudonormals;  // per vertex, unit (zero if unused)
  std::vector<std::array<Eigen::Vector3d, 3>> edge_pseudonormals;  // per triangle, edge k = (k, k+1)
  double tiny_distance{0.0};  // below this a distance is "zero" for the normal (scale-relative)
  int max_depth{0};

  // --- build ---------------------------------------------------------------------------------------
  std::vector<Eigen::Vector3d> centroids;  // per original triangle
  std::vector<double> areas;               // per original triangle
  std::vector<int> work;                   // the triangle permutation being partitioned

  int BuildNode(int begin, int end, int depth);
  Obb FitNodeBox(int begin, int end) const;

  // --- queries ----------------------------------------------------------------------------------------
  // Returns the leaf slot of the closest triangle, or -1 if none is within sqrt(*best_d2).
  int Closest(const Eigen::Vector3d& p, double* best_d2, TriPoint* best) const;
};

Obb MeshTree::Impl::FitNodeBox(int begin, int end) const {
  const int n = end - begin;
  Eigen::Matrix3d axes;
  if (n == 1) {
    // A single triangle: its own frame (longest edge, in-plane perpendicular, normal), a flat box.
    const int f = work[begin];
    const Eigen::Vector3d& a = mesh.corner(f, 0);
    const Eigen::Vector3d& b = mesh.corner(f, 1);
    const Eigen::Vector3d& c = mesh.corner(f, 2);
    Eigen::Vector3d e[3] = {b - a, c - b, a - c};
    int k = 0;
    for (int i = 1; i < 3; ++i)
      if (e[i].squaredNorm() > e[k].squaredNorm()) k = i;
    axes.col(0) = e[k].normalized();
    axes.col(2) = face_normals[f];
    axes.col(1) = axes.col(2).cross(axes.col(0)).normalized();
  } else {
    // Gottschalk, Lin, Manocha 1996, section 5.1: covariance of the triangles' surfaces (continuous,
    // area weighted). Coordinates relative to a reference point to limit cancellation.
    const Eigen::Vector3d ref = centroids[work[begin]];
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    Eigen::Vector3d M = Eigen::Vector3d::Zero();
    double A = 0.0;
    for (int i = begin; i < end; ++i) {
      const int f = work[i];
      const double ai = areas[f];
      const Eigen::Vector3d m = centroids[f] - ref;
      const Eigen::Vector3d p = mesh.corner(f, 0) - ref, q = mesh.corner(f, 1) - ref, r = mesh.corner(f, 2) - ref;
      S.noalias() += (ai / 12.0) * (9.0 * m * m.transpose() + p * p.transpose() + q * q.transpose() +
                                    r * r.transpose());
      M += ai * m;
      A += ai;
    }
    const Eigen::Vector3d mean = M / A;
    const Eigen::Matrix3d C = S / A - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    axes = es.eigenvectors();
    if (!axes.allFinite()) axes.setIdentity();
    axes.col(2) = axes.col(0).cross(axes.col(1));  // right-handed
  }
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = -lo;
  for (int i = begin; i < end; ++i) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p_B = axes.transpose() * mesh.corner(work[i], k);
      lo = lo.cwiseMin(p_B);
      hi = hi.cwiseMax(p_B);
    }
  }
  Obb box;
  box.axes = axes;
  box.center = axes * (0.5 * (lo + hi));
  box.half_extents = 0.5 * (hi - lo);
  return box;
}

int MeshTree::Impl::BuildNode(int begin, int end, int depth) {
  max_depth = std::max(max_depth, depth);
  const int index = static_cast<int>(nodes.size());
  nodes.emplace_back();
  nodes[index].box = FitNodeBox(begin, end);
  const int n = end - begin;
  if (n <= config.max_leaf_triangles) {
    nodes[index].first = begin;
    nodes[index].count = n;
    return index;
  }
  const Obb box = nodes[index].box;
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int i, int j) { return box.half_extents[i] > box.half_extents[j]; });
  int mid = -1;
  if (depth < kMedianDepth) {
    // Split at the (area-weighted) mean of the centroids along the longest axis; if that leaves a side
    // empty, along the other axes in order of extent.
    for (int axis : order) {
      const Eigen::Vector3d u = box.axes.col(axis);
      double num = 0.0, den = 0.0;
      for (int i = begin; i < end; ++i) {
        num += areas[work[i]] * u.dot(centroids[work[i]]);
        den += areas[work[i]];
      }
      const double split = num / den;
      const auto it = std::partition(work.begin() + begin, work.begin() + end,
                                     [&](int f) { return u.dot(centroids[f]) < split; });
      const int m = static_cast<int>(it - work.begin());
      if (m > begin && m < end) {
        mid = m;
        break;
      }
    }
  }
  if (mid < 0) {
    // Median along the longest axis: both halves non-empty whatever the centroids.
    const Eigen::Vector3d u = box.axes.col(order[0]);
    mid = begin + n / 2;
    std::nth_element(work.begin() + begin, work.begin() + mid, work.begin() + end,
                     [&](int f, int g) { return u.dot(centroids[f]) < u.dot(centroids[g]); });
  }
  const int left = BuildNode(begin, mid, depth + 1);
  const int right = BuildNode(mid, end, depth + 1);
  nodes[index].left = left;
  nodes[index].right = right;
  return index;
}

MeshTree MeshTree::Build(const TriangleMesh& mesh, const MeshTreeConfig& config) {
  DISHLOAD_THROW_UNLESS(config.max_leaf_triangles >= 1,
                        "MeshTree::Build: max_leaf_triangles must be >= 1, got " << config.max_leaf_triangles);
  DISHLOAD_THROW_UNLESS(mesh.num_triangles() > 0, "MeshTree::Build: the mesh has no triangles ("
                                                      << mesh.num_vertices() << " vertices)");
  const int nv = mesh.num_vertices();
  for (int i = 0; i < nv; ++i) {
    DISHLOAD_THROW_UNLESS(mesh.vertices[i].allFinite(), "MeshTree::Build: vertex "
                                                            << i << " is not finite: "
                                                            << mesh.vertices[i].transpose());
  }
  const int nf = mesh.num_triangles();
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3i& t = mesh.triangles[f];
    for (int k = 0; k < 3; ++k) {
      DISHLOAD_THROW_UNLESS(t[k] >= 0 && t[k] < nv, "MeshTree::Build: triangle "
                                                        << f << " = (" << t.transpose() << ") has index " << t[k]
                                                        << " out of range [0, " << nv << ")");
    }
  }

  auto impl = std::make_unique<Impl>();
  Impl& m = *impl;
  m.mesh = mesh;
  m.config = config;

  // Face normals, areas, centroids; degenerate triangles out.
  m.face_normals.assign(nf, Eigen::Vector3d::Zero());
  m.areas.assign(nf, 0.0);
  m.centroids.resize(nf);
  m.work.reserve(nf);
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d& a = mesh.corner(f, 0);
    const Eigen::Vector3d& b = mesh.corner(f, 1);
    const Eigen::Vector3d& c = mesh.corner(f, 2);
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    const double twice_area = cross.norm();
    const double longest_sq = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    m.centroids[f] = (a + b + c) / 3.0;
    if (!(twice_area > kDegenerateRelArea * longest_sq) || !std::isfinite(twice_area)) {
      m.degenerate.push_back(f);
      continue;
    }
    m.face_normals[f] = cross / twice_area;
    m.areas[f] = 0.5 * twice_area;
    m.work.push_back(f);
  }
  DISHLOAD_THROW_UNLESS(!m.work.empty(), "MeshTree::Build: all " << nf
                                                                  << " triangles have zero area (e.g. triangle 0 = ("
                                                                  << mesh.triangles[0].transpose() << "))");

  // Pseudonormals (Baerentzen & Aanaes 2005) over exact-welded positions, non-degenerate faces only:
  // vertex = sum of angle * face normal; edge = sum of the normals of the faces on the edge.
  const std::vector<int> canon = WeldExact(mesh.vertices);
  std::vector<Eigen::Vector3d> vn(nv, Eigen::Vector3d::Zero());
  std::unordered_map<std::uint64_t, Eigen::Vector3d> en;
  en.reserve(3 * m.work.size());
  auto edge_key = [&](int f, int k) {
    std::uint64_t i = static_cast<std::uint32_t>(canon[mesh.triangles[f][k]]);
    std::uint64_t j = static_cast<std::uint32_t>(canon[mesh.triangles[f][(k + 1) % 3]]);
    if (i > j) std::swap(i, j);
    return (i << 32) | j;
  };
  for (int f : m.work) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = mesh.corner(f, k);
      const Eigen::Vector3d u = mesh.corner(f, (k + 1) % 3) - p, w = mesh.corner(f, (k + 2) % 3) - p;
      const double angle = std::atan2(u.cross(w).norm(), u.dot(w));
      vn[canon[mesh.triangles[f][k]]] += angle * m.face_normals[f];
      auto [it, inserted] = en.try_emplace(edge_key(f, k), Eigen::Vector3d::Zero());
      it->second += m.face_normals[f];
    }
  }
  m.vertex_pseudonormals.assign(nv, Eigen::Vector3d::Zero());
  for (int i = 0; i < nv; ++i) {
    const Eigen::Vector3d& s = vn[canon[i]];
    const double len = s.norm();
    if (len > 0.0) m.vertex_pseudonormals[i] = s / len;
  }
  m.edge_pseudonormals.assign(nf, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  for (int f : m.work) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& s = en.at(edge_key(f, k));
      const double len = s.norm();
      // Two faces folded back onto each other cancel: fall back to this face's normal.
      m.edge_pseudonormals[f][k] = len > 1e-12 ? Eigen::Vector3d(s / len) : m.face_normals[f];
    }
  }

  // The hierarchy.
  m.nodes.reserve(2 * m.work.size());
  m.BuildNode(0, static_cast<int>(m.work.size()), 0);
  assert(m.max_depth + 2 <= kStackSize);
  m.ordered = m.work;

  // Scale for the padding and the "zero distance" threshold.
  Eigen::Vector3d lo, hi;
  mesh.CalcBounds(&lo, &hi);
  const double scale = (hi - lo).norm() + lo.cwiseAbs().cwiseMax(hi.cwiseAbs()).maxCoeff();
  m.tiny_distance = 1e-12 * scale;
  // Boxes are padded by a few ulps of the mesh scale, so that rounding in fitting (a vertex landing
  // 1e-16 outside its box) cannot make a traversal skip a triangle on the box boundary.
  const double pad = 1e-13 * scale;

  m.packed.resize(m.nodes.size());
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const MeshTreeNode& node = m.nodes[i];
    PackedNode& p = m.packed[i];
    p.R_BM = node.box.axes.transpose();
    p.p_MC = node.box.center;
    p.half_extents = node.box.half_extents.array() + pad;
    if (node.is_leaf()) {
      p.second_or_first = node.first;
      p.count = node.count;
    } else {
      assert(node.left == static_cast<int>(i) + 1);
      p.second_or_first = node.right;
      p.count = 0;
    }
  }
  m.tris.resize(m.ordered.size());
  for (std::size_t i = 0; i < m.ordered.size(); ++i) {
    const int f = m.ordered[i];
    m.tris[i] = PackedTri{mesh.corner(f, 0), mesh.corner(f, 1), mesh.corner(f, 2), m.face_normals[f]};
  }
  // Build scratch no longer needed.
  m.centroids = {};
  m.areas = {};
  m.work = {};
  return MeshTree(std::move(impl));
}

MeshTree::MeshTree(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MeshTree::MeshTree(MeshTree&&) noexcept = default;
MeshTree& MeshTree::operator=(MeshTree&&) noexcept = default;
MeshTree::~MeshTree() = default;

const TriangleMesh& MeshTree::mesh() const { return impl_->mesh; }
const std::vector<MeshTreeNode>& MeshTree::nodes() const { return impl_->nodes; }
const std::vector<int>& MeshTree::ordered_triangles() const { return impl_->ordered; }
const std::vector<int>& MeshTree::degenerate_triangles() const { return impl_->degenerate; }

const Eigen::Vector3d& MeshTree::face_normal(int f) const {
  DISHLOAD_THROW_UNLESS(f >= 0 && f < impl_->mesh.num_triangles(),
                        "MeshTree::face_normal: triangle " << f << " out of range [0, "
                                                           << impl_->mesh.num_triangles() << ")");
  return impl_->face_normals[f];
}

int MeshTree::Impl::Closest(const Eigen::Vector3d& p, double* best_d2, TriPoint* best) const {
  // Depth-first, nearest child first, pruned by the squared distance to each box (a lower bound on the
  // distance to every triangle below it). *best_d2 starts at the search bound; a triangle at exactly the
  // bound still counts, hence `>` in the pruning tests.
  std::array<StackEntry, kStackSize> stack;
  int top = 0;
  int best_slot = -1;
  stack[top++] = {0, BoxDistanceSquared(packed[0], p)};
  TriPoint tp;
  while (top > 0) {
    const StackEntry e = stack[--top];
    if (e.bound > *best_d2) continue;
    const PackedNode& node = packed[e.node];
    if (node.count > 0) {
      const int end = node.second_or_first + node.count;
      for (int s = node.second_or_first; s < end; ++s) {
        const PackedTri& t = tris[s];
        const double pd = t.n.dot(p - t.a);  // plane distance: a lower bound, cheap
        if (pd * pd > *best_d2) continue;
        const double d2 = ClosestOnTriangle(t, p, &tp);
        if (d2 < *best_d2 || (best_slot < 0 && d2 <= *best_d2)) {
          *best_d2 = d2;
          *best = tp;
          best_slot = s;
        }
      }
      continue;
    }
    const int c0 = e.node + 1, c1 = node.second_or_first;
    const double b0 = BoxDistanceSquared(packed[c0], p), b1 = BoxDistanceSquared(packed[c1], p);
    // Push the farther first so that the nearer is popped first.
    if (b0 <= b1) {
      if (b1 <= *best_d2) stack[top++] = {c1, b1};
      if (b0 <= *best_d2) stack[top++] = {c0, b0};
    } else {
      if (b0 <= *best_d2) stack[top++] = {c0, b0};
      if (b1 <= *best_d2) stack[top++] = {c1, b1};
    }
  }
  return best_slot;
}

std::optional<ClosestPointResult> MeshTree::ClosestPoint(const Eigen::Vector3d& p_MQ, double max_distance) const {
  DISHLOAD_THROW_UNLESS(p_MQ.allFinite(), "MeshTree::ClosestPoint: query point is not finite: " << p_MQ.transpose());
  DISHLOAD_THROW_UNLESS(max_distance >= 0.0,
                        "MeshTree::ClosestPoint: max_distance must be >= 0, got " << max_distance);
  const Impl& m = *impl_;
  double best_d2 = std::isinf(max_distance) ? kInf : max_distance * max_distance;
  TriPoint tp;
  const int slot = m.Closest(p_MQ, &best_d2, &tp);
  if (slot < 0) return std::nullopt;
  ClosestPointResult r;
  const int f = m.ordered[slot];
  r.p_MC = tp.p;
  r.distance = std::sqrt(best_d2);
  r.triangle = f;
  r.barycentric = Eigen::Vector3d(1.0 - tp.v - tp.w, tp.v, tp.w);
  if (tp.region == 0) {
    r.feature = MeshFeature::kFace;
    r.feature_index = -1;
  } else if (tp.region <= 3) {
    r.feature = MeshFeature::kVertex;
    r.feature_index = m.mesh.triangles[f][tp.region - 1];
  } else {
    r.feature = MeshFeature::kEdge;
    r.feature_index = tp.region - 4;  // AB = 0, BC = 1, CA = 2
  }
  return r;
}

SignedDistanceResult MeshTree::SignedDistance(const Eigen::Vector3d& p_MQ) const {
  const Impl& m = *impl_;
  const std::optional<ClosestPointResult> c = ClosestPoint(p_MQ);
  assert(c.has_value());
  const int f = c->triangle;
  const Eigen::Vector3d& pseudonormal =
      c->feature == MeshFeature::kFace   ? m.face_normals[f]
      : c->feature == MeshFeature::kEdge ? m.edge_pseudonormals[f][c->feature_index]
                                         : m.vertex_pseudonormals[c->feature_index];
  SignedDistanceResult r;
  r.p_MC = c->p_MC;
  r.triangle = f;
  r.feature = c->feature;
  const Eigen::Vector3d v = p_MQ - c->p_MC;
  const bool inside = v.dot(pseudonormal) < 0.0;
  r.signed_distance = inside ? -c->distance : c->distance;
  if (c->distance > m.tiny_distance) {
    r.normal_M = (inside ? -v : v) / c->distance;
  } else {
    r.normal_M = pseudonormal;
  }
  return r;
}

std::optional<RayHit> MeshTree::Raycast(const Eigen::Vector3d& p_MO, const Eigen::Vector3d& direction,
                                        double max_t) const {
  DISHLOAD_THROW_UNLESS(p_MO.allFinite() && direction.allFinite(),
                        "MeshTree::Raycast: origin (" << p_MO.transpose() << ") and direction ("
                                                      << direction.transpose() << ") must be finite");
  DISHLOAD_THROW_UNLESS(direction.squaredNorm() > 0.0, "MeshTree::Raycast: direction must be non-zero");
  DISHLOAD_THROW_UNLESS(max_t >= 0.0, "MeshTree::Raycast: max_t must be >= 0, got " << max_t);
  const Impl& m = *impl_;
  double best_t = max_t;
  int best_slot = -1;
  std::array<StackEntry, kStackSize> stack;
  int top = 0;
  const double t_root = RayBoxEntry(m.packed[0], p_MO, direction, 0.0, best_t);
  if (t_root < kInf) stack[top++] = {0, t_root};
  while (top > 0) {
    const StackEntry e = stack[--top];
    if (e.bound > best_t) continue;
    const PackedNode& node = m.packed[e.node];
    if (node.count > 0) {
      const int end = node.second_or_first + node.count;
      for (int s = node.second_or_first; s < end; ++s) {
        // Moeller & Trumbore 1997.
        const PackedTri& t = m.tris[s];
        const Eigen::Vector3d e1 = t.b - t.a, e2 = t.c - t.a;
        const Eigen::Vector3d pvec = direction.cross(e2);
        const double det = e1.dot(pvec);
        if (det == 0.0) continue;  // ray parallel to the plane
        const double inv = 1.0 / det;
        const Eigen::Vector3d tvec = p_MO - t.a;
        const double u = tvec.dot(pvec) * inv;
        if (u < 0.0 || u > 1.0) continue;
        const Eigen::Vector3d qvec = tvec.cross(e1);
        const double v = direction.dot(qvec) * inv;
        if (v < 0.0 || u + v > 1.0) continue;
        const double tt = e2.dot(qvec) * inv;
        if (tt < 0.0 || tt > best_t || (best_slot >= 0 && tt == best_t)) continue;
        best_t = tt;
        best_slot = s;
      }
      continue;
    }
    const int c0 = e.node + 1, c1 = node.second_or_first;
    const double t0 = RayBoxEntry(m.packed[c0], p_MO, direction, 0.0, best_t);
    const double t1 = RayBoxEntry(m.packed[c1], p_MO, direction, 0.0, best_t);
    if (t0 <= t1) {
      if (t1 < kInf) stack[top++] = {c1, t1};
      if (t0 < kInf) stack[top++] = {c0, t0};
    } else {
      if (t0 < kInf) stack[top++] = {c0, t0};
      if (t1 < kInf) stack[top++] = {c1, t1};
    }
  }
  if (best_slot < 0) return std::nullopt;
  RayHit hit;
  hit.t = best_t;
  hit.p_MH = p_MO + best_t * direction;
  hit.triangle = m.ordered[best_slot];
  hit.normal_M = m.face_normals[hit.triangle];
  return hit;
}

std::vector<int> MeshTree::TrianglesWithin(const Eigen::Vector3d& p_MQ, double distance) const {
  DISHLOAD_THROW_UNLESS(p_MQ.allFinite(), "MeshTree::TrianglesWithin: query point is not finite: "
                                              << p_MQ.transpose());
  DISHLOAD_THROW_UNLESS(distance >= 0.0, "MeshTree::TrianglesWithin: distance must be >= 0, got " << distance);
  const Impl& m = *impl_;
  const double r2 = distance * distance;
  std::vector<int> out;
  std::array<int, kStackSize> stack;
  int top = 0;
  stack[top++] = 0;
  TriPoint tp;
  while (top > 0) {
    const int i = stack[--top];
    const PackedNode& node = m.packed[i];
    if (BoxDistanceSquared(node, p_MQ) > r2) continue;
    if (node.count > 0) {
      const int end = node.second_or_first + node.count;
      for (int s = node.second_or_first; s < end; ++s) {
        const PackedTri& t = m.tris[s];
        const double pd = t.n.dot(p_MQ - t.a);
        if (pd * pd > r2) continue;
        if (ClosestOnTriangle(t, p_MQ, &tp) <= r2) out.push_back(m.ordered[s]);
      }
      continue;
    }
    stack[top++] = node.second_or_first;
    stack[top++] = i + 1;
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace dishload
