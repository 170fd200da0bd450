// The placement validator on the bundled dishwashers and on synthetic wire scenes: stable where a person
// would put a plate, unstable where it would fall, and no tunnelling through thin tines.
#include <cmath>
#include <limits>
#include <string>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/assets/dishwasher.h"
#include "dishload/assets/kitchen.h"
#include "dishload/core/error.h"
#include "dishload/geometry/cloud_io.h"
#include "dishload/geometry/cloud_ops.h"
#include "dishload/geometry/mesh_io.h"
#include "dishload/geometry/primitives.h"
#include "dishload/sim/placement.h"
#include "sim/sim_test_util.h"

using namespace dishload;

namespace {

struct Dw1 {
  Rack rack = MakeDishwasher1().racks[0];
  std::shared_ptr<const StaticCloud> cloud =
      StaticCloud::Create(LoadPointCloud(test::SourcePath("assets/dishwashers/dw1/lower_cloud.pcd")));
  PlacementObject plate{RigidShape::Create(LoadMesh(test::SourcePath("assets/objects/dinner_plate.obj"))),
                        {2400, 0.4, 0.0}};
  PlacementValidator validator{cloud, {2400, 0.4, 0.0}};
};

Dw1& Scene() {
  static Dw1 scene;
  return scene;
}

// Standing plate orientation for a row along +y: the class placing rotation R_PO composed with R_WP, whose
// x axis runs along the row, leaning `lean` about the horizontal axis across the row (as a hand never puts
// a plate down exactly upright; an exactly upright plate on a symmetric support is an unstable equilibrium
// that a deterministic simulation would keep).
Eigen::Matrix3d StandingInRow(const TineRow& row, double lean = 3.0 * M_PI / 180.0) {
  Eigen::Matrix3d R_WP;
  R_WP.col(0) = row.direction;
  R_WP.col(1) = Eigen::Vector3d::UnitZ().cross(row.direction);
  R_WP.col(2) = Eigen::Vector3d::UnitZ();
  return Eigen::AngleAxisd(lean, R_WP.col(1)).toRotationMatrix() * R_WP *
         CalcPlacingRotation(ItemClass::kPlate).toRotationMatrix();
}

}  // namespace

TEST_CASE("placement: a dinner plate standing between two tine rows of dishwasher 1 is stable",
          "[sim][placement]") {
  Dw1& s = Scene();
  const TineRow& outer = s.rack.rows[0];  // left_outer, x = -0.185
  const TineRow& inner = s.rack.rows[1];  // left_inner, x = -0.085
  REQUIRE(outer.direction.isApprox(Eigen::Vector3d::UnitY()));
  for (int slot : {2, 5}) {
    CAPTURE(slot);
    // Midway between the two rows, between tines slot and slot + 1, on the floor grid.
    const Eigen::Vector3d mid = 0.25 * (outer.CalcFoot(slot) + outer.CalcFoot(slot + 1) + inner.CalcFoot(slot) +
                                        inner.CalcFoot(slot + 1));
    const Eigen::Vector3d p(mid.x(), mid.y(), s.rack.floor_top_z);
    const PlacementResult r = s.validator.Validate(s.plate, p, StandingInRow(outer));
    CAPTURE(ToString(r.reason), r.deviation, r.rotation_angle, r.translation, r.sim_time);
    CHECK(r.valid);
    CHECK(r.max_penetration < 2e-3);
  }
}

TEST_CASE("placement: a plate standing in the open aisle, parallel to the rows, falls over", "[sim][placement]") {
  Dw1& s = Scene();
  const TineRow& inner = s.rack.rows[1];
  // x = 0 lies 8.5 cm from either inner row. Turned a quarter turn (its face towards the rows), a standing
  // plate has nothing within reach to lean on until it has fallen some 40 degrees onto the tine tips.
  // (Face across the aisle instead, it would span it and lean on the tines of both inner rows, which is a
  // fair placement: that is why the test turns it.)
  const Eigen::Vector3d foot = 0.5 * (inner.CalcFoot(4) + inner.CalcFoot(5));
  const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix() * StandingInRow(inner);
  const PlacementResult r = s.validator.Validate(s.plate, {0.0, foot.y(), s.rack.floor_top_z}, R);
  CAPTURE(ToString(r.reason), r.deviation, r.rotation_angle);
  CHECK_FALSE(r.valid);
  CHECK(r.rotation_angle > 30.0 * M_PI / 180.0);
}

TEST_CASE("placement: a plate lying across one row of tine tips tips off", "[sim][placement]") {
  Dw1& s = Scene();
  const TineRow& row = s.rack.rows[1];
  const Eigen::Vector3d tip = row.CalcFoot(5) + row.length * row.CalcTineAxis();
  // Flat on the tips of the left inner row and, at its rim, of the left outer row 10 cm away, centred 2 cm
  // beyond the inner row towards the open middle: its weight lies outside the tips that carry it.
  const PlacementResult r = s.validator.Validate(s.plate, tip + Eigen::Vector3d(0.02, 0.0, 0.0),
                                                 Eigen::Matrix3d::Identity());
  CAPTURE(ToString(r.reason), r.deviation, r.rotation_angle, r.translation);
  CHECK_FALSE(r.valid);
}

TEST_CASE("placement: a plate dropped 5 cm flat onto 4 mm tines does not tunnel through", "[sim][placement]") {
  // A 10 x 10 array of vertical 4 mm tines, 12 cm tall, 3 cm apart; the plate falls flat from 5 cm above
  // their tips at the default time step and must end on the tips, not among or below them.
  TriangleMesh tines;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      const Eigen::Vector3d foot(-0.135 + 0.03 * i, -0.135 + 0.03 * j, 0.0);
      tines.Append(MakeCylinderBetween(foot, foot + Eigen::Vector3d(0, 0, 0.12), 0.002, 12));
    }
  SurfaceSamplingConfig sampling;
  sampling.points_per_m2 = 4e5;
  const auto cloud = StaticCloud::Create(SampleMeshSurface(tines, sampling));
  const auto plate = RigidShape::Create(LoadMesh(test::SourcePath("assets/objects/dinner_plate.obj")));
  World world;
  world.SetEnvironment(cloud, {2400, 0.4, 0.0});
  Eigen::Isometry3d X_WM = Eigen::Isometry3d::Identity();
  X_WM.translation() = Eigen::Vector3d(0.0, 0.0, 0.12 + 0.05);
  const int b = world.AddBody(plate, {2400, 0.4, 0.0}, BodyState::FromMeshPose(X_WM, plate->p_MBcm()));
  double lowest = 1.0;
  while (world.time() < 0.6) {
    world.Step();
    lowest = std::min(lowest, world.X_WM(b).translation().z());
  }
  // The plate's lowest point (the foot ring, at z = 0 in its frame) never sinks more than 2 mm below the tips.
  CHECK(lowest > 0.12 - 2e-3);
  CHECK(world.kinetic_energy(b) < 1e-4);
}

TEST_CASE("placement: the paper's four orientations about the vertical", "[sim][placement]") {
  const Eigen::Matrix3d R_base = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const auto R = DefaultOrientations(R_base);
  REQUIRE(R.size() == 4);
  for (int k = 0; k < 4; ++k) {
    // Each is R_base followed by a yaw of 45 k degrees: R R_base^T is that yaw about z.
    const Eigen::AngleAxisd yaw(R[k] * R_base.transpose());
    CHECK(std::abs(yaw.angle() - k * M_PI / 4) < 1e-12);
    if (k > 0) CHECK(std::abs(std::abs(yaw.axis().z()) - 1.0) < 1e-12);
  }
}

TEST_CASE("placement: the deviation norm sits on 1 at the documented tolerances", "[sim][placement]") {
  // With the object held in place by a large flat plane, the only motion is the drop by the clearance;
  // check D against its definition from the reported rotation and translation.
  const auto cloud = test::PlaneTree(0.6, 0.004);
  ValidatorConfig vc;
  const PlacementValidator validator(cloud, {2400, 0.5, 0.0}, {}, vc);
  const PlacementObject box{RigidShape::Create(MakeBox({0.1, 0.08, 0.04})), {2400, 0.5, 0.0}};
  const PlacementResult r = validator.Validate(box, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  REQUIRE(r.valid);
  CHECK(r.translation == Approx(vc.clearance).margin(5e-4));
  const double rot = 2 * std::sqrt(2.0) * std::sin(r.rotation_angle / 2) / (2 * std::sqrt(2.0) * std::sin(vc.rotation_tolerance / 2));
  CHECK(r.deviation == Approx(std::hypot(rot, r.translation / vc.translation_tolerance)).epsilon(1e-9));
  // The start pose puts the lowest point `clearance` above the placing point.
  CHECK(r.X_WM_start.translation().z() == Approx(0.02 + vc.clearance).epsilon(1e-12));
}

TEST_CASE("placement: bad input is refused with InvalidInput", "[sim][placement]") {
  const auto cloud = test::PlaneTree(0.3, 0.01);
  const PlacementObject box{RigidShape::Create(MakeBox({0.1, 0.08, 0.04})), {2400, 0.5, 0.0}};
  const PlacementValidator validator(cloud, {2400, 0.5, 0.0});
  CHECK_THROWS_AS(validator.Validate(box, {std::nan(""), 0, 0}, Eigen::Matrix3d::Identity()), InvalidInput);
  CHECK_THROWS_AS(validator.Validate(box, {0, 0, 0}, 2.0 * Eigen::Matrix3d::Identity()), InvalidInput);
  CHECK_THROWS_AS(validator.ValidateMany(box, {{0, 0, 0}}, {}), InvalidInput);
  CHECK_THROWS_AS(validator.StartPenetration(box, {std::nan(""), 0, 0}, Eigen::Matrix3d::Identity()), InvalidInput);
  CHECK_THROWS_AS(validator.IsBlocked(box, {0, std::nan(""), 0}, Eigen::Matrix3d::Identity()), InvalidInput);
  CHECK_THROWS_AS(validator.StartPenetration(box, {0, 0, 0}, 2.0 * Eigen::Matrix3d::Identity()), InvalidInput);
  Eigen::Matrix3d reflection = Eigen::Matrix3d::Identity();
  reflection(2, 2) = -1.0;
  CHECK_THROWS_AS(validator.IsBlocked(box, {0, 0, 0}, reflection), InvalidInput);
  CHECK_THROWS_AS(validator.IsBlocked(PlacementObject{}, {0, 0, 0}, Eigen::Matrix3d::Identity()), InvalidInput);
  ValidatorConfig bad;
  bad.max_time = -1.0;
  CHECK_THROWS_AS(PlacementValidator(cloud, {2400, 0.5, 0.0}, {}, bad), InvalidInput);
  bad = ValidatorConfig{};
  bad.up = Eigen::Vector3d(0, 0, 2);
  CHECK_THROWS_AS(PlacementValidator(cloud, {2400, 0.5, 0.0}, {}, bad), InvalidInput);
  CHECK_THROWS_AS(PlacementValidator(std::shared_ptr<const StaticCloud>(), {2400, 0.5, 0.0}), InvalidInput);
}

TEST_CASE("placement: IsBlocked agrees with Validate's kBlocked on random candidates in dishwasher 1",
          "[sim][placement]") {
  // Random cloud points of the rack (where training draws placing points) and random orientations: the
  // paper's four of the standing plate, and uniformly random rotations. Every one is checked both ways.
  Dw1& s = Scene();
  Pcg32 rng(test::TestSeed() + 29);
  const int n = test::TestCount(300);
  const auto R4 = DefaultOrientations(StandingInRow(s.rack.rows[0], 0.0));
  const auto& cloud_points = s.cloud->cloud().points;
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Matrix3d> orientations;
  for (int i = 0; i < n; ++i) {
    points.push_back(cloud_points[rng.Below(static_cast<std::uint32_t>(cloud_points.size()))]);
    if (i % 2 == 0) {
      orientations.push_back(R4[rng.Below(4)]);
    } else {
      const double w = rng.Normal(), x = rng.Normal(), y = rng.Normal(), z = rng.Normal();
      orientations.push_back(Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix());
    }
  }
  const auto results = s.validator.ValidateMany(s.plate, points, orientations, 2);
  int blocked = 0;
  for (int i = 0; i < n; ++i) {
    CAPTURE(i, points[i].transpose(), ToString(results[i].reason));
    const double pen = s.validator.StartPenetration(s.plate, points[i], orientations[i]);
    const bool is_blocked = s.validator.IsBlocked(s.plate, points[i], orientations[i]);
    REQUIRE(is_blocked == (results[i].reason == PlacementReason::kBlocked));
    CHECK(is_blocked == (pen > s.validator.config().max_start_penetration));
    CHECK(pen >= 0.0);
    if (is_blocked) {
      // Validate stopped after its first step: its largest penetration is that step's, the same number.
      CHECK(results[i].steps == 1);
      CHECK(pen == results[i].max_penetration);
      ++blocked;
    } else {
      CHECK(pen <= results[i].max_penetration);  // the run's maximum includes the first step
    }
  }
  INFO(blocked << " of " << n << " blocked");
  CHECK(blocked >= n / 10);       // both outcomes occur (235 of 300 blocked at the default seed)
  CHECK(n - blocked >= n / 20);
}

TEST_CASE("placement: results do not depend on the thread count", "[sim][placement]") {
  Dw1& s = Scene();
  Pcg32 rng(test::TestSeed());
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Matrix3d> orientations;
  const auto R = DefaultOrientations(StandingInRow(s.rack.rows[0]));
  for (int i = 0; i < 4; ++i) {
    points.emplace_back(rng.Uniform(-0.2, 0.2), rng.Uniform(-0.2, 0.2), s.rack.floor_top_z);
    orientations.push_back(R[rng.Below(4)]);
  }
  const auto one = s.validator.ValidateMany(s.plate, points, orientations, 1);
  const auto two = s.validator.ValidateMany(s.plate, points, orientations, 2);
  for (size_t i = 0; i < points.size(); ++i) {
    CHECK(one[i].valid == two[i].valid);
    CHECK(one[i].steps == two[i].steps);
    CHECK(one[i].X_WM_final.matrix() == two[i].X_WM_final.matrix());
  }
}

TEST_CASE("placement: a cereal bowl standing on its rim against dishwasher 2's bowl pegs is stable",
          "[sim][placement]") {
  const Rack upper = MakeDishwasher2().racks.at(1);
  REQUIRE(upper.name == "upper");
  const TineRow& bowls = upper.rows.at(3);
  REQUIRE(bowls.name == "bowls");
  const auto cloud = StaticCloud::Create(LoadPointCloud(test::SourcePath("assets/dishwashers/dw2/upper_cloud.pcd")));
  const PlacementValidator validator(cloud, {2400, 0.4, 0.0});
  const PlacementObject bowl{RigidShape::Create(LoadMesh(test::SourcePath("assets/objects/cereal_bowl.obj"))),
                             {2400, 0.4, 0.0}};
  // As bowls go into an upper rack: on edge between two pegs of the row (which lean 25 degrees towards +x),
  // mouth towards the middle of the rack (-x), its back against the pegs. Mouth down over a peg instead,
  // the 15 cm bowl cuts into the neighbouring pegs' tips: that start pose is blocked.
  const Eigen::Vector3d between = 0.5 * (bowls.CalcFoot(3) + bowls.CalcFoot(4));
  const Eigen::Matrix3d on_edge = Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const PlacementResult r = validator.Validate(bowl, {0.16, between.y(), upper.floor_top_z}, on_edge);
  CAPTURE(ToString(r.reason), r.deviation, r.rotation_angle, r.translation);
  CHECK(r.valid);
  const Eigen::Vector3d peg = bowls.CalcFoot(4);
  const PlacementResult down = validator.Validate(bowl, {peg.x(), peg.y(), upper.floor_top_z},
                                                  CalcPlacingRotation(ItemClass::kBowl).toRotationMatrix());
  CHECK(down.reason == PlacementReason::kBlocked);
}

TEST_CASE("placement: random drops of the plate in dishwasher 1 almost always reach a verdict before the time cap",
          "[sim][placement]") {
  // A jittering contact set keeps a resting body moving faster than the rest threshold, and the drop then
  // ends by the time cap (still labelled invalid, but at the cost of the whole cap). With 12 contacts per
  // pair that was 4 of 15 simulated drops; with 32 it is rare: at most 1 in 20 of the simulated drops here,
  // over any seed tried (0 of 15 at the default seed, 1 of 16 at seed 5).
  Dw1& s = Scene();
  Pcg32 rng(test::TestSeed() + 17);
  const int n = test::TestCount(48);
  const auto R = DefaultOrientations(StandingInRow(s.rack.rows[0], 0.0));
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Matrix3d> orientations;
  for (int i = 0; i < n; ++i) {
    points.emplace_back(rng.Uniform(-0.2, 0.2), rng.Uniform(-0.2, 0.2), s.rack.floor_top_z);
    orientations.push_back(R[i % 4]);
  }
  const auto results = s.validator.ValidateMany(s.plate, points, orientations);
  int timeouts = 0, simulated = 0;
  for (size_t i = 0; i < results.size(); ++i) {
    simulated += results[i].reason != PlacementReason::kBlocked;
    if (results[i].reason == PlacementReason::kTimeout) {
      ++timeouts;
      CHECK_FALSE(results[i].valid);
      UNSCOPED_INFO("candidate " << i << " at " << points[i].transpose() << " timed out, deviation "
                                 << results[i].deviation);
    }
  }
  CHECK(20 * timeouts <= std::max(simulated, 20));
  CHECK(simulated > 0);
}

TEST_CASE("placement: a box resting over the container's edge is kOutside only when containment is on",
          "[sim][placement]") {
  // A 20 cm square floor of points; a 10 cm box released so that it overhangs the +x edge by 2 cm (its
  // centre of mass stays over the floor, so it rests where it was put).
  const auto floor = StaticCloud::Create(test::PlaneCloud(0.2, 0.004));
  const PlacementObject box{RigidShape::Create(MakeBox(Eigen::Vector3d(0.1, 0.1, 0.04))), {1000, 0.5, 0.0}};
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  for (const double margin : {std::numeric_limits<double>::infinity(), 0.0, 0.01, 0.03}) {
    ValidatorConfig config;
    config.containment_margin = margin;
    const PlacementValidator v(floor, {1000, 0.5, 0.0}, {}, config);
    CAPTURE(margin);
    const PlacementResult inside = v.Validate(box, Eigen::Vector3d(0.0, 0.0, 0.0), I);
    CHECK(inside.reason == PlacementReason::kStable);
    CHECK(inside.valid);
    const PlacementResult over = v.Validate(box, Eigen::Vector3d(0.07, 0.0, 0.0), I);
    CHECK(over.deviation < 1.0);
    // Overhang 2 cm beyond the outermost points (x = 0.1): outside for margins below it.
    const bool outside = margin < 0.02;
    CHECK(over.reason == (outside ? PlacementReason::kOutside : PlacementReason::kStable));
    CHECK(over.valid == !outside);
    CHECK(std::string(ToString(over.reason)) == (outside ? "outside" : "stable"));
  }
  ValidatorConfig bad;
  bad.containment_margin = -0.01;
  CHECK_THROWS_AS(PlacementValidator(floor, {1000, 0.5, 0.0}, {}, bad), InvalidInput);
}
