#include "dishload/geometry/winding_number.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Geometry>

#include "dishload/core/error.h"

namespace dishload {
namespace {

constexpr double kInv4Pi = 1.0 / (4.0 * M_PI);

// Solid angle of triangle (a, b, c) as seen from the origin, corners already relative to Q.
// Van Oosterom and Strackee 1983, eq. (8): tan(Omega/2) = a.(b x c) / (|a||b||c| + (a.b)|c| + (a.c)|b| + (b.c)|a|).
double SolidAngleRelative(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double numerator = a.dot(b.cross(c));
  // Q in the triangle's plane: the solid angle jumps from -2 pi to 2 pi across the triangle and its mean,
  // 0, is the value on the surface (which makes the winding number 1/2 there). Without this test the sign
  // of a rounding error in the numerator would pick one of the two limits.
  if (std::abs(numerator) <= 1e-14 * la * lb * lc) return 0.0;
  const double denominator = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
  return 2.0 * std::atan2(numerator, denominator);
}

}  // namespace

double CalcTriangleSolidAngle(const Eigen::Vector3d& p_MA, const Eigen::Vector3d& p_MB,
                              const Eigen::Vector3d& p_MC, const Eigen::Vector3d& p_MQ) {
  return SolidAngleRelative(p_MA - p_MQ, p_MB - p_MQ, p_MC - p_MQ);
}

double CalcWindingNumber(const TriangleMesh& mesh, const Eigen::Vector3d& p_MQ) {
  double omega = 0.0;
  for (int f = 0; f < mesh.num_triangles(); ++f) {
    const double w = SolidAngleRelative(mesh.corner(f, 0) - p_MQ, mesh.corner(f, 1) - p_MQ, mesh.corner(f, 2) - p_MQ);
    if (std::isfinite(w)) omega += w;
  }
  return omega * kInv4Pi;
}

std::vector<double> CalcWindingNumbers(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& p_MQ) {
  const int n = static_cast<int>(p_MQ.size());
  std::vector<double> w(n);
#pragma omp parallel for schedule(dynamic, 16)
  for (int i = 0; i < n; ++i) w[i] = CalcWindingNumber(mesh, p_MQ[i]);
  return w;
}

// ---------------------------------------------------------------------------------------------------------
// WindingNumberTree
// ---------------------------------------------------------------------------------------------------------

namespace {

struct Node {
  // Far-field data (Barill et al. 2018, section 3.2, expansion to second order): the cluster's
  // area-weighted centroid p, the radius r of the ball about p that holds every corner, the dipole moment
  // sum_t a_t n_t, the first moment M = sum_t a_t (c_t - p) n_t^T (c_t the centroid of triangle t) and the
  // second moments Q_i = sum_t n_ti S_t, S_t = integral over t of (x - p)(x - p)^T dA.
  Eigen::Vector3d p{Eigen::Vector3d::Zero()};
  double radius{0.0};
  Eigen::Vector3d dipole{Eigen::Vector3d::Zero()};
  Eigen::Matrix3d moment{Eigen::Matrix3d::Zero()};
  Eigen::Matrix3d second[3] = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero()};
  int left{-1};
  int right{-1};
  int first{0};
  int count{0};
};

}  // namespace

struct WindingNumberTree::Impl {
  WindingNumberTreeConfig config;
  std::vector<Eigen::Vector3d> a, b, c;  // corners of the triangles, in tree order
  std::vector<Node> nodes;

  double Evaluate(const Eigen::Vector3d& q) const {
    const double beta2 = config.beta * config.beta;
    double omega = 0.0;
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes[stack[--top]];
      const Eigen::Vector3d r = node.p - q;  // from Q to the cluster centre
      const double d2 = r.squaredNorm();
      if (d2 > beta2 * node.radius * node.radius) {
        // Solid angle of an oriented area element n dA at x seen from Q is n.(x - q)/|x - q|^3 dA. The
        // kernel is F(r) = r/|r|^3 = -grad phi, phi = 1/|r|; expand it about x = p (r = p - q, d = x - p):
        // F_i(r + d) ~ -phi_i - phi_ij d_j - 1/2 phi_ijk d_j d_k, and integrate each term over the cluster.
        const double inv_d = 1.0 / std::sqrt(d2);
        const double inv_d3 = inv_d * inv_d * inv_d;
        const double inv_d5 = inv_d3 * inv_d * inv_d;
        const double inv_d7 = inv_d5 * inv_d * inv_d;
        omega += node.dipole.dot(r) * inv_d3;
        // -phi_ij = J = 1/|r|^3 - 3 r r^T/|r|^5; trace(J M) = trace(M)/|r|^3 - 3 r^T M r/|r|^5.
        omega += node.moment.trace() * inv_d3 - 3.0 * r.dot(node.moment * r) * inv_d5;
        // phi_ijk = 3 (delta_ij r_k + delta_ik r_j + delta_jk r_i)/|r|^5 - 15 r_i r_j r_k/|r|^7, contracted
        // with T_ijk = (Q_i)_jk (symmetric in j, k).
        double sum_a = 0.0, sum_c = 0.0, sum_d = 0.0;
        for (int i = 0; i < 3; ++i) {
          const Eigen::Vector3d Qr = node.second[i] * r;
          sum_a += Qr[i];
          sum_c += r[i] * node.second[i].trace();
          sum_d += r[i] * r.dot(Qr);
        }
        omega -= 0.5 * (3.0 * (2.0 * sum_a + sum_c) * inv_d5 - 15.0 * sum_d * inv_d7);
        continue;
      }
      if (node.left < 0) {
        for (int i = node.first; i < node.first + node.count; ++i) omega += SolidAngleRelative(a[i] - q, b[i] - q, c[i] - q);
        continue;
      }
      stack[top++] = node.right;
      stack[top++] = node.left;
    }
    return omega * kInv4Pi;
  }

  // Builds the subtree over tree-order triangles [first, first + count); returns its node index.
  int BuildNode(std::vector<int>& order, const std::vector<Eigen::Vector3d>& centroid, const TriangleMesh& mesh,
                int first, int count, int depth) {
    const int index = static_cast<int>(nodes.size());
    nodes.emplace_back();
    Node node;
    node.first = first;
    node.count = count;
    double area_sum = 0.0;
    Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = Eigen::Vector3d::Constant(-INFINITY);
    Eigen::Vector3d clo = lo, chi = hi;
    for (int i = first; i < first + count; ++i) {
      const int f = order[i];
      const Eigen::Vector3d n2 = (mesh.corner(f, 1) - mesh.corner(f, 0)).cross(mesh.corner(f, 2) - mesh.corner(f, 0));
      const double area = 0.5 * n2.norm();
      area_sum += area;
      weighted += area * centroid[f];
      for (int k = 0; k < 3; ++k) {
        lo = lo.cwiseMin(mesh.corner(f, k));
        hi = hi.cwiseMax(mesh.corner(f, k));
      }
      clo = clo.cwiseMin(centroid[f]);
      chi = chi.cwiseMax(centroid[f]);
    }
    node.p = area_sum > 0.0 ? Eigen::Vector3d(weighted / area_sum) : Eigen::Vector3d(0.5 * (lo + hi));
    for (int i = first; i < first + count; ++i) {
      const int f = order[i];
      // a_t n_t = (b - a) x (c - a) / 2
      const Eigen::Vector3d an = 0.5 * (mesh.corner(f, 1) - mesh.corner(f, 0)).cross(mesh.corner(f, 2) - mesh.corner(f, 0));
      node.dipole += an;
      node.moment += (centroid[f] - node.p) * an.transpose();
      // Second moment of the triangle about p: a/12 (sum_k e_k e_k^T + s s^T), e_k = corner k - p, s = sum e_k.
      const double area = an.norm();
      if (area > 0.0) {
        const Eigen::Vector3d n = an / area;
        const Eigen::Vector3d e0 = mesh.corner(f, 0) - node.p, e1 = mesh.corner(f, 1) - node.p,
                              e2 = mesh.corner(f, 2) - node.p, s = e0 + e1 + e2;
        const Eigen::Matrix3d S = area / 12.0 *
            (e0 * e0.transpose() + e1 * e1.transpose() + e2 * e2.transpose() + s * s.transpose());
        for (int i = 0; i < 3; ++i) node.second[i] += n[i] * S;
      }
      for (int k = 0; k < 3; ++k) node.radius = std::max(node.radius, (mesh.corner(f, k) - node.p).norm());
    }
    // Depth is bounded by the stack in Evaluate; median splits give depth ~ log2(#F), far below it.
    if (count > config.max_leaf_triangles && depth < 100) {
      int axis = 0;
      (chi - clo).maxCoeff(&axis);
      const int mid = first + count / 2;
      // Median split on the centroids along the widest axis; ties broken by triangle index (deterministic).
      std::nth_element(order.begin() + first, order.begin() + mid, order.begin() + first + count, [&](int x, int y) {
        if (centroid[x][axis] != centroid[y][axis]) return centroid[x][axis] < centroid[y][axis];
        return x < y;
      });
      node.left = BuildNode(order, centroid, mesh, first, mid - first, depth + 1);
      node.right = BuildNode(order, centroid, mesh, mid, first + count - mid, depth + 1);
    }
    nodes[index] = node;
    return index;
  }
};

WindingNumberTree::WindingNumberTree(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
WindingNumberTree::WindingNumberTree(WindingNumberTree&&) noexcept = default;
WindingNumberTree& WindingNumberTree::operator=(WindingNumberTree&&) noexcept = default;
WindingNumberTree::~WindingNumberTree() = default;

WindingNumberTree WindingNumberTree::Build(const TriangleMesh& mesh, const WindingNumberTreeConfig& config) {
  DISHLOAD_THROW_UNLESS(config.max_leaf_triangles >= 1,
                        "WindingNumberTree: max_leaf_triangles must be >= 1, got " << config.max_leaf_triangles);
  DISHLOAD_THROW_UNLESS(config.beta > 1.0 && std::isfinite(config.beta),
                        "WindingNumberTree: beta must be finite and > 1, got " << config.beta);
  DISHLOAD_THROW_UNLESS(!mesh.empty(), "WindingNumberTree: the mesh has no triangles (" << mesh.num_vertices()
                                                                                        << " vertices)");
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    DISHLOAD_THROW_UNLESS(mesh.vertices[v].allFinite(),
                          "WindingNumberTree: vertex " << v << " is not finite: " << mesh.vertices[v].transpose());
  }
  for (int f = 0; f < mesh.num_triangles(); ++f) {
    const Eigen::Vector3i& t = mesh.triangles[f];
    DISHLOAD_THROW_UNLESS((t.array() >= 0).all() && (t.array() < mesh.num_vertices()).all(),
                          "WindingNumberTree: triangle " << f << " = (" << t.transpose() << ") indexes outside the "
                                                         << mesh.num_vertices() << " vertices");
  }
  auto impl = std::make_unique<Impl>();
  impl->config = config;
  const int nf = mesh.num_triangles();
  std::vector<Eigen::Vector3d> centroid(nf);
  for (int f = 0; f < nf; ++f) centroid[f] = (mesh.corner(f, 0) + mesh.corner(f, 1) + mesh.corner(f, 2)) / 3.0;
  std::vector<int> order(nf);
  std::iota(order.begin(), order.end(), 0);
  impl->nodes.reserve(2 * static_cast<std::size_t>(nf / std::max(1, config.max_leaf_triangles) + 1));
  impl->BuildNode(order, centroid, mesh, 0, nf, 0);
  impl->a.resize(nf);
  impl->b.resize(nf);
  impl->c.resize(nf);
  for (int i = 0; i < nf; ++i) {
    impl->a[i] = mesh.corner(order[i], 0);
    impl->b[i] = mesh.corner(order[i], 1);
    impl->c[i] = mesh.corner(order[i], 2);
  }
  return WindingNumberTree(std::move(impl));
}

double WindingNumberTree::Evaluate(const Eigen::Vector3d& p_MQ) const { return impl_->Evaluate(p_MQ); }

std::vector<double> WindingNumberTree::Evaluate(const std::vector<Eigen::Vector3d>& p_MQ) const {
  const int n = static_cast<int>(p_MQ.size());
  std::vector<double> w(n);
#pragma omp parallel for schedule(dynamic, 64)
  for (int i = 0; i < n; ++i) w[i] = impl_->Evaluate(p_MQ[i]);
  return w;
}

int WindingNumberTree::num_nodes() const { return static_cast<int>(impl_->nodes.size()); }

}  // namespace dishload
