#include "dishload/geometry/cloud_tree.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "dishload/core/error.h"

namespace dishload {

struct CloudTree::Impl {
  PointCloud cloud;
  std::vector<CloudTreeNode> nodes;
  std::vector<int> order;
  std::vector<Eigen::Vector3d> ordered;
};

namespace {

// Builds the subtree over order[first, first + count) and returns its node index. Iterative over the
// larger child would save stack, but the depth is about log2(n / leaf) (median split), so recursion is fine.
int BuildNode(const std::vector<Eigen::Vector3d>& points, int max_leaf, int first, int count, std::vector<int>* order,
              std::vector<CloudTreeNode>* nodes) {
  const int index = static_cast<int>(nodes->size());
  nodes->emplace_back();
  Eigen::Vector3d lo = points[(*order)[first]], hi = lo;
  for (int i = first + 1; i < first + count; ++i) {
    const Eigen::Vector3d& p = points[(*order)[i]];
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  {
    CloudTreeNode& node = (*nodes)[index];
    node.lo = lo;
    node.hi = hi;
    node.first = first;
    node.count = count;
  }
  if (count <= max_leaf) return index;
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  // Median split along the longest axis; ties broken by index so that the tree does not depend on the
  // standard library's nth_element.
  const int half = count / 2;
  auto begin = order->begin() + first;
  std::nth_element(begin, begin + half, begin + count, [&](int a, int b) {
    const double pa = points[a][axis], pb = points[b][axis];
    return pa < pb || (pa == pb && a < b);
  });
  const int left = BuildNode(points, max_leaf, first, half, order, nodes);
  const int right = BuildNode(points, max_leaf, first + half, count - half, order, nodes);
  (*nodes)[index].left = left;
  (*nodes)[index].right = right;
  return index;
}

}  // namespace

CloudTree CloudTree::Build(const PointCloud& cloud, const CloudTreeConfig& config) {
  DISHLOAD_THROW_UNLESS(!cloud.empty(), "CloudTree::Build: the cloud is empty");
  DISHLOAD_THROW_UNLESS(config.max_leaf_points >= 1,
                        "CloudTree::Build: max_leaf_points must be >= 1, got " << config.max_leaf_points);
  DISHLOAD_THROW_UNLESS(cloud.normals.empty() || cloud.normals.size() == cloud.points.size(),
                        "CloudTree::Build: the cloud has " << cloud.normals.size() << " normals for "
                                                           << cloud.points.size() << " points");
  for (int i = 0; i < cloud.size(); ++i) {
    DISHLOAD_THROW_UNLESS(cloud.points[i].allFinite(),
                          "CloudTree::Build: point " << i << " is not finite: " << cloud.points[i].transpose());
  }
  auto impl = std::make_unique<Impl>();
  impl->cloud = cloud;
  const int n = cloud.size();
  impl->order.resize(n);
  std::iota(impl->order.begin(), impl->order.end(), 0);
  impl->nodes.reserve(2 * (n / config.max_leaf_points + 1));
  BuildNode(impl->cloud.points, config.max_leaf_points, 0, n, &impl->order, &impl->nodes);
  // Within a leaf keep the points ascending by index (cheap, and makes per-leaf output ordered).
  for (const CloudTreeNode& node : impl->nodes) {
    if (node.is_leaf()) std::sort(impl->order.begin() + node.first, impl->order.begin() + node.first + node.count);
  }
  impl->ordered.resize(n);
  for (int i = 0; i < n; ++i) impl->ordered[i] = impl->cloud.points[impl->order[i]];
  return CloudTree(std::move(impl));
}

CloudTree::CloudTree(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CloudTree::CloudTree(CloudTree&&) noexcept = default;
CloudTree& CloudTree::operator=(CloudTree&&) noexcept = default;
CloudTree::~CloudTree() = default;

const PointCloud& CloudTree::cloud() const { return impl_->cloud; }
const std::vector<CloudTreeNode>& CloudTree::nodes() const { return impl_->nodes; }
const std::vector<int>& CloudTree::ordered_points() const { return impl_->order; }
const std::vector<Eigen::Vector3d>& CloudTree::ordered_positions() const { return impl_->ordered; }

std::vector<int> CloudTree::PointsWithin(const Eigen::Vector3d& p, double radius) const {
  DISHLOAD_THROW_UNLESS(p.allFinite() && std::isfinite(radius) && radius >= 0.0,
                        "CloudTree::PointsWithin: need a finite point and a radius >= 0, got p = "
                            << p.transpose() << ", radius = " << radius);
  std::vector<int> out;
  const double r2 = radius * radius;
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  const auto& nodes = impl_->nodes;
  while (top > 0) {
    const CloudTreeNode& node = nodes[stack[--top]];
    // Squared distance from p to the box, and the farthest corner (whole box inside the ball).
    const Eigen::Vector3d d = (node.lo - p).cwiseMax(p - node.hi).cwiseMax(0.0);
    if (d.squaredNorm() > r2) continue;
    const Eigen::Vector3d far = (node.lo - p).cwiseAbs().cwiseMax((node.hi - p).cwiseAbs());
    if (far.squaredNorm() <= r2) {
      out.insert(out.end(), impl_->order.begin() + node.first, impl_->order.begin() + node.first + node.count);
      continue;
    }
    if (node.is_leaf()) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        if ((impl_->ordered[i] - p).squaredNorm() <= r2) out.push_back(impl_->order[i]);
      }
    } else {
      stack[top++] = node.left;
      stack[top++] = node.right;
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<int> CloudTree::PointsInBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const {
  DISHLOAD_THROW_UNLESS(lo.allFinite() && hi.allFinite(), "CloudTree::PointsInBox: box corners must be finite, got lo = "
                                                              << lo.transpose() << ", hi = " << hi.transpose());
  std::vector<int> out;
  if ((lo.array() > hi.array()).any()) return out;
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  const auto& nodes = impl_->nodes;
  while (top > 0) {
    const CloudTreeNode& node = nodes[stack[--top]];
    if ((node.hi.array() < lo.array()).any() || (node.lo.array() > hi.array()).any()) continue;
    if ((node.lo.array() >= lo.array()).all() && (node.hi.array() <= hi.array()).all()) {
      out.insert(out.end(), impl_->order.begin() + node.first, impl_->order.begin() + node.first + node.count);
      continue;
    }
    if (node.is_leaf()) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const Eigen::Vector3d& q = impl_->ordered[i];
        if ((q.array() >= lo.array()).all() && (q.array() <= hi.array()).all()) out.push_back(impl_->order[i]);
      }
    } else {
      stack[top++] = node.left;
      stack[top++] = node.right;
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<int> CloudTree::KNearest(const Eigen::Vector3d& p, int k) const {
  std::vector<int> out;
  KNearest(p, k, &out, nullptr);
  return out;
}

void CloudTree::KNearest(const Eigen::Vector3d& p, int k, std::vector<int>* indices,
                         std::vector<double>* squared_distances) const {
  DISHLOAD_THROW_UNLESS(p.allFinite() && k >= 1,
                        "CloudTree::KNearest: need a finite point and k >= 1, got p = " << p.transpose() << ", k = " << k);
  DISHLOAD_THROW_UNLESS(indices != nullptr, "CloudTree::KNearest: indices is null");
  const int want = std::min(k, static_cast<int>(impl_->order.size()));
  // Kept sorted by (squared distance, index); insertion is O(k), fine for the small k of normal estimation.
  thread_local std::vector<std::pair<double, int>> best;
  best.clear();
  auto worst = [&]() { return static_cast<int>(best.size()) < want ? INFINITY : best.back().first; };
  const auto& nodes = impl_->nodes;
  auto box_d2 = [&](const CloudTreeNode& node) {
    return (node.lo - p).cwiseMax(p - node.hi).cwiseMax(0.0).squaredNorm();
  };
  std::pair<int, double> stack[128];
  int top = 0;
  stack[top++] = {0, box_d2(nodes[0])};
  while (top > 0) {
    const auto [id, d2_box] = stack[--top];
    if (d2_box > worst()) continue;
    const CloudTreeNode& node = nodes[id];
    if (node.is_leaf()) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const double d2 = (impl_->ordered[i] - p).squaredNorm();
        const std::pair<double, int> cand{d2, impl_->order[i]};
        if (static_cast<int>(best.size()) == want) {
          if (!(cand < best.back())) continue;
          best.pop_back();
        }
        best.insert(std::upper_bound(best.begin(), best.end(), cand), cand);
      }
      continue;
    }
    const double dl = box_d2(nodes[node.left]), dr = box_d2(nodes[node.right]);
    // Push the farther child first so that the nearer one is searched first.
    if (dl <= dr) {
      stack[top++] = {node.right, dr};
      stack[top++] = {node.left, dl};
    } else {
      stack[top++] = {node.left, dl};
      stack[top++] = {node.right, dr};
    }
  }
  indices->clear();
  if (squared_distances) squared_distances->clear();
  for (const auto& [d2, i] : best) {
    indices->push_back(i);
    if (squared_distances) squared_distances->push_back(d2);
  }
}

}  // namespace dishload
