// Free-space consistency (free_space.h) against analytic scenes: a sensor looking down at a floor sees
// through every point in front of the floor and through none behind it or within the margin; points
// outside the image are not observable; level-set surface samples lie on the surface of a sphere; a cube
// moved into observed free space is charged, at its true pose or pushed into the floor it is not; bad input.
#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/geometry/level_set.h"
#include "dishload/geometry/mesh_tree.h"
#include "dishload/geometry/primitives.h"
#include "dishload/perception/free_space.h"
#include "sensor/sensor_test_util.h"

using namespace dishload;

namespace {

RangeSensor NoiseFree(const std::string& preset) { return RangeSensor(RangeSensorPreset(preset).WithoutNoise()); }

}  // namespace

TEST_CASE("free space: points in front of a seen floor are seen through, behind it not", "[perception]") {
  for (const std::string& name : {std::string("swissranger"), std::string("laser_line")}) {
    CAPTURE(name);
    const RangeSensor sensor = NoiseFree(name);
    const RangeScan scan = sensor.Scan({test::MakeFloor()}, test::LookDown(1.0), 0, 2);
    REQUIRE(scan.num_valid > 0);
    const std::vector<FreeSpaceView> views{{sensor, scan}};
    FreeSpaceConfig config;
    config.margin = 0.01;
    Pcg32 rng(5, 1);
    std::vector<Eigen::Vector3d> in_front, behind, on_surface, outside;
    for (int i = 0; i < 500; ++i) {
      // Within a 0.2 m square under the sensor: well inside both fields of view.
      const double x = rng.Uniform(-0.1, 0.1), y = rng.Uniform(-0.1, 0.1);
      in_front.emplace_back(x, y, rng.Uniform(0.02, 0.5));   // between the floor and the sensor, in its view
      behind.emplace_back(x, y, rng.Uniform(-0.5, -0.02));   // under the floor's surface
      on_surface.emplace_back(x, y, rng.Uniform(-0.009, 0.009));
      outside.emplace_back(x + 50.0, y, 0.5);                 // outside the image
    }
    CHECK(CalcSeenThroughFraction(in_front, views, config) == 1.0);
    CHECK(CalcSeenThroughFraction(behind, views, config) == 0.0);
    CHECK(CalcSeenThroughFraction(on_surface, views, config) == 0.0);
    CHECK(CalcSeenThroughFraction(outside, views, config) == 0.0);
    // Mixed: the fraction counts observable points only.
    std::vector<Eigen::Vector3d> mixed(in_front.begin(), in_front.begin() + 100);
    mixed.insert(mixed.end(), behind.begin(), behind.begin() + 300);
    mixed.insert(mixed.end(), outside.begin(), outside.end());
    CHECK(CalcSeenThroughFraction(mixed, views, config) == Approx(0.25).epsilon(1e-12));
    // No views: nothing is observable.
    CHECK(CalcSeenThroughFraction(in_front, {}, config) == 0.0);
  }
}

TEST_CASE("free space: level-set surface samples lie on the surface", "[perception]") {
  const double r = 0.05;
  LevelSetConfig ls;
  ls.voxel_size = 0.002;
  ls.padding = 0.01;
  const LevelSetField psi = BuildLevelSet(MeshTree::Build(MakeSphere(r, 96, 48)), ls);
  const std::vector<Eigen::Vector3d> samples = CalcLevelSetSurfaceSamples(psi, 0.004);
  // A sphere of 5 cm has 0.0314 m^2 of surface: at one sample per 4 mm cube, some hundreds to thousands.
  CHECK(samples.size() > 500);
  CHECK(samples.size() < 6000);
  for (const Eigen::Vector3d& p : samples) {
    // The UV sphere's facets lie within 0.03 mm inside the sphere; the grid adds ~h^2 / r of error.
    CHECK(std::abs(p.norm() - r) < 0.0008);
  }
  CHECK_THROWS_AS(CalcLevelSetSurfaceSamples(psi, 0.0), InvalidInput);
}

TEST_CASE("free space: a fit pushed into seen free space is charged, the true pose is not", "[perception]") {
  // A 10 cm cube on the floor, seen from above at 45 degrees; its model is the same cube.
  const RangeSensor sensor = NoiseFree("swissranger");
  const double a = 0.1;
  const SceneMesh cube = test::MakeSceneMesh(MakeBox({a, a, a}), {0.0, 0.0, 0.5 * a});
  const Eigen::Vector3d target(0.0, 0.0, 0.5 * a);
  const Eigen::Isometry3d X_WS = CalcLookAtPose(target + Eigen::Vector3d(0.0, -0.5, 0.5), target);
  const RangeScan scan = sensor.Scan({test::MakeFloor(), cube}, X_WS, 0, 2);
  LevelSetConfig ls;
  ls.voxel_size = 0.002;
  ls.padding = 0.01;
  const LevelSetField psi = BuildLevelSet(MeshTree::Build(MakeBox({a, a, a})), ls);
  const std::vector<Eigen::Vector3d> samples_M = CalcLevelSetSurfaceSamples(psi, 0.004);
  const std::vector<FreeSpaceView> views{{sensor, scan}};
  const auto posed = [&](const Eigen::Vector3d& shift) {
    std::vector<Eigen::Vector3d> p_W;
    for (const Eigen::Vector3d& q : samples_M) p_W.push_back(q + target + shift);
    return p_W;
  };
  CHECK(CalcSeenThroughFraction(posed(Eigen::Vector3d::Zero()), views) < 0.01);
  // Shifted 5 cm toward the sensor: the cube would float in front of what the sensor saw.
  CHECK(CalcSeenThroughFraction(posed({0.0, -0.05, 0.0}), views) > 0.2);
  // Shifted 5 cm up: its top stands in space the sensor saw through above the real cube.
  CHECK(CalcSeenThroughFraction(posed({0.0, 0.0, 0.05}), views) > 0.05);
  // Shifted 5 cm down, into the floor: hidden, never seen through.
  CHECK(CalcSeenThroughFraction(posed({0.0, 0.0, -0.05}), views) < 0.01);
}

TEST_CASE("free space: bad input", "[perception]") {
  const RangeSensor sensor = NoiseFree("swissranger");
  const RangeScan scan = sensor.Scan({test::MakeFloor()}, test::LookDown(1.0), 0, 1);
  const std::vector<Eigen::Vector3d> p{Eigen::Vector3d(0.0, 0.0, 0.5)};
  RangeScan cropped = scan;
  cropped.width -= 1;
  CHECK_THROWS_AS(CalcSeenThroughFraction(p, {{sensor, cropped}}), InvalidInput);
  Eigen::Isometry3d nan_pose = scan.X_WS;
  nan_pose.translation().x() = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(CalcSeenThroughFraction(p, {{sensor, scan, nan_pose}}), InvalidInput);
  FreeSpaceConfig bad;
  bad.margin = -0.001;
  CHECK_THROWS_AS(CalcSeenThroughFraction(p, {{sensor, scan}}, bad), InvalidInput);
  bad = FreeSpaceConfig{};
  bad.window = -1;
  CHECK_THROWS_AS(CalcSeenThroughFraction(p, {{sensor, scan}}, bad), InvalidInput);
}
