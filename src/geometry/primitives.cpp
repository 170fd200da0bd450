#include "dishload/geometry/primitives.h"

#include <cmath>

#include <Eigen/Geometry>

#include "dishload/core/error.h"

namespace dishload {

TriangleMesh MakeBox(const Eigen::Vector3d& size) {
  DISHLOAD_THROW_UNLESS((size.array() > 0.0).all() && size.allFinite(),
                        "MakeBox: every edge length must be positive and finite, got " << size.transpose());
  const Eigen::Vector3d h = 0.5 * size;
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  }
  // Two triangles per face, wound counter-clockwise seen from outside.
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : faces) {
    m.triangles.emplace_back(q[0], q[1], q[2]);
    m.triangles.emplace_back(q[0], q[2], q[3]);
  }
  return m;
}

TriangleMesh MakeRevolved(const std::vector<Eigen::Vector2d>& profile, int slices) {
  const int n = static_cast<int>(profile.size());
  DISHLOAD_THROW_UNLESS(n >= 2, "MakeRevolved: the profile needs at least 2 points, got " << n);
  DISHLOAD_THROW_UNLESS(slices >= 3, "MakeRevolved: slices must be >= 3, got " << slices);
  constexpr double kAxisTol = 1e-12;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = profile[i];
    DISHLOAD_THROW_UNLESS(p.allFinite() && p.x() >= -kAxisTol,
                          "MakeRevolved: profile point " << i << " = (" << p.transpose()
                                                         << ") must be finite with radius >= 0");
    DISHLOAD_THROW_UNLESS(p.x() > kAxisTol || i == 0 || i == n - 1,
                          "MakeRevolved: only the first and last profile points may lie on the axis; point "
                              << i << " has radius " << p.x());
  }
  TriangleMesh m;
  // vertex index of profile point i at slice k
  std::vector<int> base(n);
  std::vector<bool> pole(n);
  for (int i = 0; i < n; ++i) {
    const double r = profile[i].x(), z = profile[i].y();
    pole[i] = r <= kAxisTol;
    base[i] = m.num_vertices();
    if (pole[i]) {
      m.vertices.emplace_back(0.0, 0.0, z);
    } else {
      for (int k = 0; k < slices; ++k) {
        const double phi = 2.0 * M_PI * k / slices;
        m.vertices.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
      }
    }
  }
  auto vid = [&](int i, int k) { return pole[i] ? base[i] : base[i] + (k % slices); };
  const int num_edges = (pole[0] && pole[n - 1]) ? n - 1 : n;
  for (int e = 0; e < num_edges; ++e) {
    const int a = e, b = (e + 1) % n;
    if (pole[a] && pole[b]) continue;
    for (int k = 0; k < slices; ++k) {
      if (!pole[b]) m.triangles.emplace_back(vid(a, k), vid(b, k + 1), vid(b, k));
      if (!pole[a]) m.triangles.emplace_back(vid(a, k), vid(a, k + 1), vid(b, k + 1));
    }
  }
  return m;
}

TriangleMesh MakeSphere(double radius, int slices, int stacks) {
  DISHLOAD_THROW_UNLESS(radius > 0.0 && std::isfinite(radius), "MakeSphere: radius must be positive, got " << radius);
  DISHLOAD_THROW_UNLESS(stacks >= 2, "MakeSphere: stacks must be >= 2, got " << stacks);
  std::vector<Eigen::Vector2d> profile;
  for (int i = 0; i <= stacks; ++i) {
    const double t = M_PI * i / stacks;
    profile.emplace_back(i == 0 || i == stacks ? 0.0 : radius * std::sin(t), -radius * std::cos(t));
  }
  return MakeRevolved(profile, slices);
}

TriangleMesh MakeCylinder(double radius, double height, int slices) {
  DISHLOAD_THROW_UNLESS(radius > 0.0 && height > 0.0 && std::isfinite(radius) && std::isfinite(height),
                        "MakeCylinder: radius and height must be positive, got r = " << radius << ", h = " << height);
  const double h = 0.5 * height;
  return MakeRevolved({{0.0, -h}, {radius, -h}, {radius, h}, {0.0, h}}, slices);
}

TriangleMesh MakeCylinderBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, int slices) {
  const Eigen::Vector3d d = b - a;
  DISHLOAD_THROW_UNLESS(a.allFinite() && b.allFinite() && d.norm() > 0.0,
                        "MakeCylinderBetween: end points must be finite and distinct, got a = "
                            << a.transpose() << ", b = " << b.transpose());
  TriangleMesh m = MakeCylinder(radius, d.norm(), slices);
  const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
  m.Transform(R, 0.5 * (a + b));
  return m;
}

TriangleMesh MakeTorus(double major_radius, double minor_radius, int major_slices, int minor_slices) {
  DISHLOAD_THROW_UNLESS(minor_radius > 0.0 && major_radius > minor_radius,
                        "MakeTorus: need 0 < minor < major radius, got major = " << major_radius
                                                                             << ", minor = " << minor_radius);
  DISHLOAD_THROW_UNLESS(minor_slices >= 3, "MakeTorus: minor_slices must be >= 3, got " << minor_slices);
  std::vector<Eigen::Vector2d> profile;
  for (int i = 0; i < minor_slices; ++i) {
    const double t = 2.0 * M_PI * i / minor_slices;
    profile.emplace_back(major_radius + minor_radius * std::cos(t), minor_radius * std::sin(t));
  }
  return MakeRevolved(profile, major_slices);
}

TriangleMesh MakeSweptTube(const std::vector<Eigen::Vector3d>& path, double radius, int slices) {
  const int n = static_cast<int>(path.size());
  DISHLOAD_THROW_UNLESS(n >= 2, "MakeSweptTube: the path needs at least 2 points, got " << n);
  DISHLOAD_THROW_UNLESS(radius > 0.0 && std::isfinite(radius), "MakeSweptTube: radius must be positive, got " << radius);
  DISHLOAD_THROW_UNLESS(slices >= 3, "MakeSweptTube: slices must be >= 3, got " << slices);
  for (int i = 0; i + 1 < n; ++i) {
    DISHLOAD_THROW_UNLESS(path[i].allFinite() && (path[i + 1] - path[i]).norm() > 0.0,
                          "MakeSweptTube: path points " << i << " and " << i + 1 << " coincide or are not finite");
  }
  // Tangents: segment directions at the ends, bisectors inside.
  std::vector<Eigen::Vector3d> t(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d in = i > 0 ? (path[i] - path[i - 1]).normalized() : Eigen::Vector3d::Zero();
    const Eigen::Vector3d out = i + 1 < n ? (path[i + 1] - path[i]).normalized() : Eigen::Vector3d::Zero();
    Eigen::Vector3d s = in + out;
    t[i] = s.norm() > 1e-9 ? s.normalized() : (out.norm() > 0 ? out : in);
  }
  // Rotation-minimising frames by double reflection (Wang, Juttler, Zheng, Liu 2008).
  std::vector<Eigen::Vector3d> u(n);
  u[0] = t[0].unitOrthogonal();
  for (int i = 0; i + 1 < n; ++i) {
    const Eigen::Vector3d v1 = path[i + 1] - path[i];
    const double c1 = v1.squaredNorm();
    const Eigen::Vector3d rL = u[i] - (2.0 / c1) * v1.dot(u[i]) * v1;
    const Eigen::Vector3d tL = t[i] - (2.0 / c1) * v1.dot(t[i]) * v1;
    const Eigen::Vector3d v2 = t[i + 1] - tL;
    const double c2 = v2.squaredNorm();
    Eigen::Vector3d next = c2 > 1e-18 ? Eigen::Vector3d(rL - (2.0 / c2) * v2.dot(rL) * v2) : rL;
    next -= next.dot(t[i + 1]) * t[i + 1];
    u[i + 1] = next.normalized();
  }
  TriangleMesh m;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d v = t[i].cross(u[i]);
    for (int j = 0; j < slices; ++j) {
      const double th = 2.0 * M_PI * j / slices;
      m.vertices.push_back(path[i] + radius * (std::cos(th) * u[i] + std::sin(th) * v));
    }
  }
  auto vid = [&](int i, int j) { return i * slices + (j % slices); };
  for (int i = 0; i + 1 < n; ++i) {
    for (int j = 0; j < slices; ++j) {
      m.triangles.emplace_back(vid(i, j), vid(i + 1, j + 1), vid(i + 1, j));
      m.triangles.emplace_back(vid(i, j), vid(i, j + 1), vid(i + 1, j + 1));
    }
  }
  const int c0 = m.num_vertices();
  m.vertices.push_back(path[0]);
  const int c1 = m.num_vertices();
  m.vertices.push_back(path[n - 1]);
  for (int j = 0; j < slices; ++j) {
    m.triangles.emplace_back(c0, vid(0, j + 1), vid(0, j));
    m.triangles.emplace_back(c1, vid(n - 1, j), vid(n - 1, j + 1));
  }
  return m;
}

}  // namespace dishload
