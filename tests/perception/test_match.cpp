// Database matching (paper IV.A): pose recovery from synthetic partial scans (scale, rotation modulo the
// symmetry of revolved items, translation), identification among the whole kitchen database, the residual
// at the true pose against perturbed poses, thread-count independence, free space with the range images and
// bad input.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <omp.h>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/assets/scene.h"
#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/geometry/cloud_ops.h"
#include "dishload/geometry/level_set.h"
#include "dishload/geometry/mesh_io.h"
#include "dishload/geometry/mesh_tree.h"
#include "dishload/geometry/primitives.h"
#include "dishload/perception/match.h"
#include "dishload/perception/synthetic_scan.h"
#include "dishload/sensor/range_sensor.h"

using dishload::MatchConfig;
using dishload::MatchObject;
using dishload::MatchResult;
using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

// Level sets at 3 mm: coarse enough to build the 11 items in a few seconds (cached in the build tree),
// fine enough for the thinnest walls (plates about 4 mm thick) to keep a zero crossing.
constexpr double kTestVoxel = 0.003;

struct Kitchen {
  std::vector<dishload::ObjectInfo> objects;
  std::vector<dishload::MeshTree> trees;
  std::vector<MatchObject> database;
};

const Kitchen& GetKitchen() {
  static const Kitchen kitchen = [] {
    Kitchen k;
    const std::string manifest = dishload::test::SourcePath("assets/objects/manifest.csv");
    k.objects = dishload::LoadManifest(manifest);
    for (const auto& o : k.objects) k.trees.push_back(dishload::MeshTree::Build(dishload::LoadMesh(o.mesh_path)));
    dishload::LevelSetConfig ls;
    ls.voxel_size = kTestVoxel;
    ls.padding = 0.02;
    k.database = dishload::BuildMatchDatabase(manifest, std::string(DISHLOAD_BINARY_DIR) + "/perception_match_cache",
                                              ls);
    return k;
  }();
  return kitchen;
}

int ItemIndex(const std::string& name) {
  const Kitchen& k = GetKitchen();
  for (size_t i = 0; i < k.objects.size(); ++i) {
    if (k.objects[i].name == name) return static_cast<int>(i);
  }
  FAIL("no item " << name);
  return -1;
}

// A scan of item `item` from `views` random viewpoints, then scaled by a, rotated by R_SM and moved by t_SM:
// p_S = a R_SM p_M + t_SM. The exact match is s = 1/a, R_MS = R_SM^T, p_MS = -R_SM^T t_SM / a.
struct Scan {
  int item{-1};
  std::vector<Vector3d> p_S;
  std::vector<Vector3d> n_S;  // per point: the normal estimated in its view, oriented toward that sensor
  double a{1.0};
  Matrix3d R_SM{Matrix3d::Identity()};
  Vector3d t_SM{Vector3d::Zero()};
  dishload::PointCloud WithNormals() const {
    dishload::PointCloud cloud;
    cloud.points = p_S;
    cloud.normals = n_S;
    return cloud;
  }
  MatchResult Truth() const {
    MatchResult r;
    r.scale = 1.0 / a;
    r.R_MS = R_SM.transpose();
    r.p_MS = -(R_SM.transpose() * t_SM) / a;
    return r;
  }
};

Scan MakeScan(int item, int views, std::uint64_t seed, int samples_per_view = 2000, double noise_lo = 0.001,
              double noise_hi = 0.003) {
  const Kitchen& k = GetKitchen();
  dishload::Pcg32 rng(seed);
  Scan scan;
  scan.item = item;
  std::vector<Vector3d> eyes;
  for (int v = 0; v < views; ++v) eyes.push_back(k.database[item].shape.centroid_M + 0.6 * rng.UnitVector());
  dishload::SyntheticScanConfig sc;
  sc.samples_per_view = samples_per_view;
  sc.noise_sigma = rng.Uniform(noise_lo, noise_hi);
  sc.seed = seed;
  dishload::PointCloud p_M;
  for (int v = 0; v < views; ++v) {
    dishload::PointCloud view;
    sc.seed = seed + static_cast<std::uint64_t>(v);
    view.points = dishload::SimulatePartialScan(k.trees[item], {eyes[v]}, sc);
    if (view.size() < 3) continue;
    dishload::NormalEstimationConfig ne;
    ne.k = 12;
    ne.viewpoint = eyes[v];
    dishload::EstimateNormals(&view, ne);
    p_M.points.insert(p_M.points.end(), view.points.begin(), view.points.end());
    p_M.normals.insert(p_M.normals.end(), view.normals.begin(), view.normals.end());
  }
  scan.a = rng.Uniform(0.8, 1.2);
  scan.R_SM = rng.Rotation().toRotationMatrix();
  scan.t_SM = rng.UniformInBox(Vector3d(-0.5, -0.5, 0.0), Vector3d(0.5, 0.5, 1.0));
  for (const Vector3d& p : p_M.points) scan.p_S.push_back(scan.a * (scan.R_SM * p) + scan.t_SM);
  for (const Vector3d& n : p_M.normals) scan.n_S.push_back(scan.R_SM * n);
  return scan;
}

double AngleDeg(double cosine) { return std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 / M_PI; }

// Rotation error in degrees: of the axis (z of M) for revolved items, of the whole rotation for mugs.
double RotationErrorDeg(const MatchResult& est, const Scan& scan, bool revolved) {
  const Matrix3d R_SM_est = est.R_MS.transpose();
  if (revolved) return AngleDeg(R_SM_est.col(2).dot(scan.R_SM.col(2)));
  return AngleDeg(((R_SM_est.transpose() * scan.R_SM).trace() - 1.0) / 2.0);
}

// Distance between the estimated and the true position of M's origin in S (invariant under rotations
// about M's z axis, which passes through the origin for every item).
double OriginErrorMm(const MatchResult& est, const Scan& scan) {
  const Vector3d origin_S = est.R_MS.transpose() * (-est.p_MS) / est.scale;
  return (origin_S - scan.t_SM).norm() * 1e3;
}

}  // namespace

TEST_CASE("match: recovers scale, rotation and translation of partial scans", "[perception][match]") {
  const Kitchen& k = GetKitchen();
  const std::uint64_t seed = dishload::test::TestSeed();
  int cases = 0, within_2pct = 0;
  for (const char* name : {"mug", "dinner_plate", "soup_bowl", "wine_glass", "tumbler", "mug_tapered"}) {
    const int item = ItemIndex(name);
    const bool revolved = k.objects[item].item_class != dishload::ItemClass::kMug;
    for (int trial = 0; trial < 2; ++trial) {
      // 1 mm noise: with more, the estimated scale is biased low (see the known bias in match.h).
      const Scan scan = MakeScan(item, 3, seed + 31 * trial + static_cast<std::uint64_t>(item), 2000, 0.001, 0.001);
      const MatchResult est = dishload::MatchToObject(scan.p_S, k.database[item].psi, k.database[item].shape);
      CAPTURE(name, trial, scan.p_S.size(), scan.a, est.scale, est.mean_sq_residual, est.iterations);
      // Thin walls (2-4 mm) with noise bias the scale low (match.h): all within 4%, most within 2%.
      CHECK(std::abs(est.scale * scan.a - 1.0) < 0.04);
      if (std::abs(est.scale * scan.a - 1.0) < 0.02) ++within_2pct;
      ++cases;
      CHECK(RotationErrorDeg(est, scan, revolved) < 5.0);
      CHECK(OriginErrorMm(est, scan) < 5.0);
      // The residual is at the noise level (sigma <= 3 mm, so mean r^2 <= ~9e-6 plus model error).
      CHECK(est.mean_sq_residual < 2e-5);
    }
  }
  std::printf("match: scale within 2%% in %d / %d scans\n", within_2pct, cases);
  CHECK(within_2pct >= cases - 2);
}

TEST_CASE("match: the residual at the true pose is below that at perturbed poses", "[perception][match]") {
  const Kitchen& k = GetKitchen();
  dishload::Pcg32 rng(dishload::test::TestSeed(77));
  for (const char* name : {"mug", "salad_plate", "cereal_bowl"}) {
    const int item = ItemIndex(name);
    const Scan scan = MakeScan(item, 3, rng.Next());
    const MatchResult truth = dishload::EvaluateMatch(scan.p_S, k.database[item].psi, scan.Truth());
    for (int i = 0; i < 10; ++i) {
      MatchResult perturbed = scan.Truth();
      perturbed.scale *= std::exp(rng.Uniform(-0.05, 0.05));
      perturbed.R_MS = Eigen::AngleAxisd(rng.Uniform(0.03, 0.1), rng.UnitVector()).toRotationMatrix() * perturbed.R_MS;
      perturbed.p_MS += 0.005 * rng.UnitVector();
      perturbed = dishload::EvaluateMatch(scan.p_S, k.database[item].psi, perturbed);
      CAPTURE(name, i, truth.mean_sq_residual, perturbed.mean_sq_residual);
      CHECK(truth.mean_sq_residual < perturbed.mean_sq_residual);
      CHECK(truth.D < perturbed.D * 1.3);  // D is in object units, so a smaller scale can shrink it a bit
    }
    // The optimum found is no worse than the truth.
    const MatchResult est = dishload::MatchToObject(scan.p_S, k.database[item].psi, k.database[item].shape);
    CHECK(est.robust_cost <= truth.robust_cost * 1.0001);
  }
}

TEST_CASE("match: identifies the item among the kitchen database", "[perception][match]") {
  const Kitchen& k = GetKitchen();
  const int count = dishload::test::TestCount(20);
  dishload::Pcg32 rng(dishload::test::TestSeed(4242));
  int correct = 0;
  for (int n = 0; n < count; ++n) {
    const int item = static_cast<int>(rng.Below(static_cast<std::uint32_t>(k.objects.size())));
    const Scan scan = MakeScan(item, 3, rng.Next(), 2000, 0.001, 0.002);
    const auto result = dishload::MatchToDatabase(scan.p_S, k.database);
    REQUIRE(result.ranking.size() == k.database.size());
    CHECK(result.winner == result.ranking[0].object);
    for (size_t i = 1; i < result.ranking.size(); ++i) {
      CHECK(result.ranking[i - 1].result.mean_sq_residual <= result.ranking[i].result.mean_sq_residual);
    }
    CHECK(result.margin >= 0.0);
    CHECK(result.margin <= 1.0);
    if (result.winner == item) {
      ++correct;
    } else {
      std::printf("  scan %d: %s matched as %s (margin %.3f)\n", n, k.objects[item].name.c_str(),
                  k.objects[result.winner].name.c_str(), result.margin);
    }
  }
  const double rate = static_cast<double>(correct) / count;
  std::printf("match: top-1 identification %d / %d = %.0f%% (3 views)\n", correct, count, 100.0 * rate);
  CHECK(rate >= 0.9);
}

// With normals the thin-wall correction applies; the scale stays biased low (about 1.5% typical, the
// saucer worst: its shallow profile fits a smaller copy nearly as well), so the scale bound is on the median.
TEST_CASE("match: with sensor normals, recovers the pose at 1-3 mm noise", "[perception][match]") {
  const Kitchen& k = GetKitchen();
  const std::uint64_t seed = dishload::test::TestSeed(515);
  std::vector<double> scale_errors;
  for (const char* name : {"mug", "dinner_plate", "soup_bowl", "wine_glass", "tumbler", "saucer"}) {
    const int item = ItemIndex(name);
    const bool revolved = k.objects[item].item_class != dishload::ItemClass::kMug;
    for (int trial = 0; trial < 2; ++trial) {
      const Scan scan = MakeScan(item, 3, seed + 17 * trial + static_cast<std::uint64_t>(item));
      const MatchResult est =
          dishload::MatchToObject(scan.WithNormals(), k.database[item].psi, k.database[item].shape);
      CAPTURE(name, trial, scan.p_S.size(), scan.a, est.scale, est.mean_sq_residual);
      CHECK(std::abs(est.scale * scan.a - 1.0) < 0.10);
      CHECK(RotationErrorDeg(est, scan, revolved) < 5.0);
      CHECK(OriginErrorMm(est, scan) < 5.0);
      std::printf("  %-13s scale error %+5.2f%%, rotation %.2f deg, origin %.2f mm\n", name,
                  100.0 * (est.scale * scan.a - 1.0), RotationErrorDeg(est, scan, revolved), OriginErrorMm(est, scan));
      scale_errors.push_back(std::abs(est.scale * scan.a - 1.0));
    }
  }
  std::sort(scale_errors.begin(), scale_errors.end());
  const double median = 0.5 * (scale_errors[5] + scale_errors[6]);
  std::printf("match (normals, 1-3 mm noise): median scale error %.2f%%\n", 100.0 * median);
  CHECK(median < 0.02);
}

TEST_CASE("match: with sensor normals, identifies the item at 1-3 mm noise", "[perception][match]") {
  const Kitchen& k = GetKitchen();
  const int count = dishload::test::TestCount(20);
  dishload::Pcg32 rng(dishload::test::TestSeed(4243));
  int correct = 0;
  for (int n = 0; n < count; ++n) {
    const int item = static_cast<int>(rng.Below(static_cast<std::uint32_t>(k.objects.size())));
    const Scan scan = MakeScan(item, 3, rng.Next());
    const auto result = dishload::MatchToDatabase(scan.WithNormals(), k.database);
    if (result.winner == item) {
      ++correct;
    } else {
      std::printf("  scan %d: %s matched as %s (margin %.3f)\n", n, k.objects[item].name.c_str(),
                  k.objects[result.winner].name.c_str(), result.margin);
    }
  }
  std::printf("match (normals): top-1 identification %d / %d = %.0f%% (3 views, 1-3 mm noise)\n", correct, count,
              100.0 * correct / count);
  CHECK(correct >= 0.9 * count);
}

// The flat and shallow items are near neighbours up to scale (a salad plate scaled by 1.3 is nearly the
// dinner plate; a saucer or a half-size soup bowl lies within a larger bowl's wall): with 3 views, sensor
// normals and the default scale prior, all but at most one scan are told apart (the dinner plate against
// the salad plate where their sizes overlap is the known residual confusion, match.h), and every fit
// keeps s in the prior. 13 of 14 on the default seed, with the old range [0.5, 2] as well: the
// prior itself is tested by the next case.
TEST_CASE("match: plates and bowls are told apart from their near neighbours", "[perception][match]") {
  const Kitchen& k = GetKitchen();
  dishload::Pcg32 rng(dishload::test::TestSeed(4244));
  const MatchConfig config;
  int correct = 0, cases = 0;
  for (const char* name : {"dinner_plate", "dinner_plate_coupe", "salad_plate", "saucer", "soup_bowl", "cereal_bowl",
                           "cereal_bowl_conical"}) {
    const int item = ItemIndex(name);
    for (int trial = 0; trial < 2; ++trial) {
      const Scan scan = MakeScan(item, 3, rng.Next());
      const auto result = dishload::MatchToDatabase(scan.WithNormals(), k.database, config);
      for (const auto& entry : result.ranking) {
        CHECK(entry.result.scale >= config.scale_min);
        CHECK(entry.result.scale <= config.scale_max);
      }
      ++cases;
      if (result.winner == item) {
        ++correct;
      } else {
        std::printf("  %s (trial %d) matched as %s (margin %.3f)\n", name, trial, k.objects[result.winner].name.c_str(),
                    result.margin);
      }
    }
  }
  std::printf("match: near neighbours told apart in %d / %d scans (3 views, normals)\n", correct, cases);
  // 13 of 14 without the through-wall correction, 12 of 14 with it (both misses a dinner plate taken for the
  // salad plate, margins 0.3-3 %) on these 3 mm level sets; the correction is the default because it wins
  // on ray-cast sensor scans (BENCHMARKS.md, Perception), where the plates' confusion was the larger one.
  CHECK(correct >= cases - 2);
}

// The mechanism behind the default scale prior (match.h): D is one-sided, so a larger item that contains a
// similar piece explains a partial scan about as well as the scan's own item. A soup bowl seen from 3 views
// (both faces of its wall) sinks at about half size into the cereal bowl's wall: with the range [0.5, 2]
// the cereal bowl fits nearly as well as, or better than, the soup bowl itself; inside the default prior
// it fits clearly worse.
TEST_CASE("match: the scale prior rules out a larger item explaining the scan as a part of itself",
          "[perception][match]") {
  const Kitchen& k = GetKitchen();
  const int soup = ItemIndex("soup_bowl"), cereal = ItemIndex("cereal_bowl");
  dishload::Pcg32 rng(dishload::test::TestSeed(4245));
  MatchConfig wide;
  wide.scale_min = 0.5;
  wide.scale_max = 2.0;
  const MatchConfig prior;
  for (int trial = 0; trial < 3; ++trial) {
    const Scan scan = MakeScan(soup, 3, rng.Next(), 2000, 0.002, 0.003);
    const MatchResult own = dishload::MatchToObject(scan.p_S, k.database[soup].psi, k.database[soup].shape, prior);
    const MatchResult part_wide =
        dishload::MatchToObject(scan.p_S, k.database[cereal].psi, k.database[cereal].shape, wide);
    const MatchResult part = dishload::MatchToObject(scan.p_S, k.database[cereal].psi, k.database[cereal].shape, prior);
    std::printf("  soup bowl scan %d (a %.3f): own %.3g at s*a %.3f; cereal bowl %.3g at s*a %.3f in [0.5, 2], "
                "%.3g at s*a %.3f in the prior\n",
                trial, scan.a, own.mean_sq_residual, own.scale * scan.a, part_wide.mean_sq_residual,
                part_wide.scale * scan.a, part.mean_sq_residual, part.scale * scan.a);
    CAPTURE(trial, scan.a, own.mean_sq_residual, part_wide.mean_sq_residual, part_wide.scale, part.mean_sq_residual);
    CHECK(std::abs(own.scale * scan.a - 1.0) < 0.05);
    CHECK(part_wide.scale * scan.a < 0.7);  // the part-of-a-larger-item fit
    CHECK(part_wide.mean_sq_residual < 1.25 * own.mean_sq_residual);
    CHECK(part.scale >= prior.scale_min);
    CHECK(part.mean_sq_residual > 1.5 * own.mean_sq_residual);
  }
}

TEST_CASE("match: the database result does not depend on the thread count", "[perception][match]") {
  const Kitchen& k = GetKitchen();
  const Scan scan = MakeScan(ItemIndex("cereal_bowl_conical"), 1, dishload::test::TestSeed(9), 1000);
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto one = dishload::MatchToDatabase(scan.p_S, k.database);
  omp_set_num_threads(3);
  const auto three = dishload::MatchToDatabase(scan.p_S, k.database);
  omp_set_num_threads(saved);
  REQUIRE(one.ranking.size() == three.ranking.size());
  CHECK(one.winner == three.winner);
  CHECK(one.margin == three.margin);
  for (size_t i = 0; i < one.ranking.size(); ++i) {
    CHECK(one.ranking[i].object == three.ranking[i].object);
    CHECK(one.ranking[i].result.mean_sq_residual == three.ranking[i].result.mean_sq_residual);
    CHECK(one.ranking[i].result.scale == three.ranking[i].result.scale);
    CHECK(one.ranking[i].result.R_MS == three.ranking[i].result.R_MS);
    CHECK(one.ranking[i].result.p_MS == three.ranking[i].result.p_MS);
  }
}

TEST_CASE("match: bad input throws InvalidInput", "[perception][match]") {
  const Kitchen& k = GetKitchen();
  const auto& psi = k.database[0].psi;
  const Scan scan = MakeScan(0, 1, 5, 500);
  CHECK_THROWS_AS(dishload::MatchToObject({}, psi), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::MatchToObject({Vector3d::Zero(), Vector3d::UnitX()}, psi), dishload::InvalidInput);
  std::vector<Vector3d> nan_scan = scan.p_S;
  nan_scan[3].y() = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(dishload::MatchToObject(nan_scan, psi), dishload::InvalidInput);
  nan_scan[3].y() = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(dishload::MatchToDatabase(nan_scan, k.database), dishload::InvalidInput);
  // All points coincide: no extent to match.
  CHECK_THROWS_AS(dishload::MatchToObject(std::vector<Vector3d>(10, Vector3d::Ones()), psi), dishload::InvalidInput);
  // A field without a zero level set (every sample positive: no surface), and the smallest possible grid.
  const dishload::LevelSetField empty(Vector3d::Zero(), 0.01, Eigen::Vector3i(2, 2, 2), std::vector<float>(8, 0.5f));
  CHECK_THROWS_AS(dishload::MatchToObject(scan.p_S, empty), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::MakeMatchObject("empty", empty), dishload::InvalidInput);
  for (auto [lo, hi] : {std::pair{0.0, 2.0}, std::pair{-1.0, 2.0}, std::pair{1.5, 1.0},
                        std::pair{0.5, std::numeric_limits<double>::infinity()},
                        std::pair{std::numeric_limits<double>::quiet_NaN(), 2.0}}) {
    MatchConfig config;
    config.scale_min = lo;
    config.scale_max = hi;
    CAPTURE(lo, hi);
    CHECK_THROWS_AS(dishload::MatchToObject(scan.p_S, psi, config), dishload::InvalidInput);
    CHECK_THROWS_AS(dishload::MatchToDatabase(scan.p_S, k.database, config), dishload::InvalidInput);
  }
  MatchConfig bad;
  bad.huber_delta = 0.0;
  CHECK_THROWS_AS(dishload::MatchToObject(scan.p_S, psi, bad), dishload::InvalidInput);
  bad = MatchConfig{};
  bad.num_refine = 0;
  CHECK_THROWS_AS(dishload::MatchToObject(scan.p_S, psi, bad), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::MatchToDatabase(scan.p_S, {}), dishload::InvalidInput);
  // Normals: one per point, unit length.
  dishload::PointCloud cloud = scan.WithNormals();
  cloud.normals.pop_back();
  CHECK_THROWS_AS(dishload::MatchToObject(cloud, psi, k.database[0].shape), dishload::InvalidInput);
  cloud = scan.WithNormals();
  cloud.normals[0] *= 2.0;
  CHECK_THROWS_AS(dishload::MatchToDatabase(cloud, k.database), dishload::InvalidInput);
}

TEST_CASE("match: synthetic scans keep only visible, noisy surface points", "[perception][match]") {
  const Kitchen& k = GetKitchen();
  const int item = ItemIndex("mug");
  const auto& tree = k.trees[item];
  const Vector3d eye(0.0, -0.6, 0.05);
  dishload::SyntheticScanConfig sc;
  sc.noise_sigma = 0.0;
  sc.samples_per_view = 2000;
  const auto a = dishload::SimulatePartialScan(tree, {eye}, sc);
  const auto b = dishload::SimulatePartialScan(tree, {eye}, sc);
  CHECK(a == b);                   // deterministic
  CHECK(a.size() > 200);           // about a third of the surface faces the eye
  CHECK(a.size() < 1000);          // and well under half of it is visible
  int bad = 0;
  for (const Vector3d& p : a) {
    if (std::abs(tree.SignedDistance(p).signed_distance) > 1e-9) ++bad;  // noise-free: on the surface
    if (tree.Raycast(p + 1e-5 * (eye - p).normalized(), eye - p, 1.0)) ++bad;  // nothing in between
  }
  CHECK(bad == 0);
  sc.occlusion = false;
  CHECK(dishload::SimulatePartialScan(tree, {eye}, sc).size() > a.size());  // the inside of the mug is occluded
  CHECK_THROWS_AS(dishload::SimulatePartialScan(tree, {}, sc), dishload::InvalidInput);
}

// Free space (match.h): an upside-down tumbler ray cast from 3 views on a table. The tapered mug is the
// tumbler's near neighbour with a handle; with the views, every fit that puts the handle where the sensor
// saw the table is charged, and the tumbler wins with a fit that the views do not contradict.
TEST_CASE("match: with the range images, free space rejects a handle where the sensor saw the table",
          "[perception][match]") {
  const Kitchen& k = GetKitchen();
  const int tumbler = ItemIndex("tumbler"), mug = ItemIndex("mug_tapered");
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::AngleAxisd(M_PI, Vector3d::UnitX()).toRotationMatrix();
  X_WO.translation() = Vector3d(0.0, 0.0, 0.100);  // the tumbler is 10 cm tall: its rim stands on z = 0
  std::vector<dishload::SceneMesh> scene(2);
  scene[0].tree = std::make_shared<const dishload::MeshTree>(dishload::MeshTree::Build(dishload::MakeBox({0.5, 0.5, 0.05})));
  scene[0].X_WM.translation() = Vector3d(0.0, 0.0, -0.025);
  scene[1].tree = std::make_shared<const dishload::MeshTree>(
      dishload::MeshTree::Build(dishload::LoadMesh(k.objects[static_cast<size_t>(tumbler)].mesh_path)));
  scene[1].X_WM = X_WO;
  const Vector3d middle(0.0, 0.0, 0.05);
  const std::vector<Eigen::Isometry3d> X_WS = dishload::CalcTurntablePoses(
      dishload::CalcLookAtPose(middle + Vector3d(0.5, 0.0, 0.5), middle), middle, {0.0, M_PI / 4.0, M_PI / 2.0});
  const dishload::RangeSensor sensor(dishload::RangeSensorPreset("swissranger").WithoutNoise());
  const std::vector<dishload::RangeScan> scans = sensor.ScanViews(scene, X_WS, 2);
  dishload::PointCloud object;
  for (const dishload::RangeScan& s : scans) {
    for (const Vector3d& p : s.CalcValidCloud().points) {
      if (p.z() > 0.002) object.points.push_back(p);  // the table's top is z = 0
    }
  }
  REQUIRE(object.size() > 300);
  std::vector<dishload::FreeSpaceView> views;
  for (const dishload::RangeScan& s : scans) views.emplace_back(sensor, s);
  const std::vector<MatchObject> pair{k.database[static_cast<size_t>(tumbler)], k.database[static_cast<size_t>(mug)]};
  const auto with = dishload::MatchToDatabase(object, pair, views);
  CHECK(with.winner == 0);
  const MatchResult& own = with.ranking[0].object == 0 ? with.ranking[0].result : with.ranking[1].result;
  const MatchResult& other = with.ranking[0].object == 1 ? with.ranking[0].result : with.ranking[1].result;
  CHECK(own.seen_through < 0.02);
  // 3 views over 90 degrees of azimuth leave no place for the handle that all of them miss.
  CHECK(other.seen_through > 0.02);
  CHECK(own.score <= other.score);
  for (const auto& entry : with.ranking) {
    CHECK(entry.result.score ==
          Approx(entry.result.mean_sq_residual * (1.0 + MatchConfig{}.free_space_weight * entry.result.seen_through)));
  }
  // Without views (or with none) the ranking is the paper's D: score = mean_sq_residual, seen_through 0,
  // and the empty-views overload gives the same results bit for bit.
  const auto without = dishload::MatchToDatabase(object, pair);
  const auto empty = dishload::MatchToDatabase(object, pair, std::vector<dishload::FreeSpaceView>{});
  for (size_t i = 0; i < without.ranking.size(); ++i) {
    CHECK(without.ranking[i].result.seen_through == 0.0);
    CHECK(without.ranking[i].result.score == without.ranking[i].result.mean_sq_residual);
    CHECK(empty.ranking[i].result.mean_sq_residual == without.ranking[i].result.mean_sq_residual);
    CHECK(empty.ranking[i].object == without.ranking[i].object);
  }
  // An object without surface samples cannot be checked against the views.
  std::vector<MatchObject> bare = pair;
  bare[1].surface_M.clear();
  CHECK_THROWS_AS(dishload::MatchToDatabase(object, bare, views), dishload::InvalidInput);
  CHECK_NOTHROW(dishload::MatchToDatabase(object, bare));
  MatchConfig bad;
  bad.free_space_weight = -1.0;
  CHECK_THROWS_AS(dishload::MatchToDatabase(object, pair, views, bad), dishload::InvalidInput);
}
