// Inverse kinematics: FK-then-IK round trips from a different seed on random configurations of the 7-DOF,
// 5-DOF and UR5-like arms (errors checked independently with FK), limits, determinism, position-only
// targets, unreachable targets and bad input.
#include <chrono>
#include <cmath>
#include <iostream>

#include <catch2/catch.hpp>

#include "dishload/core/error.h"
#include "dishload/robot/ik.h"
#include "dishload/robot/kinematics.h"
#include "dishload/robot/urdf.h"
#include "robot/robot_test_util.h"

using namespace dishload;
using Catch::Matchers::Contains;

namespace {

struct RoundTripStats {
  int solved = 0, total = 0, limit_violations = 0, error_violations = 0, restarts = 0;
  double seconds = 0;
};

// The acceptance tolerances of the issue: 1e-4 m and 1e-3 rad.
constexpr double kPositionAccept = 1e-4, kAngleAccept = 1e-3;

RoundTripStats RoundTrip(const RobotModel& model, const std::string& link, int count, std::uint64_t seed,
                         const IkOptions& base_options) {
  Pcg32 rng(seed);
  RoundTripStats s;
  const Eigen::VectorXd lo = model.lower_limits(), hi = model.upper_limits();
  for (int k = 0; k < count; ++k) {
    const Eigen::VectorXd q_true = test::RandomConfiguration(model, &rng);
    const Eigen::VectorXd q_seed = test::RandomConfiguration(model, &rng);
    const Eigen::Isometry3d X_WT = CalcLinkPose(model, q_true, link, base_options.X_WB);
    IkOptions options = base_options;
    options.seed = seed + static_cast<std::uint64_t>(k) + 1;  // a different seed from the target's
    const auto t0 = std::chrono::steady_clock::now();
    const IkResult r = SolveIk(model, link, X_WT, q_seed, options);
    s.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++s.total;
    s.restarts += r.restarts;
    REQUIRE(r.q.size() == model.num_positions());
    for (int i = 0; i < r.q.size(); ++i)
      if (r.q[i] < lo[i] || r.q[i] > hi[i]) ++s.limit_violations;
    // Check the claimed errors independently.
    const Eigen::Isometry3d X_WA = CalcLinkPose(model, r.q, link, options.X_WB);
    const double ep = (X_WA.translation() - X_WT.translation()).norm();
    const double ea = Eigen::AngleAxisd(X_WA.linear().transpose() * X_WT.linear()).angle();
    if (std::abs(ep - r.position_error) > 1e-9 || std::abs(ea - r.angle_error) > 1e-6) ++s.error_violations;
    if (r.success) {
      const bool ok = ep <= kPositionAccept && (options.position_only || ea <= kAngleAccept);
      if (ok) ++s.solved; else ++s.error_violations;
    } else {
      UNSCOPED_INFO(model.name() << " case " << k << " failed: " << r.position_error << " m, " << r.angle_error
                                 << " rad after " << r.iterations << " iterations, " << r.restarts << " restarts");
    }
  }
  std::cout << "IK " << model.name() << " -> " << link << (base_options.position_only ? " (position only)" : "")
            << ": " << s.solved << "/" << s.total << " solved, " << 1e3 * s.seconds / s.total << " ms per solve, "
            << static_cast<double>(s.restarts) / s.total << " restarts per solve\n";
  return s;
}

}  // namespace

TEST_CASE("ik: 7-DOF round trips from a different seed recover the pose within limits", "[robot][ik]") {
  const RobotModel arm = LoadUrdfFile(test::Arm7Path());
  const int count = test::TestCount(200);
  const RoundTripStats s = RoundTrip(arm, "tool_frame", count, test::TestSeed(), IkOptions{});
  CHECK(s.limit_violations == 0);
  CHECK(s.error_violations == 0);
  CHECK(s.solved >= static_cast<int>(std::ceil(0.99 * count)));
}

TEST_CASE("ik: 5-DOF round trips (full pose and position only)", "[robot][ik]") {
  const RobotModel arm = LoadUrdfFile(test::Arm5Path());
  const int count = test::TestCount(150);
  const RoundTripStats s = RoundTrip(arm, "tool_frame", count, test::TestSeed() + 5, IkOptions{});
  CHECK(s.limit_violations == 0);
  CHECK(s.error_violations == 0);
  CHECK(s.solved >= static_cast<int>(std::ceil(0.97 * count)));
  IkOptions position_only;
  position_only.position_only = true;
  const RoundTripStats p = RoundTrip(arm, "tool_frame", count, test::TestSeed() + 6, position_only);
  CHECK(p.limit_violations == 0);
  CHECK(p.error_violations == 0);
  CHECK(p.solved >= static_cast<int>(std::ceil(0.99 * count)));
}

TEST_CASE("ik: the third-party UR5-like arm, with a base pose and a tool point", "[robot][ik]") {
  const RobotModel ur = LoadUrdfFile(test::Ur5LikePath(), test::Ur5Options(false));
  IkOptions options;
  options.X_WB = Eigen::Translation3d(0.3, -0.2, 0.8) * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
  const RoundTripStats s = RoundTrip(ur, "tool0", test::TestCount(100), test::TestSeed() + 9, options);
  CHECK(s.limit_violations == 0);
  CHECK(s.error_violations == 0);
  CHECK(s.solved >= static_cast<int>(std::ceil(0.99 * test::TestCount(100))));

  // A tool point Q offset from the link: the point reaches the target position.
  options.p_LQ = Eigen::Vector3d(0, 0, 0.12);
  Pcg32 rng(test::TestSeed());
  const Eigen::VectorXd q_true = test::RandomConfiguration(ur, &rng);
  Eigen::Isometry3d X_WT = CalcLinkPose(ur, q_true, "tool0", options.X_WB);
  X_WT.translation() = X_WT * options.p_LQ;
  const IkResult r = SolveIk(ur, "tool0", X_WT, Eigen::VectorXd::Zero(6), options);
  REQUIRE(r.success);
  CHECK((CalcLinkPose(ur, r.q, "tool0", options.X_WB) * options.p_LQ - X_WT.translation()).norm() < kPositionAccept);
}

TEST_CASE("ik: deterministic for a given seed and joints off the chain keep their seed values", "[robot][ik]") {
  const RobotModel arm = LoadUrdfFile(test::Arm7Path());
  Pcg32 rng(test::TestSeed() + 3);
  for (int k = 0; k < 10; ++k) {
    const Eigen::Isometry3d X_WT = CalcLinkPose(arm, test::RandomConfiguration(arm, &rng), "tool_frame");
    Eigen::VectorXd seed = test::RandomConfiguration(arm, &rng);
    IkOptions options;
    options.seed = 42;
    options.max_iterations = 30;  // force some restarts to exercise the random stream
    const IkResult a = SolveIk(arm, "tool_frame", X_WT, seed, options);
    const IkResult b = SolveIk(arm, "tool_frame", X_WT, seed, options);
    CHECK(a.q == b.q);  // bitwise
    CHECK(a.iterations == b.iterations);
    CHECK(a.restarts == b.restarts);
    CHECK(a.q[7] == seed[7]);  // the gripper does not move tool_frame
  }
}

TEST_CASE("ik: unreachable targets fail cleanly within the limits and limits bind", "[robot][ik]") {
  const RobotModel arm = LoadUrdfFile(test::Arm7Path());
  IkOptions options;
  options.max_restarts = 3;
  const Eigen::Isometry3d far(Eigen::Translation3d(3.0, 0.0, 0.5));
  const IkResult r = SolveIk(arm, "tool_frame", far, arm.default_positions(), options);
  CHECK_FALSE(r.success);
  CHECK(r.restarts == 3);
  CHECK(r.position_error > 1.5);
  CHECK(((r.q - arm.lower_limits()).array() >= 0).all());
  CHECK(((arm.upper_limits() - r.q).array() >= 0).all());
  // The best it finds points the arm at the target: the tool is about a full reach away from the shoulder.
  const Eigen::Vector3d p = CalcLinkPose(arm, r.q, "tool_frame").translation();
  CHECK(p.x() > 0.8);

  // The planar chain with j2 limited to [-0.5, 0.5]: a full pose made with j2 = 1.0 needs j2 = +-1.0 (elbow
  // up or down), so IK fails, and the best it finds holds j2 at its limit.
  std::string xml = test::PlanarChainUrdf();
  const std::string j2_limits = "<limit lower=\"-3\" upper=\"3\" velocity=\"2\" effort=\"10\"/>\n  </joint>\n  <joint name=\"j3\"";
  REQUIRE(xml.find(j2_limits) != std::string::npos);
  xml.replace(xml.find(j2_limits), j2_limits.size(),
              "<limit lower=\"-0.5\" upper=\"0.5\" velocity=\"2\" effort=\"10\"/>\n  </joint>\n  <joint name=\"j3\"");
  const RobotModel chain = LoadUrdfString(xml);
  REQUIRE(chain.upper_limits()[2] == 0.5);
  Eigen::VectorXd q_true(4);
  q_true << 0.1, 0.3, 1.0, -0.4;
  const Eigen::Isometry3d X_WT = CalcLinkPose(chain, q_true, "tip");
  options.max_restarts = 10;
  const IkResult bound = SolveIk(chain, "tip", X_WT, Eigen::VectorXd::Zero(4), options);
  CHECK_FALSE(bound.success);
  CHECK(std::abs(bound.q[2]) == Approx(0.5));
  CHECK(((bound.q - chain.lower_limits()).array() >= 0).all());
  CHECK(((chain.upper_limits() - bound.q).array() >= 0).all());
  // Position only, the redundant chain reaches the same point within the limits.
  IkOptions position_only;
  position_only.position_only = true;
  const IkResult reached = SolveIk(chain, "tip", X_WT, Eigen::VectorXd::Zero(4), position_only);
  CHECK(reached.success);
  CHECK(std::abs(reached.q[2]) <= 0.5);
  // A seed outside the limits is clamped first.
  Eigen::VectorXd wild(4);
  wild << 5.0, -9.0, 9.0, 0.0;
  const IkResult clamped = SolveIk(chain, "tip", X_WT, wild, position_only);
  CHECK(clamped.success);
  CHECK(clamped.q[0] <= 0.4);
  CHECK(clamped.q[0] >= -0.2);
}

TEST_CASE("ik: on the redundant 7-DOF the null-space pull keeps joints nearer mid-range", "[robot][ik]") {
  const RobotModel arm = LoadUrdfFile(test::Arm7Path());
  const Eigen::VectorXd lo = arm.lower_limits(), hi = arm.upper_limits();
  const int count = test::TestCount(100);
  double deviation[2] = {0, 0};  // mean |q - mid| / half range over the six limited arm joints
  int solved[2] = {0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    Pcg32 rng(test::TestSeed() + 21);
    IkOptions options;
    options.null_space_gain = pass == 0 ? 0.0 : 0.2;
    for (int k = 0; k < count; ++k) {
      const Eigen::Isometry3d X_WT = CalcLinkPose(arm, test::RandomConfiguration(arm, &rng), "tool_frame");
      const Eigen::VectorXd seed = test::RandomConfiguration(arm, &rng);
      options.seed = static_cast<std::uint64_t>(k) + 1;
      const IkResult r = SolveIk(arm, "tool_frame", X_WT, seed, options);
      solved[pass] += r.success ? 1 : 0;
      for (int i = 0; i < 6; ++i)
        deviation[pass] += std::abs(r.q[i] - 0.5 * (lo[i] + hi[i])) / (0.5 * (hi[i] - lo[i])) / (6.0 * count);
    }
  }
  CAPTURE(deviation[0], deviation[1]);
  CHECK(solved[0] == count);
  CHECK(solved[1] == count);
  CHECK(deviation[1] < deviation[0] - 0.01);
}

TEST_CASE("ik: a finger link moved through mimic joints", "[robot][ik]") {
  // finger_2_distal_link hangs off gripper_joint through two mimics (1:1, then 0.5): the Jacobian's
  // mimic columns carry the solve.
  const RobotModel arm = LoadUrdfFile(test::Arm7Path());
  IkOptions position_only;
  position_only.position_only = true;
  const RoundTripStats s = RoundTrip(arm, "finger_2_distal_link", test::TestCount(50), test::TestSeed() + 11,
                                     position_only);
  CHECK(s.limit_violations == 0);
  CHECK(s.error_violations == 0);
  CHECK(s.solved >= static_cast<int>(std::ceil(0.98 * test::TestCount(50))));
}

TEST_CASE("ik: bad input is InvalidInput naming the link or option", "[robot][ik][errors]") {
  const RobotModel arm = LoadUrdfFile(test::Arm7Path());
  const Eigen::VectorXd q = arm.default_positions();
  const Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  CHECK_THAT(test::ThrownMessage<InvalidInput>([&] { SolveIk(arm, "no_such_link", X, q); }),
             Contains("dishload_arm7.urdf") && Contains("no_such_link"));
  CHECK_THAT(test::ThrownMessage<InvalidInput>([&] { SolveIk(arm, "tool_frame", X, Eigen::VectorXd::Zero(2)); }),
             Contains("2 entries"));
  Eigen::Isometry3d nan_target = X;
  nan_target.translation().x() = std::nan("");
  CHECK_THAT(test::ThrownMessage<InvalidInput>([&] { SolveIk(arm, "tool_frame", nan_target, q); }),
             Contains("tool_frame") && Contains("not finite"));
  IkOptions bad;
  bad.position_tolerance = 0;
  CHECK_THAT(test::ThrownMessage<InvalidInput>([&] { SolveIk(arm, "tool_frame", X, q, bad); }),
             Contains("tolerances"));
  // The root link cannot move: trivially solved when the target is its pose, else a clean failure.
  CHECK(SolveIk(arm, "base_link", X, q).success);
  CHECK_FALSE(SolveIk(arm, "base_link", Eigen::Isometry3d(Eigen::Translation3d(1, 0, 0)), q).success);
}
