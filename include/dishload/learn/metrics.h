#pragma once
/// @file
/// Classification metrics and the paper's section V measure: the expected number of placing points one
/// must try (validate by simulation) until a valid one is found, when trying them in the classifier's
/// ranked order versus at random.
///
/// Labels are 0 / 1 (1 = valid placing point); predictions are 0 / 1; scores are any real numbers where
/// larger means "more likely valid" (decision values or probabilities).

#include <cstdint>

#include <Eigen/Core>

namespace dishload {

struct ConfusionCounts {
  int true_positive{0};
  int false_positive{0};
  int true_negative{0};
  int false_negative{0};
  int total() const { return true_positive + false_positive + true_negative + false_negative; }
  /// Fraction of wrong predictions (0 when there are none).
  double Error() const;
  /// Mean of the per-class error rates (false-negative rate and false-positive rate); a class that is
  /// absent contributes nothing (the mean is over the classes present).
  double BalancedError() const;
};

/// Counts of (label, prediction) pairs. Throws InvalidInput on mismatched sizes or values not in {0, 1}.
ConfusionCounts Confusion(const Eigen::VectorXi& labels, const Eigen::VectorXi& predicted);

/// 1 where score > threshold, else 0.
Eigen::VectorXi Threshold(const Eigen::VectorXd& scores, double threshold = 0.0);

/// Area under the ROC curve, the probability that a random positive outscores a random negative, ties
/// counting one half (Mann-Whitney U / (n+ n-)). Throws InvalidInput on a single class, mismatched sizes or
/// non-finite scores.
double RocAuc(const Eigen::VectorXi& labels, const Eigen::VectorXd& scores);

/// Expected number of candidates drawn, in order of decreasing score, until the first valid one (label 1)
/// is drawn, candidates with equal scores being drawn in uniformly random order. If the first tied group
/// that contains a valid candidate has g members, v of them valid, and m candidates score higher, the
/// expectation is m + (g + 1) / (v + 1). Returns +infinity when no candidate is valid. Throws InvalidInput
/// on mismatched sizes, no candidates or non-finite scores.
double ExpectedPicksRanked(const Eigen::VectorXi& labels, const Eigen::VectorXd& scores);

/// The two expected picks when only `subset_size` candidates are on offer, as a placer that samples that
/// many placing points (the paper's held-out set is 102): the means over `draws` uniformly random subsets of
/// that size (Pcg32(seed); subsets without a valid candidate are drawn again, so both figures are
/// conditioned on at least one valid candidate) of ExpectedPicksRanked and of ExpectedPicksRandom on the
/// subset. A subset_size >= the number of candidates gives the full set's figures. Unlike those, they do
/// not grow with the number of held-out candidates, so learning-curve points of different size compare.
/// Throws InvalidInput as ExpectedPicksRanked, on no valid candidate, subset_size < 1 or draws < 1.
struct SubsetPicks {
  double ranked{0.0};
  double random{0.0};
};
SubsetPicks ExpectedPicksOnSubsets(const Eigen::VectorXi& labels, const Eigen::VectorXd& scores, int subset_size,
                                   int draws = 1000, std::uint64_t seed = 1);

/// Expected number of candidates drawn uniformly at random without replacement until the first valid one:
/// (N + 1) / (K + 1) for K valid among N. +infinity when K = 0. Throws InvalidInput on N < 1 or K outside
/// [0, N].
double ExpectedPicksRandom(int num_candidates, int num_valid);
/// The same with K and N counted from labels.
double ExpectedPicksRandom(const Eigen::VectorXi& labels);

}  // namespace dishload
