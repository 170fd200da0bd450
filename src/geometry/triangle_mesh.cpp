#include "dishload/geometry/triangle_mesh.h"

#include <limits>

#include <Eigen/Geometry>  // cross(): without it CalcArea leaves an undefined template instance

namespace dishload {

void TriangleMesh::Append(const TriangleMesh& other) {
  const int offset = num_vertices();
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const Eigen::Vector3i& t : other.triangles) triangles.push_back(t.array() + offset);
}

void TriangleMesh::Transform(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  for (Eigen::Vector3d& v : vertices) v = R * v + t;
}

void TriangleMesh::Scale(double s) {
  for (Eigen::Vector3d& v : vertices) v *= s;
}

void TriangleMesh::CalcBounds(Eigen::Vector3d* lo, Eigen::Vector3d* hi) const {
  lo->setConstant(std::numeric_limits<double>::infinity());
  hi->setConstant(-std::numeric_limits<double>::infinity());
  for (const Eigen::Vector3d& v : vertices) {
    *lo = lo->cwiseMin(v);
    *hi = hi->cwiseMax(v);
  }
}

double TriangleMesh::CalcArea() const {
  double area = 0.0;
  for (int f = 0; f < num_triangles(); ++f) {
    area += 0.5 * (corner(f, 1) - corner(f, 0)).cross(corner(f, 2) - corner(f, 0)).norm();
  }
  return area;
}

}  // namespace dishload
