// RangeSensor against analytic scenes: a plane at known distance, a sphere's silhouette under the pinhole
// projection, the intrinsics, noise statistics against sigma(z), flying pixels only at depth edges,
// thread-count independence, forward-kinematics sensor poses, multi-view scans and bad input.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/robot/kinematics.h"
#include "dishload/robot/urdf.h"
#include "dishload/sensor/range_sensor.h"
#include "sensor/sensor_test_util.h"

using namespace dishload;
using Catch::Matchers::Contains;

namespace {

// Ray casts are exact to rounding in double over metre distances: 1e-9 m.
constexpr double kDepthTol = 1e-9;

}  // namespace

TEST_CASE("range sensor: intrinsics and pixel rays", "[sensor]") {
  for (const std::string& name : RangeSensorPresetNames()) {
    CAPTURE(name);
    const RangeSensor sensor(RangeSensorPreset(name));
    const RangeSensorConfig& c = sensor.config();
    const PinholeIntrinsics& k = sensor.intrinsics();
    CHECK(k.width == c.width);
    CHECK(k.height == c.height);
    CHECK(k.fx == Approx((c.width / 2.0) / std::tan(c.hfov_deg * M_PI / 360.0)).epsilon(1e-14));
    CHECK(k.fy == Approx((c.height / 2.0) / std::tan(c.vfov_deg * M_PI / 360.0)).epsilon(1e-14));
    CHECK(k.cx == c.width / 2.0);
    CHECK(k.cy == c.height / 2.0);
    const bool swept = c.kind == RangeSensorKind::kLaserLine;
    CHECK(swept == (name == "laser_line"));
    // Each ray projects back onto its pixel centre; z is 1; the outer pixel edges span the field of view.
    // A swept line: within its sheet (angle phi_v about x) a pinhole row; sheets in equal angle steps.
    const double step = c.vfov_deg * M_PI / 180.0 / c.height;
    for (const auto& [u, v] : {std::pair<int, int>{0, 0}, {c.width - 1, 0}, {c.width / 3, c.height - 1}, {7, 5}}) {
      CAPTURE(u, v);
      const Eigen::Vector3d d = sensor.CalcPixelRay(u, v);
      CHECK(d.z() == 1.0);
      if (swept) {
        const double phi = std::atan(d.y());
        CHECK(phi == Approx((v + 0.5 - c.height / 2.0) * step).epsilon(1e-12));
        CHECK(k.fx * d.x() * std::cos(phi) + k.cx == Approx(u + 0.5).epsilon(1e-12));
        // The ray lies in the sheet through x tilted by phi: orthogonal to (0, cos phi, -sin phi).
        CHECK(std::abs(d.dot(Eigen::Vector3d(0, std::cos(phi), -std::sin(phi)))) < 1e-15);
      } else {
        CHECK(k.fx * d.x() + k.cx == Approx(u + 0.5).epsilon(1e-12));
        CHECK(k.fy * d.y() + k.cy == Approx(v + 0.5).epsilon(1e-12));
      }
    }
    const double half_h = std::atan((sensor.CalcPixelRay(c.width - 1, c.height / 2).x() *
                                         (swept ? std::cos(std::atan(sensor.CalcPixelRay(0, c.height / 2).y())) : 1.0) +
                                     0.5 / k.fx));
    CHECK(2 * half_h * 180 / M_PI == Approx(c.hfov_deg).epsilon(1e-12));
    const double last_y = sensor.CalcPixelRay(0, c.height - 1).y();
    const double half_v = swept ? std::atan(last_y) + 0.5 * step : std::atan(last_y + 0.5 / k.fy);
    CHECK(2 * half_v * 180 / M_PI == Approx(c.vfov_deg).epsilon(1e-12));
    if (swept) {
      // Consecutive lines are one sweep step apart.
      for (int v = 1; v < c.height; ++v) {
        const double dphi = std::atan(sensor.CalcPixelRay(3, v).y()) - std::atan(sensor.CalcPixelRay(3, v - 1).y());
        if (std::abs(dphi - step) > 1e-12) FAIL_CHECK("line " << v << " is " << dphi << " rad from the previous one");
      }
    }
    // Optical frame: x right (u grows with x), y down (v grows with y).
    CHECK(sensor.CalcPixelRay(c.width - 1, 0).x() > 0);
    CHECK(sensor.CalcPixelRay(0, c.height - 1).y() > 0);
  }
}

TEST_CASE("range sensor: a plane at distance d is seen at depth d everywhere", "[sensor]") {
  const std::vector<SceneMesh> scene = {test::MakeFloor()};
  for (const std::string& name : RangeSensorPresetNames()) {
    for (const double d : {0.5, 1.0, 2.0}) {
      CAPTURE(name, d);
      const RangeSensor sensor(RangeSensorPreset(name).WithoutNoise());
      const Eigen::Isometry3d X_WS = test::LookDown(d, 0.3, -0.2);
      const RangeScan scan = sensor.Scan(scene, X_WS);
      REQUIRE(scan.width == sensor.config().width);
      REQUIRE(scan.height == sensor.config().height);
      REQUIRE(scan.num_valid == scan.width * scan.height);
      REQUIRE(scan.cloud_W.size() == scan.width * scan.height);
      CHECK(scan.X_WS.isApprox(X_WS, 0.0));
      int bad_depth = 0, off_plane = 0, off_ray = 0;
      for (int v = 0; v < scan.height; ++v) {
        for (int u = 0; u < scan.width; ++u) {
          if (std::abs(scan.depth_at(u, v) - d) > kDepthTol) ++bad_depth;
          const Eigen::Vector3d& p_W = scan.cloud_W.points[static_cast<std::size_t>(v) * scan.width + u];
          if (std::abs(p_W.z()) > kDepthTol) ++off_plane;
          // The point lies on the pixel's ray: back in S, it is the ray times the depth.
          const Eigen::Vector3d p_S = X_WS.inverse() * p_W;
          if ((p_S - sensor.CalcPixelRay(u, v) * d).norm() > 10 * kDepthTol) ++off_ray;
        }
      }
      CHECK(bad_depth == 0);
      CHECK(off_plane == 0);
      CHECK(off_ray == 0);
    }
  }
}

TEST_CASE("range sensor: a tilted plane under a posed mesh frame matches the ray-plane intersection", "[sensor]") {
  // The floor turned by alpha about W's x (and about z), its top face through p_WP: every pixel's depth is
  // n . (p_WP - p_WS) / (n . R_WS d_S) with n the turned up axis.
  for (const double alpha : {0.2, -0.5, 0.9}) {
    CAPTURE(alpha);
    const Eigen::Matrix3d R_WM = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX())).toRotationMatrix();
    const Eigen::Vector3d n = R_WM.col(2), p_WP(0.1, -0.2, 0.05);
    const std::vector<SceneMesh> scene = {test::MakeSceneMesh(MakeBox({40.0, 40.0, 0.2}), p_WP - 0.1 * n, R_WM)};
    const RangeSensor sensor(RangeSensorPreset("swissranger").WithoutNoise());
    const Eigen::Isometry3d X_WS = CalcLookAtPose({0.0, -0.6, 1.2}, {0.05, 0.1, 0.0});
    const RangeScan scan = sensor.Scan(scene, X_WS);
    int wrong = 0, valid = 0;
    for (int v = 0; v < scan.height; ++v) {
      for (int u = 0; u < scan.width; ++u) {
        const Eigen::Vector3d r_W = X_WS.linear() * sensor.CalcPixelRay(u, v);
        const double t = n.dot(p_WP - X_WS.translation()) / n.dot(r_W);
        const bool expect = t > 0 && t * r_W.norm() <= sensor.config().max_range;
        const double z = scan.depth_at(u, v);
        if (expect != std::isfinite(z) || (expect && std::abs(z - t) > 1e-9)) ++wrong;
        valid += expect;
      }
    }
    CHECK(wrong == 0);
    CHECK(valid > scan.width * scan.height / 2);
  }
}

TEST_CASE("range sensor: max and min range cut returns by Euclidean ray length", "[sensor]") {
  const std::vector<SceneMesh> scene = {test::MakeFloor()};
  RangeSensorConfig c = RangeSensorPreset("swissranger").WithoutNoise();
  c.max_range = 1.05;
  const RangeSensor sensor(c);
  const double d = 1.0;
  const RangeScan scan = sensor.Scan(scene, test::LookDown(d));
  int wrong = 0, valid = 0;
  for (int v = 0; v < scan.height; ++v) {
    for (int u = 0; u < scan.width; ++u) {
      const double length = d * sensor.CalcPixelRay(u, v).norm();
      const bool expect = length <= c.max_range;
      const bool got = std::isfinite(scan.depth_at(u, v));
      valid += got;
      if (expect != got) ++wrong;
    }
  }
  CHECK(wrong == 0);
  CHECK(valid == scan.num_valid);
  CHECK(valid > 0);
  CHECK(valid < scan.width * scan.height);
  // Everything nearer than min_range: no return at all, the documented empty result.
  c.max_range = 5.0;
  c.min_range = 1.5;
  const RangeScan none = RangeSensor(c).Scan(scene, test::LookDown(d));
  CHECK(none.num_valid == 0);
  CHECK(none.CalcValidCloud().empty());
  CHECK(std::all_of(none.depth.begin(), none.depth.end(), [](double z) { return std::isnan(z); }));
}

TEST_CASE("range sensor: a sphere's silhouette matches the pinhole projection", "[sensor]") {
  // A sphere of radius r at distance D on the optical axis subtends the half angle asin(r / D); its
  // silhouette in the image is the circle of radius f tan(asin(r / D)) pixels about the principal point.
  // The UV sphere's polygon lies within r (1 - cos(pi / 256)) of the sphere: far below a pixel here.
  const double r = 0.1, D = 1.0;
  const std::vector<SceneMesh> scene = {test::MakeSceneMesh(MakeSphere(r, 256, 128), {0, 0, 0})};
  const RangeSensor sensor(RangeSensorPreset("bumblebee").WithoutNoise());
  const PinholeIntrinsics& k = sensor.intrinsics();
  const RangeScan scan = sensor.Scan(scene, CalcLookAtPose({0, 0, D}, {0, 0, 0}));
  const double tan_half = std::tan(std::asin(r / D));
  const double rx = k.fx * tan_half, ry = k.fy * tan_half;
  // The silhouette is an ellipse of semi-axes rx, ry in pixels (fx == fy only for square pixels).
  int inside_missed = 0, outside_hit = 0;
  for (int v = 0; v < scan.height; ++v) {
    for (int u = 0; u < scan.width; ++u) {
      const double x = (u + 0.5 - k.cx) / rx, y = (v + 0.5 - k.cy) / ry;
      const double rho = std::sqrt(x * x + y * y);
      const bool hit = std::isfinite(scan.depth_at(u, v));
      // One pixel of slack across the boundary for the tessellation and pixel-centre sampling.
      if (rho < 1 - 1.0 / rx && !hit) ++inside_missed;
      if (rho > 1 + 1.0 / rx && hit) ++outside_hit;
    }
  }
  CHECK(inside_missed == 0);
  CHECK(outside_hit == 0);
  CHECK(scan.num_valid == Approx(M_PI * rx * ry).epsilon(0.02));
  // The centre pixel sees the near pole at depth D - r (to the tessellation's flattening).
  const double z_centre = scan.depth_at(k.width / 2, k.height / 2);
  CHECK(z_centre == Approx(D - r).margin(r * (1 - std::cos(M_PI / 128))));
}

TEST_CASE("range sensor: noise has mean 0 and the specified std against distance", "[sensor]") {
  const std::vector<SceneMesh> scene = {test::MakeFloor()};
  struct Case {
    const char* preset;
    double d;
  };
  const Case cases[] = {{"swissranger", 0.8}, {"swissranger", 2.0}, {"swissranger", 4.0}, {"bumblebee", 1.0},
                        {"bumblebee", 2.0},   {"bumblebee", 4.0},   {"laser_line", 1.0}, {"laser_line", 2.5}};
  for (const Case& cs : cases) {
    CAPTURE(cs.preset, cs.d);
    RangeSensorConfig c = RangeSensorPreset(cs.preset);
    c.flying_pixel_probability = 0.0;
    c.seed = test::TestSeed();
    const RangeScan scan = RangeSensor(c).Scan(scene, test::LookDown(cs.d));
    REQUIRE(scan.num_valid == scan.width * scan.height);
    double sum = 0, sum2 = 0;
    for (const double z : scan.depth) {
      sum += z - cs.d;
      sum2 += (z - cs.d) * (z - cs.d);
    }
    const double n = static_cast<double>(scan.depth.size());
    const double mean = sum / n, stddev = std::sqrt(sum2 / n - mean * mean);
    const double sigma = c.CalcNoiseStd(cs.d);
    // Standard errors: sigma / sqrt(n) for the mean, about sigma / sqrt(2 n) for the std (n >= 25344).
    CHECK(std::abs(mean) < 5 * sigma / std::sqrt(n));
    // Noise moves each point along its own pixel ray: back in S it is the ray times the noisy depth.
    const RangeSensor sensor(c);
    int off_ray = 0;
    for (int v = 0; v < scan.height; ++v) {
      for (int u = 0; u < scan.width; ++u) {
        const Eigen::Vector3d p_S = scan.X_WS.inverse() * scan.cloud_W.points[static_cast<std::size_t>(v) * scan.width + u];
        if ((p_S - sensor.CalcPixelRay(u, v) * scan.depth_at(u, v)).norm() > 1e-9) ++off_ray;
      }
    }
    CHECK(off_ray == 0);
    CHECK(stddev == Approx(sigma).epsilon(5 / std::sqrt(2 * n)));
  }
  // The models themselves: linear in d for the time-of-flight camera, quadratic for stereo.
  const RangeSensorConfig tof = RangeSensorPreset("swissranger"), stereo = RangeSensorPreset("bumblebee");
  CHECK(tof.CalcNoiseStd(4.0) - tof.CalcNoiseStd(2.0) == Approx(2 * (tof.CalcNoiseStd(2.0) - tof.CalcNoiseStd(1.0))));
  CHECK(stereo.CalcNoiseStd(4.0) == Approx(4 * stereo.CalcNoiseStd(2.0)));
  // Same seed, same noise; another seed or another view, other noise.
  RangeSensorConfig c = RangeSensorPreset("swissranger");
  const RangeScan a = RangeSensor(c).Scan(scene, test::LookDown(1.0));
  const RangeScan b = RangeSensor(c).Scan(scene, test::LookDown(1.0));
  const RangeScan other_view = RangeSensor(c).Scan(scene, test::LookDown(1.0), 1);
  c.seed += 1;
  const RangeScan other_seed = RangeSensor(c).Scan(scene, test::LookDown(1.0));
  CHECK(a.depth == b.depth);
  CHECK(a.depth != other_view.depth);
  CHECK(a.depth != other_seed.depth);
}

TEST_CASE("range sensor: flying pixels appear only at depth discontinuities", "[sensor]") {
  // A 0.3 m cube on the floor, seen from 1.5 m: its top is 0.3 m nearer than the floor around it.
  const std::vector<SceneMesh> scene = {test::MakeFloor(), test::MakeSceneMesh(MakeBox({0.3, 0.3, 0.3}), {0, 0, 0.15})};
  RangeSensorConfig c = RangeSensorPreset("swissranger").WithoutNoise();
  const Eigen::Isometry3d X_WS = test::LookDown(1.5, 0.02, 0.03);
  const RangeScan clean = RangeSensor(c).Scan(scene, X_WS);
  c.flying_pixel_probability = 1.0;
  const RangeScan flying = RangeSensor(c).Scan(scene, X_WS);
  const int w = clean.width, h = clean.height;
  int edge = 0, changed = 0, changed_off_edge = 0, out_of_bracket = 0;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const double z = clean.depth_at(u, v);
      double lo = z, hi = z;
      bool is_edge = false;
      for (const auto& [du, dv] : {std::pair<int, int>{-1, 0}, {1, 0}, {0, -1}, {0, 1}}) {
        if (u + du < 0 || u + du >= w || v + dv < 0 || v + dv >= h) continue;
        const double zn = clean.depth_at(u + du, v + dv);
        if (std::abs(zn - z) > c.flying_pixel_threshold) {
          is_edge = true;
          lo = std::min(lo, zn);
          hi = std::max(hi, zn);
        }
      }
      edge += is_edge;
      const double zf = flying.depth_at(u, v);
      if (zf != z) {
        ++changed;
        if (!is_edge) ++changed_off_edge;
        if (zf < lo || zf > hi) ++out_of_bracket;
      }
    }
  }
  CHECK(edge > 100);               // both sides of the cube's outline
  CHECK(changed_off_edge == 0);    // only at discontinuities
  CHECK(out_of_bracket == 0);      // a mixed return lies between the two surfaces
  CHECK(changed >= 0.95 * edge);   // probability 1: all edge pixels but those with a mixing weight near 0
  // Half probability: about half of the edge pixels.
  c.flying_pixel_probability = 0.5;
  const RangeScan half = RangeSensor(c).Scan(scene, X_WS);
  int changed_half = 0;
  for (std::size_t i = 0; i < half.depth.size(); ++i) changed_half += half.depth[i] != clean.depth[i];
  CHECK(changed_half == Approx(0.5 * edge).margin(4 * std::sqrt(0.25 * edge)));
}

TEST_CASE("range sensor: the result does not depend on the thread count", "[sensor]") {
  const std::vector<SceneMesh> scene = {test::MakeFloor(), test::MakeSceneMesh(MakeSphere(0.2, 64, 32), {0.1, 0, 0.2}),
                                        test::MakeSceneMesh(MakeBox({0.3, 0.1, 0.4}), {-0.3, 0.1, 0.2})};
  const Eigen::Isometry3d X_WS = CalcLookAtPose({0.8, -0.9, 1.2}, {0, 0, 0.1});
  for (const std::string& name : {std::string("swissranger"), std::string("bumblebee")}) {
    CAPTURE(name);
    const RangeSensor sensor(RangeSensorPreset(name));
    const RangeScan one = sensor.Scan(scene, X_WS, 3, 1);
    const RangeScan two = sensor.Scan(scene, X_WS, 3, 2);
    const RangeScan four = sensor.Scan(scene, X_WS, 3, 4);
    REQUIRE(one.depth.size() == two.depth.size());
    CHECK(std::memcmp(one.depth.data(), two.depth.data(), one.depth.size() * sizeof(double)) == 0);
    CHECK(std::memcmp(one.depth.data(), four.depth.data(), one.depth.size() * sizeof(double)) == 0);
    CHECK(std::memcmp(one.cloud_W.points.data(), two.cloud_W.points.data(),
                      one.cloud_W.points.size() * sizeof(Eigen::Vector3d)) == 0);
    CHECK(one.num_valid == two.num_valid);
    CHECK(one.num_valid > 0);
  }
}

TEST_CASE("range sensor: forward kinematics gives the optical frame's pose", "[sensor][robot]") {
  const RobotModel arm = LoadUrdfFile(test::SourcePath("assets/robots/dishload_arm7.urdf"));
  const std::string link = "camera_depth_optical_frame";
  Pcg32 rng(test::TestSeed());
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() = Eigen::Vector3d(0.2, -0.4, 0.05);
  const RangeSensor sensor(RangeSensorPreset("swissranger").WithoutNoise());
  std::vector<Eigen::VectorXd> qs;
  for (int k = 0; k < 5; ++k) {
    Eigen::VectorXd q = arm.default_positions();
    const Eigen::VectorXd lo = arm.lower_limits(), hi = arm.upper_limits();
    for (int i = 0; i < q.size(); ++i) {
      q[i] = std::isfinite(lo[i]) && std::isfinite(hi[i]) ? rng.Uniform(lo[i], hi[i]) : rng.Uniform(-M_PI, M_PI);
    }
    qs.push_back(q);
  }
  const std::vector<Eigen::Isometry3d> X_WS = CalcSensorPoses(arm, qs, link, X_WB);
  REQUIRE(X_WS.size() == qs.size());
  for (std::size_t k = 0; k < qs.size(); ++k) {
    CAPTURE(k);
    const Eigen::Isometry3d X_fk = CalcLinkPose(arm, qs[k], link, X_WB);
    CHECK(X_WS[k].isApprox(X_fk, 0.0));
    // The link's z axis is the optical axis: a sphere 0.6 m along it is seen on the centre pixel at depth
    // 0.6 - r (within the UV sphere's flattening at the pole).
    const double r = 0.05;
    const std::vector<SceneMesh> scene = {
        test::MakeSceneMesh(MakeSphere(r, 128, 64), X_fk * Eigen::Vector3d(0, 0, 0.6))};
    const RangeScan scan = sensor.Scan(scene, X_WS[k]);
    const PinholeIntrinsics& in = sensor.intrinsics();
    CHECK(scan.depth_at(in.width / 2, in.height / 2) == Approx(0.6 - r).margin(r * (1 - std::cos(M_PI / 64)) + 1e-9));
    CHECK(scan.X_WS.isApprox(X_fk, 0.0));
  }
  // A multi-view scan over the configurations returns each view with its true (kinematic) sensor pose.
  const std::vector<RangeScan> views = sensor.ScanViews({test::MakeFloor()}, X_WS);
  REQUIRE(views.size() == qs.size());
  for (std::size_t k = 0; k < qs.size(); ++k) CHECK(views[k].X_WS.isApprox(CalcLinkPose(arm, qs[k], link, X_WB), 0.0));
  // Default configuration too: the optical frame's z is the camera_link's x (the URDF's convention).
  const Eigen::Isometry3d X_WC = CalcLinkPose(arm, arm.default_positions(), "camera_link");
  const Eigen::Isometry3d X_WO = CalcSensorPose(arm, arm.default_positions(), link);
  CHECK((X_WO.linear().col(2) - X_WC.linear().col(0)).norm() < 1e-12);
  CHECK((X_WO.linear().col(0) - -X_WC.linear().col(1)).norm() < 1e-12);
  // A link that does not exist is named in the error.
  CHECK_THROWS_AS(CalcSensorPose(arm, arm.default_positions(), "no_such_camera"), InvalidInput);
  CHECK_THROWS_WITH(CalcSensorPose(arm, arm.default_positions(), "no_such_camera"), Contains("no_such_camera"));
}

TEST_CASE("range sensor: multi-view turntable scans lie on the object in W", "[sensor]") {
  const double r = 0.12;
  const Eigen::Vector3d p_WC(0.3, -0.1, 0.2);
  const std::vector<SceneMesh> scene = {test::MakeSceneMesh(MakeSphere(r, 128, 64), p_WC)};
  const Eigen::Isometry3d X_WS0 = CalcLookAtPose(p_WC + Eigen::Vector3d(0.9, 0, 0.4), p_WC);
  std::vector<double> theta;
  for (int k = 0; k < 6; ++k) theta.push_back(2 * M_PI * k / 6);
  const std::vector<Eigen::Isometry3d> X_WS = CalcTurntablePoses(X_WS0, p_WC, theta);
  REQUIRE(X_WS.size() == 6);
  CHECK(X_WS[0].isApprox(X_WS0, 1e-15));
  const RangeSensor sensor(RangeSensorPreset("swissranger").WithoutNoise());
  const std::vector<RangeScan> scans = sensor.ScanViews(scene, X_WS);
  REQUIRE(scans.size() == 6);
  Eigen::Vector3d mean_all = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < scans.size(); ++k) {
    CAPTURE(k);
    CHECK(scans[k].X_WS.isApprox(X_WS[k], 0.0));
    // The sensor stays at the same height and distance from the turntable axis.
    CHECK((X_WS[k].translation() - p_WC).norm() == Approx((X_WS0.translation() - p_WC).norm()));
    CHECK(X_WS[k].translation().z() == Approx(X_WS0.translation().z()));
    const PointCloud cloud = scans[k].CalcValidCloud();
    REQUIRE(cloud.size() == scans[k].num_valid);
    REQUIRE(cloud.size() > 100);
    int off = 0;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : cloud.points) {
      if (std::abs((p - p_WC).norm() - r) > r * (1 - std::cos(M_PI / 64)) + 1e-9) ++off;
      mean += p;
    }
    CHECK(off == 0);
    mean /= cloud.size();
    // Each view sees the side facing its sensor.
    CHECK((mean - p_WC).dot(X_WS[k].translation() - p_WC) > 0);
    mean_all += mean;
  }
  // Views all round: the seen sides average out horizontally.
  mean_all /= 6;
  CHECK(std::hypot(mean_all.x() - p_WC.x(), mean_all.y() - p_WC.y()) < 1e-3);
}

TEST_CASE("range sensor: bad input", "[sensor]") {
  const RangeSensor sensor(RangeSensorPreset("swissranger"));
  const std::vector<SceneMesh> scene = {test::MakeFloor()};
  // An empty scene is valid: the documented empty result.
  const RangeScan empty = sensor.Scan({}, test::LookDown(1.0));
  CHECK(empty.num_valid == 0);
  CHECK(empty.depth.size() == 176u * 144u);
  CHECK(empty.cloud_W.size() == 176 * 144);
  CHECK(std::isnan(empty.cloud_W.points[0].x()));
  // A null tree, a pose that is not rigid or not finite, a negative thread count.
  std::vector<SceneMesh> null_scene = {SceneMesh{}};
  CHECK_THROWS_WITH(sensor.Scan(null_scene, test::LookDown(1.0)), Contains("null tree"));
  Eigen::Isometry3d scaled = test::LookDown(1.0);
  scaled.linear() *= 2.0;
  CHECK_THROWS_WITH(sensor.Scan(scene, scaled), Contains("rigid"));
  Eigen::Isometry3d nan_pose = test::LookDown(1.0);
  nan_pose.translation().x() = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(sensor.Scan(scene, nan_pose), Contains("not finite"));
  std::vector<SceneMesh> bad_mesh_pose = scene;
  bad_mesh_pose[0].X_WM.linear() *= 0.5;
  CHECK_THROWS_AS(sensor.Scan(bad_mesh_pose, test::LookDown(1.0)), InvalidInput);
  CHECK_THROWS_AS(sensor.Scan(scene, test::LookDown(1.0), 0, -1), InvalidInput);
  // Constructing from nonsense parameters.
  RangeSensorConfig c;
  c.width = 0;
  CHECK_THROWS_WITH(RangeSensor(c), Contains("width"));
  CHECK_THROWS_AS(CalcLookAtPose({1, 2, 3}, {1, 2, 3}), InvalidInput);
  CHECK_THROWS_AS(CalcTurntablePoses(test::LookDown(1.0), {0, 0, 0}, {std::numeric_limits<double>::infinity()}),
                  InvalidInput);
}

TEST_CASE("range sensor: ProjectToPixel inverts CalcPixelRay", "[sensor]") {
  Pcg32 rng(41, 3);
  for (const std::string& name : RangeSensorPresetNames()) {
    CAPTURE(name);
    const RangeSensor sensor(RangeSensorPreset(name));
    const PinholeIntrinsics& k = sensor.intrinsics();
    for (int trial = 0; trial < 2000; ++trial) {
      const int u = static_cast<int>(rng.Below(static_cast<std::uint32_t>(k.width)));
      const int v = static_cast<int>(rng.Below(static_cast<std::uint32_t>(k.height)));
      const double depth = rng.Uniform(0.1, 5.0);
      int u2 = -1, v2 = -1;
      REQUIRE(sensor.ProjectToPixel(sensor.CalcPixelRay(u, v) * depth, &u2, &v2));
      CHECK(u2 == u);
      CHECK(v2 == v);
    }
    int u = 0, v = 0;
    CHECK_FALSE(sensor.ProjectToPixel({0.0, 0.0, -1.0}, &u, &v));         // behind the sensor
    CHECK_FALSE(sensor.ProjectToPixel({0.0, 0.0, 0.0}, &u, &v));          // at its centre
    CHECK_FALSE(sensor.ProjectToPixel({100.0, 0.0, 1.0}, &u, &v));        // far outside the field of view
    CHECK_FALSE(sensor.ProjectToPixel({0.0, -100.0, 1.0}, &u, &v));
  }
}
