#pragma once
// Seeded synthetic classification problems for the learn tests.
#include <cmath>

#include <Eigen/Core>

#include "dishload/core/random.h"

namespace dishload::test {

struct Problem {
  Eigen::MatrixXd X;
  Eigen::VectorXi y;
};

// Two Gaussian classes in d dimensions, means +-shift along a fixed direction, unit covariance; a fraction
// `positive` of the examples has label 1. shift large -> (almost surely) separable.
inline Problem GaussianClasses(Pcg32& rng, int n, int d, double shift, double positive = 0.4) {
  Problem p;
  p.X.resize(n, d);
  p.y.resize(n);
  Eigen::VectorXd dir(d);
  for (int k = 0; k < d; ++k) dir[k] = 1.0 + 0.5 * std::sin(1.7 * k);
  dir.normalize();
  for (int i = 0; i < n; ++i) {
    p.y[i] = rng.Uniform() < positive ? 1 : 0;
    for (int k = 0; k < d; ++k) p.X(i, k) = rng.Normal() * (1.0 + 0.1 * k);
    p.X.row(i) += (p.y[i] == 1 ? shift : -shift) * dir.transpose();
  }
  return p;
}

// A linearly separable problem with a margin: label = sign(w . x + b), points closer than `margin` to the
// plane are pushed off it.
inline Problem SeparableWithMargin(Pcg32& rng, int n, int d, double margin) {
  Problem p;
  p.X.resize(n, d);
  p.y.resize(n);
  Eigen::VectorXd w(d);
  for (int k = 0; k < d; ++k) w[k] = std::cos(0.9 * k + 0.3);
  w.normalize();
  const double b = 0.2;
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd x(d);
    for (int k = 0; k < d; ++k) x[k] = rng.Uniform(-2.0, 2.0);
    double f = w.dot(x) + b;
    if (std::abs(f) < margin) {
      const double push = (f >= 0 ? 1.0 : -1.0) * margin - f;
      x += push * w;
      f = w.dot(x) + b;
    }
    p.X.row(i) = x.transpose();
    p.y[i] = f > 0 ? 1 : 0;
  }
  return p;
}

// Concentric rings: label 1 inside radius 1 (in the first two coordinates), 0 in the ring [1.5, 2.5];
// not linearly separable, separable by an RBF SVM. Extra coordinates are small noise.
inline Problem Rings(Pcg32& rng, int n, int d) {
  Problem p;
  p.X.resize(n, d);
  p.y.resize(n);
  for (int i = 0; i < n; ++i) {
    const bool inner = rng.Uniform() < 0.5;
    const double r = inner ? std::sqrt(rng.Uniform()) * 1.0 : rng.Uniform(1.5, 2.5);
    const double a = rng.Uniform(0.0, 2.0 * M_PI);
    p.X(i, 0) = r * std::cos(a);
    p.X(i, 1) = r * std::sin(a);
    for (int k = 2; k < d; ++k) p.X(i, k) = 0.05 * rng.Normal();
    p.y[i] = inner ? 1 : 0;
  }
  return p;
}

}  // namespace dishload::test
