// Linear SVM by dual coordinate descent, RBF SVM by SMO (WSS 2), Platt scaling. See svm.h.
#include "dishload/learn/svm.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/learn/dataset.h"

namespace dishload {

// ---------------------------------------------------------------------------------------------------------
// Linear SVM: Hsieh et al. 2008, Algorithm 1 (L1 loss: D_ii = 0, U = C c_i).

Eigen::VectorXd LinearSvmModel::Decision(const Eigen::MatrixXd& X) const {
  DISHLOAD_THROW_UNLESS(X.cols() == weights.size(),
                        "linear SVM has " << weights.size() << " weights, data has " << X.cols() << " features");
  return (X * weights).array() + bias;
}

LinearSvmModel TrainLinearSvm(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const Eigen::VectorXd& weights,
                              const LinearSvmConfig& config, SvmReport* report) {
  ValidateTrainingSet(X, y, weights, "linear SVM");
  DISHLOAD_THROW_UNLESS(std::isfinite(config.C) && config.C > 0.0, "linear SVM: C must be finite and > 0, got " << config.C);
  DISHLOAD_THROW_UNLESS(std::isfinite(config.bias_scale) && config.bias_scale >= 0.0,
                        "linear SVM: bias_scale must be finite and >= 0, got " << config.bias_scale);
  DISHLOAD_THROW_UNLESS(config.tolerance > 0.0 && config.max_epochs >= 1,
                        "linear SVM: tolerance must be > 0 and max_epochs >= 1, got " << config.tolerance << ", "
                                                                                      << config.max_epochs);
  const int n = static_cast<int>(X.rows());
  const Eigen::Index d = X.cols();
  const double B = config.bias_scale;
  // Row-major copy so that x_i is contiguous.
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Xr = X;
  Eigen::VectorXd s(n), U(n), Qii(n);
  for (int i = 0; i < n; ++i) {
    s[i] = y[i] == 1 ? 1.0 : -1.0;
    U[i] = config.C * (weights.size() ? weights[i] : 1.0);
    Qii[i] = Xr.row(i).squaredNorm() + B * B;
  }
  Eigen::VectorXd alpha = Eigen::VectorXd::Zero(n), w = Eigen::VectorXd::Zero(d);
  double wb = 0.0;
  // Shrinking (Hsieh et al. 2008, section 3.2 / LIBLINEAR): a variable at a bound whose gradient points out of
  // the box by more than last pass's extreme projected gradient leaves the active set; when the active set
  // has converged, everything is reactivated and checked once more, so the stopping test is on all n.
  std::vector<int> active(n);
  std::iota(active.begin(), active.end(), 0);
  Pcg32 rng(config.seed);
  SvmReport rep;
  const double inf = std::numeric_limits<double>::infinity();
  double gap = inf, pg_max_old = inf, pg_min_old = -inf;
  for (rep.iterations = 0; rep.iterations < config.max_epochs;) {
    const int m_active = static_cast<int>(active.size());
    for (int k = m_active - 1; k > 0; --k) std::swap(active[k], active[rng.Below(static_cast<std::uint32_t>(k + 1))]);
    double pg_max = -inf, pg_min = inf;
    std::size_t keep = 0;
    for (std::size_t q = 0; q < active.size(); ++q) {
      const int i = active[q];
      if (Qii[i] <= 0.0) continue;  // a zero example without bias: its alpha does not change the model
      const double G = s[i] * (Xr.row(i).dot(w) + B * wb) - 1.0;
      double PG = G;
      if (alpha[i] <= 0.0) {
        if (G > pg_max_old) continue;  // shrink
        PG = std::min(G, 0.0);
      } else if (alpha[i] >= U[i]) {
        if (G < pg_min_old) continue;  // shrink
        PG = std::max(G, 0.0);
      }
      active[keep++] = i;
      pg_max = std::max(pg_max, PG);
      pg_min = std::min(pg_min, PG);
      if (PG == 0.0) continue;
      const double old = alpha[i];
      alpha[i] = std::min(std::max(old - G / Qii[i], 0.0), U[i]);
      const double delta = (alpha[i] - old) * s[i];
      w += delta * Xr.row(i).transpose();
      wb += delta * B;
    }
    active.resize(keep);
    ++rep.iterations;
    if (active.empty()) pg_max = pg_min = 0.0;
    gap = pg_max - pg_min;
    if (gap < config.tolerance) {
      if (static_cast<int>(active.size()) == n) break;
      active.resize(n);  // verify on the full set
      std::iota(active.begin(), active.end(), 0);
      pg_max_old = inf;
      pg_min_old = -inf;
      gap = inf;
      continue;
    }
    pg_max_old = pg_max <= 0.0 ? inf : pg_max;
    pg_min_old = pg_min >= 0.0 ? -inf : pg_min;
  }
  rep.gap = gap;
  rep.converged = gap < config.tolerance;
  rep.alpha = alpha;
  rep.upper = U;
  if (report) *report = rep;
  LinearSvmModel m;
  m.weights = w;
  m.bias = B * wb;
  return m;
}

// ---------------------------------------------------------------------------------------------------------
// RBF SVM: SMO with WSS 2 (Fan, Chen & Lin 2005), following LIBSVM's Solver without shrinking.

namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// LRU cache of kernel rows K(i, .).
class KernelRows {
 public:
  KernelRows(const RowMatrix& X, double gamma, double megabytes) : X_(X), gamma_(gamma) {
    n_ = static_cast<int>(X.rows());
    norms_ = X.rowwise().squaredNorm();
    const double bytes_per_row = 8.0 * std::max(1, n_);
    capacity_ = static_cast<int>(std::clamp(megabytes * 1048576.0 / bytes_per_row, 2.0, static_cast<double>(n_)));
    slot_of_.assign(n_, -1);
    rows_.reserve(capacity_);  // row pointers handed out stay valid: no reallocation
  }

  const double* Row(int i) {
    int slot = slot_of_[i];
    if (slot < 0) {
      if (static_cast<int>(rows_.size()) < capacity_) {
        slot = static_cast<int>(rows_.size());
        rows_.emplace_back(n_);
        owner_.push_back(-1);
        stamp_.push_back(0);
      } else {
        slot = static_cast<int>(std::min_element(stamp_.begin(), stamp_.end()) - stamp_.begin());
        slot_of_[owner_[slot]] = -1;
      }
      Eigen::VectorXd& r = rows_[slot];
      r.noalias() = X_ * X_.row(i).transpose();
      // Vectorised exp (Eigen's packet math); squared distances clamped at 0 against rounding.
      r = (-gamma_ * (norms_.array() + norms_[i] - 2.0 * r.array()).cwiseMax(0.0)).exp().matrix();
      owner_[slot] = i;
      slot_of_[i] = slot;
    }
    stamp_[slot] = ++clock_;
    return rows_[slot].data();
  }

 private:
  const RowMatrix& X_;
  double gamma_;
  int n_ = 0, capacity_ = 2;
  Eigen::VectorXd norms_;
  std::vector<Eigen::VectorXd> rows_;
  std::vector<int> owner_;
  std::vector<long long> stamp_;
  std::vector<int> slot_of_;
  long long clock_ = 0;
};

}  // namespace

int KernelSvmModel::num_support(int label) const {
  return static_cast<int>(label == 1 ? (dual_coef.array() > 0.0).count() : (dual_coef.array() < 0.0).count());
}

Eigen::VectorXd RbfDecision(const Eigen::MatrixXd& support_vectors, const Eigen::VectorXd& dual_coef, double bias,
                            double gamma, const Eigen::MatrixXd& X) {
  DISHLOAD_THROW_UNLESS(X.cols() == support_vectors.cols() && support_vectors.rows() == dual_coef.size(),
                        "kernel SVM has " << support_vectors.rows() << " x " << support_vectors.cols()
                                          << " support vectors and " << dual_coef.size()
                                          << " coefficients; data has " << X.cols() << " features");
  Eigen::VectorXd out(X.rows());
  const Eigen::ArrayXd sv_norm = support_vectors.rowwise().squaredNorm().array();
  // Blocks of query rows: one matrix product per block (#SV by block), then exp and a matrix-vector product.
  constexpr Eigen::Index kBlock = 256;
  for (Eigen::Index r0 = 0; r0 < X.rows(); r0 += kBlock) {
    const Eigen::Index m = std::min(kBlock, X.rows() - r0);
    const Eigen::MatrixXd Q = X.middleRows(r0, m);
    Eigen::MatrixXd D = support_vectors * Q.transpose();  // #SV by m dot products
    const Eigen::ArrayXd qn = Q.rowwise().squaredNorm().array();
    for (Eigen::Index c = 0; c < m; ++c)
      D.col(c) = (-gamma * (sv_norm + qn[c] - 2.0 * D.col(c).array()).cwiseMax(0.0)).exp().matrix();
    out.segment(r0, m) = (D.transpose() * dual_coef).array() + bias;
  }
  return out;
}

Eigen::VectorXd KernelSvmModel::Decision(const Eigen::MatrixXd& X) const {
  return RbfDecision(support_vectors, dual_coef, bias, gamma, X);
}

KernelSvmModel TrainRbfSvm(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const Eigen::VectorXd& weights,
                           const RbfSvmConfig& config, SvmReport* report) {
  ValidateTrainingSet(X, y, weights, "RBF SVM");
  DISHLOAD_THROW_UNLESS(std::isfinite(config.C) && config.C > 0.0, "RBF SVM: C must be finite and > 0, got " << config.C);
  DISHLOAD_THROW_UNLESS(std::isfinite(config.gamma) && config.gamma > 0.0,
                        "RBF SVM: gamma must be finite and > 0, got " << config.gamma);
  DISHLOAD_THROW_UNLESS(config.tolerance > 0.0 && config.max_iterations >= 0 && config.cache_megabytes >= 0.0,
                        "RBF SVM: tolerance must be > 0, max_iterations >= 0, cache >= 0; got "
                            << config.tolerance << ", " << config.max_iterations << ", " << config.cache_megabytes);
  const int n = static_cast<int>(X.rows());
  const RowMatrix Xr = X;
  KernelRows K(Xr, config.gamma, config.cache_megabytes);
  constexpr double kTau = 1e-12;
  Eigen::VectorXd s(n), U(n);
  for (int i = 0; i < n; ++i) {
    s[i] = y[i] == 1 ? 1.0 : -1.0;
    U[i] = config.C * (weights.size() ? weights[i] : 1.0);
  }
  Eigen::VectorXd alpha = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd G = Eigen::VectorXd::Constant(n, -1.0);  // gradient of the dual, Q a - e
  const long long max_iter =
      config.max_iterations > 0 ? config.max_iterations : std::max<long long>(10000000LL, 100LL * n);
  auto is_up = [&](int t) { return (s[t] > 0 && alpha[t] < U[t]) || (s[t] < 0 && alpha[t] > 0); };
  auto is_low = [&](int t) { return (s[t] > 0 && alpha[t] > 0) || (s[t] < 0 && alpha[t] < U[t]); };
  SvmReport rep;
  double gap = std::numeric_limits<double>::infinity();
  long long iter = 0;
  for (; iter < max_iter; ++iter) {
    // Working set: i maximises -s_t G_t over I_up; j minimises -b^2 / a over I_low with b > 0 (WSS 2).
    double gmax = -std::numeric_limits<double>::infinity();
    int i = -1;
    for (int t = 0; t < n; ++t)
      if (is_up(t) && -s[t] * G[t] >= gmax) {  // ties go to the last index, as in LIBSVM
        gmax = -s[t] * G[t];
        i = t;
      }
    if (i < 0) break;
    const double* Ki = K.Row(i);
    double gmax2 = -std::numeric_limits<double>::infinity(), best = std::numeric_limits<double>::infinity();
    int j = -1;
    for (int t = 0; t < n; ++t) {
      if (!is_low(t)) continue;
      const double v = s[t] * G[t];
      gmax2 = std::max(gmax2, v);
      const double b = gmax + v;
      if (b > 0.0) {
        double a = 2.0 - 2.0 * Ki[t];  // K_ii + K_tt - 2 K_it, K_ii = 1 for the RBF kernel
        if (a <= 0.0) a = kTau;
        const double obj = -(b * b) / a;
        if (obj < best) {
          best = obj;
          j = t;
        }
      }
    }
    gap = gmax + gmax2;
    if (gap < config.tolerance || j < 0) break;
    const double* Kj = K.Row(j);
    Ki = K.Row(i);  // may have been evicted by fetching row j when the cache holds two rows
    const double Qij = s[i] * s[j] * Ki[j];
    const double old_i = alpha[i], old_j = alpha[j];
    const double Ci = U[i], Cj = U[j];
    if (s[i] != s[j]) {
      double quad = 2.0 + 2.0 * Qij;
      if (quad <= 0.0) quad = kTau;
      const double delta = (-G[i] - G[j]) / quad;
      const double diff = alpha[i] - alpha[j];
      alpha[i] += delta;
      alpha[j] += delta;
      if (diff > 0) {
        if (alpha[j] < 0) { alpha[j] = 0; alpha[i] = diff; }
      } else {
        if (alpha[i] < 0) { alpha[i] = 0; alpha[j] = -diff; }
      }
      if (diff > Ci - Cj) {
        if (alpha[i] > Ci) { alpha[i] = Ci; alpha[j] = Ci - diff; }
      } else {
        if (alpha[j] > Cj) { alpha[j] = Cj; alpha[i] = Cj + diff; }
      }
    } else {
      double quad = 2.0 - 2.0 * Qij;
      if (quad <= 0.0) quad = kTau;
      const double delta = (G[i] - G[j]) / quad;
      const double sum = alpha[i] + alpha[j];
      alpha[i] -= delta;
      alpha[j] += delta;
      if (sum > Ci) {
        if (alpha[i] > Ci) { alpha[i] = Ci; alpha[j] = sum - Ci; }
      } else {
        if (alpha[j] < 0) { alpha[j] = 0; alpha[i] = sum; }
      }
      if (sum > Cj) {
        if (alpha[j] > Cj) { alpha[j] = Cj; alpha[i] = sum - Cj; }
      } else {
        if (alpha[i] < 0) { alpha[i] = 0; alpha[j] = sum; }
      }
    }
    const double di = (alpha[i] - old_i) * s[i], dj = (alpha[j] - old_j) * s[j];
    // G_t += Q_ti d alpha_i + Q_tj d alpha_j, Q_tk = s_t s_k K_tk.
    for (int t = 0; t < n; ++t) G[t] += s[t] * (Ki[t] * di + Kj[t] * dj);
  }
  rep.iterations = static_cast<int>(std::min<long long>(iter, std::numeric_limits<int>::max()));
  rep.gap = gap;
  rep.converged = gap < config.tolerance;

  // rho (LIBSVM's calculate_rho): mean of s_t G_t over free alphas, else the middle of the feasible range.
  double ub = std::numeric_limits<double>::infinity(), lb = -ub, sum_free = 0.0;
  int num_free = 0;
  for (int t = 0; t < n; ++t) {
    const double yG = s[t] * G[t];
    if (alpha[t] >= U[t]) {
      if (s[t] < 0) ub = std::min(ub, yG);
      else lb = std::max(lb, yG);
    } else if (alpha[t] <= 0.0) {
      if (s[t] > 0) ub = std::min(ub, yG);
      else lb = std::max(lb, yG);
    } else {
      ++num_free;
      sum_free += yG;
    }
  }
  const double rho = num_free > 0 ? sum_free / num_free : 0.5 * (ub + lb);

  KernelSvmModel m;
  m.gamma = config.gamma;
  m.bias = -rho;
  const int num_sv = static_cast<int>((alpha.array() > 0.0).count());
  m.support_vectors.resize(num_sv, X.cols());
  m.dual_coef.resize(num_sv);
  for (int t = 0, k = 0; t < n; ++t)
    if (alpha[t] > 0.0) {
      m.support_vectors.row(k) = X.row(t);
      m.dual_coef[k++] = s[t] * alpha[t];
    }
  rep.alpha = alpha;
  rep.upper = U;
  if (report) *report = rep;
  return m;
}

// ---------------------------------------------------------------------------------------------------------
// Platt scaling, Lin, Lin & Weng 2007, Appendix (pseudo code of the improved algorithm).

double PlattScaling::Probability(double decision) const {
  const double t = a * decision + b;
  return t >= 0.0 ? std::exp(-t) / (1.0 + std::exp(-t)) : 1.0 / (1.0 + std::exp(t));
}

PlattScaling FitPlatt(const Eigen::VectorXd& decision, const Eigen::VectorXi& y) {
  DISHLOAD_THROW_UNLESS(decision.size() == y.size() && y.size() > 0,
                        "Platt scaling: " << decision.size() << " decision values for " << y.size() << " labels");
  DISHLOAD_THROW_UNLESS(decision.allFinite(), "Platt scaling: decision values must be finite");
  const int n = static_cast<int>(y.size());
  const int prior1 = CountPositives(y), prior0 = n - prior1;
  for (int i = 0; i < n; ++i)
    DISHLOAD_THROW_UNLESS(y[i] == 0 || y[i] == 1, "Platt scaling: label " << i << " is " << y[i]);
  DISHLOAD_THROW_UNLESS(prior1 > 0 && prior0 > 0, "Platt scaling needs both classes, got " << prior1
                                                      << " positive and " << prior0 << " negative");
  const double hi = (prior1 + 1.0) / (prior1 + 2.0), lo = 1.0 / (prior0 + 2.0);
  Eigen::VectorXd t(n);
  for (int i = 0; i < n; ++i) t[i] = y[i] == 1 ? hi : lo;
  auto objective = [&](double A, double B) {
    double f = 0.0;
    for (int i = 0; i < n; ++i) {
      const double z = decision[i] * A + B;
      f += z >= 0.0 ? t[i] * z + std::log1p(std::exp(-z)) : (t[i] - 1.0) * z + std::log1p(std::exp(z));
    }
    return f;
  };
  const int max_iter = 100;
  const double min_step = 1e-10, sigma = 1e-12, eps = 1e-5;
  double A = 0.0, B = std::log((prior0 + 1.0) / (prior1 + 1.0));
  double fval = objective(A, B);
  for (int it = 0; it < max_iter; ++it) {
    double h11 = sigma, h22 = sigma, h21 = 0.0, g1 = 0.0, g2 = 0.0;
    for (int i = 0; i < n; ++i) {
      const double z = decision[i] * A + B;
      double p, q;
      if (z >= 0.0) {
        p = std::exp(-z) / (1.0 + std::exp(-z));
        q = 1.0 / (1.0 + std::exp(-z));
      } else {
        p = 1.0 / (1.0 + std::exp(z));
        q = std::exp(z) / (1.0 + std::exp(z));
      }
      const double d2 = p * q;
      h11 += decision[i] * decision[i] * d2;
      h22 += d2;
      h21 += decision[i] * d2;
      const double d1 = t[i] - p;
      g1 += decision[i] * d1;
      g2 += d1;
    }
    if (std::abs(g1) < eps && std::abs(g2) < eps) break;
    const double det = h11 * h22 - h21 * h21;
    const double dA = -(h22 * g1 - h21 * g2) / det, dB = -(-h21 * g1 + h11 * g2) / det;
    const double gd = g1 * dA + g2 * dB;
    double step = 1.0;
    while (step >= min_step) {
      const double nA = A + step * dA, nB = B + step * dB, nf = objective(nA, nB);
      if (nf < fval + 1e-4 * step * gd) {
        A = nA;
        B = nB;
        fval = nf;
        break;
      }
      step *= 0.5;
    }
    if (step < min_step) break;  // line search failed: at the optimum to rounding
  }
  return PlattScaling{A, B};
}

}  // namespace dishload
