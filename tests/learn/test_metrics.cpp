// Metrics: confusion counts, errors, ROC AUC, and the expected number of picks until a valid placing point
// (paper section V), each checked against hand values and exhaustive enumeration.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/learn/metrics.h"

namespace {
Eigen::VectorXi Ints(std::initializer_list<int> v) {
  Eigen::VectorXi x(v.size());
  int k = 0;
  for (int a : v) x[k++] = a;
  return x;
}
Eigen::VectorXd Doubles(std::initializer_list<double> v) {
  Eigen::VectorXd x(v.size());
  int k = 0;
  for (double a : v) x[k++] = a;
  return x;
}

// Exact expectation over all orders of each tied group (enumerates permutations of the whole list, which
// is small): the position of the first valid candidate when drawing by decreasing score.
double BruteForceRanked(const Eigen::VectorXi& labels, const Eigen::VectorXd& scores) {
  const int n = static_cast<int>(labels.size());
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  double sum = 0.0;
  long count = 0;
  do {
    bool sorted = true;  // only orders consistent with decreasing score
    for (int k = 1; k < n; ++k) sorted = sorted && scores[perm[k - 1]] >= scores[perm[k]];
    if (!sorted) continue;
    int first = 0;
    while (labels[perm[first]] != 1) ++first;
    sum += first + 1;
    ++count;
  } while (std::next_permutation(perm.begin(), perm.end()));
  return sum / count;
}
}  // namespace

TEST_CASE("metrics: confusion counts and errors", "[learn][metrics]") {
  const Eigen::VectorXi y = Ints({1, 1, 1, 0, 0, 0, 0, 0});
  const Eigen::VectorXi p = Ints({1, 0, 1, 1, 0, 0, 0, 0});
  const auto c = dishload::Confusion(y, p);
  CHECK(c.true_positive == 2);
  CHECK(c.false_negative == 1);
  CHECK(c.false_positive == 1);
  CHECK(c.true_negative == 4);
  CHECK(c.Error() == Approx(2.0 / 8));
  CHECK(c.BalancedError() == Approx(0.5 * (1.0 / 3 + 1.0 / 5)));
  CHECK(dishload::Threshold(Doubles({-1, 0, 0.5})) == Ints({0, 0, 1}));
  CHECK_THROWS_AS(dishload::Confusion(y, p.head(3)), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::Confusion(y, Ints({1, 0, 1, 2, 0, 0, 0, 0})), dishload::InvalidInput);
}

TEST_CASE("metrics: ROC AUC with and without ties", "[learn][metrics]") {
  CHECK(dishload::RocAuc(Ints({1, 0, 1, 0}), Doubles({0.9, 0.8, 0.4, 0.1})) == Approx(0.75));
  CHECK(dishload::RocAuc(Ints({1, 1, 0, 0}), Doubles({3, 2, 1, 0})) == 1.0);
  CHECK(dishload::RocAuc(Ints({0, 0, 1, 1}), Doubles({3, 2, 1, 0})) == 0.0);
  CHECK(dishload::RocAuc(Ints({1, 0, 1, 0}), Doubles({1, 1, 1, 1})) == Approx(0.5));
  // one tie between a positive and a negative: pairs (p1>n1: 1, p1=n2: 0.5, p2>n1: 1, p2>n2: 1) / 4
  CHECK(dishload::RocAuc(Ints({1, 0, 1, 0}), Doubles({2, 0, 3, 2})) == Approx(3.5 / 4));
  CHECK_THROWS_AS(dishload::RocAuc(Ints({1, 1}), Doubles({1, 2})), dishload::InvalidInput);
}

TEST_CASE("metrics: expected picks until a valid one, ranked and random", "[learn][metrics]") {
  // Strict ranking: the first valid one is third.
  CHECK(dishload::ExpectedPicksRanked(Ints({0, 1, 0, 1}), Doubles({9, 7, 8, 1})) == 3.0);
  // Ties: two above, then a group of 3 with 2 valid: 2 + (3 + 1) / (2 + 1).
  const Eigen::VectorXi l = Ints({0, 0, 1, 0, 1, 1});
  const Eigen::VectorXd s = Doubles({5, 5, 3, 3, 3, 0});
  CHECK(dishload::ExpectedPicksRanked(l, s) == Approx(2.0 + 4.0 / 3.0));
  CHECK(dishload::ExpectedPicksRanked(l, s) == Approx(BruteForceRanked(l, s)));
  // All tied = random selection: (N + 1) / (K + 1).
  const Eigen::VectorXi l2 = Ints({0, 1, 0, 0, 1, 0, 0});
  CHECK(dishload::ExpectedPicksRanked(l2, Eigen::VectorXd::Zero(7)) == Approx(8.0 / 3.0));
  CHECK(dishload::ExpectedPicksRandom(l2) == Approx(8.0 / 3.0));
  CHECK(BruteForceRanked(l2, Eigen::VectorXd::Zero(7)) == Approx(8.0 / 3.0));
  // Random tables against enumeration.
  dishload::Pcg32 rng(dishload::test::TestSeed(31));
  for (int rep = 0; rep < 20; ++rep) {
    const int n = 6;
    Eigen::VectorXi lab(n);
    Eigen::VectorXd sc(n);
    for (int i = 0; i < n; ++i) {
      lab[i] = rng.Uniform() < 0.4 ? 1 : 0;
      sc[i] = static_cast<double>(rng.Below(3));
    }
    if (lab.sum() == 0) lab[rng.Below(n)] = 1;
    CAPTURE(rep);
    CHECK(dishload::ExpectedPicksRanked(lab, sc) == Approx(BruteForceRanked(lab, sc)).epsilon(1e-12));
  }
  CHECK(dishload::ExpectedPicksRandom(10, 0) == std::numeric_limits<double>::infinity());
  CHECK(dishload::ExpectedPicksRanked(Ints({0, 0}), Doubles({1, 2})) == std::numeric_limits<double>::infinity());
  CHECK(dishload::ExpectedPicksRandom(1, 1) == 1.0);
  CHECK_THROWS_AS(dishload::ExpectedPicksRandom(3, 4), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::ExpectedPicksRanked(Eigen::VectorXi(0), Eigen::VectorXd(0)), dishload::InvalidInput);
}

TEST_CASE("metrics: expected picks on subsets agree with exhaustive enumeration of the subsets", "[learn][metrics]") {
  // 9 candidates, 3 valid, distinct scores except one tie; subsets of 4. The exact conditional means over
  // all C(9, 4) = 126 subsets holding a valid one, against the Monte Carlo estimate of 20000 draws.
  const Eigen::VectorXi labels = (Eigen::VectorXi(9) << 0, 1, 0, 0, 1, 0, 0, 1, 0).finished();
  const Eigen::VectorXd scores = (Eigen::VectorXd(9) << 0.9, 0.8, 0.8, 0.7, 0.3, 0.6, 0.5, 0.1, 0.95).finished();
  double ranked = 0, random = 0;
  int subsets = 0;
  for (int mask = 0; mask < (1 << 9); ++mask) {
    if (__builtin_popcount(static_cast<unsigned>(mask)) != 4) continue;
    std::vector<int> l;
    std::vector<double> s;
    for (int i = 0; i < 9; ++i) {
      if (!(mask >> i & 1)) continue;
      l.push_back(labels[i]);
      s.push_back(scores[i]);
    }
    const int k = std::accumulate(l.begin(), l.end(), 0);
    if (k == 0) continue;
    ranked += dishload::ExpectedPicksRanked(Eigen::Map<Eigen::VectorXi>(l.data(), 4),
                                            Eigen::Map<Eigen::VectorXd>(s.data(), 4));
    random += dishload::ExpectedPicksRandom(4, k);
    ++subsets;
  }
  REQUIRE(subsets == 126 - 15);  // C(6, 4) = 15 subsets hold no valid candidate
  ranked /= subsets;
  random /= subsets;
  const dishload::SubsetPicks mc = dishload::ExpectedPicksOnSubsets(labels, scores, 4, 20000, 3);
  // Monte Carlo: the per-subset values lie in [1, 4], so the standard error is below 1.5 / sqrt(20000) ~ 0.011.
  CHECK(mc.ranked == Approx(ranked).margin(0.05));
  CHECK(mc.random == Approx(random).margin(0.05));
  // The full set (or more) gives the plain figures exactly; bad arguments throw.
  const dishload::SubsetPicks full = dishload::ExpectedPicksOnSubsets(labels, scores, 9);
  CHECK(full.ranked == dishload::ExpectedPicksRanked(labels, scores));
  CHECK(full.random == dishload::ExpectedPicksRandom(labels));
  CHECK_THROWS_AS(dishload::ExpectedPicksOnSubsets(labels, scores, 0), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::ExpectedPicksOnSubsets(Eigen::VectorXi::Zero(9), scores, 4), dishload::InvalidInput);
}
