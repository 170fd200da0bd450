// View registration, outlier removal, support segmentation and pose perturbation on ray-cast scans: an
// object (a box and a cylinder) on a table box, three turntable views from a noisy swissranger, the
// kinematic poses of views 1 and 2 off by 3 cm and 5 degrees; recovery of the true poses, the merged cloud
// against the true surface, injected outliers, the table plane, determinism and bad input.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <limits>
#include <memory>
#include <vector>

#include <catch2/catch.hpp>

#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/geometry/cloud_ops.h"
#include "dishload/geometry/mesh_tree.h"
#include "dishload/geometry/primitives.h"
#include "dishload/perception/registration.h"
#include "dishload/sensor/range_sensor.h"

using namespace dishload;
using Catch::Matchers::Contains;
using Eigen::Isometry3d;
using Eigen::Vector3d;

namespace {

constexpr double kDeg = M_PI / 180.0;

SceneMesh MakeMesh(const TriangleMesh& mesh, const Vector3d& p_WM, double yaw = 0.0) {
  SceneMesh s;
  s.tree = std::make_shared<const MeshTree>(MeshTree::Build(mesh));
  s.X_WM.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  s.X_WM.translation() = p_WM;
  return s;
}

// A 0.5 m x 0.5 m table whose top is z = 0 of W, a box and a cylinder standing on it.
struct TableScene {
  std::vector<SceneMesh> meshes;  // [0] the table, then the object's parts
  TableScene() {
    meshes.push_back(MakeMesh(MakeBox({0.5, 0.5, 0.05}), {0, 0, -0.025}));
    meshes.push_back(MakeMesh(MakeBox({0.12, 0.08, 0.10}), {0.05, -0.03, 0.05}, 25 * kDeg));
    meshes.push_back(MakeMesh(MakeCylinder(0.04, 0.14), {-0.10, 0.10, 0.07}));
  }
  // Distance from p_W to the nearest surface among meshes [first, last).
  double Distance(const Vector3d& p_W, int first = 0, int last = -1) const {
    if (last < 0) last = static_cast<int>(meshes.size());
    double best = std::numeric_limits<double>::infinity();
    for (int m = first; m < last; ++m) {
      const auto c = meshes[m].tree->ClosestPoint(meshes[m].X_WM.inverse() * p_W);
      if (c) best = std::min(best, c->distance);
    }
    return best;
  }
  double MeanDistance(const PointCloud& cloud_W) const {
    double sum = 0;
    for (const Vector3d& p : cloud_W.points) sum += Distance(p);
    return sum / cloud_W.size();
  }
};

struct Views {
  std::vector<Isometry3d> X_WS_true, X_WS_init;
  std::vector<PointCloud> views_S;
};

// Three turntable views (0, 35, 70 degrees) of the scene from a noisy swissranger 1.1 m away; the
// believed poses of views 1 and 2 are off by 3 cm and 5 degrees (view 0, the anchor, is exact).
Views ScanTable(const TableScene& scene, const std::string& preset = "swissranger") {
  const RangeSensor sensor(RangeSensorPreset(preset));
  Views v;
  const Isometry3d X_WS0 = CalcLookAtPose({0.9, 0.0, 0.6}, {0.0, 0.0, 0.05});
  v.X_WS_true = CalcTurntablePoses(X_WS0, Vector3d::Zero(), {0.0, 35 * kDeg, 70 * kDeg});
  const std::vector<RangeScan> scans = sensor.ScanViews(scene.meshes, v.X_WS_true, 1);
  const Vector3d dirs[] = {Vector3d(1, 0, 0), Vector3d(1, -1, 1).normalized(), Vector3d(-1, 2, -1).normalized()};
  const Vector3d axes[] = {Vector3d(0, 0, 1), Vector3d(1, 1, 0).normalized(), Vector3d(0, -1, 1).normalized()};
  for (int k = 0; k < 3; ++k) {
    PointCloud valid = scans[k].CalcValidCloud();
    PointCloud s;
    for (const Vector3d& p : valid.points) s.points.push_back(v.X_WS_true[k].inverse() * p);
    v.views_S.push_back(s);
    Isometry3d X = v.X_WS_true[k];
    if (k > 0) {
      X.linear() = Eigen::AngleAxisd(5 * kDeg, axes[k]).toRotationMatrix() * X.linear();
      X.translation() += 0.03 * dirs[k];
    }
    v.X_WS_init.push_back(X);
  }
  return v;
}

// GICP (plane to plane) on 1 cm voxels: point-to-point ICP slides along the dominant table plane (measured:
// 7-11 mm, 0.4-0.5 deg left at the sensor; on a 0.8 m table it does not recover a 5 degree yaw at all).
RegistrationConfig TestConfig(RegistrationMethod method) {
  RegistrationConfig c;
  c.method = method;
  c.voxel_size = 0.01;
  return c;
}

double AngleBetween(const Isometry3d& a, const Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

PointCloud MergeUnregistered(const Views& v, double voxel) {
  PointCloud all;
  for (std::size_t k = 0; k < v.views_S.size(); ++k) {
    for (const Vector3d& p : v.views_S[k].points) all.points.push_back(v.X_WS_init[k] * p);
  }
  return VoxelDownsample(all, voxel);
}

}  // namespace

TEST_CASE("registration: GICP recovers the true poses of perturbed turntable views", "[perception]") {
  const TableScene scene;
  const Views v = ScanTable(scene);
  const RegistrationConfig config = TestConfig(RegistrationMethod::kGicp);
  const RegistrationResult r = RegisterViews(v.views_S, v.X_WS_init, config);
  REQUIRE(r.X_WS.size() == 3);
  CHECK(r.X_WS[0].isApprox(v.X_WS_init[0]));
  for (int k = 1; k < 3; ++k) {
    CAPTURE(k);
    const double dt0 = (v.X_WS_init[k].translation() - v.X_WS_true[k].translation()).norm();
    const double dt = (r.X_WS[k].translation() - v.X_WS_true[k].translation()).norm();
    const double da = AngleBetween(r.X_WS[k], v.X_WS_true[k]);
    // Displacement of the scene centre (the object, 1.1 m from the sensor) by the remaining pose error:
    // what the merge sees. The sensor origin's error is larger: the residual angle times the 1.1 m lever.
    const Vector3d p_WC(0, 0, 0.05);
    const double dc = (r.X_WS[k] * v.X_WS_true[k].inverse() * p_WC - p_WC).norm();
    CAPTURE(dt0, dt, dc, da / kDeg, r.fitness[k]);
    WARN("view " << k << ": sensor origin error " << dt * 1e3 << " mm (from " << dt0 * 1e3 << " mm), at the object "
                 << dc * 1e3 << " mm, angle error " << da / kDeg << " deg (from 5), fitness " << r.fitness[k]
                 << " m^2");
    CHECK(r.converged[k]);
    CHECK(dc < 0.005);
    CHECK(dt < 0.015);
    CHECK(da < 1.0 * kDeg);
    CHECK(r.fitness[k] < 5e-5);  // mean squared residual over pairs within 1 cm, on 1 cm voxels
  }
  // The merged cloud lies closer to the true surface than the merge by the believed poses.
  const double registered = scene.MeanDistance(r.merged_W);
  const double unregistered = scene.MeanDistance(MergeUnregistered(v, config.voxel_size));
  WARN("mean distance to the true surface: registered " << registered * 1e3 << " mm, unregistered "
                                                        << unregistered * 1e3 << " mm");
  CHECK(registered < 0.5 * unregistered);
  CHECK(registered < 0.004);
}

TEST_CASE("registration: GICP on bumblebee (stereo) views", "[perception]") {
  const TableScene scene;
  const Views v = ScanTable(scene, "bumblebee");
  const RegistrationResult r = RegisterViews(v.views_S, v.X_WS_init, TestConfig(RegistrationMethod::kGicp));
  for (int k = 1; k < 3; ++k) {
    const Vector3d p_WC(0, 0, 0.05);
    const double dc = (r.X_WS[k] * v.X_WS_true[k].inverse() * p_WC - p_WC).norm();
    const double da = AngleBetween(r.X_WS[k], v.X_WS_true[k]);
    CAPTURE(k, dc, da / kDeg);
    WARN("bumblebee view " << k << ": at the object " << dc * 1e3 << " mm, angle error " << da / kDeg << " deg");
    CHECK(dc < 0.005);
    CHECK(da < 1.0 * kDeg);
  }
}

TEST_CASE("registration: point-to-point ICP on the same views", "[perception]") {
  const TableScene scene;
  const Views v = ScanTable(scene);
  const RegistrationResult r = RegisterViews(v.views_S, v.X_WS_init, TestConfig(RegistrationMethod::kIcp));
  for (int k = 1; k < 3; ++k) {
    const double dt = (r.X_WS[k].translation() - v.X_WS_true[k].translation()).norm();
    const double da = AngleBetween(r.X_WS[k], v.X_WS_true[k]);
    CAPTURE(k, dt, da / kDeg);
    CHECK(dt < 0.015);  // measured 7.8 and 11 mm: worse than GICP, the table plane lets it slide
    CHECK(da < 1.0 * kDeg);
  }
  CHECK(scene.MeanDistance(r.merged_W) < 0.5 * scene.MeanDistance(MergeUnregistered(v, 0.01)));
}

TEST_CASE("registration: deterministic", "[perception]") {
  const TableScene scene;
  const Views v = ScanTable(scene);
  for (const RegistrationMethod method : {RegistrationMethod::kIcp, RegistrationMethod::kGicp}) {
    CAPTURE(static_cast<int>(method));
    RegistrationConfig config = TestConfig(method);
    config.stages = 2;
    const RegistrationResult a = RegisterViews(v.views_S, v.X_WS_init, config);
    const RegistrationResult b = RegisterViews(v.views_S, v.X_WS_init, config);
    for (int k = 0; k < 3; ++k) {
      CHECK(a.X_WS[k].matrix() == b.X_WS[k].matrix());
      CHECK(a.fitness[k] == b.fitness[k]);
    }
    REQUIRE(a.merged_W.size() == b.merged_W.size());
    CHECK(a.merged_W.points == b.merged_W.points);
  }
}

TEST_CASE("registration: statistical outlier removal drops injected outliers", "[perception]") {
  PointCloud cloud;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j) cloud.points.emplace_back(0.005 * i, 0.005 * j, 0.0);
  }
  const int genuine = cloud.size();
  Pcg32 rng(7);
  for (int i = 0; i < 20; ++i) cloud.points.push_back(rng.UniformInBox({-0.5, -0.5, 0.1}, {0.7, 0.7, 0.6}));
  std::vector<int> removed;
  const PointCloud kept = RemoveStatisticalOutliers(cloud, {true, 16, 2.0}, &removed);
  int injected_removed = 0;
  for (int i : removed) injected_removed += i >= genuine;
  CHECK(injected_removed == 20);
  CHECK(static_cast<int>(removed.size()) <= 20 + genuine / 100);
  CHECK(kept.size() + static_cast<int>(removed.size()) == cloud.size());
  // Inside RegisterViews: the count is reported per view.
  std::vector<PointCloud> views = {cloud};
  const RegistrationResult r = RegisterViews(views, {Isometry3d::Identity()});
  CHECK(r.num_outliers[0] >= 20);
}

TEST_CASE("segmentation: the table plane and the object above it", "[perception]") {
  const TableScene scene;
  const Views v = ScanTable(scene);
  const RegistrationResult r = RegisterViews(v.views_S, v.X_WS_init, TestConfig(RegistrationMethod::kGicp));
  const SupportSegmentation s = SegmentFromSupport(r.merged_W);
  const double angle = std::acos(std::min(1.0, s.n.dot(Vector3d::UnitZ())));
  CAPTURE(s.n.transpose(), s.d, angle / kDeg);
  CHECK(angle < 1.0 * kDeg);
  CHECK(std::abs(s.d) < 0.005);  // the top is z = 0
  REQUIRE(s.object.size() > 100);
  CHECK(s.object.size() == static_cast<int>(s.object_indices.size()));
  // Object points lie on the object's parts, not on the table; most of the object's points are kept.
  int off_object = 0, object_points = 0;
  for (const Vector3d& p : s.object.points) off_object += scene.Distance(p, 1) > 0.01;
  for (const Vector3d& p : r.merged_W.points) object_points += p.z() > 0.02 && scene.Distance(p, 1) < 0.01;
  CHECK(off_object <= s.object.size() / 50);  // flying pixels at the object's silhouette (measured 11 of ~950)
  CHECK(s.object.size() >= object_points * 9 / 10);
  // Same again: deterministic.
  const SupportSegmentation s2 = SegmentFromSupport(r.merged_W);
  CHECK(s2.n == s.n);
  CHECK(s2.object_indices == s.object_indices);
}

TEST_CASE("registration: PerturbPose", "[perception]") {
  const Isometry3d X = CalcLookAtPose({1, 0, 1}, {0, 0, 0});
  Pcg32 a(3), b(3);
  const Isometry3d Xa = PerturbPose(X, 0.03, 5 * kDeg, &a);
  CHECK(Xa.matrix() == PerturbPose(X, 0.03, 5 * kDeg, &b).matrix());
  CHECK((Xa.linear().transpose() * Xa.linear() - Eigen::Matrix3d::Identity()).norm() < 1e-12);
  // Statistics: E|dp|^2 = 3 sigma^2, E angle^2 = sigma^2.
  Pcg32 rng(11);
  double sum_t = 0, sum_a = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const Isometry3d Y = PerturbPose(X, 0.03, 5 * kDeg, &rng);
    sum_t += (Y.translation() - X.translation()).squaredNorm();
    sum_a += std::pow(AngleBetween(X, Y), 2);
  }
  CHECK(std::sqrt(sum_t / n) == Approx(0.03 * std::sqrt(3.0)).epsilon(0.05));
  CHECK(std::sqrt(sum_a / n) == Approx(5 * kDeg).epsilon(0.05));
  CHECK(PerturbPose(X, 0, 0, &rng).isApprox(X, 1e-15));
  CHECK_THROWS_WITH(PerturbPose(X, -1, 0, &rng), Contains("sigmas"));
  CHECK_THROWS_WITH(PerturbPose(X, 0, 0, nullptr), Contains("null"));
}

TEST_CASE("registration: bad input", "[perception]") {
  PointCloud good;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) good.points.emplace_back(0.01 * i, 0.01 * j, 0.001 * i * j);
  }
  const Isometry3d I = Isometry3d::Identity();
  CHECK_THROWS_AS(RegisterViews({}, {}), InvalidInput);
  CHECK_THROWS_WITH(RegisterViews({good, good}, {I}), Contains("2 views but 1 poses"));
  CHECK_THROWS_WITH(RegisterViews({good, PointCloud{}}, {I, I}), Contains("view 1 is empty"));
  PointCloud nan = good;
  nan.points[5].y() = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(RegisterViews({good, nan}, {I, I}), Contains("view 1, point 5 is not finite"));
  Isometry3d scaled = I;
  scaled.linear() *= 2.0;
  CHECK_THROWS_WITH(RegisterViews({good, good}, {I, scaled}), Contains("not rigid"));
  RegistrationConfig bad;
  bad.final_correspondence_distance = 0.5;
  CHECK_THROWS_WITH(RegisterViews({good}, {I}, bad), Contains("correspondence distances"));
  bad = {};
  bad.voxel_size = 0;
  CHECK_THROWS_WITH(RegisterViews({good}, {I}, bad), Contains("voxel_size"));
  CHECK_THROWS_WITH(RemoveStatisticalOutliers(nan, {}), Contains("not finite"));
  CHECK_THROWS_WITH(RemoveStatisticalOutliers(good, {true, 0, 2.0}), Contains("k must be"));

  // No plane: points spread over a unit sphere.
  PointCloud sphere;
  Pcg32 rng(5);
  for (int i = 0; i < 2000; ++i) sphere.points.push_back(rng.UnitVector());
  SupportSegmentationConfig seg;
  seg.distance_threshold = 0.001;
  CHECK_THROWS_WITH(SegmentFromSupport(sphere, seg), Contains("no support plane found"));
  CHECK_THROWS_WITH(SegmentFromSupport(nan), Contains("not finite"));
  CHECK_THROWS_WITH(SegmentFromSupport(PointCloud{}), Contains("need >= 3 points"));
  seg.distance_threshold = 0;
  CHECK_THROWS_WITH(SegmentFromSupport(good, seg), Contains("distance_threshold"));
}

namespace {

// A synthetic upright plate on a table at z = 0, points on a 4 mm grid with N(0, sigma) noise along z (the
// depth direction, roughly): the floor (r < 80 mm) 6 mm high, the rim (80-120 mm) rising linearly to 25 mm,
// the table everywhere in the 0.4 m square outside r = 120 mm (under the plate it is hidden). Labels: 0
// table, 1 floor, 2 rim.
struct PlateScan {
  static constexpr double kFloorR = 0.08, kPlateR = 0.12, kFloorH = 0.006, kRimH = 0.025;
  PointCloud cloud;
  std::vector<int> label;
};

PlateScan MakePlateScan(double sigma, uint64_t seed) {
  PlateScan s;
  Pcg32 rng(seed);
  const Vector3d centre(0.03, -0.02, 0.0);
  for (int i = -50; i < 50; ++i) {
    for (int j = -50; j < 50; ++j) {
      const Vector3d q(0.004 * i + 0.001, 0.004 * j + 0.001, 0.0);
      const double r = q.norm();
      double z = 0.0;
      int l = 0;
      if (r < PlateScan::kFloorR) {
        z = PlateScan::kFloorH;
        l = 1;
      } else if (r < PlateScan::kPlateR) {
        z = PlateScan::kFloorH + (PlateScan::kRimH - PlateScan::kFloorH) * (r - PlateScan::kFloorR) /
                                     (PlateScan::kPlateR - PlateScan::kFloorR);
        l = 2;
      }
      s.cloud.points.push_back(centre + q + Vector3d(0, 0, z + rng.Normal(0.0, sigma)));
      s.label.push_back(l);
    }
  }
  return s;
}

double RadiusFromCentre(const Vector3d& p) { return (p - Vector3d(0.03, -0.02, 0.0)).head<2>().norm(); }

SupportSegmentationConfig PlateConfig(double sigma) {
  SupportSegmentationConfig c;
  c.distance_threshold = 2.5 * sigma;
  c.min_height = 3.0 * sigma;
  c.footprint_below = 2.0 * sigma;
  return c;
}

}  // namespace

TEST_CASE("segmentation: the footprint rule keeps a plate's floor and drops the table around it", "[perception]") {
  const double sigma = 0.004;  // SwissRanger-like at 0.7 m: 3 sigma = 12 mm is above the 6 mm floor
  for (uint64_t seed : {1u, 2u, 3u}) {
    CAPTURE(seed);
    const PlateScan scan = MakePlateScan(sigma, seed);
    const SupportSegmentationConfig config = PlateConfig(sigma);
    const SupportSegmentation s = SegmentFromSupport(scan.cloud, config);
    std::vector<int> total(3, 0), kept(3, 0);
    for (int l : scan.label) ++total[l];
    for (int i : s.object_indices) ++kept[scan.label[i]];
    CAPTURE(total[0], total[1], total[2], kept[0], kept[1], kept[2], s.footprint_indices.size());
    // The floor (below 3 sigma, so mostly lost by the height rule) and the rim are kept. Floor points go
    // when more than 3.5 sigma below their mean (6 + 8 mm; 2.3e-4) or where the noisy mean height of
    // their 12 mm neighbourhood falls under footprint_min_mean_height (3 mm): measured 2.6-2.9 % over
    // seeds 1-3.
    CHECK(kept[1] >= total[1] * 96 / 100);
    CHECK(kept[2] >= total[2] * 99 / 100);
    // No table point outside the dilated true footprint is kept: the hull of the seeds lies within the plate
    // (isolated noise above 3 sigma on the table has no neighbours and does not count).
    for (int i : s.object_indices) {
      if (scan.label[i] == 0) CHECK(RadiusFromCentre(scan.cloud.points[i]) <= PlateScan::kPlateR + config.footprint_margin);
    }
    CHECK(kept[0] <= total[0] / 20);  // so almost every table point is dropped
    // The rim is one cluster with a many-sided hull; noise clumps on the floor may add small ones inside.
    REQUIRE(!s.footprint_hulls.empty());
    size_t largest = 0;
    for (const std::vector<Vector3d>& hull : s.footprint_hulls) {
      largest = std::max(largest, hull.size());
      for (const Vector3d& p : hull) {
        CHECK(std::abs(s.n.dot(p) + s.d) < 1e-9);
        CHECK(RadiusFromCentre(p) <= PlateScan::kPlateR + 1e-3);
      }
    }
    CHECK(largest >= 8);
    // The indices: ascending, the footprint's a subset with heights at most min_height, object = selection.
    CHECK(std::is_sorted(s.object_indices.begin(), s.object_indices.end()));
    CHECK(s.object.size() == static_cast<int>(s.object_indices.size()));
    for (int i : s.footprint_indices) {
      CHECK(std::binary_search(s.object_indices.begin(), s.object_indices.end(), i));
      CHECK(s.n.dot(scan.cloud.points[i]) + s.d <= config.min_height);
    }
    // The height rule alone (footprint off) loses most of the floor: the failure this rule repairs.
    SupportSegmentationConfig height_only = config;
    height_only.footprint_margin = -1;
    const SupportSegmentation h = SegmentFromSupport(scan.cloud, height_only);
    int floor_kept_by_height = 0;
    for (int i : h.object_indices) floor_kept_by_height += scan.label[i] == 1;
    CHECK(floor_kept_by_height < total[1] / 5);  // P(N(6, 4) > 12) = 0.067
    CHECK(h.footprint_indices.empty());
    CHECK(h.footprint_hulls.empty());
    for (int i : h.object_indices) {  // the height rule's object points are kept, its table noise is not
      if (scan.label[i] != 0) CHECK(std::binary_search(s.object_indices.begin(), s.object_indices.end(), i));
    }
  }
}

TEST_CASE("segmentation: points below the plane inside the footprint and far outliers", "[perception]") {
  const double sigma = 0.004;
  PlateScan scan = MakePlateScan(sigma, 9);
  const int n0 = scan.cloud.size();
  // Inside the footprint: 10 points 30 mm below the table (more than footprint_below: dropped). Outside it:
  // 6 isolated points 50 mm above the table, 50 mm apart (too few neighbours: they do not widen the
  // footprint and, outside it, are dropped with the table around them).
  for (int k = 0; k < 10; ++k) scan.cloud.points.emplace_back(0.03 + 0.005 * k, -0.02, -0.03);
  for (int k = 0; k < 6; ++k) scan.cloud.points.emplace_back(-0.16 + 0.05 * k, 0.17, 0.05);
  const SupportSegmentation s = SegmentFromSupport(scan.cloud, PlateConfig(sigma));
  for (int i : s.object_indices) CHECK(!(i >= n0 && i < n0 + 10));
  for (int i : s.object_indices) CHECK(scan.cloud.points[i].y() < 0.15);
  int plate_kept = 0, plate = 0;
  for (int i = 0; i < n0; ++i) plate += scan.label[i] != 0;
  for (int i : s.object_indices) plate_kept += i < n0 && scan.label[i] != 0;
  CHECK(plate_kept >= plate * 98 / 100);  // measured 2796 of 2826
  REQUIRE(!s.footprint_hulls.empty());
  for (const std::vector<Vector3d>& hull : s.footprint_hulls) {
    for (const Vector3d& p : hull) CHECK(RadiusFromCentre(p) <= PlateScan::kPlateR + 1e-3);
  }
}

TEST_CASE("segmentation: the table seen under an overhang is dropped", "[perception]") {
  // A bowl-like overhang: a flat ring 40 mm up (r 60-120 mm) on a 60 mm foot, and the table under the
  // ring seen obliquely (r 64-120 mm, z = 0): inside the footprint but on a patch of mean height ~0.
  const double sigma = 0.004;
  Pcg32 rng(4);
  PointCloud cloud;
  std::vector<int> label;  // 0 table outside, 1 ring, 2 foot's top, 3 table under the ring
  for (int i = -50; i < 50; ++i) {
    for (int j = -50; j < 50; ++j) {
      const Vector3d q(0.004 * i + 0.001, 0.004 * j + 0.001, 0.0);
      const double r = q.norm();
      const auto add = [&](double z, int l) {
        cloud.points.push_back(q + Vector3d(0, 0, z + rng.Normal(0.0, sigma)));
        label.push_back(l);
      };
      if (r < 0.06) {
        add(0.04, 2);
      } else if (r < 0.12) {
        add(0.04, 1);
        if (r > 0.064 + 0.012) add(0.0, 3);  // (table within 12 mm of the foot's wall is left out)
      } else {
        add(0.0, 0);
      }
    }
  }
  const SupportSegmentation s = SegmentFromSupport(cloud, PlateConfig(sigma));
  std::vector<int> total(4, 0), kept(4, 0);
  for (int l : label) ++total[l];
  for (int i : s.object_indices) ++kept[label[i]];
  CAPTURE(total[0], total[1], total[2], total[3], kept[0], kept[1], kept[2], kept[3]);
  CHECK(kept[1] >= total[1] * 99 / 100);
  CHECK(kept[2] >= total[2] * 99 / 100);
  CHECK(kept[3] <= total[3] / 20);  // the hull alone would keep them all; measured 42 of 1689
  CHECK(kept[0] <= total[0] / 50);
}

TEST_CASE("segmentation: no object on the plane", "[perception]") {
  PointCloud flat;
  for (int i = 0; i < 30; ++i) {
    for (int j = 0; j < 30; ++j) flat.points.emplace_back(0.01 * i, 0.01 * j, 0.0);
  }
  CHECK_THROWS_AS(SegmentFromSupport(flat), InvalidInput);
  CHECK_THROWS_WITH(SegmentFromSupport(flat), Contains("no object on the plane: none of 900 points"));
  // Isolated points above it: seeds, but no footprint.
  PointCloud sparse = flat;
  for (int k = 0; k < 3; ++k) sparse.points.emplace_back(0.1 * k, 0.1, 0.05);
  CHECK_THROWS_WITH(SegmentFromSupport(sparse), Contains("no object footprint: none of the 3 points"));
  SupportSegmentationConfig off;
  off.footprint_margin = -1;  // the height rule alone takes them
  CHECK(SegmentFromSupport(sparse, off).object.size() == 3);
  SupportSegmentationConfig bad;
  bad.footprint_radius = 0;
  CHECK_THROWS_WITH(SegmentFromSupport(sparse, bad), Contains("bad footprint parameters"));
  bad = {};
  bad.footprint_below = -0.001;
  CHECK_THROWS_WITH(SegmentFromSupport(sparse, bad), Contains("bad footprint parameters"));
  bad = {};
  bad.footprint_cluster_distance = 0;
  CHECK_THROWS_WITH(SegmentFromSupport(sparse, bad), Contains("bad footprint parameters"));
  bad = {};
  bad.footprint_min_neighbors = -1;
  CHECK_THROWS_WITH(SegmentFromSupport(sparse, bad), Contains("bad footprint parameters"));
}
