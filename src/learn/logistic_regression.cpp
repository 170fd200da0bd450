// Newton / IRLS for L2-regularised logistic regression (see logistic_regression.h).
#include "dishload/learn/logistic_regression.h"

#include <cmath>

#include <Eigen/Cholesky>

#include "dishload/core/error.h"
#include "dishload/learn/dataset.h"

namespace dishload {

double Sigmoid(double t) {
  if (t >= 0.0) return 1.0 / (1.0 + std::exp(-t));
  const double e = std::exp(t);
  return e / (1.0 + e);
}

double Log1pExp(double t) { return t > 0.0 ? t + std::log1p(std::exp(-t)) : std::log1p(std::exp(t)); }

Eigen::VectorXd LogisticModel::Decision(const Eigen::MatrixXd& X) const {
  DISHLOAD_THROW_UNLESS(X.cols() == weights.size(),
                        "logistic model has " << weights.size() << " weights, data has " << X.cols() << " features");
  return (X * weights).array() + bias;
}

Eigen::VectorXd LogisticModel::Probability(const Eigen::MatrixXd& X) const {
  return Decision(X).unaryExpr([](double t) { return Sigmoid(t); });
}

namespace {

void ValidateConfig(const LogisticConfig& c) {
  DISHLOAD_THROW_UNLESS(std::isfinite(c.lambda) && c.lambda > 0.0,
                        "logistic regression: lambda must be finite and > 0, got " << c.lambda);
  DISHLOAD_THROW_UNLESS(c.max_iterations >= 1, "logistic regression: max_iterations must be >= 1, got "
                                                   << c.max_iterations);
  DISHLOAD_THROW_UNLESS(std::isfinite(c.gradient_tolerance) && c.gradient_tolerance >= 0.0,
                        "logistic regression: gradient_tolerance must be >= 0, got " << c.gradient_tolerance);
}

// theta = [w; b]. Returns L; fills gradient (d + 1) and, when H is non-null, the Hessian.
double Evaluate(const Eigen::MatrixXd& X, const Eigen::VectorXd& yd, const Eigen::VectorXd& c,
                const LogisticConfig& cfg, const Eigen::VectorXd& theta, Eigen::VectorXd* g, Eigen::MatrixXd* H) {
  const Eigen::Index n = X.rows(), d = X.cols();
  const Eigen::VectorXd w = theta.head(d);
  const double b = cfg.fit_intercept ? theta[d] : 0.0;
  const Eigen::VectorXd z = (X * w).array() + b;
  double loss = 0.0;
  Eigen::VectorXd r(n), s(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    loss += c[i] * (Log1pExp(z[i]) - yd[i] * z[i]);
    const double p = Sigmoid(z[i]);
    r[i] = c[i] * (p - yd[i]);
    s[i] = c[i] * p * (1.0 - p);
  }
  const bool pen_b = cfg.fit_intercept && cfg.penalize_intercept;
  loss += 0.5 * cfg.lambda * (w.squaredNorm() + (pen_b ? b * b : 0.0));
  if (g) {
    g->resize(d + 1);
    g->head(d) = X.transpose() * r + cfg.lambda * w;
    (*g)[d] = cfg.fit_intercept ? r.sum() + (pen_b ? cfg.lambda * b : 0.0) : 0.0;
  }
  if (H) {
    H->setZero(d + 1, d + 1);
    const Eigen::MatrixXd Xs = X.array().colwise() * s.array();
    H->topLeftCorner(d, d) = X.transpose() * Xs;
    H->topLeftCorner(d, d).diagonal().array() += cfg.lambda;
    if (cfg.fit_intercept) {
      const Eigen::VectorXd col = Xs.colwise().sum().transpose();
      H->block(0, d, d, 1) = col;
      H->block(d, 0, 1, d) = col.transpose();
      (*H)(d, d) = s.sum() + (pen_b ? cfg.lambda : 0.0);
    } else {
      (*H)(d, d) = 1.0;  // b is fixed at 0; a unit pivot keeps the system regular
    }
  }
  return loss;
}

}  // namespace

double LogisticObjective(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const Eigen::VectorXd& weights,
                         const LogisticConfig& config, const LogisticModel& at, Eigen::VectorXd* gradient) {
  ValidateTrainingSet(X, y, weights, "logistic objective", false);
  ValidateConfig(config);
  DISHLOAD_THROW_UNLESS(at.weights.size() == X.cols(),
                        "logistic objective: " << at.weights.size() << " weights for " << X.cols() << " features");
  const Eigen::VectorXd c = weights.size() ? weights : Eigen::VectorXd::Ones(X.rows());
  Eigen::VectorXd theta(X.cols() + 1);
  theta << at.weights, at.bias;
  Eigen::VectorXd g;
  const double L = Evaluate(X, y.cast<double>(), c, config, theta, &g, nullptr);
  if (gradient) *gradient = g;
  return L;
}

LogisticModel TrainLogistic(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const Eigen::VectorXd& weights,
                            const LogisticConfig& config, LogisticReport* report) {
  ValidateTrainingSet(X, y, weights, "logistic regression");
  ValidateConfig(config);
  const Eigen::Index d = X.cols();
  const Eigen::VectorXd c = weights.size() ? weights : Eigen::VectorXd::Ones(X.rows());
  const Eigen::VectorXd yd = y.cast<double>();
  const double tol = config.gradient_tolerance * std::max(1.0, c.sum());

  Eigen::VectorXd theta = Eigen::VectorXd::Zero(d + 1);
  if (config.fit_intercept && !config.penalize_intercept) {  // start at the log-odds of the weighted prior
    const double pos = c.dot(yd), all = c.sum();
    theta[d] = std::log(pos / (all - pos));
  }
  Eigen::VectorXd g, g_new;
  Eigen::MatrixXd H;
  double L = Evaluate(X, yd, c, config, theta, &g, &H);
  LogisticReport rep;
  for (rep.iterations = 0; rep.iterations < config.max_iterations; ++rep.iterations) {
    if (g.lpNorm<Eigen::Infinity>() <= tol) break;
    // Newton direction H p = -g; H is positive definite (lambda I on w, s_i > 0 on b unless every
    // probability saturated). Damping is added only if the factorisation fails.
    Eigen::VectorXd p;
    double damping = 0.0;
    for (int attempt = 0; attempt < 20; ++attempt) {
      Eigen::MatrixXd Hd = H;
      Hd.diagonal().array() += damping;
      Eigen::LLT<Eigen::MatrixXd> llt(Hd);
      if (llt.info() == Eigen::Success) {
        p = llt.solve(-g);
        if (p.allFinite() && g.dot(p) < 0.0) break;
      }
      damping = damping == 0.0 ? 1e-10 * std::max(1.0, H.diagonal().maxCoeff()) : damping * 10.0;
      p.resize(0);
    }
    if (p.size() == 0) p = -g;
    if (!config.fit_intercept) p[d] = 0.0;
    // Backtracking (Armijo) line search from the full Newton step.
    const double slope = g.dot(p);
    double t = 1.0, L_new = L;
    Eigen::VectorXd theta_new;
    bool accepted = false;
    // Near the optimum the predicted decrease -slope/2 falls below the rounding error of L, and Armijo
    // cannot tell; there Newton is in its quadratic regime, so the full step is taken when it reduces |g|.
    const bool tiny = -slope < 1e-11 * (std::abs(L) + 1.0);
    for (int ls = 0; ls < 60; ++ls) {
      theta_new = theta + t * p;
      L_new = Evaluate(X, yd, c, config, theta_new, tiny ? &g_new : nullptr, nullptr);
      if (tiny) {
        accepted = g_new.lpNorm<Eigen::Infinity>() < g.lpNorm<Eigen::Infinity>();
        break;
      }
      if (L_new <= L + 1e-4 * t * slope) {
        accepted = true;
        break;
      }
      t *= 0.5;
    }
    if (!accepted) break;  // no decrease representable in floating point: at the optimum to rounding
    theta = theta_new;
    L = Evaluate(X, yd, c, config, theta, &g, &H);
  }
  rep.objective = L;
  rep.gradient_norm = g.lpNorm<Eigen::Infinity>();
  rep.converged = rep.gradient_norm <= tol;
  if (report) *report = rep;
  LogisticModel m;
  m.weights = theta.head(d);
  m.bias = config.fit_intercept ? theta[d] : 0.0;
  return m;
}

}  // namespace dishload
