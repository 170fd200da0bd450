// Training and prediction times of the placement classifiers on n x 36 synthetic examples, single thread
// (OMP_NUM_THREADS is forced to 1 for the trainers; the feature batch is also timed on one thread).
//   bench_learn [n = 10000] [csv path: also write the examples, for timing other libraries on them]
// Prints a table and one JSON line.
#include <omp.h>

#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "dishload/core/random.h"
#include "dishload/learn/classifier.h"
#include "dishload/learn/logistic_regression.h"
#include "dishload/learn/metrics.h"
#include "dishload/learn/placement_features.h"
#include "dishload/learn/svm.h"

namespace {
// Process CPU seconds (the honest single-thread cost on a shared machine); wall time is printed at the end.
struct Clock {
  std::clock_t cpu;
  std::chrono::steady_clock::time_point wall;
};
Clock Now() { return {std::clock(), std::chrono::steady_clock::now()}; }
double Seconds(const Clock& t0) { return static_cast<double>(std::clock() - t0.cpu) / CLOCKS_PER_SEC; }
}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 10000;
  const int d = dishload::kNumPlacementFeatures;
  omp_set_num_threads(1);
  Eigen::setNbThreads(1);
  // Overlapping classes with a nonlinear part (like the fixture): label from a noisy score.
  dishload::Pcg32 rng(20261212);
  Eigen::MatrixXd X(n, d);
  Eigen::VectorXi y(n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < d; ++k) X(i, k) = rng.Normal();
    const double z = 0.8 * X(i, 0) - 0.5 * X(i, 3) + 0.6 * X(i, 30) + std::sin(2.0 * X(i, 31)) - 0.4;
    y[i] = rng.Uniform() < 1.0 / (1.0 + std::exp(-2.0 * z)) ? 1 : 0;
  }
  if (argc > 2) {
    std::FILE* f = std::fopen(argv[2], "w");
    if (!f) return 2;
    for (int i = 0; i < n; ++i) {
      std::fprintf(f, "%d", y[i]);
      for (int k = 0; k < d; ++k) std::fprintf(f, ",%.17g", X(i, k));
      std::fprintf(f, "\n");
    }
    std::fclose(f);
  }
  const dishload::Standardizer st = dishload::Standardizer::Fit(X);
  const Eigen::MatrixXd Z = st.Apply(X);
  std::printf("n = %d, d = %d, positives %d, 1 thread\n", n, d, dishload::CountPositives(y));
  std::printf("%-34s %10s %10s %12s\n", "trainer", "cpu s", "train err", "iters");
  const Clock start = Now();

  Clock t0 = Now();
  dishload::LogisticReport lr;
  const auto lm = dishload::TrainLogistic(Z, y, {}, dishload::LogisticConfig{}, &lr);
  const double t_lr = Seconds(t0);
  const double e_lr = dishload::Confusion(y, dishload::Threshold(lm.Decision(Z))).Error();
  std::printf("%-34s %10.3f %10.4f %12d\n", "logistic (Newton, lambda 1)", t_lr, e_lr, lr.iterations);

  t0 = Now();
  dishload::SvmReport ls;
  dishload::LinearSvmConfig lc;
  lc.C = 1.0;
  lc.tolerance = 1e-3;
  const auto lsm = dishload::TrainLinearSvm(Z, y, {}, lc, &ls);
  const double t_ls = Seconds(t0);
  const double e_ls = dishload::Confusion(y, dishload::Threshold(lsm.Decision(Z))).Error();
  std::printf("%-34s %10.3f %10.4f %12d\n", "linear SVM (dual CD, C 1, eps 1e-3)", t_ls, e_ls, ls.iterations);

  t0 = Now();
  dishload::SvmReport rs;
  dishload::RbfSvmConfig rc;
  rc.C = 1.0;
  rc.gamma = 1.0 / d;
  const auto rm = dishload::TrainRbfSvm(Z, y, {}, rc, &rs);
  const double t_rbf = Seconds(t0);
  t0 = Now();
  const Eigen::VectorXd fr = rm.Decision(Z);
  const double t_rbf_pred = Seconds(t0);
  const double e_rbf = dishload::Confusion(y, dishload::Threshold(fr)).Error();
  std::printf("%-34s %10.3f %10.4f %12d  (%d SVs; predicting %d: %.3f s)\n", "RBF SVM (SMO, C 1, gamma 1/36)", t_rbf,
              e_rbf, rs.iterations, static_cast<int>(rm.dual_coef.size()), n, t_rbf_pred);

  t0 = Now();
  dishload::TrainerConfig tc;
  tc.kind = dishload::ModelKind::kRbfSvm;
  const auto cl = dishload::TrainClassifier(X, y, tc);
  const double t_full = Seconds(t0);
  std::printf("%-34s %10.3f\n", "RBF + Platt (5-fold CV), total", t_full);

  std::printf("wall time for everything: %.3f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start.wall).count());
  std::printf("{\"bench\":\"learn\",\"n\":%d,\"logistic_s\":%.4f,\"linear_svm_s\":%.4f,\"rbf_svm_s\":%.4f,"
              "\"rbf_platt_cv_s\":%.4f,\"rbf_sv\":%d}\n",
              n, t_lr, t_ls, t_rbf, t_full, static_cast<int>(rm.dual_coef.size()));
  return cl.has_platt ? 0 : 1;
}
