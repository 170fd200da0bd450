#include "dishload/learn/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "dishload/core/error.h"
#include "dishload/core/random.h"

namespace dishload {

namespace {
void CheckLabels(const Eigen::VectorXi& labels, const char* what) {
  for (Eigen::Index i = 0; i < labels.size(); ++i)
    DISHLOAD_THROW_UNLESS(labels[i] == 0 || labels[i] == 1,
                          what << " " << i << " is " << labels[i] << ", must be 0 or 1");
}
void CheckScores(const Eigen::VectorXi& labels, const Eigen::VectorXd& scores) {
  DISHLOAD_THROW_UNLESS(labels.size() == scores.size(),
                        labels.size() << " labels but " << scores.size() << " scores");
  DISHLOAD_THROW_UNLESS(scores.allFinite(), "scores must be finite");
  CheckLabels(labels, "label");
}
// Indices sorted by decreasing score, stable.
std::vector<int> RankDescending(const Eigen::VectorXd& scores) {
  std::vector<int> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return scores[a] > scores[b]; });
  return order;
}
}  // namespace

double ConfusionCounts::Error() const {
  const int n = total();
  return n == 0 ? 0.0 : static_cast<double>(false_positive + false_negative) / n;
}

double ConfusionCounts::BalancedError() const {
  const int pos = true_positive + false_negative, neg = true_negative + false_positive;
  double sum = 0.0;
  int classes = 0;
  if (pos > 0) {
    sum += static_cast<double>(false_negative) / pos;
    ++classes;
  }
  if (neg > 0) {
    sum += static_cast<double>(false_positive) / neg;
    ++classes;
  }
  return classes == 0 ? 0.0 : sum / classes;
}

ConfusionCounts Confusion(const Eigen::VectorXi& labels, const Eigen::VectorXi& predicted) {
  DISHLOAD_THROW_UNLESS(labels.size() == predicted.size(),
                        labels.size() << " labels but " << predicted.size() << " predictions");
  CheckLabels(labels, "label");
  CheckLabels(predicted, "prediction");
  ConfusionCounts c;
  for (Eigen::Index i = 0; i < labels.size(); ++i) {
    if (labels[i] == 1) (predicted[i] == 1 ? c.true_positive : c.false_negative)++;
    else (predicted[i] == 1 ? c.false_positive : c.true_negative)++;
  }
  return c;
}

Eigen::VectorXi Threshold(const Eigen::VectorXd& scores, double threshold) {
  return (scores.array() > threshold).cast<int>();
}

double RocAuc(const Eigen::VectorXi& labels, const Eigen::VectorXd& scores) {
  CheckScores(labels, scores);
  const int n = static_cast<int>(labels.size());
  const int pos = static_cast<int>((labels.array() == 1).count()), neg = n - pos;
  DISHLOAD_THROW_UNLESS(pos > 0 && neg > 0, "ROC AUC needs both classes, got " << pos << " positive, " << neg
                                                                               << " negative");
  // Mid-ranks in ascending order of score; U = sum of positive ranks - pos (pos + 1) / 2.
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return scores[a] < scores[b]; });
  double rank_sum = 0.0;
  for (int a = 0; a < n;) {
    int b = a;
    while (b + 1 < n && scores[order[b + 1]] == scores[order[a]]) ++b;
    const double mid = 0.5 * (a + b) + 1.0;
    for (int k = a; k <= b; ++k)
      if (labels[order[k]] == 1) rank_sum += mid;
    a = b + 1;
  }
  const double u = rank_sum - 0.5 * pos * (pos + 1.0);
  return u / (static_cast<double>(pos) * neg);
}

double ExpectedPicksRanked(const Eigen::VectorXi& labels, const Eigen::VectorXd& scores) {
  CheckScores(labels, scores);
  DISHLOAD_THROW_UNLESS(labels.size() > 0, "expected picks: no candidates");
  const std::vector<int> order = RankDescending(scores);
  const int n = static_cast<int>(order.size());
  int before = 0;
  for (int a = 0; a < n;) {
    int b = a;
    while (b + 1 < n && scores[order[b + 1]] == scores[order[a]]) ++b;
    const int g = b - a + 1;
    int v = 0;
    for (int k = a; k <= b; ++k) v += labels[order[k]];
    if (v > 0) return before + (g + 1.0) / (v + 1.0);
    before += g;
    a = b + 1;
  }
  return std::numeric_limits<double>::infinity();
}

SubsetPicks ExpectedPicksOnSubsets(const Eigen::VectorXi& labels, const Eigen::VectorXd& scores, int subset_size,
                                   int draws, std::uint64_t seed) {
  CheckScores(labels, scores);
  const int n = static_cast<int>(labels.size());
  DISHLOAD_THROW_UNLESS(n > 0, "expected picks: no candidates");
  DISHLOAD_THROW_UNLESS(subset_size >= 1 && draws >= 1,
                        "expected picks on subsets: subset_size " << subset_size << " and draws " << draws
                                                                  << " must be >= 1");
  const int valid = static_cast<int>((labels.array() == 1).count());
  DISHLOAD_THROW_UNLESS(valid > 0, "expected picks on subsets: no valid candidate among " << n);
  if (subset_size >= n) return {ExpectedPicksRanked(labels, scores), ExpectedPicksRandom(labels)};
  Pcg32 rng(seed);
  std::vector<int> index(static_cast<std::size_t>(n));
  Eigen::VectorXi sub_labels(subset_size);
  Eigen::VectorXd sub_scores(subset_size);
  SubsetPicks sum;
  long long attempts = 0;
  for (int d = 0; d < draws;) {
    DISHLOAD_THROW_UNLESS(++attempts <= 1000LL * draws,
                          "expected picks on subsets: subsets of " << subset_size << " of " << n
                                                                   << " candidates almost never hold one of the "
                                                                   << valid << " valid");
    // Partial Fisher-Yates: the first subset_size entries of a fresh permutation.
    for (int i = 0; i < n; ++i) index[static_cast<std::size_t>(i)] = i;
    int k = 0;
    for (int i = 0; i < subset_size; ++i) {
      const int j = i + static_cast<int>(rng.Below(static_cast<std::uint32_t>(n - i)));
      std::swap(index[static_cast<std::size_t>(i)], index[static_cast<std::size_t>(j)]);
      sub_labels[i] = labels[index[static_cast<std::size_t>(i)]];
      sub_scores[i] = scores[index[static_cast<std::size_t>(i)]];
      k += sub_labels[i];
    }
    if (k == 0) continue;  // no valid candidate on offer: drawn again
    sum.ranked += ExpectedPicksRanked(sub_labels, sub_scores);
    sum.random += ExpectedPicksRandom(subset_size, k);
    ++d;
  }
  return {sum.ranked / draws, sum.random / draws};
}

double ExpectedPicksRandom(int num_candidates, int num_valid) {
  DISHLOAD_THROW_UNLESS(num_candidates >= 1 && num_valid >= 0 && num_valid <= num_candidates,
                        "expected picks: need N >= 1 and 0 <= K <= N, got N = " << num_candidates
                                                                               << ", K = " << num_valid);
  if (num_valid == 0) return std::numeric_limits<double>::infinity();
  return (num_candidates + 1.0) / (num_valid + 1.0);
}

double ExpectedPicksRandom(const Eigen::VectorXi& labels) {
  CheckLabels(labels, "label");
  return ExpectedPicksRandom(static_cast<int>(labels.size()), static_cast<int>((labels.array() == 1).count()));
}

}  // namespace dishload
