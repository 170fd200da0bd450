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

// Separating-axis test between an axis-aligned box (centre a, half extents ha, in W) and an oriented box b
// (in W): Gottschalk et al. 1996 with A's axes the identity, so R_AB = b.axes. The 1e-12 on |R| keeps
// near-parallel edge axes from separating by rounding alone.
bool AabbObbOverlap(const Eigen::Vector3d& a, const Eigen::Vector3d& ha, const BoxW& b) {
  const Eigen::Matrix3d& R = b.axes;
  const Eigen::Vector3d t = b.center - a;
  const Eigen::Vector3d& hb = b.half;
  Eigen::Matrix3d abs_R = R.cwiseAbs();
  abs_R.array() += 1e-12;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(t[i]) > ha[i] + hb.dot(abs_R.row(i))) return false;
  }
  for (int j = 0; j < 3; ++j) {
    if (std::abs(t.dot(R.col(j))) > ha.dot(abs_R.col(j)) + hb[j]) return false;
  }
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = ha[i1] * abs_R(i2, j) + ha[i2] * abs_R(i1, j);
      const double rb = hb[j1] * abs_R(i, j2) + hb[j2] * abs_R(i, j1);
      if (std::abs(t[i2] * R(i1, j) - t[i1] * R(i2, j)) > ra + rb) return false;
    }
  }
  return true;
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
      ws_.stamp[m] = ws_.call;
    }
    return ws_.boxes[m];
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

  void Leaf(const CloudTreeNode& c, int begin, int end) {
    for (int s = c.first; s < c.first + c.count; ++s) {
      const Eigen::Vector3d p_M = ToM(positions_[s]);
      bool near = false;
      for (int k = begin; k < end && !near; ++k) {
        const Obb& box = mesh_nodes_[ws_.active[k]].box;
        near = ((box.axes.transpose() * (p_M - box.center)).cwiseAbs().array() <=
                box.half_extents.array() + (margin_ + pad_))
                   .all();
      }
      if (near) {
        const std::optional<ClosestPointResult> cp = mesh_.ClosestPoint(p_M, margin_);
        if (cp) {
          SignedDistanceResult r;
          if (cp->feature == MeshFeature::kFace && cp->distance > tiny_) {
            // The pseudonormal of a face is its normal: the sign without a second, unbounded search (the
            // same test as MeshTree::SignedDistance). The outward direction is then exactly the face normal,
            // which (p - c) / d only approximates for small d.
            const Eigen::Vector3d& n_f = mesh_.face_normal(cp->triangle);
            const bool inside = (p_M - cp->p_MC).dot(n_f) < 0.0;
            r.signed_distance = inside ? -cp->distance : cp->distance;
            r.p_MC = cp->p_MC;
            r.normal_M = n_f;
            r.triangle = cp->triangle;
            r.feature = cp->feature;
          } else {
            r = mesh_.SignedDistance(p_M);
          }
          if (r.signed_distance < margin_) Emit(s, r);
          continue;
        }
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
