// FindPointsNearMesh: a dual traversal of the cloud's AABB tree (in W) and the mesh's OBB tree (in M, boxes
// posed into W lazily and inflated by the margin), then per-point closest points among the triangles of the
// mesh leaves that survive.
//
// Correctness argument, in three cases for a cloud node N reached in the traversal:
//  1. N's box is disjoint from the mesh's root box inflated by the margin: every point in N is outside the
//     mesh (the mesh lies in its root box) and farther than the margin from it. Pruned.
//  2. N's box overlaps the root box but no mesh leaf box inflated by the margin (the "active" list is
//     empty): no surface point lies within the margin of N's box, so the box, being connected and crossed
//     by no surface, is entirely inside or entirely outside. One signed-distance query at its centre
//     decides, or a cached free-space ball (a query at Q with |sd| = r proves the open ball B(Q, r) free of
//     surface, so any point in it shares Q's sign). Outside: pruned. Inside: every point is reported, with
//     its own closest point.
//  3. N is a leaf with active mesh leaves: every triangle within the margin of N is in one of them, so per
//     point the nearest such triangle within the margin is exact. If there is one, its feature gives the
//     sign (a face: its normal, the face's pseudonormal; an edge or vertex: MeshTree::SignedDistance).
//     If there is none, the point is farther than the margin; a ball gives its sign if it is outside,
//     else a closest-point query beyond the margin decides and, for inside points, supplies the result.
// Every closest-point search is bounded by |P - C| for the surface point C found for the previous point in
// the traversal (consecutive points are close), which keeps the searches short. So points deep inside the
// body are found, at the cost of one bounded query each, and surface-free boxes cost one query per box.
#include "dishload/geometry/proximity.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "dishload/core/error.h"

namespace dishload {
namespace {

struct BoxW {
  Eigen::Vector3d center;  // p_WC of the mesh node's box
  Eigen::Matrix3d axes;    // R_WB
  Eigen::Vector3d half;    // half extents + margin + pad
  Eigen::Matrix3d abs_axes;  // |R_WB| + 1e-12 (RAPID's guard against rounding)
  Eigen::Vector3d extent_W;  // half extents of the box's world-aligned bounding box: abs_axes * half
};

// A triangle's corners and unit normal in M, gathered on first use in a call (contiguous, no indirection).
struct TriM {
  Eigen::Vector3d a, b, c, n;
  int f;
};

struct Ball {
  Eigen::Vector3d center_M;
  double radius;
  bool inside;
};

// Scratch reused across calls on the same thread: no allocation once warmed up.
struct Workspace {
  std::vector<BoxW> boxes;
  std::vector<std::uint64_t> stamp;
  std::vector<TriM> tris;  // by slot in MeshTree::ordered_triangles()
  std::vector<std::uint64_t> tri_stamp;
  std::uint64_t call = 0;
  std::vector<int> active;  // stack of active mesh-node lists, one segment per traversal level
  std::array<Ball, 8> balls;
  int num_balls = 0;
  int next_ball = 0;
};

Workspace& GetWorkspace() {
  thread_local Workspace ws;
  return ws;
}

// Overlap test between an axis-aligned box (centre a, half extents ha, in W) and an oriented box b (in W)
// on the 6 face axes of the separating-axis theorem (Gottschalk et al. 1996, with A's axes the identity so
// that R_AB = b.axes). Skipping the 9 edge-edge axes makes the test conservative (it may report overlap
// for boxes that are separated only along an edge axis), which costs a little pruning, never correctness,
// and is much cheaper. The 1e-12 on |R| is RAPID's guard against rounding.
bool AabbObbOverlap(const Eigen::Vector3d& a, const Eigen::Vector3d& ha, const BoxW& b) {
  const Eigen::Vector3d t = b.center - a;
  // A's axes: the world-aligned bounds of b against a.
  if (((t.cwiseAbs() - b.extent_W).array() > ha.array()).any()) return false;
  // B's axes.
  return !(((b.axes.transpose() * t).cwiseAbs() - b.abs_axes.transpose() * ha).array() > b.half.array()).any();
}

// Closest point to p on triangle (a, b, c) (Ericson, Real-Time Collision Detection, 5.1.5); *on_face tells
// whether it lies in the triangle's interior (then p - c is along the face normal). Returns |p - c|^2.
double ClosestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         const Eigen::Vector3d& c, Eigen::Vector3d* closest, bool* on_face) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  *on_face = false;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) {
    *closest = a;
    return ap.squaredNorm();
  }
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) {
    *closest = b;
    return bp.squaredNorm();
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    *closest = a + (d1 / (d1 - d3)) * ab;
    return (p - *closest).squaredNorm();
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) {
    *closest = c;
    return cp.squaredNorm();
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    *closest = a + (d2 / (d2 - d6)) * ac;
    return (p - *closest).squaredNorm();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
    *closest = b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
    return (p - *closest).squaredNorm();
  }
  const double denom = 1.0 / (va + vb + vc);
  *closest = a + ab * (vb * denom) + ac * (vc * denom);
  *on_face = true;
  return (p - *closest).squaredNorm();
}

class Query {
 public:
  Query(const CloudTree& cloud, const MeshTree& mesh, const Eigen::Isometry3d& X_WM, double margin,
        std::vector<PointMeshProximity>* out)
      : cloud_(cloud),
        mesh_(mesh),
        nodes_(cloud.nodes()),
        mesh_nodes_(mesh.nodes()),
        positions_(cloud.ordered_positions()),
        order_(cloud.ordered_points()),
        R_WM_(X_WM.linear()),
        p_WM_(X_WM.translation()),
        R_MW_(R_WM_.transpose()),
        p_MW_(-(R_MW_ * p_WM_)),
        margin_(margin),
        ws_(GetWorkspace()),
        out_(out) {
    const Obb& root = mesh_nodes_[0].box;
    const double scale = root.center.norm() + root.half_extents.norm();
    // The public boxes are not padded: pad by a few ulps of the mesh scale (as MeshTree does internally) so
    // that rounding cannot drop a triangle lying on a box face.
    pad_ = 1e-12 * scale + 1e-12 * margin;
    tiny_ = 1e-9 * scale;
    ++ws_.call;
    if (ws_.stamp.size() < mesh_nodes_.size()) {
      ws_.stamp.resize(mesh_nodes_.size(), 0);
      ws_.boxes.resize(mesh_nodes_.size());
    }
    const std::size_t num_slots = mesh.ordered_triangles().size();
    if (ws_.tri_stamp.size() < num_slots) {
      ws_.tri_stamp.resize(num_slots, 0);
      ws_.tris.resize(num_slots);
    }
    ws_.active.clear();
    ws_.num_balls = 0;
    ws_.next_ball = 0;
  }

  void Run() {
    const CloudTreeNode& root = nodes_[0];
    if (!Overlaps(0, root)) return;  // case 1
    ws_.active.push_back(0);
    Visit(0, 0, 1);
    std::sort(out_->begin(), out_->end(),
              [](const PointMeshProximity& a, const PointMeshProximity& b) { return a.point < b.point; });
  }

 private:
  const BoxW& Box(int m) {
    if (ws_.stamp[m] != ws_.call) {
      const Obb& box = mesh_nodes_[m].box;
      BoxW& b = ws_.boxes[m];
      b.center = R_WM_ * box.center + p_WM_;
      b.axes = R_WM_ * box.axes;
      b.half = box.half_extents.array() + (margin_ + pad_);
      b.abs_axes = b.axes.cwiseAbs().array() + 1e-12;
      b.extent_W = b.abs_axes * b.half;
      ws_.stamp[m] = ws_.call;
    }
    return ws_.boxes[m];
  }

  const TriM& Tri(int slot) {
    if (ws_.tri_stamp[slot] != ws_.call) {
      const int f = mesh_.ordered_triangles()[slot];
      const TriangleMesh& mesh = mesh_.mesh();
      ws_.tris[slot] = TriM{mesh.corner(f, 0), mesh.corner(f, 1), mesh.corner(f, 2), mesh_.face_normal(f), f};
      ws_.tri_stamp[slot] = ws_.call;
    }
    return ws_.tris[slot];
  }

  bool Overlaps(int m, const CloudTreeNode& c) {
    return AabbObbOverlap(0.5 * (c.lo + c.hi), 0.5 * (c.hi - c.lo), Box(m));
  }

  // Appends to the active list the descendants of mesh node m (m itself if small enough) that overlap c.
  void Refine(int m, const CloudTreeNode& c, double cloud_size) {
    if (!Overlaps(m, c)) return;
    const MeshTreeNode& node = mesh_nodes_[m];
    if (node.is_leaf() || (!c.is_leaf() && node.box.half_extents.maxCoeff() <= cloud_size)) {
      ws_.active.push_back(m);
      return;
    }
    Refine(node.left, c, cloud_size);
    Refine(node.right, c, cloud_size);
  }

  void Visit(int id, int begin, int end) {
    const CloudTreeNode& c = nodes_[id];
    const int new_begin = static_cast<int>(ws_.active.size());
    const double cloud_size = 0.5 * (c.hi - c.lo).maxCoeff();
    for (int k = begin; k < end; ++k) Refine(ws_.active[k], c, cloud_size);
    const int new_end = static_cast<int>(ws_.active.size());
    if (new_begin == new_end) {
      FreeNode(c);  // case 2
    } else if (c.is_leaf()) {
      Leaf(c, new_begin, new_end);  // case 3
    } else {
      for (int child : {c.left, c.right}) {
        if (Overlaps(0, nodes_[child])) Visit(child, new_begin, new_end);
      }
    }
    ws_.active.resize(new_begin);
  }

  Eigen::Vector3d ToM(const Eigen::Vector3d& p_W) const { return R_MW_ * p_W + p_MW_; }

  // Free-space balls: a signed-distance answer sd at Q proves the open ball B(Q, |sd|) free of surface, so
  // every point in it has Q's sign. BallSign looks p_M up among the last few; AddBall records one.
  bool BallSign(const Eigen::Vector3d& p_M, bool* inside) const {
    for (int b = 0; b < ws_.num_balls; ++b) {
      const Ball& ball = ws_.balls[b];
      if ((p_M - ball.center_M).squaredNorm() < ball.radius * ball.radius) {
        *inside = ball.inside;
        return true;
      }
    }
    return false;
  }

  void AddBall(const Eigen::Vector3d& p_M, double signed_distance) {
    ws_.balls[ws_.next_ball] = Ball{p_M, std::abs(signed_distance), signed_distance < 0.0};
    ws_.next_ball = (ws_.next_ball + 1) % static_cast<int>(ws_.balls.size());
    ws_.num_balls = std::min(ws_.num_balls + 1, static_cast<int>(ws_.balls.size()));
  }

  void Emit(int slot, const SignedDistanceResult& r) {
    PointMeshProximity e;
    e.point = order_[slot];
    e.p_WP = positions_[slot];
    e.p_WC = R_WM_ * r.p_MC + p_WM_;
    e.signed_distance = r.signed_distance;
    e.n_W = (R_WM_ * r.normal_M).normalized();  // unit even when (p - c) / d came from a tiny d
    e.triangle = r.triangle;
    out_->push_back(e);
  }

  // MeshTree::SignedDistance's answer from a closest point: on a face the pseudonormal is the face normal,
  // so the sign needs no further search (and the outward direction is exactly the face normal, which
  // (p - c) / d only approximates for small d); on an edge or a vertex MeshTree's pseudonormals decide.
  SignedDistanceResult FromClosest(const Eigen::Vector3d& p_M, const Eigen::Vector3d& p_MC, double distance,
                                   int triangle, bool on_face) const {
    if (!on_face || !(distance > tiny_)) return mesh_.SignedDistance(p_M);
    SignedDistanceResult r;
    const Eigen::Vector3d& n_f = mesh_.face_normal(triangle);
    const bool inside = (p_M - p_MC).dot(n_f) < 0.0;
    r.signed_distance = inside ? -distance : distance;
    r.p_MC = p_MC;
    r.normal_M = n_f;
    r.triangle = triangle;
    r.feature = MeshFeature::kFace;
    return r;
  }

  // Signed distance at p_M when an upper bound on its distance is known (a neighbour Q at distance d_Q
  // gives d_Q + |P - Q|): a bounded closest-point search is much cheaper than an unbounded one.
  SignedDistanceResult BoundedSignedDistance(const Eigen::Vector3d& p_M, double bound) const {
    std::optional<ClosestPointResult> cp;
    if (std::isfinite(bound)) cp = mesh_.ClosestPoint(p_M, bound);
    if (!cp) cp = mesh_.ClosestPoint(p_M);  // no bound, or rounding defeated it
    return FromClosest(p_M, cp->p_MC, cp->distance, cp->triangle, cp->feature == MeshFeature::kFace);
  }

  // Warm start: the surface point C found for the previous point bounds this point's distance by |P - C|
  // (consecutive points in the traversal are close): a far tighter bound for the closest-point search than
  // the margin, or than none for points beyond it.
  double WarmBound(const Eigen::Vector3d& p_M) const {
    return have_c_ ? (p_M - c_prev_M_).norm() * (1.0 + 1e-12) + tiny_ : INFINITY;
  }
  void Remember(const Eigen::Vector3d& p_MC) {
    have_c_ = true;
    c_prev_M_ = p_MC;
  }

  void FreeNode(const CloudTreeNode& c) {
    const Eigen::Vector3d centre_M = ToM(0.5 * (c.lo + c.hi));
    bool inside = false;
    if (!BallSign(centre_M, &inside)) {
      const SignedDistanceResult r = BoundedSignedDistance(centre_M, WarmBound(centre_M));
      Remember(r.p_MC);
      AddBall(centre_M, r.signed_distance);
      inside = r.signed_distance < 0.0;
    }
    if (!inside) return;
    for (int s = c.first; s < c.first + c.count; ++s) {
      const Eigen::Vector3d p_M = ToM(positions_[s]);
      const SignedDistanceResult r = BoundedSignedDistance(p_M, WarmBound(p_M));
      Remember(r.p_MC);
      Emit(s, r);
    }
  }

  // The surface point nearest to p_M among the triangles of the active mesh leaves (every triangle within
  // the margin of the cloud leaf is in one of them), searched within `bound` <= margin. A leaf is skipped
  // when its box is farther than the best distance so far, so it pays to try first the leaf `*hint` that
  // held the previous point's answer (updated on return). Returns false if nothing is within `bound`.
  bool NearestInLeaves(const Eigen::Vector3d& p_M, int begin, int end, double bound, int* hint, Eigen::Vector3d* p_MC,
                       double* distance, int* triangle, bool* on_face) {
    double best = bound * bound;
    bool found = false;
    const int first = (*hint >= begin && *hint < end) ? *hint : begin;
    for (int j = 0; j < end - begin; ++j) {
      const int k = j == 0 ? first : (begin + j - 1 < first ? begin + j - 1 : begin + j);
      const MeshTreeNode& node = mesh_nodes_[ws_.active[k]];
      const Obb& box = node.box;
      const Eigen::Vector3d excess =
          ((box.axes.transpose() * (p_M - box.center)).cwiseAbs() - box.half_extents).array().max(0.0) - pad_;
      if (excess.cwiseMax(0.0).squaredNorm() > best) continue;  // lower bound on every triangle in the leaf
      for (int t = node.first; t < node.first + node.count; ++t) {
        const TriM& tri = Tri(t);
        const double plane = tri.n.dot(p_M - tri.a);
        if (plane * plane > best) continue;  // the plane distance bounds the triangle distance from below
        Eigen::Vector3d q;
        bool face = false;
        const double d2 = ClosestOnTriangle(p_M, tri.a, tri.b, tri.c, &q, &face);
        if (d2 < best || (!found && d2 <= best)) {
          best = d2;
          found = true;
          *p_MC = q;
          *triangle = tri.f;
          *on_face = face;
          *hint = k;
        }
      }
    }
    if (found) *distance = std::sqrt(best);
    return found;
  }

  void Leaf(const CloudTreeNode& c, int begin, int end) {
    int hint = begin;
    for (int s = c.first; s < c.first + c.count; ++s) {
      const Eigen::Vector3d p_M = ToM(positions_[s]);
      const double warm = WarmBound(p_M);
      Eigen::Vector3d p_MC;
      double distance = 0.0;
      int triangle = -1;
      bool on_face = false;
      bool found = NearestInLeaves(p_M, begin, end, std::min(margin_, warm), &hint, &p_MC, &distance, &triangle, &on_face);
      if (!found && warm < margin_) {  // rounding in the warm-start bound: cannot happen, but be safe
        found = NearestInLeaves(p_M, begin, end, margin_, &hint, &p_MC, &distance, &triangle, &on_face);
      }
      if (found) {
        Remember(p_MC);
        const SignedDistanceResult r = FromClosest(p_M, p_MC, distance, triangle, on_face);
        if (r.signed_distance < margin_) Emit(s, r);
        continue;
      }
      // No surface within the margin: outside points are dropped (a cached ball usually knows), inside
      // ones need their closest point beyond the margin.
      bool inside = false;
      if (BallSign(p_M, &inside) && !inside) continue;
      const SignedDistanceResult r = BoundedSignedDistance(p_M, warm);
      Remember(r.p_MC);
      AddBall(p_M, r.signed_distance);
      if (r.signed_distance < margin_) Emit(s, r);
    }
  }

  const CloudTree& cloud_;
  const MeshTree& mesh_;
  const std::vector<CloudTreeNode>& nodes_;
  const std::vector<MeshTreeNode>& mesh_nodes_;
  const std::vector<Eigen::Vector3d>& positions_;
  const std::vector<int>& order_;
  const Eigen::Matrix3d R_WM_;
  const Eigen::Vector3d p_WM_;
  const Eigen::Matrix3d R_MW_;
  const Eigen::Vector3d p_MW_;
  const double margin_;
  double pad_ = 0.0;
  double tiny_ = 0.0;
  bool have_c_ = false;
  Eigen::Vector3d c_prev_M_{Eigen::Vector3d::Zero()};
  Workspace& ws_;
  std::vector<PointMeshProximity>* out_;
};

}  // namespace

void FindPointsNearMesh(const CloudTree& cloud, const MeshTree& mesh, const Eigen::Isometry3d& X_WM, double margin,
                        std::vector<PointMeshProximity>* out) {
  DISHLOAD_THROW_UNLESS(out != nullptr, "FindPointsNearMesh: out is null");
  DISHLOAD_THROW_UNLESS(std::isfinite(margin) && margin >= 0.0,
                        "FindPointsNearMesh: margin must be finite and >= 0, got " << margin);
  const Eigen::Matrix3d& R = X_WM.linear();
  DISHLOAD_THROW_UNLESS(X_WM.matrix().allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6,
                        "FindPointsNearMesh: X_WM must be a finite rigid transform, got\n" << X_WM.matrix());
  out->clear();
  Query(cloud, mesh, X_WM, margin, out).Run();
}

std::vector<PointMeshProximity> FindPointsNearMesh(const CloudTree& cloud, const MeshTree& mesh,
                                                   const Eigen::Isometry3d& X_WM, double margin) {
  std::vector<PointMeshProximity> out;
  FindPointsNearMesh(cloud, mesh, X_WM, margin, &out);
  return out;
}

}  // namespace dishload
