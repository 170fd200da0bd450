// The 36 placement features on hand-made clouds whose features are worked out by hand, on rotated
// footprints, empty regions and single points, and invariance under horizontal translation and under a
// rotation of the cloud and the orientation together about the vertical axis.
#include <chrono>
#include <cmath>

#include <catch2/catch.hpp>
#include <Eigen/Geometry>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/learn/placement_features.h"

using dishload::ComputeFootprint;
using dishload::ComputeFootprintOfBox;
using dishload::ComputePlacementFeatures;
using dishload::FeatureConfig;
using dishload::Footprint;
using dishload::HorizontalGridIndex;
using dishload::Pcg32;
using dishload::PlacementCandidate;
using dishload::PlacementFeatureDetail;
using dishload::PlacementFeatureVector;
using dishload::PointCloud;

namespace {

constexpr double kTol = 1e-12;  // hand values are short decimals; only a few roundings separate them

Eigen::Matrix3d Yaw(double angle) { return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

// Hand case in the footprint frame (s along the heading, t across, h height): B half sizes (0.1, 0.2),
// alpha 3, so ~B is |s| <= 0.3, |t| <= 0.6; cells split at s = +-0.1 and t = +-0.2. Placing point height 1.
struct HandPoint {
  double s, t, h;
};
const std::vector<HandPoint> kHandPoints = {
    {0.0, 0.0, 0.0},     // cell (1,1); lowest -> layer 0
    {0.2, 0.0, 0.4},     // cell (2,1); 3*0.4/0.9 = 1.33 -> layer 1
    {-0.2, -0.4, 0.5},   // cell (0,0); 1.67 -> layer 1
    {0.05, 0.5, 0.9},    // cell (1,2); highest -> layer 2
    {1.0, 0.0, 5.0},     // outside (s > 0.3)
    {0.0, 0.7, -3.0},    // outside (t > 0.6)
    {0.29, -0.59, 0.1},  // cell (2,0); 0.33 -> layer 0
};

PlacementFeatureVector HandExpected(const FeatureConfig& config) {
  PlacementFeatureVector f = PlacementFeatureVector::Zero();
  // 5 points in I: fractions at index i + 3 j + 9 k.
  f[1 + 3 * 1 + 9 * 0] = 0.2;
  f[2 + 3 * 1 + 9 * 1] = 0.2;
  f[0 + 3 * 0 + 9 * 1] = 0.2;
  f[1 + 3 * 2 + 9 * 2] = 0.2;
  f[2 + 3 * 0 + 9 * 0] = 0.2;
  const double empty = config.empty_cell == dishload::EmptyCellHeight::kRegionLowest ? 0.0 - 1.0 : config.empty_height;
  f.tail<9>().setConstant(empty);
  f[27 + 1 + 3 * 1] = 0.0 - 1.0;
  f[27 + 2 + 3 * 1] = 0.4 - 1.0;
  f[27 + 0 + 3 * 0] = 0.5 - 1.0;
  f[27 + 1 + 3 * 2] = 0.9 - 1.0;
  f[27 + 2 + 3 * 0] = 0.1 - 1.0;
  return f;
}

// The hand cloud placed around x = (x0, y0, 1) with heading psi (Z up).
PointCloud HandCloud(double x0, double y0, double psi) {
  PointCloud cloud;
  const double c = std::cos(psi), s = std::sin(psi);
  for (const HandPoint& p : kHandPoints)
    cloud.points.emplace_back(x0 + c * p.s - s * p.t, y0 + s * p.s + c * p.t, p.h);
  return cloud;
}

PlacementCandidate HandCandidate(double x0, double y0, double psi) {
  PlacementCandidate c;
  c.p_WX = Eigen::Vector3d(x0, y0, 1.0);
  c.footprint.heading = psi;
  c.footprint.half_size = Eigen::Vector2d(0.1, 0.2);
  return c;
}

void RequireFeaturesNear(const PlacementFeatureVector& got, const PlacementFeatureVector& want, double tol) {
  for (int k = 0; k < dishload::kNumPlacementFeatures; ++k) {
    CAPTURE(k, dishload::PlacementFeatureNames()[k], got[k], want[k]);
    REQUIRE(std::abs(got[k] - want[k]) <= tol);
  }
}

// A container-like cloud: a rack floor with tines and walls, random but seeded.
PointCloud RandomContainer(Pcg32& rng, int n) {
  PointCloud cloud;
  cloud.points.reserve(n);
  for (int q = 0; q < n; ++q) {
    const double x = rng.Uniform(-0.3, 0.3), y = rng.Uniform(-0.25, 0.25);
    double z = 0.02 * rng.Uniform();
    if (rng.Uniform() < 0.3) z = rng.Uniform(0.0, 0.12) * (std::fmod(std::abs(x) * 20.0, 1.0) < 0.2 ? 1.0 : 0.3);
    cloud.points.emplace_back(x, y, z);
  }
  return cloud;
}

}  // namespace

TEST_CASE("placement features: names and layout", "[learn][features]") {
  const auto& names = dishload::PlacementFeatureNames();
  CHECK(names.size() == 36);
  CHECK(names[0] == "frac_i0_j0_k0");
  CHECK(names[1 + 3 * 2 + 9 * 1] == "frac_i1_j2_k1");
  CHECK(names[26] == "frac_i2_j2_k2");
  CHECK(names[27] == "top_i0_j0");
  CHECK(names[35] == "top_i2_j2");
}

TEST_CASE("placement features: hand-made cloud, axis-aligned footprint", "[learn][features]") {
  FeatureConfig config;
  const PointCloud cloud = HandCloud(0.0, 0.0, 0.0);
  PlacementFeatureDetail detail;
  const PlacementFeatureVector f = ComputePlacementFeatures(cloud, HandCandidate(0.0, 0.0, 0.0), config, &detail);
  CHECK(detail.num_points_in_region == 5);
  CHECK(detail.p_low == 0.0);
  CHECK(detail.p_high == 0.9);
  RequireFeaturesNear(f, HandExpected(config), kTol);
  CHECK(f.head<27>().sum() == Approx(1.0).epsilon(1e-15));

  SECTION("sentinel convention for empty cells") {
    config.empty_cell = dishload::EmptyCellHeight::kSentinel;
    config.empty_height = -2.5;
    RequireFeaturesNear(ComputePlacementFeatures(cloud, HandCandidate(0.0, 0.0, 0.0), config), HandExpected(config),
                        kTol);
  }
  SECTION("same through the grid index, any cell size") {
    for (double cell : {0.0, 0.01, 0.07, 5.0}) {
      dishload::HorizontalGridIndexConfig ic;
      ic.cell_size = cell;
      const HorizontalGridIndex index = HorizontalGridIndex::Build(cloud, 2, ic);
      CAPTURE(cell);
      RequireFeaturesNear(ComputePlacementFeatures(index, HandCandidate(0.0, 0.0, 0.0), config), f, 0.0);
    }
  }
  SECTION("alpha 2: outer cells half as wide as B, ~B is |s| <= 0.2, |t| <= 0.4") {
    config.alpha = 2.0;
    // Now only (0,0,0), (0.2,0,0.4) [on the closed boundary s = 0.2], (0.05,...) is out (t = 0.5 > 0.4),
    // (-0.2,-0.4,0.5) on the corner (in), (0.29, ...) out.
    const PlacementFeatureVector g = ComputePlacementFeatures(cloud, HandCandidate(0.0, 0.0, 0.0), config, &detail);
    CHECK(detail.num_points_in_region == 3);
    CHECK(detail.p_high == 0.5);
    CHECK(g[1 + 3 * 1 + 9 * 0] == Approx(1.0 / 3));  // h 0
    CHECK(g[2 + 3 * 1 + 9 * 2] == Approx(1.0 / 3));  // h 0.4: 3*0.4/0.5 = 2.4 -> layer 2
    CHECK(g[0 + 3 * 0 + 9 * 2] == Approx(1.0 / 3));  // h 0.5: top -> layer 2
  }
}

TEST_CASE("placement features: footprint rotated by 90 and 45 degrees", "[learn][features]") {
  const FeatureConfig config;
  for (double deg : {90.0, 45.0, -30.0, 180.0}) {
    const double psi = deg * M_PI / 180.0;
    CAPTURE(deg);
    // The footprint of a 0.2 x 0.4 x 0.1 box turned by yaw psi: heading psi, half sizes unchanged.
    const Footprint fp = ComputeFootprintOfBox(Eigen::Vector3d(-0.1, -0.2, 0.0), Eigen::Vector3d(0.1, 0.2, 0.1),
                                               Yaw(psi), config);
    CHECK(fp.heading == Approx(std::atan2(std::sin(psi), std::cos(psi))).margin(1e-14));
    CHECK(fp.half_size.x() == Approx(0.1).epsilon(1e-12));
    CHECK(fp.half_size.y() == Approx(0.2).epsilon(1e-12));
    PlacementCandidate cand = HandCandidate(0.4, -0.7, psi);
    cand.footprint = fp;
    RequireFeaturesNear(ComputePlacementFeatures(HandCloud(0.4, -0.7, psi), cand, config), HandExpected(config),
                        1e-12);
  }
  SECTION("45 degrees: a corner point of the axis-aligned box is outside the turned box") {
    PointCloud cloud;
    cloud.points = {{0.25, 0.25, 0.0}, {0.0, 0.0, 0.0}};
    PlacementCandidate cand;
    cand.p_WX = Eigen::Vector3d(0, 0, 0);
    cand.footprint.half_size = Eigen::Vector2d(0.1, 0.1);
    PlacementFeatureDetail d;
    ComputePlacementFeatures(cloud, cand, config, &d);
    CHECK(d.num_points_in_region == 2);  // axis-aligned: (0.25, 0.25) is in cell (2,2)
    CHECK(d.counts[2 + 3 * 2] == 1);
    cand.footprint.heading = M_PI / 4;  // s = 0.354 > 0.3
    ComputePlacementFeatures(cloud, cand, config, &d);
    CHECK(d.num_points_in_region == 1);
  }
}

TEST_CASE("placement features: footprint of tilted orientations", "[learn][features]") {
  const FeatureConfig config;
  const Eigen::Vector3d lo(-0.1, -0.2, -0.3), hi(0.1, 0.2, 0.3);
  // Rotation about X by 90 degrees: local x stays the heading; the local z extent lies along world y.
  const Footprint a =
      ComputeFootprintOfBox(lo, hi, Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix());
  CHECK(a.heading == Approx(0.0).margin(1e-14));
  CHECK(a.half_size.x() == Approx(0.1));
  CHECK(a.half_size.y() == Approx(0.3));
  // Rotation about Y by 90 degrees: local x turns vertical, so the heading comes from local y (0,1) turned
  // by -90 degrees, i.e. 0; world x extent comes from local z.
  const Footprint b =
      ComputeFootprintOfBox(lo, hi, Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix());
  CHECK(b.heading == Approx(0.0).margin(1e-12));
  CHECK(b.half_size.x() == Approx(0.3));
  CHECK(b.half_size.y() == Approx(0.2));
  // Mesh vertices and AABB corners agree for a box.
  std::vector<Eigen::Vector3d> verts;
  for (int m = 0; m < 8; ++m) verts.emplace_back(m & 1 ? hi.x() : lo.x(), m & 2 ? hi.y() : lo.y(), m & 4 ? hi.z() : lo.z());
  const Eigen::Matrix3d R = Yaw(0.3) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Footprint c = ComputeFootprint(verts, R), d = ComputeFootprintOfBox(lo, hi, R);
  CHECK(c.heading == d.heading);
  CHECK(c.half_size == d.half_size);
  CHECK(c.heading == Approx(0.3).margin(1e-12));
  CHECK_THROWS_AS(ComputeFootprint({}, R), dishload::InvalidInput);
  CHECK_THROWS_AS(ComputeFootprint(verts, 2.0 * R), dishload::InvalidInput);
}

TEST_CASE("placement features: empty region and single point", "[learn][features]") {
  FeatureConfig config;
  config.empty_height = -0.75;
  PlacementCandidate cand = HandCandidate(0.0, 0.0, 0.0);
  SECTION("empty cloud and a cloud with no point in ~B") {
    for (const PointCloud& cloud : {PointCloud{}, HandCloud(5.0, 5.0, 0.0)}) {
      PlacementFeatureDetail d;
      const PlacementFeatureVector f = ComputePlacementFeatures(cloud, cand, config, &d);
      CHECK(d.num_points_in_region == 0);
      CHECK(f.head<27>().isZero(0.0));
      CHECK((f.tail<9>().array() == -0.75).all());
      const HorizontalGridIndex index = HorizontalGridIndex::Build(cloud);
      CHECK(ComputePlacementFeatures(index, cand, config) == f);
    }
  }
  SECTION("single point: p_low == p_high, the point is in layer 0") {
    PointCloud cloud;
    cloud.points = {{0.15, 0.0, 2.0}};  // cell (2,1)
    PlacementFeatureDetail d;
    const PlacementFeatureVector f = ComputePlacementFeatures(cloud, cand, config, &d);
    CHECK(d.p_low == 2.0);
    CHECK(d.p_high == 2.0);
    PlacementFeatureVector want = PlacementFeatureVector::Zero();
    want[2 + 3 * 1 + 9 * 0] = 1.0;
    want.tail<9>().setConstant(2.0 - 1.0);  // region_lowest: empty cells read p_low - x height
    RequireFeaturesNear(f, want, 0.0);
    config.empty_cell = dishload::EmptyCellHeight::kSentinel;
    want.tail<9>().setConstant(-0.75);
    want[27 + 2 + 3 * 1] = 1.0;
    RequireFeaturesNear(ComputePlacementFeatures(cloud, cand, config), want, 0.0);
  }
  SECTION("flat patch: every point in layer 0") {
    PointCloud cloud;
    for (int q = 0; q < 9; ++q) cloud.points.emplace_back(-0.2 + 0.2 * (q % 3), -0.4 + 0.4 * (q / 3), 0.5);
    PlacementFeatureDetail d;
    const PlacementFeatureVector f = ComputePlacementFeatures(cloud, cand, config, &d);
    for (int c = 0; c < 9; ++c) CHECK(f[c] == Approx(1.0 / 9));
    CHECK(f.segment<18>(9).isZero(0.0));
    CHECK((f.tail<9>().array() == -0.5).all());
  }
}

TEST_CASE("placement features: vertical axis Y (the paper's frame) equals Z up after relabelling",
          "[learn][features]") {
  // Z up (X, Y, Z) = (h1, h2, up); Y up (Z, X, Y) = (h1, h2, up): a Z-up point (a, b, c) is (b, c, a) with Y up.
  const PointCloud z_cloud = HandCloud(0.3, 0.1, 0.6);
  PointCloud y_cloud;
  for (const auto& p : z_cloud.points) y_cloud.points.emplace_back(p.y(), p.z(), p.x());
  PlacementCandidate zc = HandCandidate(0.3, 0.1, 0.6), yc = zc;
  yc.p_WX = Eigen::Vector3d(zc.p_WX.y(), zc.p_WX.z(), zc.p_WX.x());
  FeatureConfig yconf;
  yconf.vertical_axis = 1;
  RequireFeaturesNear(ComputePlacementFeatures(y_cloud, yc, yconf), HandExpected(FeatureConfig{}), 1e-12);
  const HorizontalGridIndex yindex = HorizontalGridIndex::Build(y_cloud, 1);
  RequireFeaturesNear(ComputePlacementFeatures(yindex, yc, yconf), HandExpected(FeatureConfig{}), 1e-12);
  CHECK_THROWS_AS(ComputePlacementFeatures(yindex, yc, FeatureConfig{}), dishload::InvalidInput);
  // Heading from a yaw about Y: local Z (h1) turned.
  const Footprint fp = ComputeFootprintOfBox(Eigen::Vector3d(-0.2, -0.1, -0.1), Eigen::Vector3d(0.2, 0.1, 0.1),
                                             Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                                             yconf);
  CHECK(fp.heading == Approx(0.5).margin(1e-12));
  CHECK(fp.half_size.x() == Approx(0.1));  // along local Z
  CHECK(fp.half_size.y() == Approx(0.2));  // along local X
}

TEST_CASE("placement features: invariance under horizontal translation and a common yaw", "[learn][features]") {
  Pcg32 rng(dishload::test::TestSeed(71));
  const PointCloud cloud = RandomContainer(rng, 3000);
  const FeatureConfig config;
  const Eigen::Vector3d box_lo(-0.06, -0.03, 0.0), box_hi(0.06, 0.03, 0.02);
  const int count = dishload::test::TestCount(200);
  int mismatches = 0;
  for (int c = 0; c < count; ++c) {
    const double yaw = rng.Uniform(-M_PI, M_PI);
    const Eigen::Matrix3d R_WO = Yaw(yaw) * Eigen::AngleAxisd(rng.Uniform(-0.3, 0.3), Eigen::Vector3d::UnitX());
    PlacementCandidate cand;
    cand.p_WX = Eigen::Vector3d(rng.Uniform(-0.2, 0.2), rng.Uniform(-0.15, 0.15), rng.Uniform(0.0, 0.15));
    cand.footprint = ComputeFootprintOfBox(box_lo, box_hi, R_WO);
    const PlacementFeatureVector f = ComputePlacementFeatures(cloud, cand, config);

    // Translate everything (horizontally and vertically).
    const Eigen::Vector3d t(rng.Uniform(-5, 5), rng.Uniform(-5, 5), rng.Uniform(-1, 1));
    PointCloud moved = cloud;
    for (auto& p : moved.points) p += t;
    PlacementCandidate cand_t = cand;
    cand_t.p_WX += t;
    const PlacementFeatureVector ft = ComputePlacementFeatures(moved, cand_t, config);

    // Rotate the cloud, the point and R together about the vertical axis through the origin.
    const Eigen::Matrix3d Rz = Yaw(rng.Uniform(-M_PI, M_PI));
    PointCloud turned = cloud;
    for (auto& p : turned.points) p = Rz * p;
    PlacementCandidate cand_r;
    cand_r.p_WX = Rz * cand.p_WX;
    cand_r.footprint = ComputeFootprintOfBox(box_lo, box_hi, Rz * R_WO);
    const PlacementFeatureVector fr = ComputePlacementFeatures(turned, cand_r, config);
    if ((ft - f).cwiseAbs().maxCoeff() > 1e-9 || (fr - f).cwiseAbs().maxCoeff() > 1e-9) {
      ++mismatches;
      UNSCOPED_INFO("candidate " << c << ": |dt| = " << (ft - f).cwiseAbs().maxCoeff()
                                 << ", |dr| = " << (fr - f).cwiseAbs().maxCoeff());
    }
  }
  CHECK(mismatches == 0);
}

TEST_CASE("placement features: grid index and batch equal brute force on 100k points", "[learn][features]") {
  Pcg32 rng(dishload::test::TestSeed(72));
  const PointCloud cloud = RandomContainer(rng, 100000);
  const FeatureConfig config;
  std::vector<PlacementCandidate> cands;
  for (int c = 0; c < 2000; ++c) {
    PlacementCandidate cand;
    cand.p_WX = Eigen::Vector3d(rng.Uniform(-0.35, 0.35), rng.Uniform(-0.3, 0.3), rng.Uniform(0.0, 0.15));
    cand.footprint = ComputeFootprintOfBox(Eigen::Vector3d(-0.05, -0.02, 0), Eigen::Vector3d(0.05, 0.02, 0.01),
                                           Yaw(rng.Uniform(-M_PI, M_PI)));
    cands.push_back(cand);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const HorizontalGridIndex index = HorizontalGridIndex::Build(cloud);
  const Eigen::MatrixXd batch = dishload::ComputePlacementFeaturesBatch(index, cands, config);
  const auto t1 = std::chrono::steady_clock::now();
  WARN("index build + 2000 candidates on 100k points: "
       << std::chrono::duration<double>(t1 - t0).count() << " s, cell " << index.cell_size() << " m");
  const Eigen::MatrixXd single = dishload::ComputePlacementFeaturesBatch(index, cands, config, 1);
  CHECK(batch == single);  // deterministic for any thread count
  for (int c = 0; c < 2000; c += 97) {
    CAPTURE(c);
    CHECK(batch.row(c).transpose() == ComputePlacementFeatures(cloud, cands[c], config));
  }
  CHECK(index.num_points() == 100000);
}

TEST_CASE("placement features: bad input", "[learn][features]") {
  const PointCloud cloud = HandCloud(0, 0, 0);
  PlacementCandidate cand = HandCandidate(0, 0, 0);
  FeatureConfig config;
  config.alpha = 1.0;
  CHECK_THROWS_AS(ComputePlacementFeatures(cloud, cand, config), dishload::InvalidInput);
  config = FeatureConfig{};
  config.vertical_axis = 3;
  CHECK_THROWS_AS(ComputePlacementFeatures(cloud, cand, config), dishload::InvalidInput);
  cand.footprint.half_size.x() = 0.0;
  CHECK_THROWS_AS(ComputePlacementFeatures(cloud, cand, FeatureConfig{}), dishload::InvalidInput);
  cand = HandCandidate(0, 0, 0);
  cand.p_WX.x() = std::nan("");
  CHECK_THROWS_AS(ComputePlacementFeatures(cloud, cand, FeatureConfig{}), dishload::InvalidInput);
  PointCloud bad = cloud;
  bad.points[3].z() = std::nan("");
  CHECK_THROWS_WITH(HorizontalGridIndex::Build(bad), Catch::Contains("point 3"));
  CHECK_THROWS_WITH(ComputePlacementFeatures(bad, HandCandidate(0, 0, 0)), Catch::Contains("point 3"));
}

TEST_CASE("placement features: grid index on degenerate clouds (a line, a single spot, far away)",
          "[learn][features]") {
  Pcg32 rng(dishload::test::TestSeed(73));
  const FeatureConfig config;
  std::vector<PointCloud> clouds(3);
  for (int q = 0; q < 500; ++q) {
    clouds[0].points.emplace_back(rng.Uniform(-1, 1), 0.0, rng.Uniform(0, 0.1));  // a line along X
    clouds[1].points.emplace_back(0.01, -0.02, rng.Uniform(0, 0.1));             // one horizontal spot
    clouds[2].points.emplace_back(1e6 + rng.Uniform(-0.2, 0.2), -3e5 + rng.Uniform(-0.2, 0.2), rng.Uniform(0, 0.1));
  }
  for (int c = 0; c < 3; ++c) {
    const HorizontalGridIndex index = HorizontalGridIndex::Build(clouds[c]);
    for (int k = 0; k < 50; ++k) {
      PlacementCandidate cand;
      const Eigen::Vector3d base = c == 2 ? Eigen::Vector3d(1e6, -3e5, 0) : Eigen::Vector3d::Zero();
      cand.p_WX = base + Eigen::Vector3d(rng.Uniform(-0.2, 0.2), rng.Uniform(-0.1, 0.1), 0.05);
      cand.footprint.heading = rng.Uniform(-M_PI, M_PI);
      cand.footprint.half_size = Eigen::Vector2d(rng.Uniform(0.01, 0.1), rng.Uniform(0.01, 0.1));
      CAPTURE(c, k);
      CHECK(ComputePlacementFeatures(index, cand, config) == ComputePlacementFeatures(clouds[c], cand, config));
    }
  }
}
