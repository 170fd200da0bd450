// Training data: examples agree with an independent recomputation of their features and label, depend on
// (seed, index) only, and the CSV and binary files round-trip exactly and refuse corrupt input.
#include "dishload/learn/training_data.h"

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/core/error.h"

using namespace dishload;

namespace {

const TrainingGenerator& DefaultGenerator() {
  static const auto gen = TrainingGenerator::Create(LoadScene(test::SourcePath("assets/scenes/default.scene")));
  return *gen;
}

bool SameRow(const TrainingRow& a, const TrainingRow& b) {
  return a.index == b.index && a.object == b.object && a.orientation == b.orientation && a.p_WX == b.p_WX &&
         a.q_WM.coeffs() == b.q_WM.coeffs() && a.features == b.features && a.label == b.label &&
         a.deviation == b.deviation && a.reason == b.reason;
}

TrainingData SmallData(int n, std::uint64_t seed = 7) {
  const TrainingGenerator& gen = DefaultGenerator();
  TrainingData d{gen.MakeHeader(seed, static_cast<std::uint64_t>(n)), {}};
  for (int i = 0; i < n; ++i) d.rows.push_back(gen.Generate(seed, static_cast<std::uint64_t>(i)));
  return d;
}

}  // namespace

TEST_CASE("training_data: features and label equal an independent recomputation", "[learn][training]") {
  const TrainingGenerator& gen = DefaultGenerator();
  const Scene scene = LoadScene(test::SourcePath("assets/scenes/default.scene"));
  const std::uint64_t seed = test::TestSeed(3);
  const int n = test::TestCount(12);
  int valid = 0;
  for (int i = 0; i < n; ++i) {
    CAPTURE(seed, i);
    const TrainingRow row = gen.Generate(seed, static_cast<std::uint64_t>(i));
    REQUIRE(row.object == 0u);  // one object in the default scene
    // The orientation from its definition: R_up(yaw) R_WP R_PO.
    const double yaw = gen.options().yaw_deg.at(row.orientation) * M_PI / 180.0;
    const Eigen::Matrix3d R_WM = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                 CalcSlotFrame(scene) * scene.objects[0].q_PO.toRotationMatrix();
    // 1e-12: the quaternion round trip of a rotation matrix, a few ulps per entry.
    CHECK((row.q_WM.toRotationMatrix() - R_WM).norm() < 1e-12);
    // The point is a cloud point.
    bool on_cloud = false;
    for (const Eigen::Vector3d& p : gen.cloud().points) on_cloud = on_cloud || p == row.p_WX;
    CHECK(on_cloud);
    // Features by brute force over the whole cloud (no grid index): identical by the header's promise.
    const TrainingObject& o = gen.objects()[0];
    const PlacementCandidate c{row.p_WX, ComputeFootprint(o.object.shape->mesh().vertices, R_WM)};
    const PlacementFeatureVector f = ComputePlacementFeatures(gen.cloud(), c);
    CHECK((f - row.features).cwiseAbs().maxCoeff() < 1e-12);
    // Label by a direct validation.
    const PlacementResult r = gen.validator().Validate(o.object, row.p_WX, o.R_WM[row.orientation]);
    CHECK(row.label == (r.valid ? 1 : 0));
    CHECK(row.reason == r.reason);
    CHECK(row.deviation == r.deviation);
    valid += row.label;
  }
  INFO(valid << " of " << n << " valid");
  SUCCEED();
}

TEST_CASE("training_data: an example depends on (seed, index) only", "[learn][training]") {
  const TrainingGenerator& gen = DefaultGenerator();
  for (std::uint64_t i : {0ull, 5ull, 1000003ull}) {
    CAPTURE(i);
    const TrainingSample a = gen.Sample(11, i), b = gen.Sample(11, i);
    CHECK(a.p_WX == b.p_WX);
    CHECK(a.orientation == b.orientation);
  }
  // Different seeds or indices draw different points (120k cloud points: a collision is unlikely).
  CHECK(gen.Sample(11, 0).p_WX != gen.Sample(12, 0).p_WX);
  CHECK(gen.Sample(11, 0).p_WX != gen.Sample(11, 1).p_WX);
  CHECK(SameRow(gen.Generate(11, 2), gen.Generate(11, 2)));
}

TEST_CASE("training_data: the orientation indices and points spread over the configured set", "[learn][training]") {
  const TrainingGenerator& gen = DefaultGenerator();
  int per_orientation[4] = {0, 0, 0, 0};
  for (std::uint64_t i = 0; i < 400; ++i) ++per_orientation[gen.Sample(1, i).orientation];
  for (int k = 0; k < 4; ++k) {
    CAPTURE(k);
    CHECK(per_orientation[k] > 60);  // binomial(400, 1/4): mean 100, sd 8.7
  }
}

TEST_CASE("training_data: a region restricts the placing points", "[learn][training]") {
  TrainingOptions options;
  options.region_lo = Eigen::Vector3d(-0.1, -0.1, -1.0);
  options.region_hi = Eigen::Vector3d(0.0, 0.0, 1.0);
  options.yaw_deg = {0.0, 90.0};
  const auto gen = TrainingGenerator::Create(LoadScene(test::SourcePath("assets/scenes/default.scene")), options);
  REQUIRE(!gen->eligible_points().empty());
  for (std::uint64_t i = 0; i < 50; ++i) {
    const TrainingSample s = gen->Sample(4, i);
    CHECK(s.p_WX.x() >= -0.1);
    CHECK(s.p_WX.x() <= 0.0);
    CHECK(s.p_WX.y() >= -0.1);
    CHECK(s.p_WX.y() <= 0.0);
    CHECK(s.orientation < 2u);
  }
  CHECK(gen->config_text() != DefaultGenerator().config_text());
  options.region_lo = Eigen::Vector3d(5, 5, 5);
  options.region_hi = Eigen::Vector3d(6, 6, 6);
  CHECK_THROWS_AS(TrainingGenerator::Create(LoadScene(test::SourcePath("assets/scenes/default.scene")), options),
                  InvalidInput);
}

TEST_CASE("training_data: CSV and binary files round-trip exactly", "[learn][training]") {
  const TrainingData d = SmallData(6);
  for (TrainingFormat format : {TrainingFormat::kCsv, TrainingFormat::kBinary}) {
    const std::string text = format == TrainingFormat::kCsv ? FormatTrainingCsv(d) : FormatTrainingBinary(d);
    const TrainingData back = ParseTrainingData(text, "memory");
    CHECK(back.header.seed == d.header.seed);
    CHECK(back.header.count == d.header.count);
    CHECK(back.header.config_hash == d.header.config_hash);
    CHECK(back.header.config_text == d.header.config_text);
    CHECK(back.header.objects == d.header.objects);
    CHECK(back.header.container == d.header.container);
    REQUIRE(back.rows.size() == d.rows.size());
    for (std::size_t k = 0; k < d.rows.size(); ++k) CHECK(SameRow(back.rows[k], d.rows[k]));
    CHECK((format == TrainingFormat::kCsv ? FormatTrainingCsv(back) : FormatTrainingBinary(back)) == text);
  }
  CHECK(FormatTrainingBinary(d).size() ==
        8 + 6 * 4 + 5 * 8 + d.header.config_text.size() + d.rows.size() * kTrainingRecordBytes + 8);
  // Through files, atomically, by extension.
  const std::string path = test::ScratchDir() + "/training_roundtrip.bin";
  SaveTrainingData(path, d, TrainingFormatForPath(path));
  CHECK(LoadTrainingData(path).rows.size() == d.rows.size());
}

TEST_CASE("training_data: corrupt or truncated files are refused with a message", "[learn][training]") {
  const TrainingData d = SmallData(3);
  const std::string bin = FormatTrainingBinary(d);
  auto says = [](const std::string& bytes, const std::string& what) {
    try {
      ParseTrainingData(bytes, "f.bin");
    } catch (const FileError& e) {
      CAPTURE(e.what());
      CHECK(std::string(e.what()).find(what) != std::string::npos);
      CHECK(std::string(e.what()).rfind("f.bin", 0) == 0);
      return;
    }
    FAIL("no FileError, expected one about " << what);
  };
  std::string flipped = bin;
  flipped[bin.size() - 100] = static_cast<char>(flipped[bin.size() - 100] ^ 0x10);
  says(flipped, "checksum");
  says(bin.substr(0, bin.size() - 1), "truncated");
  says(bin.substr(0, 20), "truncated");
  std::string version = bin;
  version[8] = 9;
  says(version, "version");
  const std::string csv = FormatTrainingCsv(d);
  says(csv.substr(0, csv.size() - 30), "fields");
  says("hello\n", "not a dishload training file");
  std::string bad_yaw = csv;
  const std::size_t row = bad_yaw.find("\n0,7,dinner_plate,") + 1;
  const std::size_t yaw_field = [&] {
    std::size_t p = row;
    for (int k = 0; k < 8; ++k) p = bad_yaw.find(',', p) + 1;
    return p;
  }();
  bad_yaw.insert(yaw_field, "1");
  says(bad_yaw, "configured yaws");
  std::string bad_hash = csv;
  const std::size_t digit = bad_hash.find("config_hash = ") + 14;
  bad_hash[digit] = bad_hash[digit] == '0' ? '1' : '0';
  says(bad_hash, "config_hash");
}

TEST_CASE("training_data: merge checks seed, configuration and disjointness", "[learn][training]") {
  const TrainingData full = SmallData(5);
  TrainingData a{full.header, {}}, b{full.header, {}};
  a.header.shard_count = b.header.shard_count = 2;
  b.header.shard_index = 1;
  for (const TrainingRow& r : full.rows) (r.index % 2 == 0 ? a : b).rows.push_back(r);
  const TrainingData m = MergeTrainingData({b, a}, {"b", "a"});
  CHECK(FormatTrainingBinary(m) == FormatTrainingBinary(full));
  CHECK_THROWS_WITH(MergeTrainingData({a, a}, {"a1", "a2"}), Catch::Contains("both a1 and a2"));
  TrainingData other = b;
  other.header.seed = 8;
  CHECK_THROWS_WITH(MergeTrainingData({a, other}, {"a", "other"}), Catch::Contains("seed"));
  other = b;
  other.header.config_hash ^= 1;
  CHECK_THROWS_WITH(MergeTrainingData({a, other}, {"a", "other"}), Catch::Contains("configuration"));
}

TEST_CASE("training_data: missing indices of a shard", "[learn][training]") {
  CHECK(MissingTrainingIndices(7, 1, 3, nullptr) == std::vector<std::uint64_t>{1, 4});
  TrainingData d = SmallData(4);
  d.rows.erase(d.rows.begin() + 1);  // holds 0, 2, 3
  CHECK(MissingTrainingIndices(6, 0, 1, &d) == std::vector<std::uint64_t>{1, 4, 5});
  CHECK_THROWS_AS(MissingTrainingIndices(6, 2, 2, nullptr), InvalidInput);
  TrainingData bad = d;
  std::swap(bad.rows[0], bad.rows[1]);
  CHECK_THROWS_AS(CheckTrainingData(bad), InvalidInput);
}

TEST_CASE("training_data: the upper surface is exactly the points nothing covers from above (brute force)",
          "[learn][training]") {
  TrainingOptions options;
  options.placing_points = PlacingPointSet::kUpperSurface;
  const auto gen = TrainingGenerator::Create(LoadScene(test::SourcePath("assets/scenes/default.scene")), options);
  const PointCloud& cloud = gen->cloud();
  const std::vector<int>& eligible = gen->eligible_points();
  REQUIRE(!eligible.empty());
  CHECK(eligible.size() < static_cast<std::size_t>(cloud.size()));
  std::vector<bool> is_eligible(static_cast<std::size_t>(cloud.size()), false);
  for (int i : eligible) is_eligible[static_cast<std::size_t>(i)] = true;
  // Brute force over a spread of points (every 97th), against every other point of the cloud.
  const double r = options.upper_surface_radius, drop = options.upper_surface_drop;
  int checked = 0, upper = 0;
  for (int i = 0; i < cloud.size(); i += 97) {
    const Eigen::Vector3d& p = cloud.points[static_cast<std::size_t>(i)];
    bool covered = false;
    for (const Eigen::Vector3d& q : cloud.points) {
      if (q.z() > p.z() + drop && (q - p).head<2>().norm() <= r) {
        covered = true;
        break;
      }
    }
    CAPTURE(i, p.transpose());
    CHECK(is_eligible[static_cast<std::size_t>(i)] == !covered);
    ++checked;
    upper += covered ? 0 : 1;
  }
  CHECK(checked > 500);
  CHECK(upper > 0);
  CHECK(upper < checked);
  // Every sample is drawn from the upper surface, and the option is part of the configuration.
  for (std::uint64_t i = 0; i < 50; ++i) {
    const TrainingSample s = gen->Sample(3, i);
    bool found = false;
    for (int k : eligible) found = found || cloud.points[static_cast<std::size_t>(k)] == s.p_WX;
    CHECK(found);
  }
  CHECK(gen->config_text().find("placing_points = upper_surface") != std::string::npos);
  CHECK(DefaultGenerator().config_text().find("placing_points") == std::string::npos);
  options.upper_surface_radius = 0.0;
  CHECK_THROWS_AS(TrainingGenerator::Create(LoadScene(test::SourcePath("assets/scenes/default.scene")), options),
                  InvalidInput);
}

namespace {
const TrainingGenerator& FeasibleGenerator() {
  static const auto gen = TrainingGenerator::Create(LoadScene(test::SourcePath("assets/scenes/default.scene")), [] {
    TrainingOptions o;
    o.candidates = CandidateSet::kFeasible;
    return o;
  }());
  return *gen;
}
}  // namespace

TEST_CASE("training_data: feasible candidates redraw blocked start poses from the example's own stream",
          "[learn][training]") {
  const TrainingGenerator& all = DefaultGenerator();
  const TrainingGenerator& feasible = FeasibleGenerator();
  const TrainingObject& o = all.objects()[0];
  const std::uint64_t seed = test::TestSeed(13);
  const int n = test::TestCount(16);
  int redrawn = 0;
  for (int i = 0; i < n; ++i) {
    CAPTURE(seed, i);
    const TrainingSample first = all.Sample(seed, static_cast<std::uint64_t>(i));
    const TrainingSample s = feasible.Sample(seed, static_cast<std::uint64_t>(i));
    CHECK(first.draws == 1u);
    REQUIRE(s.draws >= 1u);
    const bool first_blocked = all.validator().IsBlocked(o.object, first.p_WX, o.R_WM[first.orientation]);
    // The first draw is the kAll example; it is kept exactly when it is not blocked.
    CHECK((s.draws == 1u) == !first_blocked);
    if (!first_blocked) {
      CHECK(s.p_WX == first.p_WX);
      CHECK(s.orientation == first.orientation);
    }
    redrawn += first_blocked;
    // The kept draw is not blocked, by the full validation (the simulated first step) too.
    const TrainingRow row = feasible.Generate(seed, static_cast<std::uint64_t>(i));
    CHECK(row.draws == s.draws);
    CHECK(row.p_WX == s.p_WX);
    CHECK(row.reason != PlacementReason::kBlocked);
    CHECK(row.reason == feasible.validator().Validate(o.object, row.p_WX, o.R_WM[row.orientation]).reason);
    // Deterministic per (seed, index).
    CHECK(SameRow(row, feasible.Generate(seed, static_cast<std::uint64_t>(i))));
  }
  INFO(redrawn << " of " << n << " first draws were blocked");
  CHECK(redrawn > 0);  // all points of the default rack: most draws are blocked (278 of 340 at seed 1)
  // The configuration says so (and only then: the default text has no such line, as before the option).
  CHECK(feasible.config_text().find("\ncandidates = feasible") != std::string::npos);
  CHECK(all.config_text().find("candidates") == std::string::npos);
  CHECK(feasible.MakeHeader(1, 1).config_hash != all.MakeHeader(1, 1).config_hash);
}

TEST_CASE("training_data: max_draws blocked draws in a row give an error naming container, object and count",
          "[learn][training]") {
  const Scene scene = LoadScene(test::SourcePath("assets/scenes/default.scene"));
  TrainingOptions options;
  options.candidates = CandidateSet::kFeasible;
  options.max_draws = 1;
  const auto one = TrainingGenerator::Create(scene, options);
  const TrainingGenerator& all = DefaultGenerator();
  const TrainingObject& o = all.objects()[0];
  // An index whose first draw is blocked (most are on the default rack's full cloud).
  std::uint64_t index = 0;
  while (!all.validator().IsBlocked(o.object, all.Sample(1, index).p_WX, o.R_WM[all.Sample(1, index).orientation])) {
    ++index;
    REQUIRE(index < 100);
  }
  CAPTURE(index);
  try {
    (void)one->Sample(1, index);
    FAIL("no exception");
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    CAPTURE(what);
    CHECK(what.find("dw1/lower") != std::string::npos);
    CHECK(what.find("dinner_plate") != std::string::npos);
    CHECK(what.find("after 1 draws") != std::string::npos);
  }
  CHECK_THROWS_AS(one->Generate(1, index), InvalidInput);
  options.max_draws = 0;
  CHECK_THROWS_AS(TrainingGenerator::Create(scene, options), InvalidInput);
}
