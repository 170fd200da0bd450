#include "dishload/sim/rigid_body.h"

#include <algorithm>
#include <cmath>

#include "dishload/core/error.h"

namespace dishload {

namespace {
// Surface samples for body-vs-body and body-vs-mesh contacts: every vertex, plus points on each triangle
// on a barycentric lattice fine enough for `spacing`. Deterministic; normals are the face normals.
PointCloud SampleSurface(const MeshTree& tree, double spacing) {
  const TriangleMesh& m = tree.mesh();
  PointCloud cloud;
  std::vector<Eigen::Vector3d> vn(m.vertices.size(), Eigen::Vector3d::Zero());
  for (int f = 0; f < m.num_triangles(); ++f) {
    const Eigen::Vector3d& n = tree.face_normal(f);
    for (int k = 0; k < 3; ++k) vn[m.triangles[f][k]] += n;
  }
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    if (vn[v].norm() == 0.0) continue;
    cloud.points.push_back(m.vertices[v]);
    cloud.normals.push_back(vn[v].normalized());
  }
  for (int f = 0; f < m.num_triangles(); ++f) {
    const Eigen::Vector3d &a = m.corner(f, 0), &b = m.corner(f, 1), &c = m.corner(f, 2);
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int k = static_cast<int>(std::ceil(longest / spacing));
    if (k < 2 || tree.face_normal(f).norm() == 0.0) continue;
    for (int i = 1; i < k; ++i) {
      for (int j = 1; i + j < k; ++j) {
        const double u = static_cast<double>(i) / k, w = static_cast<double>(j) / k;
        cloud.points.push_back(a + u * (b - a) + w * (c - a));
        cloud.normals.push_back(tree.face_normal(f));
      }
    }
  }
  return cloud;
}
}  // namespace

RigidShape::RigidShape(MeshTree tree, MassProperties unit, std::unique_ptr<CloudTree> samples, double radius)
    : tree_(std::move(tree)), unit_(unit), samples_B_(std::move(samples)), radius_(radius) {}

std::shared_ptr<const RigidShape> RigidShape::Create(const TriangleMesh& mesh_M, const RigidShapeConfig& config) {
  DISHLOAD_THROW_UNLESS(std::isfinite(config.surface_sample_spacing) && config.surface_sample_spacing > 0.0,
                        "RigidShapeConfig: surface_sample_spacing must be positive, got "
                            << config.surface_sample_spacing);
  MeshTree tree = MeshTree::Build(mesh_M, config.tree);
  const MassProperties unit = CalcMassProperties(mesh_M, 1.0);
  double radius = 0.0;
  for (const Eigen::Vector3d& v : mesh_M.vertices) radius = std::max(radius, (v - unit.p_MCm).norm());
  PointCloud samples = SampleSurface(tree, config.surface_sample_spacing);
  for (Eigen::Vector3d& p : samples.points) p -= unit.p_MCm;  // M -> B (pure translation)
  auto samples_tree = std::make_unique<CloudTree>(CloudTree::Build(samples));
  return std::shared_ptr<const RigidShape>(new RigidShape(std::move(tree), unit, std::move(samples_tree), radius));
}

}  // namespace dishload
