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

// The hierarchy laid out for the queries: one record per internal node holding the boxes of both its
// children in structure-of-arrays form, so that the two lower bounds of a visit are computed together in
// 2-wide SIMD (SSE2 / NEON through Eigen's Array2d) from 256 contiguous bytes. Records are in depth-first
// preorder of their internal nodes.
struct PairNode {
  Eigen::Array2d c[3];  // box centres p_MC, component k of child j at c[k](j)
  Eigen::Array2d r[9];  // R_BM (rows = box axes) row-major: r[3 i + k](j) = R_BM(i, k) of child j
  Eigen::Array2d h[3];  // half extents, padded slightly (see Build)
  int child[2]{0, 0};   // internal child: its record; leaf child: its first ordered triangle
  int count[2]{0, 0};   // leaf child: number of triangles (> 0); internal child: 0
};
static_assert(sizeof(PairNode) == 256, "PairNode should be four cache lines");

// An item of work: a leaf (count > 0, child = first triangle) or an internal node (count == 0, child =
// its record), with the lower bound (squared distance or ray entry t) it was queued with.
struct Item {
  int child{0};
  int count{0};
  double bound{0.0};
};

// Squared distances from p_MQ to both child boxes of a record: the lower bounds the traversals prune with.
inline Eigen::Array2d BoxDistanceSquared(const PairNode& n, const Eigen::Vector3d& p_MQ) {
  const Eigen::Array2d dx = p_MQ.x() - n.c[0], dy = p_MQ.y() - n.c[1], dz = p_MQ.z() - n.c[2];
  const Eigen::Array2d bx = n.r[0] * dx + n.r[1] * dy + n.r[2] * dz;
  const Eigen::Array2d by = n.r[3] * dx + n.r[4] * dy + n.r[5] * dz;
  const Eigen::Array2d bz = n.r[6] * dx + n.r[7] * dy + n.r[8] * dz;
  const Eigen::Array2d ex = (bx.abs() - n.h[0]).max(0.0);
  const Eigen::Array2d ey = (by.abs() - n.h[1]).max(0.0);
  const Eigen::Array2d ez = (bz.abs() - n.h[2]).max(0.0);
  return ex * ex + ey * ey + ez * ez;
}

// Ray-box slab test for child j of a record, in the box frame. Returns the entry parameter in
// [t_lo, t_hi], or +inf for a miss.
inline double RayBoxEntry(const PairNode& n, int j, const Eigen::Vector3d& p_MO, const Eigen::Vector3d& dir_M,
                          double t_lo, double t_hi) {
  const Eigen::Vector3d d_MO(p_MO.x() - n.c[0](j), p_MO.y() - n.c[1](j), p_MO.z() - n.c[2](j));
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d row(n.r[3 * i](j), n.r[3 * i + 1](j), n.r[3 * i + 2](j));
    const double o = row.dot(d_MO), d = row.dot(dir_M), h = n.h[i](j);
    if (d == 0.0) {
      if (std::abs(o) > h) return kInf;
      continue;
    }
    const double inv = 1.0 / d;
    double t0 = (-h - o) * inv, t1 = (h - o) * inv;
    if (t0 > t1) std::swap(t0, t1);
    t_lo = std::max(t_lo, t0);
    t_hi = std::min(t_hi, t1);
    if (t_lo > t_hi) return kInf;
  }
  return t_lo;
}

// A triangle laid out for the queries, in leaf order: 128 bytes, with what the closest-point test needs
// precomputed so that a test costs three dot products (plane distance and two edge projections).
struct PackedTri {
  Eigen::Vector3d a;       // corner A
  Eigen::Vector3d ab, ac;  // B - A, C - A
  Eigen::Vector3d n;       // unit normal
  double aa{0.0}, abac{0.0}, cc{0.0};  // ab.ab, ab.ac, ac.ac
  double det{0.0};                     // aa cc - abac^2 = |ab x ac|^2 > 0
};
static_assert(sizeof(PackedTri) == 128, "PackedTri should be two cache lines");

// Closest point on a triangle, Ericson, Real-Time Collision Detection, section 5.1.5 (Voronoi regions of
// the features, tested in order), with the six dot products reduced to two by the precomputed Gram
// matrix: with d1 = ab.ap and d2 = ac.ap, ab.bp = d1 - aa, ac.bp = d2 - abac, ab.cp = d1 - abac,
// ac.cp = d2 - cc, and Ericson's vc, vb, va simplify to aa d2 - abac d1, cc d1 - abac d2 and
// det - vb - vc. Region codes: 0 face, 1..3 vertex A, B, C, 4 edge AB, 5 edge BC, 6 edge CA; (v, w) are
// the barycentric coordinates of B and C.
struct TriPoint {
  double v{0.0}, w{0.0};
  int region{0};
};

// Returns the squared distance, or +inf without filling `out` if the plane distance alone shows that it
// exceeds `bound` (the caller's best so far).
inline double TriangleDistanceSquared(const PackedTri& t, const Eigen::Vector3d& p, double bound, TriPoint* out) {
  const Eigen::Vector3d ap = p - t.a;
  const double pd = t.n.dot(ap);
  if (pd * pd > bound) return kInf;
  const double d1 = t.ab.dot(ap), d2 = t.ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) {
    *out = {0.0, 0.0, 1};
    return ap.squaredNorm();
  }
  const double d3 = d1 - t.aa, d4 = d2 - t.abac;
  if (d3 >= 0.0 && d4 <= d3) {
    *out = {1.0, 0.0, 2};
    return (ap - t.ab).squaredNorm();
  }
  const double vc = t.aa * d2 - t.abac * d1;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / t.aa;
    *out = {v, 0.0, 4};
    return (ap - v * t.ab).squaredNorm();
  }
  const double d5 = d1 - t.abac, d6 = d2 - t.cc;
  if (d6 >= 0.0 && d5 <= d6) {
    *out = {0.0, 1.0, 3};
    return (ap - t.ac).squaredNorm();
  }
  const double vb = t.cc * d1 - t.abac * d2;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / t.cc;
    *out = {0.0, w, 6};
    return (ap - w * t.ac).squaredNorm();
  }
  const double e43 = d4 - d3, e56 = d5 - d6;
  const double va = t.det - vb - vc;
  if (va <= 0.0 && e43 >= 0.0 && e56 >= 0.0) {
    const double w = e43 / (e43 + e56);
    *out = {1.0 - w, w, 5};
    return (ap - t.ab - w * (t.ac - t.ab)).squaredNorm();
  }
  // Face region: the distance is the plane distance, exact to rounding even when the barycentric
  // coordinates suffer cancellation for far points.
  const double inv = 1.0 / t.det;
  *out = {vb * inv, vc * inv, 0};
  return pd * pd;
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
  std::vector<PairNode> pairs;  // one per internal node
  Item root;                     // the root as an item (a leaf if the mesh is small)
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
  // The point of triangle f at tp, from the mesh's own corners (exactly a vertex in a vertex region).
  Eigen::Vector3d PointOn(int f, const TriPoint& tp) const {
    const Eigen::Vector3d& A = mesh.corner(f, 0);
    const Eigen::Vector3d& B = mesh.corner(f, 1);
    const Eigen::Vector3d& C = mesh.corner(f, 2);
    switch (tp.region) {
      case 1: return A;
      case 2: return B;
      case 3: return C;
      case 4: return A + tp.v * (B - A);
      case 5: return B + tp.w * (C - B);
      case 6: return A + tp.w * (C - A);
      default: return A + tp.v * (B - A) + tp.w * (C - A);
    }
  }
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

  // Pair records, numbered in preorder of the internal nodes.
  std::vector<int> record(m.nodes.size(), -1);
  int num_records = 0;
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    if (!m.nodes[i].is_leaf()) record[i] = num_records++;
  auto as_item = [&](int i) {
    const MeshTreeNode& node = m.nodes[i];
    return node.is_leaf() ? Item{node.first, node.count, 0.0} : Item{record[i], 0, 0.0};
  };
  m.root = as_item(0);
  m.pairs.resize(num_records);
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    if (record[i] < 0) continue;
    PairNode& pn = m.pairs[record[i]];
    const int children[2] = {m.nodes[i].left, m.nodes[i].right};
    for (int j = 0; j < 2; ++j) {
      const Obb& box = m.nodes[children[j]].box;
      for (int k = 0; k < 3; ++k) {
        pn.c[k](j) = box.center[k];
        pn.h[k](j) = box.half_extents[k] + pad;
        for (int l = 0; l < 3; ++l) pn.r[3 * k + l](j) = box.axes(l, k);  // R_BM = axes^T
      }
      const Item item = as_item(children[j]);
      pn.child[j] = item.child;
      pn.count[j] = item.count;
    }
  }
  m.tris.resize(m.ordered.size());
  for (std::size_t i = 0; i < m.ordered.size(); ++i) {
    const int f = m.ordered[i];
    PackedTri& t = m.tris[i];
    t.a = mesh.corner(f, 0);
    t.ab = mesh.corner(f, 1) - t.a;
    t.ac = mesh.corner(f, 2) - t.a;
    t.n = m.face_normals[f];
    t.aa = t.ab.squaredNorm();
    t.abac = t.ab.dot(t.ac);
    t.cc = t.ac.squaredNorm();
    t.det = t.ab.cross(t.ac).squaredNorm();  // not aa cc - abac^2: that cancels for slivers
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
  // bound still counts, hence `>` in the pruning tests. The nearer child is visited at once, the farther
  // pushed, so the stack holds at most one entry per level.
  std::array<Item, kStackSize> stack;
  int top = 0;
  int best_slot = -1;
  double d2_best = *best_d2;
  TriPoint tp;
  Item cur = root;
  for (;;) {
    if (cur.count > 0) {
      const int end = cur.child + cur.count;
      for (int s = cur.child; s < end; ++s) {
        const double d2 = TriangleDistanceSquared(tris[s], p, d2_best, &tp);
        if (d2 < d2_best || (best_slot < 0 && d2 <= d2_best)) {
          d2_best = d2;
          *best = tp;
          best_slot = s;
        }
      }
    } else {
      const PairNode& n = pairs[cur.child];
      const Eigen::Array2d b = BoxDistanceSquared(n, p);
      const int near = b[0] <= b[1] ? 0 : 1, far = 1 - near;
      if (b[near] <= d2_best) {
        if (b[far] <= d2_best) stack[top++] = {n.child[far], n.count[far], b[far]};
        cur = {n.child[near], n.count[near], b[near]};
        continue;
      }
    }
    // Pop the next node still worth visiting.
    while (top > 0 && stack[top - 1].bound > d2_best) --top;
    if (top == 0) break;
    cur = stack[--top];
  }
  *best_d2 = d2_best;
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
  r.p_MC = m.PointOn(f, tp);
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
  // Nearest-entry-first depth-first traversal, pruned by each box's entry parameter.
  std::array<Item, kStackSize> stack;
  int top = 0;
  Item cur = m.root;
  for (;;) {
    if (cur.count > 0) {
      const int end = cur.child + cur.count;
      for (int s = cur.child; s < end; ++s) {
        // Moeller & Trumbore 1997.
        const PackedTri& t = m.tris[s];
        const Eigen::Vector3d pvec = direction.cross(t.ac);
        const double det = t.ab.dot(pvec);
        if (det == 0.0) continue;  // ray parallel to the plane
        const double inv = 1.0 / det;
        const Eigen::Vector3d tvec = p_MO - t.a;
        const double u = tvec.dot(pvec) * inv;
        if (u < 0.0 || u > 1.0) continue;
        const Eigen::Vector3d qvec = tvec.cross(t.ab);
        const double v = direction.dot(qvec) * inv;
        if (v < 0.0 || u + v > 1.0) continue;
        const double tt = t.ac.dot(qvec) * inv;
        if (tt < 0.0 || tt > best_t || (best_slot >= 0 && tt == best_t)) continue;
        best_t = tt;
        best_slot = s;
      }
    } else {
      const PairNode& n = m.pairs[cur.child];
      const double t0 = RayBoxEntry(n, 0, p_MO, direction, 0.0, best_t);
      const double t1 = RayBoxEntry(n, 1, p_MO, direction, 0.0, best_t);
      const int near = t0 <= t1 ? 0 : 1, far = 1 - near;
      const double t_near = near == 0 ? t0 : t1, t_far = near == 0 ? t1 : t0;
      if (t_near < kInf) {
        if (t_far < kInf) stack[top++] = {n.child[far], n.count[far], t_far};
        cur = {n.child[near], n.count[near], t_near};
        continue;
      }
    }
    while (top > 0 && stack[top - 1].bound > best_t) --top;
    if (top == 0) break;
    cur = stack[--top];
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
  std::array<Item, kStackSize> stack;
  int top = 0;
  stack[top++] = m.root;
  TriPoint tp;
  while (top > 0) {
    const Item cur = stack[--top];
    if (cur.count > 0) {
      const int end = cur.child + cur.count;
      for (int s = cur.child; s < end; ++s) {
        if (TriangleDistanceSquared(m.tris[s], p_MQ, r2, &tp) <= r2) out.push_back(m.ordered[s]);
      }
      continue;
    }
    const PairNode& n = m.pairs[cur.child];
    const Eigen::Array2d b = BoxDistanceSquared(n, p_MQ);
    for (int j = 0; j < 2; ++j)
      if (b[j] <= r2) stack[top++] = {n.child[j], n.count[j], b[j]};
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace dishload
