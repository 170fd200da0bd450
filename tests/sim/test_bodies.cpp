// Several dynamic bodies in one world, and the environment as a mesh: stacking, momentum exchange, rest.
#include <cmath>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/geometry/mesh_tree.h"
#include "dishload/geometry/primitives.h"
#include "dishload/sim/world.h"
#include "sim/sim_test_util.h"

using namespace dishload;

namespace {
BodyState At(const Eigen::Vector3d& p, const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) {
  BodyState s;
  s.p_WB = p;
  s.q_WB = q;
  return s;
}
}  // namespace

TEST_CASE("bodies: a box stacked on another box rests at the summed heights", "[sim][bodies]") {
  World world;
  world.SetEnvironment(test::PlaneTree(0.6, 0.004), {2400, 0.5, 0.0});
  const auto lower = RigidShape::Create(MakeBox({0.12, 0.10, 0.04}));
  const auto upper = RigidShape::Create(MakeBox({0.06, 0.05, 0.03}));
  const int a = world.AddBody(lower, {2400, 0.5, 0.0}, At({0.0, 0.0, 0.0205}));
  const int b = world.AddBody(upper, {2400, 0.5, 0.0}, At({0.01, -0.01, 0.04 + 0.015 + 0.003}));
  double max_penetration = 0.0;
  bool body_contact = false;
  while (world.time() < 1.5) {
    max_penetration = std::max(max_penetration, world.Step().max_penetration);
    for (const Contact& c : world.contacts()) body_contact |= c.body_b >= 0;
  }
  CHECK(body_contact);
  CHECK(world.state(a).p_WB.z() == Approx(0.02).margin(1e-3));
  CHECK(world.state(b).p_WB.z() == Approx(0.04 + 0.015).margin(1.5e-3));
  CHECK(world.kinetic_energy(a) + world.kinetic_energy(b) < 1e-6);
  CHECK(max_penetration < 2e-3);
}

TEST_CASE("bodies: a free collision conserves linear momentum", "[sim][bodies]") {
  // No gravity, no environment: two balls meet head on; body-body impulses are equal and opposite.
  SimConfig config;
  config.gravity.setZero();
  World world(config);
  const auto ball = RigidShape::Create(MakeSphere(0.02, 32, 16));
  BodyState s1 = At({-0.05, 0.0, 0.0}), s2 = At({0.05, 0.003, 0.0});
  s1.v_WB = {0.5, 0.0, 0.0};
  s2.v_WB = {-0.2, 0.0, 0.0};
  const int a = world.AddBody(ball, {2400, 0.3, 0.5}, s1);
  const int b = world.AddBody(ball, {7800, 0.3, 0.5}, s2);
  const Eigen::Vector3d p0 = world.mass(a) * world.state(a).v_WB + world.mass(b) * world.state(b).v_WB;
  const double e0 = world.total_kinetic_energy();
  bool touched = false;
  while (world.time() < 0.3) {
    world.Step();
    touched |= !world.contacts().empty();
  }
  REQUIRE(touched);
  const Eigen::Vector3d p1 = world.mass(a) * world.state(a).v_WB + world.mass(b) * world.state(b).v_WB;
  CHECK((p1 - p0).norm() < 1e-9 * (1.0 + p0.norm()));
  CHECK(world.total_kinetic_energy() <= e0 * (1 + 1e-9));
  // They bounced: the light ball now moves backwards.
  CHECK(world.state(a).v_WB.x() < 0.0);
}

TEST_CASE("bodies: a box comes to rest on an environment given as a mesh", "[sim][bodies]") {
  World world;
  TriangleMesh ground = MakeBox({0.6, 0.6, 0.02});
  ground.Transform(Eigen::Matrix3d::Identity(), {0.0, 0.0, -0.01});  // top face at z = 0
  world.SetEnvironment(std::make_shared<const MeshTree>(MeshTree::Build(ground)), {2400, 0.5, 0.0});
  const auto box = RigidShape::Create(MakeBox({0.08, 0.06, 0.04}));
  const int b = world.AddBody(box, {2400, 0.5, 0.0}, At({0.0, 0.0, 0.03}));
  while (world.time() < 1.0) world.Step();
  CHECK(world.state(b).p_WB.z() == Approx(0.02).margin(1.5e-3));
  CHECK(world.kinetic_energy(b) < 1e-6);
}
