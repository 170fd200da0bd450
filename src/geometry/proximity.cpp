// FindPointsNearMesh: a dual traversal of the cloud's AABB tree (in W) and the mesh's OBB tree (in M, boxes
// posed into W lazily), followed by per-point bounded closest-point queries.
//
// Correctness argument, in three cases for a cloud node N reached in the traversal:
//  1. N's box is disjoint from the mesh's root box inflated by the margin: every point in N is outside the
//     mesh (the mesh lies in its root box) and farther than the margin from it. Pruned.
//  2. N's box overlaps the root box but no mesh leaf box inflated by the margin ("active" list empty): no
//     surface point lies within the margin of N's box, so the box, being connected and crossed by no
//     surface, is entirely inside or entirely outside. One signed-distance query at its centre decides
//     (or a cached free-space ball: a query at Q with |sd| = r proves the open ball B(Q, r) surface free,
//     so any point in it shares Q's sign). Outside: pruned. Inside: every point is reported.
//  3. Otherwise (a leaf with active mesh leaves): per point, if it lies in an inflated active leaf box, a
//     closest-point query bounded by the margin; if that finds the surface, the signed distance decides.
//     Points with no surface within the margin get their sign as in case 2 (ball cache or a query).
// So even points deep inside the body, far from its surface, are found, and cost one unbounded query per
// surface-free cloud node (rare for thin bodies such as plates).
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

  // Sign of a point known to be farther than the margin from the surface: from a cached ball, or a query
  // (whose result is stored in *sd_out when one was made).
  bool Inside(const Eigen::Vector3d& p_M, SignedDistanceResult* sd_out, bool* queried) {
    for (int b = 0; b < ws_.num_balls; ++b) {
      const Ball& ball = ws_.balls[b];
      if ((p_M - ball.center_M).squaredNorm() < ball.radius * ball.radius) {
        *queried = false;
        return ball.inside;
      }
    }
    *sd_out = mesh_.SignedDistance(p_M);
    *queried = true;
    const bool inside = sd_out->signed_distance < 0.0;
    ws_.balls[ws_.next_ball] = Ball{p_M, std::abs(sd_out->signed_distance), inside};
    ws_.next_ball = (ws_.next_ball + 1) % static_cast<int>(ws_.balls.size());
    ws_.num_balls = std::min(ws_.num_balls + 1, static_cast<int>(ws_.balls.size()));
    return inside;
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

  void FreeNode(const CloudTreeNode& c) {
    SignedDistanceResult sd;
    bool queried = false;
    if (!Inside(ToM(0.5 * (c.lo + c.hi)), &sd, &queried)) return;
    for (int s = c.first; s < c.first + c.count; ++s) Emit(s, mesh_.SignedDistance(ToM(positions_[s])));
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
    // Warm start: the previous point Q of this leaf whose closest surface point is known at distance d_Q
    // bounds this point's distance by d_Q + |P - Q| (neighbouring points are ~1 mm apart), a much tighter
    // bound for the closest-point search than the margin.
    bool have_prev = false;
    Eigen::Vector3d p_prev = Eigen::Vector3d::Zero();
    double d_prev = 0.0;
    int hint = begin;
    for (int s = c.first; s < c.first + c.count; ++s) {
      const Eigen::Vector3d p_M = ToM(positions_[s]);
      double bound = margin_;
      if (have_prev) bound = std::min(margin_, (d_prev + (p_M - p_prev).norm()) * (1.0 + 1e-12) + tiny_);
      Eigen::Vector3d p_MC;
      double distance = 0.0;
      int triangle = -1;
      bool on_face = false;
      bool found = NearestInLeaves(p_M, begin, end, bound, &hint, &p_MC, &distance, &triangle, &on_face);
      if (!found && bound < margin_) {  // rounding in the warm-start bound: cannot happen, but be safe
        found = NearestInLeaves(p_M, begin, end, margin_, &hint, &p_MC, &distance, &triangle, &on_face);
      }
      if (found) {
        have_prev = true;
        p_prev = p_M;
        d_prev = distance;
        SignedDistanceResult r;
        if (on_face && distance > tiny_) {
          // The pseudonormal of a face is its normal: the sign without an unbounded search (the same test as
          // MeshTree::SignedDistance). The outward direction is then exactly the face normal, which
          // (p - c) / d only approximates for small d.
          const Eigen::Vector3d& n_f = mesh_.face_normal(triangle);
          const bool inside = (p_M - p_MC).dot(n_f) < 0.0;
          r.signed_distance = inside ? -distance : distance;
          r.p_MC = p_MC;
          r.normal_M = n_f;
          r.triangle = triangle;
          r.feature = MeshFeature::kFace;
        } else {
          r = mesh_.SignedDistance(p_M);  // an edge or vertex: MeshTree's pseudonormals decide
        }
        if (r.signed_distance < margin_) Emit(s, r);
        continue;
      }
      SignedDistanceResult sd;
      bool queried = false;
      if (!Inside(p_M, &sd, &queried)) continue;
      Emit(s, queried ? sd : mesh_.SignedDistance(p_M));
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
