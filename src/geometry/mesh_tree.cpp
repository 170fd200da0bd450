#include "dishload/geometry/mesh_tree.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <utility>

#if defined(__SSE2__) && !defined(DISHLOAD_NO_SIMD)
#include <emmintrin.h>
#endif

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

// Query stacks are fixed arrays of this size. The binary depth is at most kMedianDepth + log2(#triangles)
// + 1 <= 72, the 4-ary tree is no deeper, and a 4-ary visit pushes at most 3 items: 3 * 73 + 1 <= 256.
constexpr int kStackSize = 256;

// Queries farther than this from the mesh's centre (in any coordinate) skip the single-precision bounds,
// whose squares would overflow float near 1e19, and test every triangle.
constexpr double kFloatRange = 1e15;
// Queries farther than this are refused: squared distances would overflow double.
constexpr double kMaxQueryRange = 1e100;

// The hierarchy laid out for the distance queries: the binary tree collapsed into a 4-ary one whose
// nodes hold the boxes of their (up to) four children in single precision, structure of arrays, so that
// one visit computes four lower bounds in 4-wide SIMD (SSE / NEON through Eigen's Array4f) from 224
// contiguous bytes, and a descent makes half as many dependent memory accesses as in the binary tree.
// Only the first two box axes are stored; the third is their float cross product (ThirdAxis), computed
// at each visit: 224 instead of 272 bytes, and with 32-byte alignment a node is exactly 4 cache lines
// instead of 5. Coordinates are relative to the mesh's centre `origin` (double). Single precision is
// made conservative, never optimistic: each child's half extents are refitted in double around its
// triangles with the float-rounded centre and axes (the third as ThirdAxis computes it) and rounded up,
// and the query inflates them by a slack that bounds the float evaluation error (see QuadBounds).
// Triangles stay in double; results are exact.
struct alignas(32) QuadNode {
  Eigen::Array4f c[3];  // box centres relative to origin, component k of child j at c[k](j)
  Eigen::Array4f r[6];  // rows 0 and 1 of R_BM (box axes 0 and 1): r[3 i + k](j) = R_BM(i, k) of child j
  Eigen::Array4f h[3];  // half extents, rounded up; -inf in unused slots
  int child[4]{0, 0, 0, 0};  // internal child: its node; leaf child: its first ordered triangle
  int count[4]{0, 0, 0, 0};  // leaf child: number of triangles (> 0); internal child: 0; unused slot: -1
};
static_assert(sizeof(QuadNode) == 224, "QuadNode layout");

// Row 2 of R_BM as the float cross product of rows 0 and 1, the same expression in the build (scalar)
// and the queries (4-wide). Compilers that contract it into fused multiply-adds may round the two uses
// differently by an ulp; the query slack covers that (MeshTree::Impl::MakeQuadQuery).
template <typename T>
inline void ThirdAxis(const T& x0, const T& y0, const T& z0, const T& x1, const T& y1, const T& z1, T* x2, T* y2,
                      T* z2) {
  *x2 = y0 * z1 - z0 * y1;
  *y2 = z0 * x1 - x0 * z1;
  *z2 = x0 * y1 - y0 * x1;
}

// An item of work: a leaf (count > 0, child = first triangle) or an internal node (count == 0, child =
// its node), with the float lower bound it was queued with (squared distance). Trivial, so that the
// query stacks (fixed arrays) cost nothing to set up.
struct Item {
  float bound;
  int child;
  int count;
};

// Query point in the single-precision frame of the quad nodes, with its slack.
struct QuadQuery {
  float x, y, z;
  float slack;
};

// Squared distances from the query to the four child boxes of a node, as float lower bounds. With the
// half extents inflated by q.slack, the float evaluation can only underestimate (the slack bounds the
// rounding of p - c and of R (p - c), see MeshTree::Impl::MakeQuadQuery); the remaining relative error
// (axes rounded to float are orthonormal only to ~1e-7) is removed by the caller's kQuadShrink. If
// `center_d2` is given, it receives the squared distances from the query to the four box centres, the
// key by which the closest-point search orders the children it visits.
inline Eigen::Array4f QuadBounds(const QuadNode& n, const QuadQuery& q, Eigen::Array4f* center_d2 = nullptr) {
  const Eigen::Array4f dx = q.x - n.c[0], dy = q.y - n.c[1], dz = q.z - n.c[2];
  const Eigen::Array4f bx = n.r[0] * dx + n.r[1] * dy + n.r[2] * dz;
  const Eigen::Array4f by = n.r[3] * dx + n.r[4] * dy + n.r[5] * dz;
  Eigen::Array4f r6, r7, r8;
  ThirdAxis(n.r[0], n.r[1], n.r[2], n.r[3], n.r[4], n.r[5], &r6, &r7, &r8);
  const Eigen::Array4f bz = r6 * dx + r7 * dy + r8 * dz;
  const Eigen::Array4f ex = (bx.abs() - (n.h[0] + q.slack)).max(0.0f);
  const Eigen::Array4f ey = (by.abs() - (n.h[1] + q.slack)).max(0.0f);
  const Eigen::Array4f ez = (bz.abs() - (n.h[2] + q.slack)).max(0.0f);
  if (center_d2) *center_d2 = bx * bx + by * by + bz * bz;
  return ex * ex + ey * ey + ez * ez;
}

// Float bounds are scaled by this before pruning: |R_f y|^2 <= (1 + 4e-7) |y|^2 for float-rounded axes
// R_f, and the float sum of squares adds another 2e-7.
constexpr double kQuadShrink = 1.0 - 4e-6;

// The float pruning threshold for a best squared distance d2: the smallest float >= d2 / kQuadShrink
// (+inf beyond float range). A float bound b > threshold implies b * kQuadShrink > d2: pruned safely.
// The next float above f (f finite and not the largest), without a library call.
inline float NextUp(float f) {
  if (f == 0.0f) return std::numeric_limits<float>::denorm_min();
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  bits += f > 0.0f ? 1 : -1;
  std::memcpy(&f, &bits, sizeof bits);
  return f;
}

inline float PruneThreshold(double d2) {
  const double t = d2 / kQuadShrink;
  if (!(t <= static_cast<double>(std::numeric_limits<float>::max()))) return std::numeric_limits<float>::infinity();
  float f = static_cast<float>(t);
  if (static_cast<double>(f) < t) f = NextUp(f);
  return f;
}

constexpr int kBitCount[16] = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4};
constexpr int kLowestBit[16] = {0, 0, 1, 0, 2, 0, 1, 0, 3, 0, 1, 0, 2, 0, 1, 0};

// Which children of n to visit and in which order: bit j of the result is set when slot j is used and
// its bound b[j] <= thr; then rank[j] is the number of kept children with a smaller key than j (equal
// keys by slot order), so the kept ranks are 0 .. count - 1. Also stores the bounds in `bound`.
inline int RankKept(const QuadNode& n, const Eigen::Array4f& b, const Eigen::Array4f& key, float thr, float bound[4],
                    int rank[4]) {
#if defined(__SSE2__) && !defined(DISHLOAD_NO_SIMD)
  const __m128 Bd = _mm_loadu_ps(b.data());
  _mm_storeu_ps(bound, Bd);
  const __m128 used = _mm_cmpge_ps(_mm_loadu_ps(n.h[0].data()), _mm_setzero_ps());  // -inf when unused
  const __m128 keep = _mm_and_ps(_mm_cmple_ps(Bd, _mm_set1_ps(thr)), used);
  const __m128 B = _mm_loadu_ps(key.data());
  // Lane j compared with lane (j + s) % 4 for s = 1, 2, 3; on a tie the lower slot is nearer, which is
  // the partner exactly when j + s >= 4.
  __m128i r = _mm_setzero_si128();
  auto count = [&](__m128 Bs, __m128 Ks, __m128 tie) {
    const __m128 nearer = _mm_or_ps(_mm_cmplt_ps(Bs, B), _mm_and_ps(_mm_cmpeq_ps(Bs, B), tie));
    r = _mm_sub_epi32(r, _mm_castps_si128(_mm_and_ps(nearer, Ks)));  // a true lane is -1
  };
  count(_mm_shuffle_ps(B, B, _MM_SHUFFLE(0, 3, 2, 1)), _mm_shuffle_ps(keep, keep, _MM_SHUFFLE(0, 3, 2, 1)),
        _mm_castsi128_ps(_mm_set_epi32(-1, 0, 0, 0)));
  count(_mm_shuffle_ps(B, B, _MM_SHUFFLE(1, 0, 3, 2)), _mm_shuffle_ps(keep, keep, _MM_SHUFFLE(1, 0, 3, 2)),
        _mm_castsi128_ps(_mm_set_epi32(-1, -1, 0, 0)));
  count(_mm_shuffle_ps(B, B, _MM_SHUFFLE(2, 1, 0, 3)), _mm_shuffle_ps(keep, keep, _MM_SHUFFLE(2, 1, 0, 3)),
        _mm_castsi128_ps(_mm_set_epi32(-1, -1, -1, 0)));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(rank), r);
  return _mm_movemask_ps(keep);
#else
  int kept = 0;
  for (int j = 0; j < 4; ++j) {
    bound[j] = b[j];
    if (n.h[0](j) >= 0.0f && b[j] <= thr) kept |= 1 << j;
  }
  for (int j = 0; j < 4; ++j) {
    rank[j] = 0;
    for (int i = 0; i < 4; ++i)
      if ((kept >> i & 1) && (key[i] < key[j] || (key[i] == key[j] && i < j))) ++rank[j];
  }
  return kept;
#endif
}

// Asks for a node ahead of its visit (see PrefetchTriangles).
inline void PrefetchQuad(const QuadNode* n) {
#if defined(__GNUC__) || defined(__clang__)
  const char* p = reinterpret_cast<const char*>(n);
  for (int i = 0; i < static_cast<int>(sizeof(QuadNode)); i += 64) __builtin_prefetch(p + i);
#else
  (void)n;
#endif
}

// Ray-box slab test in the box frame, double precision, box half extents padded by `pad`. Returns the
// entry parameter in [t_lo, t_hi], or +inf for a miss.
inline double RayBoxEntry(const Obb& box, double pad, const Eigen::Vector3d& p_MO, const Eigen::Vector3d& dir_M,
                          double t_lo, double t_hi) {
  const Eigen::Vector3d o_B = box.axes.transpose() * (p_MO - box.center);
  const Eigen::Vector3d d_B = box.axes.transpose() * dir_M;
  for (int i = 0; i < 3; ++i) {
    const double o = o_B[i], d = d_B[i], h = box.half_extents[i] + pad;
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

// The triangles for the queries, in leaf order, as indices into a copy of the vertices renumbered in
// order of first use by the leaves: 16 bytes a triangle plus 24 a vertex, so that a 20k-triangle mesh's
// leaf data (~0.5 MB) stays in cache. Everything else a test needs (edges, Gram matrix, normal) is a
// few flops, cheaper than the cache misses of storing it.
struct LeafTri {
  int v[3];      // into leaf_vertices
  int original;  // triangle index in the mesh
};
static_assert(sizeof(LeafTri) == 16, "LeafTri layout");

// Asks for a leaf's triangles ahead of their test, so that their cache misses overlap with the
// traversal instead of stalling it. A hint only.
inline void PrefetchTriangles(const LeafTri* t) {
#if defined(__GNUC__) || defined(__clang__)
  __builtin_prefetch(t);
#else
  (void)t;
#endif
}

// Closest point on a triangle, Ericson, Real-Time Collision Detection, section 5.1.5 (Voronoi regions of
// the features, tested in order), with the six dot products reduced to two by the Gram matrix of the
// edges: with d1 = ab.ap and d2 = ac.ap, ab.bp = d1 - aa, ac.bp = d2 - abac, ab.cp = d1 - abac,
// ac.cp = d2 - cc, and Ericson's vc, vb, va simplify to aa d2 - abac d1, cc d1 - abac d2 and
// det - vb - vc. Region codes: 0 face, 1..3 vertex A, B, C, 4 edge AB, 5 edge BC, 6 edge CA; (v, w) are
// the barycentric coordinates of B and C.
struct TriPoint {
  double v{0.0}, w{0.0};
  int region{0};
};

// Returns the squared distance, or +inf without filling `out` if the plane distance alone shows that it
// exceeds `bound` (the caller's best so far).
inline double TriangleDistanceSquared(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                      const Eigen::Vector3d& p, double bound, TriPoint* out) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const Eigen::Vector3d n = ab.cross(ac);  // |n|^2 = aa cc - abac^2 without the cancellation
  const double det = n.squaredNorm();
  const double s = n.dot(ap);  // plane distance times |n|
  if (s * s > bound * det) return kInf;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) {
    *out = {0.0, 0.0, 1};
    return ap.squaredNorm();
  }
  const double aa = ab.squaredNorm(), abac = ab.dot(ac);
  const double d3 = d1 - aa, d4 = d2 - abac;
  if (d3 >= 0.0 && d4 <= d3) {
    *out = {1.0, 0.0, 2};
    return (ap - ab).squaredNorm();
  }
  const double vc = aa * d2 - abac * d1;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / aa;
    *out = {v, 0.0, 4};
    return (ap - v * ab).squaredNorm();
  }
  const double cc = ac.squaredNorm();
  const double d5 = d1 - abac, d6 = d2 - cc;
  if (d6 >= 0.0 && d5 <= d6) {
    *out = {0.0, 1.0, 3};
    return (ap - ac).squaredNorm();
  }
  const double vb = cc * d1 - abac * d2;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / cc;
    *out = {0.0, w, 6};
    return (ap - w * ac).squaredNorm();
  }
  const double e43 = d4 - d3, e56 = d5 - d6;
  const double va = det - vb - vc;
  if (va <= 0.0 && e43 >= 0.0 && e56 >= 0.0) {
    const double w = e43 / (e43 + e56);
    *out = {1.0 - w, w, 5};
    return (ap - ab - w * (ac - ab)).squaredNorm();
  }
  // Face region: the distance is the plane distance, exact to rounding even when the barycentric
  // coordinates suffer cancellation for far points.
  const double inv = 1.0 / det;
  *out = {vb * inv, vc * inv, 0};
  return s * s * inv;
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
  std::vector<QuadNode> quads;  // the 4-ary tree for the distance queries, quads[0] is the root
  Item root;                     // the root as an item (a leaf if the mesh has few triangles)
  Eigen::Vector3d origin{Eigen::Vector3d::Zero()};  // of the quad nodes' coordinates
  double quad_extent{0.0};  // max over quad boxes of |c|_1 + |h|_1, for the slack
  double pad{0.0};          // of the binary boxes in the ray test
  std::vector<int> ordered;     // original triangle index of each leaf slot
  std::vector<LeafTri> tris;                   // in leaf order
  std::vector<Eigen::Vector3d> leaf_vertices;  // vertices renumbered in order of first use by tris
  std::vector<int> degenerate;
  std::vector<Eigen::Vector3d> face_normals;          // per original triangle, unit or zero
  std::vector<Eigen::Vector3d> vertex_pseudonormals;  // per vertex, unit (zero if unused)
  std::vector<std::array<Eigen::Vector3d, 3>> edge_pseudonormals;  // per triangle, edge k = (k, k+1)
  double tiny_distance{0.0};  // below this a distance is "zero" for the normal (scale-relative)
  Eigen::Vector3d lo{Eigen::Vector3d::Zero()}, hi{Eigen::Vector3d::Zero()};  // bounds of the used vertices
  int max_depth{0};

  // --- build ---------------------------------------------------------------------------------------
  std::vector<Eigen::Vector3d> centroids;  // per original triangle
  std::vector<double> areas;               // per original triangle
  std::vector<int> work;                   // the triangle permutation being partitioned

  // Split scratch: one triangle's bounds in a node's box frame, or a set's with its triangle count.
  struct SplitBounds {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = Eigen::Vector3d::Constant(-kInf);
    int count = 0;
    void Add(const SplitBounds& o) {
      lo = lo.cwiseMin(o.lo), hi = hi.cwiseMax(o.hi), count += o.count;
    }
    double Cost() const {  // surface-area cost: triangles times half the surface of the box
      if (count == 0) return 0.0;
      const Eigen::Vector3d e = hi - lo;
      return count * (e.x() * e.y() + e.y() * e.z() + e.z() * e.x());
    }
  };
  std::vector<SplitBounds> split_tri;
  std::vector<Eigen::Vector3d> split_centroid;
  std::vector<int> split_right;

  std::vector<int> node_begin;  // per binary node: first ordered slot below it (leaves and internal)
  std::vector<int> node_end;
  int BuildNode(int begin, int end, int depth);
  int BuildQuad(int binary_node);
  Obb FitNodeBox(int begin, int end) const;

  // --- queries ----------------------------------------------------------------------------------------
  // The query point in the quad nodes' frame, with the slack that makes their float bounds conservative:
  // the rounding of p to float, of p - c and of the 3-term dot products R (p - c), and of |.| - h, is at
  // most ~8 u (|p|_1 + |c|_1 + |h|_1) with u = 2^-24; a third axis that the query's ThirdAxis rounds
  // differently from the build's (fused multiply-adds) moves a box face by at most ~11 u |h|_1; we take
  // 32 u, which also dwarfs the double rounding (~1e-16 of the coordinates) in refitting the half extents.
  QuadQuery MakeQuadQuery(const Eigen::Vector3d& p_MQ) const {
    const Eigen::Vector3d p = p_MQ - origin;
    constexpr double u = 1.0 / 16777216.0;  // 2^-24
    return QuadQuery{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()),
                     static_cast<float>(32.0 * u * (p.lpNorm<1>() + quad_extent))};
  }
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
  node_begin.push_back(begin);
  node_end.push_back(end);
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
    // Candidate splits along each box axis: at the (area-weighted) mean of the centroids, and at the
    // kBins - 1 inner boundaries of kBins equal bins of the centroids' range (binned surface-area
    // heuristic); the one with the smallest surface-area cost (children's boxes in this box's frame,
    // times their triangle counts) wins, the longest axis and then the mean on ties. A candidate that
    // leaves a side empty is out.
    constexpr int kBins = 20;
    // Per triangle: its bounds and centroid in this box's frame (scratch shared by all nodes: the
    // children are built after this node is done with it).
    std::vector<SplitBounds>& tri_B = split_tri;
    std::vector<Eigen::Vector3d>& cen_B = split_centroid;
    tri_B.assign(n, SplitBounds{});
    cen_B.resize(n);
    for (int i = 0; i < n; ++i) {
      const int f = work[begin + i];
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d p_B = box.axes.transpose() * mesh.corner(f, k);
        tri_B[i].lo = tri_B[i].lo.cwiseMin(p_B);
        tri_B[i].hi = tri_B[i].hi.cwiseMax(p_B);
      }
      tri_B[i].count = 1;
      cen_B[i] = box.axes.transpose() * centroids[f];
    }
    double best_cost = kInf;
    int best_axis = -1, best_bin = -1;  // best_bin < 0: the mean split
    double best_split = 0.0, best_t0 = 0.0, best_scale = 0.0;
    auto bin_of = [](double t, double t0, double scale) {
      return std::clamp(static_cast<int>((t - t0) * scale), 0, kBins - 1);
    };
    for (int axis : order) {
      double num = 0.0, den = 0.0, t_lo = kInf, t_hi = -kInf;
      for (int i = 0; i < n; ++i) {
        const double t = cen_B[i][axis];
        num += areas[work[begin + i]] * t;
        den += areas[work[begin + i]];
        t_lo = std::min(t_lo, t), t_hi = std::max(t_hi, t);
      }
      const double split = num / den;
      SplitBounds side[2];
      SplitBounds bins[kBins];
      const double scale = t_hi > t_lo ? kBins / (t_hi - t_lo) : 0.0;
      for (int i = 0; i < n; ++i) {
        const double t = cen_B[i][axis];
        side[t < split ? 0 : 1].Add(tri_B[i]);
        bins[bin_of(t, t_lo, scale)].Add(tri_B[i]);
      }
      if (side[0].count > 0 && side[1].count > 0) {
        const double cost = side[0].Cost() + side[1].Cost();
        if (cost < best_cost) best_cost = cost, best_axis = axis, best_bin = -1, best_split = split;
      }
      SplitBounds right[kBins + 1];
      for (int i = kBins - 1; i >= 0; --i) right[i] = right[i + 1], right[i].Add(bins[i]);
      SplitBounds left;
      for (int i = 1; i < kBins; ++i) {
        left.Add(bins[i - 1]);
        if (left.count == 0 || right[i].count == 0) continue;
        const double cost = left.Cost() + right[i].Cost();
        if (cost < best_cost)
          best_cost = cost, best_axis = axis, best_bin = i, best_t0 = t_lo, best_scale = scale;
      }
    }
    if (best_axis >= 0) {
      // Partition by the same predicate as the cost (the centroid in the box frame, computed alike).
      std::vector<int>& right_side = split_right;
      right_side.clear();
      int nl = 0;
      for (int i = 0; i < n; ++i) {
        const double t = cen_B[i][best_axis];
        const bool left = best_bin < 0 ? t < best_split : bin_of(t, best_t0, best_scale) < best_bin;
        if (left) work[begin + nl++] = work[begin + i];  // stable: nl <= i
        else right_side.push_back(work[begin + i]);
      }
      std::copy(right_side.begin(), right_side.end(), work.begin() + begin + nl);
      mid = begin + nl;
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

int MeshTree::Impl::BuildQuad(int binary_node) {
  // Collapse: start from the two children and keep opening the internal child of largest box surface
  // until there are four children or only leaves.
  int kids[4] = {nodes[binary_node].left, nodes[binary_node].right, -1, -1};
  int nk = 2;
  while (nk < 4) {
    int open = -1;
    double largest = -1.0;
    for (int j = 0; j < nk; ++j) {
      const MeshTreeNode& k = nodes[kids[j]];
      if (k.is_leaf()) continue;
      const Eigen::Vector3d& e = k.box.half_extents;
      const double area = e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
      if (area > largest) largest = area, open = j;
    }
    if (open < 0) break;
    const int opened = kids[open];
    kids[open] = nodes[opened].left;
    kids[nk++] = nodes[opened].right;
  }
  const int index = static_cast<int>(quads.size());
  quads.emplace_back();
  for (int j = 0; j < 4; ++j) {
    QuadNode& q = quads[index];
    for (int k = 0; k < 3; ++k) {
      q.c[k](j) = 0.0f;
      q.h[k](j) = -std::numeric_limits<float>::infinity();
    }
    for (int l = 0; l < 6; ++l) q.r[l](j) = 0.0f;
    q.child[j] = 0;
    q.count[j] = -1;  // unused slot
  }
  for (int j = 0; j < nk; ++j) {
    const int k = kids[j];
    const Obb& box = nodes[k].box;
    // Float centre and axes, then half extents refitted in double around the triangles with exactly
    // those float values and rounded up: the float box contains every triangle below it.
    Eigen::Matrix3d R_f;
    Eigen::Vector3d c_f;
    for (int a = 0; a < 3; ++a) {
      c_f[a] = static_cast<float>(box.center[a] - origin[a]);
      if (a < 2)
        for (int l = 0; l < 3; ++l) R_f(a, l) = static_cast<float>(box.axes(l, a));
    }
    float r2[3];  // the third row exactly as the queries compute it
    ThirdAxis(static_cast<float>(R_f(0, 0)), static_cast<float>(R_f(0, 1)), static_cast<float>(R_f(0, 2)),
              static_cast<float>(R_f(1, 0)), static_cast<float>(R_f(1, 1)), static_cast<float>(R_f(1, 2)), &r2[0],
              &r2[1], &r2[2]);
    for (int l = 0; l < 3; ++l) R_f(2, l) = r2[l];
    Eigen::Vector3d h = Eigen::Vector3d::Zero();
    for (int sl = node_begin[k]; sl < node_end[k]; ++sl) {
      for (int corner = 0; corner < 3; ++corner) {
        const Eigen::Vector3d v = mesh.corner(work[sl], corner) - origin - c_f;
        h = h.cwiseMax((R_f * v).cwiseAbs());
      }
    }
    QuadNode& q = quads[index];
    double extent = 0.0;
    for (int a = 0; a < 3; ++a) {
      float hf = static_cast<float>(h[a]);
      if (static_cast<double>(hf) < h[a]) hf = std::nextafter(hf, std::numeric_limits<float>::infinity());
      hf = std::nextafter(hf, std::numeric_limits<float>::infinity());  // covers the double refit's rounding
      q.c[a](j) = static_cast<float>(c_f[a]);
      q.h[a](j) = hf;
      if (a < 2)
        for (int l = 0; l < 3; ++l) q.r[3 * a + l](j) = static_cast<float>(R_f(a, l));
      extent += std::abs(c_f[a]) + hf;
    }
    quad_extent = std::max(quad_extent, extent);
    if (nodes[k].is_leaf()) {
      q.child[j] = nodes[k].first;
      q.count[j] = nodes[k].count;
    } else {
      const int sub = BuildQuad(k);  // may reallocate quads: no reference held across
      quads[index].child[j] = sub;
      quads[index].count[j] = 0;
    }
  }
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
  assert(3 * (m.max_depth + 1) + 1 <= kStackSize);
  m.ordered = m.work;

  // Scale for the padding and the "zero distance" threshold.
  Eigen::Vector3d lo, hi;
  mesh.CalcBounds(&lo, &hi);
  const double scale = (hi - lo).norm() + lo.cwiseAbs().cwiseMax(hi.cwiseAbs()).maxCoeff();
  m.tiny_distance = 1e-12 * scale;
  // Boxes are padded by a few ulps of the mesh scale, so that rounding in fitting (a vertex landing
  // 1e-16 outside its box) cannot make a traversal skip a triangle on the box boundary.
  const double pad = 1e-13 * scale;

  m.pad = pad;
  m.origin = 0.5 * (lo + hi);
  if (m.nodes[0].is_leaf()) {
    m.root = Item{0.0f, m.nodes[0].first, m.nodes[0].count};
  } else {
    m.quads.reserve(m.nodes.size() / 2);
    m.root = Item{0.0f, m.BuildQuad(0), 0};
  }
  m.tris.resize(m.ordered.size());
  {
    std::vector<int> renumber(nv, -1);
    for (std::size_t i = 0; i < m.ordered.size(); ++i) {
      const int f = m.ordered[i];
      LeafTri& t = m.tris[i];
      t.original = f;
      for (int k = 0; k < 3; ++k) {
        int& r = renumber[mesh.triangles[f][k]];
        if (r < 0) {
          r = static_cast<int>(m.leaf_vertices.size());
          m.leaf_vertices.push_back(mesh.corner(f, k));
        }
        t.v[k] = r;
      }
    }
  }
  m.lo = m.hi = m.leaf_vertices[0];
  for (const Eigen::Vector3d& v : m.leaf_vertices) {
    m.lo = m.lo.cwiseMin(v);
    m.hi = m.hi.cwiseMax(v);
  }
  // Build scratch no longer needed.
  m.centroids = {};
  m.areas = {};
  m.work = {};
  m.node_begin = {};
  m.node_end = {};
  m.split_tri = {};
  m.split_centroid = {};
  m.split_right = {};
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
  int best_slot = -1;
  double d2_best = *best_d2;
  TriPoint tp;
  auto test_leaf = [&](int first, int count) {
    for (int s = first; s < first + count; ++s) {
      const LeafTri& t = tris[s];
      const double d2 = TriangleDistanceSquared(leaf_vertices[t.v[0]], leaf_vertices[t.v[1]], leaf_vertices[t.v[2]],
                                                p, d2_best, &tp);
      if (d2 < d2_best || (best_slot < 0 && d2 <= d2_best)) {
        d2_best = d2;
        *best = tp;
        best_slot = s;
      }
    }
  };
  if (!((p - origin).cwiseAbs().maxCoeff() < kFloatRange)) {
    // Too far for the float bounds (they would overflow): every triangle, still exact.
    test_leaf(0, static_cast<int>(tris.size()));
    *best_d2 = d2_best;
    return best_slot;
  }
  // Depth-first, pruned by the squared distance to each box (a lower bound on the distance to every
  // triangle below it). d2_best starts at the search bound; a triangle at exactly the bound still
  // counts, hence `>` in the pruning tests. The pruning compares the float bounds with `thr`, a float at
  // least d2_best / kQuadShrink (PruneThreshold), so it never prunes a child that the double comparison
  // b * kQuadShrink > d2_best would keep. A node's kept children are visited in order of the distance
  // from the query to their box centres, not of their lower bounds: near the top of the tree the query
  // lies inside several boxes (bounds all 0), and the centre distance finds a near triangle sooner, so
  // that the bound tightens sooner (bench_mesh_tree: 13-32% fewer microseconds per query than ordering
  // by the lower bound). The order comes from ranks computed in 4-wide SIMD without branches (RankKept);
  // the nearest is pushed last, onto the top. When the two items on top of the stack are both internal nodes
  // they are expanded together, so that their two independent chains of float work overlap in the
  // pipeline.
  const QuadQuery q = MakeQuadQuery(p);
  float thr = PruneThreshold(d2_best);
  // Capacity: the stack is groups of at most 4 siblings in order of non-decreasing depth, at most two
  // groups per depth (a pair expansion adds one group for each of the two), so 8 per level of the
  // 4-ary tree suffice: 8 (72 + 1) < 3 kStackSize. One more entry takes the writes of pruned children.
  constexpr int kPairStackSize = 3 * kStackSize;
  Item stack[kPairStackSize + 1];
  int top = 0;
  auto push_kept = [&](const QuadNode& n, int kept, const float* bound, const int* rank) {
    const int nc = kBitCount[kept];
    for (int j = 0; j < 4; ++j) {
      const int at = (kept >> j & 1) ? top + nc - 1 - rank[j] : kPairStackSize;
      stack[at] = Item{bound[j], n.child[j], n.count[j]};
    }
    for (int bits = kept; bits != 0; bits &= bits - 1) {
      const int j = kLowestBit[bits];
      if (n.count[j] > 0) PrefetchTriangles(&tris[n.child[j]]);
      else PrefetchQuad(&quads[n.child[j]]);
    }
    top += nc;
  };
  auto visit = [&](const Item& cur) {
    if (cur.count > 0) {
      const double before = d2_best;
      test_leaf(cur.child, cur.count);
      if (d2_best != before) thr = PruneThreshold(d2_best);
    } else {
      const QuadNode& n = quads[cur.child];
      float bound[4];
      int rank[4];
      Eigen::Array4f key;
      const Eigen::Array4f b = QuadBounds(n, q, &key);
      const int kept = RankKept(n, b, key, thr, bound, rank);
      push_kept(n, kept, bound, rank);
    }
  };
  stack[top++] = root;
  for (;;) {
    while (top > 0 && stack[top - 1].bound > thr) --top;
    if (top == 0) break;
    const Item a = stack[--top];
    while (top > 0 && stack[top - 1].bound > thr) --top;
    if (top > 0 && a.count == 0 && stack[top - 1].count == 0) {
      // Two internal nodes at once: their bounds are independent chains that overlap in the pipeline.
      const Item b = stack[--top];
      const QuadNode& na = quads[a.child];
      const QuadNode& nb = quads[b.child];
      Eigen::Array4f key_a, key_b;
      const Eigen::Array4f ba = QuadBounds(na, q, &key_a), bb = QuadBounds(nb, q, &key_b);
      float bound_a[4], bound_b[4];
      int rank_a[4], rank_b[4];
      const int kept_a = RankKept(na, ba, key_a, thr, bound_a, rank_a);
      const int kept_b = RankKept(nb, bb, key_b, thr, bound_b, rank_b);
      push_kept(nb, kept_b, bound_b, rank_b);  // b was the farther: its children go below a's
      push_kept(na, kept_a, bound_a, rank_a);
    } else {
      visit(a);
    }
  }
  *best_d2 = d2_best;
  return best_slot;
}

std::optional<ClosestPointResult> MeshTree::ClosestPoint(const Eigen::Vector3d& p_MQ, double max_distance) const {
  DISHLOAD_THROW_UNLESS(p_MQ.allFinite() && (p_MQ - impl_->origin).cwiseAbs().maxCoeff() < kMaxQueryRange,
                        "MeshTree::ClosestPoint: query point must be finite and within 1e100 of the mesh, got "
                            << p_MQ.transpose());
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
  // Cannot fail for a query within range (ClosestPoint checked it) and a mesh with finite vertices.
  if (!c) throw Error("MeshTree::SignedDistance: no closest point found (internal error)");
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
  // A point outside the bounds of the surface is outside it. The test matters for queries so far away
  // (beyond ~1e7 mesh sizes) that rounding blurs which feature is closest, and with it the pseudonormal.
  const bool in_bounds = (p_MQ.array() >= m.lo.array()).all() && (p_MQ.array() <= m.hi.array()).all();
  const bool inside = in_bounds && v.dot(pseudonormal) < 0.0;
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
  // Nearest-entry-first depth-first traversal of the binary tree (double precision boxes, padded),
  // pruned by each box's entry parameter.
  struct RayItem {
    int node;
    double t;
  };
  std::array<RayItem, kStackSize> stack;
  int top = 0;
  const std::vector<MeshTreeNode>& nodes = m.nodes;
  const double t_root = RayBoxEntry(nodes[0].box, m.pad, p_MO, direction, 0.0, best_t);
  int cur = t_root < kInf ? 0 : -1;
  while (cur >= 0) {
    const MeshTreeNode& node = nodes[cur];
    cur = -1;
    if (node.is_leaf()) {
      for (int s = node.first; s < node.first + node.count; ++s) {
        // Moeller & Trumbore 1997.
        const LeafTri& t = m.tris[s];
        const Eigen::Vector3d& a = m.leaf_vertices[t.v[0]];
        const Eigen::Vector3d ab = m.leaf_vertices[t.v[1]] - a, ac = m.leaf_vertices[t.v[2]] - a;
        const Eigen::Vector3d pvec = direction.cross(ac);
        const double det = ab.dot(pvec);
        if (det == 0.0) continue;  // ray parallel to the plane
        const double inv = 1.0 / det;
        const Eigen::Vector3d tvec = p_MO - a;
        const double u = tvec.dot(pvec) * inv;
        if (u < 0.0 || u > 1.0) continue;
        const Eigen::Vector3d qvec = tvec.cross(ab);
        const double v = direction.dot(qvec) * inv;
        if (v < 0.0 || u + v > 1.0) continue;
        const double tt = ac.dot(qvec) * inv;
        if (tt < 0.0 || tt > best_t || (best_slot >= 0 && tt == best_t)) continue;
        best_t = tt;
        best_slot = s;
      }
    } else {
      const double t0 = RayBoxEntry(nodes[node.left].box, m.pad, p_MO, direction, 0.0, best_t);
      const double t1 = RayBoxEntry(nodes[node.right].box, m.pad, p_MO, direction, 0.0, best_t);
      const bool left_first = t0 <= t1;
      const int near = left_first ? node.left : node.right, far = left_first ? node.right : node.left;
      const double t_near = left_first ? t0 : t1, t_far = left_first ? t1 : t0;
      if (t_far < kInf) stack[top++] = {far, t_far};
      if (t_near < kInf) {
        cur = near;
        continue;
      }
    }
    while (top > 0 && stack[top - 1].t > best_t) --top;
    if (top > 0) cur = stack[--top].node;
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
  DISHLOAD_THROW_UNLESS(p_MQ.allFinite() && (p_MQ - impl_->origin).cwiseAbs().maxCoeff() < kMaxQueryRange,
                        "MeshTree::TrianglesWithin: query point must be finite and within 1e100 of the mesh, got "
                                              << p_MQ.transpose());
  DISHLOAD_THROW_UNLESS(distance >= 0.0, "MeshTree::TrianglesWithin: distance must be >= 0, got " << distance);
  const Impl& m = *impl_;
  const double r2 = distance * distance;
  std::vector<int> out;
  TriPoint tp;
  auto test_leaf = [&](int first, int count) {
    for (int s = first; s < first + count; ++s) {
      const LeafTri& t = m.tris[s];
      if (TriangleDistanceSquared(m.leaf_vertices[t.v[0]], m.leaf_vertices[t.v[1]], m.leaf_vertices[t.v[2]], p_MQ,
                                  r2, &tp) <= r2) {
        out.push_back(t.original);
      }
    }
  };
  if (!((p_MQ - m.origin).cwiseAbs().maxCoeff() < kFloatRange)) {
    test_leaf(0, static_cast<int>(m.tris.size()));  // too far for the float bounds
  } else {
    const QuadQuery q = m.MakeQuadQuery(p_MQ);
    Item stack[kStackSize];
    int top = 0;
    stack[top++] = m.root;
    while (top > 0) {
      const Item cur = stack[--top];
      if (cur.count > 0) {
        test_leaf(cur.child, cur.count);
        continue;
      }
      const QuadNode& n = m.quads[cur.child];
      const Eigen::Array4f b = QuadBounds(n, q);
      for (int j = 0; j < 4; ++j)
        if (n.count[j] >= 0 && static_cast<double>(b[j]) * kQuadShrink <= r2) stack[top++] = {0.0f, n.child[j], n.count[j]};
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace dishload
