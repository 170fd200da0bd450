#pragma once
/// @file
/// Oriented bounding boxes and the 15-axis separating-axis overlap test.

#include <vector>

#include <Eigen/Core>

namespace dishload {

/// An oriented box in some frame F: centre p_FC, axes R_FB (columns are the box axes expressed in F), and
/// non-negative half extents along those axes.
struct Obb {
  Eigen::Vector3d center{Eigen::Vector3d::Zero()};        ///< p_FC
  Eigen::Matrix3d axes{Eigen::Matrix3d::Identity()};      ///< R_FB
  Eigen::Vector3d half_extents{Eigen::Vector3d::Zero()};  ///< along each column of axes

  /// The same box expressed in frame G, given the pose of F in G: p_G = R_GF p_F + p_GF.
  Obb Transformed(const Eigen::Matrix3d& R_GF, const Eigen::Vector3d& p_GF) const {
    return Obb{R_GF * center + p_GF, R_GF * axes, half_extents};
  }
  /// Whether p_FQ lies inside or on the box.
  bool Contains(const Eigen::Vector3d& p_FQ, double tolerance = 0.0) const;
  /// Euclidean distance from p_FQ to the box (0 inside).
  double Distance(const Eigen::Vector3d& p_FQ) const;
};

/// Whether boxes a and b, both expressed in the same frame, overlap (touching counts), by the 15-axis
/// separating-axis test (3 + 3 face axes, 9 edge-edge cross products), robust to parallel edges.
bool HasOverlap(const Obb& a, const Obb& b);

/// The tightest box of a fixed orientation R_FB (columns = axes) around points p_F.
Obb FitObbWithAxes(const std::vector<Eigen::Vector3d>& p_F, const Eigen::Matrix3d& R_FB);

}  // namespace dishload
