#pragma once
// Independent checks shared by the asset tests: closedness by directed-edge counting (as
// tests/geometry/test_primitives.cpp does) and the divergence-theorem volume.
#include <map>
#include <utility>

#include "dishload/geometry/triangle_mesh.h"

namespace dishload::test {

// Every directed edge appears exactly once and its reverse exactly once: closed, oriented, manifold.
inline bool IsClosedOriented(const TriangleMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [e, count] : directed) {
    if (count != 1) return false;
    auto it = directed.find({e.second, e.first});
    if (it == directed.end() || it->second != 1) return false;
  }
  return !m.triangles.empty();
}

inline double SignedVolume(const TriangleMesh& m) {
  double v = 0.0;
  for (int f = 0; f < m.num_triangles(); ++f) v += m.corner(f, 0).dot(m.corner(f, 1).cross(m.corner(f, 2))) / 6.0;
  return v;
}

}  // namespace dishload::test
