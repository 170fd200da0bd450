#pragma once
/// @file
/// Free-space consistency of a fitted database object with the range images of its scan.
///
/// The matcher's residual D (match.h) is one-sided: it charges scan points that lie off the model, never
/// model surface that the scan should have shown and did not. A mug fitted to a tumbler's scan can turn
/// its handle anywhere and pay nothing. The range images know better: every pixel with a return says that
/// the space along its ray, up to the measured depth, is empty. A model point that projects into a pixel
/// and lies in front of that pixel's depth by more than a margin sits in space the sensor saw through.
///
/// CalcSeenThroughFraction counts such points among the model's surface samples, posed by a match, over
/// all views. A point is "observable" in a view when it projects into the image onto a pixel whose
/// neighbourhood (FreeSpaceConfig::window) has returns; it is "seen through" when its depth along the
/// view's z axis is smaller than the nearest depth in that neighbourhood by more than `margin` (the nearest
/// one, so that silhouettes and flying pixels at depth edges do not count against the true object). The
/// fraction is seen-through points over points observable in at least one view (0 when none is).
///
/// Frames: the views' poses X_WS and the points are in the world frame W (the scan frame S of match.h);
/// match.h maps a model's samples from its frame M into W by the inverse of the fit p_M = s R_MS p_S + p_MS
/// and uses the fraction to rank database objects (MatchToDatabase with views).

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dishload/geometry/level_set.h"
#include "dishload/sensor/range_sensor.h"

namespace dishload {

struct FreeSpaceConfig {
  /// m: how far in front of the measured depth a model point must be to count as seen through; well above
  /// the sensor's depth noise (a few sigma) and below the parts that tell items apart (a handle's 2 cm).
  double margin = 0.012;
  /// Half-width in pixels of the neighbourhood whose nearest depth is compared (0: the pixel alone).
  int window = 1;
  /// m: spacing of the model's surface samples (CalcLevelSetSurfaceSamples).
  double sample_spacing = 0.004;
};

/// One view of the scan: the sensor that took it (its projection), its range image, and the pose X_WS of
/// the sensor in W by which the view's points were merged (the scan's own X_WS by default; the registered
/// pose when the views were registered). The sensor and the scan are borrowed and must outlive the use.
struct FreeSpaceView {
  FreeSpaceView(const RangeSensor& sensor_in, const RangeScan& scan_in)
      : sensor(&sensor_in), scan(&scan_in), X_WS(scan_in.X_WS) {}
  FreeSpaceView(const RangeSensor& sensor_in, const RangeScan& scan_in, const Eigen::Isometry3d& X_WS_in)
      : sensor(&sensor_in), scan(&scan_in), X_WS(X_WS_in) {}
  const RangeSensor* sensor;
  const RangeScan* scan;
  Eigen::Isometry3d X_WS;
};

/// Points on the zero level set of psi, in M: grid nodes within half a voxel of the surface projected
/// onto it along the gradient, thinned to one per cube of `spacing`. Deterministic (grid order).
/// Throws InvalidInput for spacing <= 0.
std::vector<Eigen::Vector3d> CalcLevelSetSurfaceSamples(const LevelSetField& psi, double spacing);

/// Fraction of the points p_W seen through by the views (see the file comment), in [0, 1].
/// Throws InvalidInput for an image whose size does not match its sensor, a non-finite pose, or a bad config
/// (margin < 0, window < 0).
double CalcSeenThroughFraction(const std::vector<Eigen::Vector3d>& p_W, const std::vector<FreeSpaceView>& views,
                               const FreeSpaceConfig& config = {});

}  // namespace dishload
