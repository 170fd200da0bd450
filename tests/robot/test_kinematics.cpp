// Forward kinematics against hand-computed poses, invariance properties, and the geometric Jacobian against
// central finite differences of forward kinematics on seeded random configurations.
#include <cmath>

#include <catch2/catch.hpp>

#include "dishload/core/error.h"
#include "dishload/robot/kinematics.h"
#include "dishload/robot/urdf.h"
#include "robot/robot_test_util.h"

using namespace dishload;
using Catch::Matchers::Contains;

namespace {

// Round-off of a few compositions of unit-norm rotations: 100 eps.
constexpr double kEps = 100 * std::numeric_limits<double>::epsilon();

Eigen::Isometry3d RandomPose(Pcg32* rng) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = rng->Rotation().toRotationMatrix();
  X.translation() = rng->UniformInBox(Eigen::Vector3d::Constant(-2), Eigen::Vector3d::Constant(2));
  return X;
}

// Central differences of FK: column i = [log(R(q+h e_i) R(q-h e_i)^T); p(q+h e_i) - p(q-h e_i)] / 2h.
Eigen::MatrixXd FiniteDifferenceJacobian(const RobotModel& model, const Eigen::VectorXd& q, int link,
                                         const Eigen::Vector3d& p_LQ, const Eigen::Isometry3d& X_WB, double h) {
  Eigen::MatrixXd J(6, model.num_positions());
  for (int i = 0; i < model.num_positions(); ++i) {
    Eigen::VectorXd qp = q, qm = q;
    qp[i] += h;
    qm[i] -= h;
    const Eigen::Isometry3d Xp = CalcLinkPose(model, qp, link, X_WB), Xm = CalcLinkPose(model, qm, link, X_WB);
    J.block<3, 1>(0, i) = RotationLog(Xp.linear() * Xm.linear().transpose()) / (2 * h);
    J.block<3, 1>(3, i) = (Xp * p_LQ - Xm * p_LQ) / (2 * h);
  }
  return J;
}

}  // namespace

TEST_CASE("kinematics: planar chain against hand-computed poses", "[robot][kinematics]") {
  const RobotModel chain = LoadUrdfString(test::PlanarChainUrdf());
  REQUIRE(chain.num_positions() == 4);
  REQUIRE(chain.position_names() == std::vector<std::string>{"slide", "j1", "j2", "j3"});
  struct Case {
    const char* name;
    double s, t1, t2, t3;
  };
  const Case cases[] = {{"zero", 0, 0, 0, 0},
                        {"elbow up", 0.1, M_PI / 2, -M_PI / 2, 0},
                        {"folded", -0.2, 0.3, 2.5, -2.9},
                        {"continuous past pi", 0.4, -1.0, 0.5, 4.0},
                        {"all negative", -0.05, -2.9, -0.7, -1.3}};
  const double L1 = 0.5, L2 = 0.3, L3 = 0.2;
  for (const Case& c : cases) {
    CAPTURE(c.name);
    Eigen::VectorXd q(4);
    q << c.s, c.t1, c.t2, c.t3;
    const double a1 = c.t1, a2 = c.t1 + c.t2, a3 = c.t1 + c.t2 + c.t3;
    const Eigen::Vector3d p_tip(L1 * std::cos(a1) + L2 * std::cos(a2) + L3 * std::cos(a3),
                                L1 * std::sin(a1) + L2 * std::sin(a2) + L3 * std::sin(a3), 0.1 + c.s);
    const Eigen::Isometry3d X_WT = CalcLinkPose(chain, q, "tip");
    CHECK((X_WT.translation() - p_tip).norm() < kEps);
    const Eigen::Matrix3d R_expected = Eigen::AngleAxisd(a3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    CHECK((X_WT.linear() - R_expected).norm() < kEps);
    // Intermediate frames: l2 sits at the end of link 1, rotated by t1 + t2.
    const Eigen::Isometry3d X_W2 = CalcLinkPose(chain, q, "l2");
    CHECK((X_W2.translation() - Eigen::Vector3d(L1 * std::cos(a1), L1 * std::sin(a1), 0.1 + c.s)).norm() < kEps);
    CHECK((X_W2.linear() - Eigen::AngleAxisd(a2, Eigen::Vector3d::UnitZ()).toRotationMatrix()).norm() < kEps);
    // The prismatic joint moves the carriage along z only.
    CHECK((CalcLinkPose(chain, q, "carriage").translation() - Eigen::Vector3d(0, 0, 0.1 + c.s)).norm() < kEps);
    // Hand-computed planar Jacobian of the tip: d(x, y)/d(t1, t2, t3), dz/ds = 1, w_z = 1 per revolute joint.
    const Eigen::MatrixXd J = CalcJacobian(chain, q, "tip");
    Eigen::MatrixXd J_expected = Eigen::MatrixXd::Zero(6, 4);
    J_expected(5, 0) = 1;
    J_expected.block(2, 1, 1, 3).setOnes();
    J_expected(3, 1) = -p_tip.y();
    J_expected(4, 1) = p_tip.x();
    J_expected(3, 2) = -(L2 * std::sin(a2) + L3 * std::sin(a3));
    J_expected(4, 2) = L2 * std::cos(a2) + L3 * std::cos(a3);
    J_expected(3, 3) = -L3 * std::sin(a3);
    J_expected(4, 3) = L3 * std::cos(a3);
    CHECK((J - J_expected).norm() < kEps);
  }
}

TEST_CASE("kinematics: FK invariances (base pose, all-links vs one link, rotations, continuous 2 pi)",
          "[robot][kinematics]") {
  const RobotModel arm = LoadUrdfFile(test::Arm7Path());
  const RobotModel ur = LoadUrdfFile(test::Ur5LikePath(), test::Ur5Options(false));
  Pcg32 rng(test::TestSeed());
  const int count = test::TestCount(50);
  int violations = 0;
  for (const RobotModel* model : {&arm, &ur}) {
    for (int k = 0; k < count; ++k) {
      const Eigen::VectorXd q = test::RandomConfiguration(*model, &rng);
      const Eigen::Isometry3d X_WB = RandomPose(&rng);
      const std::vector<Eigen::Isometry3d> X_BL = CalcLinkPoses(*model, q);
      const std::vector<Eigen::Isometry3d> X_WL = CalcLinkPoses(*model, q, X_WB);
      for (int l = 0; l < model->num_links(); ++l) {
        const auto ls = static_cast<std::size_t>(l);
        // A base pose moves every link rigidly.
        if (!(X_WL[ls].matrix() - (X_WB * X_BL[ls]).matrix()).isZero(1e-12)) ++violations;
        // The one-link walk agrees with the all-links pass.
        if (!(CalcLinkPose(*model, q, l, X_WB).matrix() - X_WL[ls].matrix()).isZero(1e-12)) ++violations;
        // Right-handed orthonormal frames.
        const Eigen::Matrix3d& R = X_WL[ls].linear();
        if (!(R.transpose() * R - Eigen::Matrix3d::Identity()).isZero(1e-12) || std::abs(R.determinant() - 1) > 1e-12)
          ++violations;
      }
      // Distances between link origins do not depend on the base pose.
      const auto a = static_cast<std::size_t>(rng.Below(static_cast<std::uint32_t>(model->num_links())));
      const auto b = static_cast<std::size_t>(rng.Below(static_cast<std::uint32_t>(model->num_links())));
      if (std::abs((X_WL[a].translation() - X_WL[b].translation()).norm() -
                   (X_BL[a].translation() - X_BL[b].translation()).norm()) > 1e-12)
        ++violations;
    }
  }
  CHECK(violations == 0);
  // A continuous joint is periodic.
  Eigen::VectorXd q = test::RandomConfiguration(arm, &rng);
  const Eigen::Isometry3d X0 = CalcLinkPose(arm, q, "tool_frame");
  q[6] += 2 * M_PI;
  CHECK(CalcLinkPose(arm, q, "tool_frame").isApprox(X0, 1e-12));
}

TEST_CASE("kinematics: Jacobian matches central finite differences on random configurations",
          "[robot][kinematics]") {
  const RobotModel arm7 = LoadUrdfFile(test::Arm7Path());
  const RobotModel arm5 = LoadUrdfFile(test::Arm5Path());
  const RobotModel ur = LoadUrdfFile(test::Ur5LikePath(), test::Ur5Options(false));
  const RobotModel chain = LoadUrdfString(test::PlanarChainUrdf());
  Pcg32 rng(test::TestSeed(), 7);
  const int count = test::TestCount(40);
  // h = 1e-6 gives truncation ~h^2 |d3 FK| ~ 1e-12 and round-off ~eps/h ~ 1e-10 relative to O(1) poses.
  const double h = 1e-6, tolerance = 1e-7;
  struct Target {
    const RobotModel* model;
    const char* link;
  };
  const Target targets[] = {{&arm7, "tool_frame"},       {&arm7, "finger_2_distal_link"},
                            {&arm7, "camera_depth_optical_frame"}, {&arm5, "tool_frame"},
                            {&arm5, "right_finger_link"}, {&ur, "tool0"},
                            {&ur, "forearm_link"},        {&chain, "tip"}};
  int checked = 0, violations = 0;
  double worst = 0;
  for (const Target& t : targets) {
    const int link = t.model->GetLinkIndex(t.link);
    for (int k = 0; k < count; ++k) {
      const Eigen::VectorXd q = test::RandomConfiguration(*t.model, &rng);
      const Eigen::Vector3d p_LQ = rng.UniformInBox(Eigen::Vector3d::Constant(-0.2), Eigen::Vector3d::Constant(0.2));
      const Eigen::Isometry3d X_WB = RandomPose(&rng);
      const Eigen::MatrixXd J = CalcJacobian(*t.model, q, link, p_LQ, X_WB);
      const Eigen::MatrixXd J_fd = FiniteDifferenceJacobian(*t.model, q, link, p_LQ, X_WB, h);
      const double err = (J - J_fd).cwiseAbs().maxCoeff();
      worst = std::max(worst, err);
      ++checked;
      if (err > tolerance) {
        ++violations;
        UNSCOPED_INFO(t.link << " case " << k << ": |J - J_fd|_max = " << err);
      }
    }
  }
  CAPTURE(worst);
  CHECK(checked == 8 * count);
  CHECK(violations == 0);
}

TEST_CASE("kinematics: mimic joints follow multiplier and offset", "[robot][kinematics]") {
  const RobotModel arm = LoadUrdfFile(test::Arm7Path());
  Eigen::VectorXd q = arm.default_positions();
  for (double g : {0.0, 0.4, 1.1}) {
    CAPTURE(g);
    q[7] = g;
    for (const char* name : {"finger_2_proximal_joint", "finger_3_proximal_joint"})
      CHECK(arm.JointValue(arm.GetJointIndex(name), q) == g);
    for (const char* name : {"finger_1_distal_joint", "finger_2_distal_joint", "finger_3_distal_joint"})
      CHECK(arm.JointValue(arm.GetJointIndex(name), q) == 0.5 * g);
    // The three fingers stay symmetric: their tips are 120 degrees apart about the tool axis.
    const Eigen::Isometry3d X_WG = CalcLinkPose(arm, q, "gripper_base_link");
    const Eigen::Vector3d p1 = X_WG.inverse() * CalcLinkPose(arm, q, "finger_1_distal_link").translation();
    const Eigen::Vector3d p2 = X_WG.inverse() * CalcLinkPose(arm, q, "finger_2_distal_link").translation();
    CHECK((Eigen::AngleAxisd(2 * M_PI / 3, Eigen::Vector3d::UnitZ()) * p1 - p2).norm() < 1e-12);
  }
  // Closing moves finger 1's distal link towards the tool axis.
  q[7] = 0.0;
  const Eigen::Isometry3d X_WG = CalcLinkPose(arm, q, "gripper_base_link");
  const double r_open = (X_WG.inverse() * CalcLinkPose(arm, q, "finger_1_distal_link").translation()).head<2>().norm();
  q[7] = 1.0;
  const double r_closed = (X_WG.inverse() * CalcLinkPose(arm, q, "finger_1_distal_link").translation()).head<2>().norm();
  CHECK(r_closed < r_open);

  // A mimic with an offset and a negative multiplier, and a chain of two mimics, in a test-written URDF.
  const RobotModel m = LoadUrdfString(R"(<robot name="mimics">
    <link name="base"/><link name="a"/><link name="b"/><link name="c"/>
    <joint name="lead" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
      <limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
    <joint name="follow" type="revolute"><parent link="a"/><child link="b"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
      <limit lower="-5" upper="5" velocity="1" effort="1"/><mimic joint="lead" multiplier="-2" offset="0.3"/></joint>
    <joint name="follow2" type="prismatic"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/>
      <limit lower="-5" upper="5" velocity="1" effort="1"/><mimic joint="follow" multiplier="0.5" offset="-0.1"/></joint>
  </robot>)");
  REQUIRE(m.num_positions() == 1);
  Eigen::VectorXd q1(1);
  q1 << 0.7;
  CHECK(m.JointValue(m.GetJointIndex("follow"), q1) == Approx(-2 * 0.7 + 0.3));
  CHECK(m.JointValue(m.GetJointIndex("follow2"), q1) == Approx(0.5 * (-2 * 0.7 + 0.3) - 0.1));
  const Joint& f2 = m.joints()[static_cast<std::size_t>(m.GetJointIndex("follow2"))];
  CHECK(f2.mimic_multiplier == Approx(-1.0));
  CHECK(f2.mimic_offset == Approx(0.05));
  // b is rotated by lead + follow = 0.7 - 1.1 = -0.4 about z.
  const Eigen::Isometry3d X_Wb = CalcLinkPose(m, q1, "b");
  CHECK(Eigen::AngleAxisd(X_Wb.linear()).angle() == Approx(0.4));
  CHECK(X_Wb.translation().isApprox(Eigen::Vector3d(std::cos(0.7), std::sin(0.7), 0)));
}

TEST_CASE("kinematics: bad configurations and link names are InvalidInput", "[robot][kinematics][errors]") {
  const RobotModel arm = LoadUrdfFile(test::Arm7Path());
  const Eigen::VectorXd q = arm.default_positions();
  CHECK_THAT(test::ThrownMessage<InvalidInput>([&] { CalcLinkPose(arm, q, "no_such_link"); }),
             Contains("dishload_arm7.urdf") && Contains("no_such_link"));
  CHECK_THAT(test::ThrownMessage<InvalidInput>([&] { CalcJacobian(arm, q, "no_such_link"); }),
             Contains("no_such_link"));
  CHECK_THAT(test::ThrownMessage<InvalidInput>([&] { CalcLinkPose(arm, q, 99); }), Contains("99"));
  CHECK_THAT(test::ThrownMessage<InvalidInput>([&] { CalcLinkPoses(arm, Eigen::VectorXd::Zero(3)); }),
             Contains("3 entries") && Contains("expected 8"));
  Eigen::VectorXd bad = q;
  bad[2] = std::nan("");
  CHECK_THAT(test::ThrownMessage<InvalidInput>([&] { CalcJacobian(arm, bad, "tool_frame"); }),
             Contains("not finite"));
}

TEST_CASE("kinematics: a robot with a single link and no joints", "[robot][kinematics]") {
  const RobotModel lone = LoadUrdfString(
      "<robot name=\"lone\"><link name=\"only\"><collision><geometry><sphere radius=\"0.1\"/></geometry>"
      "</collision></link></robot>");
  CHECK(lone.num_links() == 1);
  CHECK(lone.num_joints() == 0);
  CHECK(lone.num_positions() == 0);
  const Eigen::VectorXd q(0);
  const Eigen::Isometry3d X_WB(Eigen::Translation3d(1, 2, 3));
  CHECK(CalcLinkPose(lone, q, "only", X_WB).isApprox(X_WB));
  CHECK(CalcJacobian(lone, q, "only").size() == 0);
  CHECK(CalcCollisionPoses(lone, q, X_WB)[0].at(0).isApprox(X_WB));
}
