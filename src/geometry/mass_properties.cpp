#include "dishload/geometry/mass_properties.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include <Eigen/Geometry>

#include "dishload/core/error.h"
#include "dishload/core/log.h"
#include "dishload/geometry/mesh_check.h"
#include "dishload/geometry/winding_number.h"

namespace dishload {
namespace {

// Volume integrals of a unit-density solid: integral of 1, x, y, z, x^2, y^2, z^2, xy, yz, zx over it.
struct VolumeIntegrals {
  double v{0.0};
  Eigen::Vector3d first{Eigen::Vector3d::Zero()};   // x, y, z
  Eigen::Vector3d square{Eigen::Vector3d::Zero()};  // x^2, y^2, z^2
  Eigen::Vector3d cross{Eigen::Vector3d::Zero()};   // xy, yz, zx
};

// Eberly, "Polyhedral Mass Properties (Revisited)", 2009 (a restatement of Mirtich 1996): the divergence
// theorem turns each volume integral into a sum over the triangles of polynomials in the corners.
void Subexpressions(double w0, double w1, double w2, double* f1, double* f2, double* f3, double* g0, double* g1,
                    double* g2) {
  const double temp0 = w0 + w1;
  *f1 = temp0 + w2;
  const double temp1 = w0 * w0;
  const double temp2 = temp1 + w1 * temp0;
  *f2 = temp2 + w2 * (*f1);
  *f3 = w0 * temp1 + w1 * temp2 + w2 * (*f2);
  *g0 = *f2 + w0 * (*f1 + w0);
  *g1 = *f2 + w1 * (*f1 + w1);
  *g2 = *f2 + w2 * (*f1 + w2);
}

// Integrals over the solid bounded by the mesh, with every vertex shifted by -origin (so that a mesh far
// from M's origin keeps its precision).
VolumeIntegrals IntegrateClosed(const TriangleMesh& mesh, const Eigen::Vector3d& origin) {
  double intg[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  for (int f = 0; f < mesh.num_triangles(); ++f) {
    const Eigen::Vector3d p0 = mesh.corner(f, 0) - origin;
    const Eigen::Vector3d p1 = mesh.corner(f, 1) - origin;
    const Eigen::Vector3d p2 = mesh.corner(f, 2) - origin;
    const Eigen::Vector3d d = (p1 - p0).cross(p2 - p0);
    double f1x, f2x, f3x, g0x, g1x, g2x, f1y, f2y, f3y, g0y, g1y, g2y, f1z, f2z, f3z, g0z, g1z, g2z;
    Subexpressions(p0.x(), p1.x(), p2.x(), &f1x, &f2x, &f3x, &g0x, &g1x, &g2x);
    Subexpressions(p0.y(), p1.y(), p2.y(), &f1y, &f2y, &f3y, &g0y, &g1y, &g2y);
    Subexpressions(p0.z(), p1.z(), p2.z(), &f1z, &f2z, &f3z, &g0z, &g1z, &g2z);
    intg[0] += d.x() * f1x;
    intg[1] += d.x() * f2x;
    intg[2] += d.y() * f2y;
    intg[3] += d.z() * f2z;
    intg[4] += d.x() * f3x;
    intg[5] += d.y() * f3y;
    intg[6] += d.z() * f3z;
    intg[7] += d.x() * (p0.y() * g0x + p1.y() * g1x + p2.y() * g2x);
    intg[8] += d.y() * (p0.z() * g0y + p1.z() * g1y + p2.z() * g2y);
    intg[9] += d.z() * (p0.x() * g0z + p1.x() * g1z + p2.x() * g2z);
  }
  VolumeIntegrals r;
  r.v = intg[0] / 6.0;
  r.first = Eigen::Vector3d(intg[1], intg[2], intg[3]) / 24.0;
  r.square = Eigen::Vector3d(intg[4], intg[5], intg[6]) / 60.0;
  r.cross = Eigen::Vector3d(intg[7], intg[8], intg[9]) / 120.0;
  return r;
}

// Mass properties from the integrals (taken about `origin`), scaled by the density.
MassProperties FromIntegrals(const VolumeIntegrals& in, const Eigen::Vector3d& origin, double density) {
  MassProperties mp;
  mp.volume = in.v;
  mp.mass = density * in.v;
  const Eigen::Vector3d c = in.first / in.v;  // centre of mass relative to origin
  mp.p_MCm = origin + c;
  // Second moments about the centre of mass (parallel-axis theorem on the volume integrals).
  const double xx = in.square.x() - in.v * c.x() * c.x();
  const double yy = in.square.y() - in.v * c.y() * c.y();
  const double zz = in.square.z() - in.v * c.z() * c.z();
  const double xy = in.cross.x() - in.v * c.x() * c.y();
  const double yz = in.cross.y() - in.v * c.y() * c.z();
  const double zx = in.cross.z() - in.v * c.z() * c.x();
  Eigen::Matrix3d I;
  I << yy + zz, -xy, -zx,  //
      -xy, xx + zz, -yz,   //
      -zx, -yz, xx + yy;
  mp.I_Cm_M = density * I;
  return mp;
}

// The fallback's grid: the mesh's bounding box cut into cells, kCoarseCells along its longest side (and
// proportionally fewer along the others); coarse cells that the surface may cross (a triangle's plane cuts
// the cell within the triangle's bounding box) or where the winding number is not clearly 0 or 1 (the 1/2
// level set spanning a hole) are refined kRefine times per axis, so the effective resolution at the surface
// is 96 cells along the longest side. Each cell counts as inside when the winding number at its centre
// exceeds 1/2 (midpoint rule). Measured in test_mass_properties.cpp on meshes with one triangle removed
// (box, rotated box, sphere, torus): volume within 1e-4 and inertia within 5e-4 of the closed mesh's exact
// figures. The error grows with the ratio of the cell size to the thickness of the thinnest part (a cup's
// wall a few cells thick can be off by tens of percent), which the warning says.
constexpr int kCoarseCells = 32;
constexpr int kRefine = 3;

const char* const kVoxelMethod =
    "voxelized: region where the generalized winding number > 1/2, on a grid of 32 cells along the longest "
    "side refined 3x at the surface (the mesh is not watertight)";

MassProperties VoxelFallback(const TriangleMesh& mesh, const MeshReport& report, double density) {
  Eigen::Vector3d lo, hi;
  mesh.CalcBounds(&lo, &hi);
  const Eigen::Vector3d extent = hi - lo;
  const double longest = extent.maxCoeff();
  DISHLOAD_THROW_UNLESS(longest > 0.0, "CalcMassProperties: the mesh's bounding box is a point: " << lo.transpose());
  Eigen::Vector3i n;
  for (int k = 0; k < 3; ++k) n[k] = std::max(1, static_cast<int>(std::ceil(kCoarseCells * extent[k] / longest)));
  const Eigen::Vector3d h = extent.cwiseQuotient(n.cast<double>()).cwiseMax(longest / kCoarseCells * 1e-9);

  // Only the side of 1/2 matters here, so the tree's default accuracy is more than needed: beta = 2 (max
  // error about 7e-3, see winding_number.h) is twice as fast.
  WindingNumberTreeConfig tree_config;
  tree_config.beta = 2.0;
  const WindingNumberTree tree = WindingNumberTree::Build(mesh, tree_config);
  const int num_coarse = n.x() * n.y() * n.z();
  auto index = [&](int i, int j, int k) { return (k * n.y() + j) * n.x() + i; };
  auto centre = [&](int i, int j, int k) {
    return Eigen::Vector3d(lo.x() + (i + 0.5) * h.x(), lo.y() + (j + 0.5) * h.y(), lo.z() + (k + 0.5) * h.z());
  };
  std::vector<Eigen::Vector3d> points;
  points.reserve(num_coarse);
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i) points.push_back(centre(i, j, k));
  const std::vector<double> w = tree.Evaluate(points);

  // Coarse cells to refine: those a triangle's bounding box touches (the surface may cross them), and those
  // whose value is not clearly 0 or 1 (where the 1/2 level set spans a hole, away from any triangle).
  std::vector<bool> is_refined(num_coarse, false);
  auto cell_of = [&](double x, int axis) {
    return std::clamp(static_cast<int>(std::floor((x - lo[axis]) / h[axis])), 0, n[axis] - 1);
  };
  for (int f = 0; f < mesh.num_triangles(); ++f) {
    Eigen::Vector3i c0, c1;
    for (int axis = 0; axis < 3; ++axis) {
      const double a = mesh.corner(f, 0)[axis], b = mesh.corner(f, 1)[axis], c = mesh.corner(f, 2)[axis];
      c0[axis] = cell_of(std::min({a, b, c}), axis);
      c1[axis] = cell_of(std::max({a, b, c}), axis);
    }
    // Cells in the triangle's bounding box that its plane cuts (the plane test keeps a large, slanted
    // triangle from marking its whole bounding box).
    const Eigen::Vector3d normal =
        (mesh.corner(f, 1) - mesh.corner(f, 0)).cross(mesh.corner(f, 2) - mesh.corner(f, 0));
    const double reach = 0.5 * normal.cwiseAbs().dot(h) * (1 + 1e-9);
    for (int k = c0.z(); k <= c1.z(); ++k)
      for (int j = c0.y(); j <= c1.y(); ++j)
        for (int i = c0.x(); i <= c1.x(); ++i) {
          if (std::abs(normal.dot(centre(i, j, k) - mesh.corner(f, 0))) <= reach) is_refined[index(i, j, k)] = true;
        }
  }
  std::vector<int> refine;
  for (int c = 0; c < num_coarse; ++c) {
    if (std::abs(w[c] - 0.5) < 0.25) is_refined[c] = true;
    if (is_refined[c]) refine.push_back(c);
  }
  const Eigen::Vector3d hs = h / kRefine;
  std::vector<Eigen::Vector3d> sub;
  sub.reserve(refine.size() * kRefine * kRefine * kRefine);
  for (const int c : refine) {
    const int i = c % n.x(), j = (c / n.x()) % n.y(), k = c / (n.x() * n.y());
    const Eigen::Vector3d corner = centre(i, j, k) - 0.5 * h;
    for (int c2 = 0; c2 < kRefine; ++c2)
      for (int b2 = 0; b2 < kRefine; ++b2)
        for (int a2 = 0; a2 < kRefine; ++a2)
          sub.push_back(corner + Eigen::Vector3d((a2 + 0.5) * hs.x(), (b2 + 0.5) * hs.y(), (c2 + 0.5) * hs.z()));
  }
  const std::vector<double> wsub = tree.Evaluate(sub);

  // Integrate in a fixed order about the box's centre (serial, so the sums are deterministic). Each cell
  // adds its own second moment (h^2/12 per axis) so that the figures do not depend on the cell size.
  const Eigen::Vector3d origin = 0.5 * (lo + hi);
  VolumeIntegrals in;
  auto add_cell = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& size) {
    const double v = size.prod();
    const Eigen::Vector3d x = p - origin;
    in.v += v;
    in.first += v * x;
    in.square += v * (x.cwiseProduct(x) + size.cwiseProduct(size) / 12.0);
    in.cross += v * Eigen::Vector3d(x.x() * x.y(), x.y() * x.z(), x.z() * x.x());
  };
  for (int c = 0; c < num_coarse; ++c) {
    if (!is_refined[c] && w[c] > 0.5) add_cell(points[c], h);
  }
  for (std::size_t s = 0; s < sub.size(); ++s) {
    if (wsub[s] > 0.5) add_cell(sub[s], hs);
  }
  const double diag = extent.norm();
  DISHLOAD_THROW_UNLESS(in.v > 1e-9 * diag * diag * diag,
                        "CalcMassProperties: the mesh is not watertight and encloses no volume (winding number "
                        "> 1/2 nowhere on a "
                            << n.transpose() << " grid over the box " << lo.transpose() << " .. " << hi.transpose()
                            << "); is it flat, or wound inward? Mesh problems:\n"
                            << report.Summary());
  MassProperties mp = FromIntegrals(in, origin, density);
  mp.method = kVoxelMethod;
  std::ostringstream os;
  os << "CalcMassProperties: the mesh (" << report.num_vertices << " vertices, " << report.num_triangles
     << " triangles) is not watertight, so its mass properties come from the region where its winding number "
        "exceeds 1/2, on a "
     << n.x() << "x" << n.y() << "x" << n.z() << " voxel grid refined " << kRefine << "x in " << refine.size()
     << " surface cells of " << (longest / (kCoarseCells * kRefine))
     << " m (about 1% error for compact shapes, more for parts only a few such cells thick): volume " << mp.volume << " m^3, mass " << mp.mass
     << " kg. Mesh problems:\n"
     << report.Summary();
  Warn(os.str());
  return mp;
}

}  // namespace

MassProperties CalcMassProperties(const TriangleMesh& mesh, double density) {
  DISHLOAD_THROW_UNLESS(std::isfinite(density) && density > 0.0,
                        "CalcMassProperties: density must be finite and > 0, got " << density << " kg/m^3");
  DISHLOAD_THROW_UNLESS(!mesh.empty(), "CalcMassProperties: the mesh has no triangles (" << mesh.num_vertices()
                                                                                         << " vertices)");
  const MeshReport report = CheckMesh(mesh, 0.0);
  DISHLOAD_THROW_UNLESS(report.nonfinite_vertices.empty(),
                        "CalcMassProperties: " << report.nonfinite_vertices.size()
                                               << " vertices are NaN or infinite, the first is vertex "
                                               << report.nonfinite_vertices.front() << " = "
                                               << mesh.vertices[report.nonfinite_vertices.front()].transpose());
  DISHLOAD_THROW_UNLESS(report.bad_index_triangles.empty(),
                        "CalcMassProperties: " << report.bad_index_triangles.size()
                                               << " triangles have an out-of-range or repeated index, the first is "
                                               << report.bad_index_triangles.front() << " = "
                                               << mesh.triangles[report.bad_index_triangles.front()].transpose()
                                               << " (" << mesh.num_vertices() << " vertices)");
  if (!report.is_watertight()) return VoxelFallback(mesh, report, density);

  Eigen::Vector3d lo, hi;
  mesh.CalcBounds(&lo, &hi);
  const Eigen::Vector3d origin = 0.5 * (lo + hi);
  const VolumeIntegrals in = IntegrateClosed(mesh, origin);
  const double diag = (hi - lo).norm();
  DISHLOAD_THROW_UNLESS(in.v > 1e-12 * diag * diag * diag,
                        "CalcMassProperties: the closed mesh encloses a volume of "
                            << in.v << " m^3 (bounding box " << lo.transpose() << " .. " << hi.transpose()
                            << "); it must be positive: is the mesh wound inward (clockwise seen from outside) or "
                               "flat?");
  MassProperties mp = FromIntegrals(in, origin, density);
  mp.method = "exact";
  return mp;
}

}  // namespace dishload
