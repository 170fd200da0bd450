// End to end on a synthetic rack (no simulator): features of random candidates, labels from a geometric
// stand-in for the simulator's verdict, training, and the paper's section V measure: the expected number of
// candidates to validate until a valid one, in ranked order versus at random.
#include <cmath>

#include <catch2/catch.hpp>
#include <Eigen/Geometry>

#include "common/test_util.h"
#include "dishload/learn/metrics.h"
#include "dishload/learn/placement_model.h"

using dishload::PlacementCandidate;
using dishload::PointCloud;

namespace {

// Floor z = 0 on [-0.4, 0.4] x [-0.3, 0.3] (1 cm grid) with a hole, and rows of tines up to 8 cm.
PointCloud Rack() {
  PointCloud c;
  for (int i = 0; i <= 80; ++i)
    for (int j = 0; j <= 60; ++j) {
      const double x = -0.4 + 0.01 * i, y = -0.3 + 0.01 * j;
      if (x > 0.1 && x < 0.3 && y < -0.1) continue;  // hole
      c.points.emplace_back(x, y, 0.0);
    }
  for (int k = 0; k < 7; ++k)
    for (int j = 0; j <= 30; ++j)
      for (int h = 1; h <= 8; ++h) c.points.emplace_back(-0.33 + 0.11 * k, -0.3 + 0.02 * j, 0.01 * h);
  return c;
}

// Stand-in verdict: valid when nothing rises above 5 mm under the footprint and the floor supports it with
// at least 20 points.
int Verdict(const PointCloud& cloud, const PlacementCandidate& cand) {
  const double c = std::cos(cand.footprint.heading), s = std::sin(cand.footprint.heading);
  int support = 0;
  for (const auto& p : cloud.points) {
    const double dx = p.x() - cand.p_WX.x(), dy = p.y() - cand.p_WX.y();
    const double u = c * dx + s * dy, v = -s * dx + c * dy;
    if (std::abs(u) > cand.footprint.half_size.x() || std::abs(v) > cand.footprint.half_size.y()) continue;
    if (p.z() > 0.005) return 0;
    ++support;
  }
  return support >= 20 ? 1 : 0;
}

std::vector<PlacementCandidate> Candidates(dishload::Pcg32& rng, int n) {
  std::vector<PlacementCandidate> out;
  for (int k = 0; k < n; ++k) {
    PlacementCandidate cand;
    cand.p_WX = Eigen::Vector3d(rng.Uniform(-0.35, 0.35), rng.Uniform(-0.25, 0.25), 0.03);
    const double yaw = M_PI / 4 * rng.Below(4);  // the paper's 0, 45, 90, 135 degrees
    cand.footprint = dishload::ComputeFootprintOfBox(Eigen::Vector3d(-0.05, -0.025, 0), Eigen::Vector3d(0.05, 0.025, 0.02),
                                                     Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix());
    out.push_back(cand);
  }
  return out;
}

}  // namespace

TEST_CASE("placement pipeline: ranked candidates need fewer validations than random ones", "[learn][pipeline]") {
  dishload::Pcg32 rng(dishload::test::TestSeed(81));
  const PointCloud cloud = Rack();
  const dishload::HorizontalGridIndex index = dishload::HorizontalGridIndex::Build(cloud);
  const auto train = Candidates(rng, 600), test = Candidates(rng, 300);
  Eigen::VectorXi y(600), yt(300);
  for (int k = 0; k < 600; ++k) y[k] = Verdict(cloud, train[k]);
  for (int k = 0; k < 300; ++k) yt[k] = Verdict(cloud, test[k]);
  const dishload::FeatureConfig fc;
  const Eigen::MatrixXd X = dishload::ComputePlacementFeaturesBatch(index, train, fc);
  INFO("valid: " << y.sum() << " of 600 training, " << yt.sum() << " of 300 test candidates");
  REQUIRE(y.sum() > 30);
  REQUIRE(y.sum() < 570);
  for (auto kind : {dishload::ModelKind::kLogistic, dishload::ModelKind::kRbfSvm}) {
    dishload::TrainerConfig tc;
    tc.kind = kind;
    tc.weighting = dishload::ClassWeighting::kBalanced;
    dishload::PlacementModel model;
    model.features = fc;
    model.classifier = dishload::TrainClassifier(X, y, tc);
    const Eigen::VectorXd p = model.ScoreCandidates(index, test);
    const double ranked = dishload::ExpectedPicksRanked(yt, p);
    const double random = dishload::ExpectedPicksRandom(yt);
    const double auc = dishload::RocAuc(yt, p);
    const double err = dishload::Confusion(yt, dishload::Threshold(p, 0.5)).Error();
    WARN(dishload::ToString(kind) << ": test error " << err << ", AUC " << auc << ", expected picks ranked " << ranked
                                  << " vs random " << random);
    CHECK(auc > 0.85);
    CHECK(ranked < random);
    CHECK(ranked <= 1.5);
  }
}
