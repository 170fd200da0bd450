#include "dishload/geometry/obb.h"

#include <cmath>
#include <limits>

#include "dishload/core/error.h"

namespace dishload {

bool Obb::Contains(const Eigen::Vector3d& p_FQ, double tolerance) const {
  // p_BQ: the point in the box's own frame, relative to its centre.
  const Eigen::Vector3d p_BQ = axes.transpose() * (p_FQ - center);
  return (p_BQ.cwiseAbs().array() <= half_extents.array() + tolerance).all();
}

double Obb::Distance(const Eigen::Vector3d& p_FQ) const {
  const Eigen::Vector3d p_BQ = axes.transpose() * (p_FQ - center);
  const Eigen::Vector3d excess = (p_BQ.cwiseAbs() - half_extents).cwiseMax(0.0);
  return excess.norm();
}

bool HasOverlap(const Obb& a, const Obb& b) {
  // Gottschalk, Lin, Manocha 1996 (RAPID), section 4: everything is expressed in a's frame A.
  // R_AB: b's axes in A; p_AB: b's centre relative to a's, in A.
  const Eigen::Matrix3d R_AB = a.axes.transpose() * b.axes;
  const Eigen::Vector3d p_AB = a.axes.transpose() * (b.center - a.center);
  const Eigen::Vector3d& ha = a.half_extents;
  const Eigen::Vector3d& hb = b.half_extents;
  // The epsilon keeps the 9 edge-edge axes from producing a spurious separation when two edges are
  // (nearly) parallel and their cross product is (nearly) zero: then the projected radii and the
  // projected distance are all ~0, and rounding alone would decide. Adding eps to |R| inflates the
  // radii slightly so such an axis can never separate (RAPID uses the same term).
  const double kEps = 1e-12;
  Eigen::Matrix3d abs_R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) abs_R(i, j) = std::abs(R_AB(i, j)) + kEps;

  // a's face axes A_i.
  for (int i = 0; i < 3; ++i) {
    const double rb = hb.dot(abs_R.row(i));
    if (std::abs(p_AB[i]) > ha[i] + rb) return false;
  }
  // b's face axes B_j.
  for (int j = 0; j < 3; ++j) {
    const double ra = ha.dot(abs_R.col(j));
    if (std::abs(p_AB.dot(R_AB.col(j))) > ra + hb[j]) return false;
  }
  // Edge-edge axes A_i x B_j.
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = ha[i1] * abs_R(i2, j) + ha[i2] * abs_R(i1, j);
      const double rb = hb[j1] * abs_R(i, j2) + hb[j2] * abs_R(i, j1);
      const double t = p_AB[i2] * R_AB(i1, j) - p_AB[i1] * R_AB(i2, j);
      if (std::abs(t) > ra + rb) return false;
    }
  }
  return true;
}

Obb FitObbWithAxes(const std::vector<Eigen::Vector3d>& p_F, const Eigen::Matrix3d& R_FB) {
  DISHLOAD_THROW_UNLESS(!p_F.empty(), "FitObbWithAxes: needs at least one point, got none");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (std::size_t i = 0; i < p_F.size(); ++i) {
    DISHLOAD_THROW_UNLESS(p_F[i].allFinite(),
                          "FitObbWithAxes: point " << i << " is not finite: " << p_F[i].transpose());
    const Eigen::Vector3d p_B = R_FB.transpose() * p_F[i];
    lo = lo.cwiseMin(p_B);
    hi = hi.cwiseMax(p_B);
  }
  Obb box;
  box.axes = R_FB;
  box.center = R_FB * (0.5 * (lo + hi));
  box.half_extents = 0.5 * (hi - lo);
  return box;
}

}  // namespace dishload
