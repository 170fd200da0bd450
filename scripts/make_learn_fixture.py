#!/usr/bin/env python3
"""Writes tests/data/learn_fixture/: a small deterministic 36-feature placement data set and scikit-learn's
results on it, for tests/learn/test_sklearn_agreement.cpp. Run once when the fixture changes; the C++ test
reads only the committed outputs.

    python3 -m venv /tmp/skvenv && /tmp/skvenv/bin/pip install scikit-learn numpy
    /tmp/skvenv/bin/python scripts/make_learn_fixture.py

Data: 200 training and 60 test rows shaped like the section IV.C features (27 occupancy fractions summing
to 1, 9 relative heights in metres), labels drawn from a fixed logistic model plus a nonlinear term, so the
classes overlap (the logistic optimum is finite) and the RBF kernel has something to find.

Conventions matched on the C++ side:
  * standardisation: StandardScaler (population std, constant columns scale 1), fitted on the training rows;
    every model below is fitted on the standardised training rows;
  * logistic: LogisticRegression(C = 1 / lambda, newton-cholesky), intercept not penalised;
  * linear SVM: LinearSVC(loss='hinge', dual=True, intercept_scaling=1): LIBLINEAR's bias as a penalised
    constant feature of value 1;
  * RBF SVM: SVC(kernel='rbf', C, gamma) (LIBSVM).
"""
import json
import os
import sys

import numpy as np
import sklearn
from sklearn.linear_model import LogisticRegression
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC, LinearSVC

SEED = 20261212
N_TRAIN, N_TEST = 200, 60
OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "data", "learn_fixture")


def make_rows(rng, n):
    frac = rng.gamma(shape=0.6, scale=1.0, size=(n, 27))
    frac[rng.random((n, 27)) < 0.3] = 0.0
    frac[:, 4] += 0.05  # the centre bottom cell is never empty, so every row sums to a positive number
    frac /= frac.sum(axis=1, keepdims=True)
    heights = rng.normal(loc=-0.02, scale=0.04, size=(n, 9))
    return np.hstack([frac, heights])


def make_labels(rng, X):
    w = np.zeros(36)
    w[0:9] = 4.0 * rng.normal(size=9)       # bottom layer occupancy
    w[18:27] = -3.0 * rng.normal(size=9)    # top layer occupancy
    w[27:36] = 25.0 * rng.normal(size=9)    # cell heights
    z = X @ w
    z = (z - z.mean()) / z.std()
    z += 1.5 * np.sin(3.0 * X[:, 31] / 0.04) - 0.6  # centre-cell height, nonlinear
    p = 1.0 / (1.0 + np.exp(-2.0 * z))
    return (rng.random(len(z)) < p).astype(int)


def write_csv(path, X, y):
    with open(path, "w") as f:
        f.write("label," + ",".join(f"f{k}" for k in range(X.shape[1])) + "\n")
        for row, label in zip(X, y):
            f.write(str(int(label)) + "," + ",".join(f"{v:.17g}" for v in row) + "\n")


def main():
    rng = np.random.default_rng(SEED)
    X_all = make_rows(rng, N_TRAIN + N_TEST)
    y_all = make_labels(rng, X_all)
    X, y = X_all[:N_TRAIN], y_all[:N_TRAIN]
    Xt, yt = X_all[N_TRAIN:], y_all[N_TRAIN:]
    os.makedirs(OUT, exist_ok=True)
    write_csv(os.path.join(OUT, "train.csv"), X, y)
    write_csv(os.path.join(OUT, "test.csv"), Xt, yt)

    scaler = StandardScaler().fit(X)
    Z, Zt = scaler.transform(X), scaler.transform(Xt)
    res = {
        "generator": "scripts/make_learn_fixture.py",
        "seed": SEED,
        "sklearn_version": sklearn.__version__,
        "numpy_version": np.__version__,
        "n_train": N_TRAIN,
        "n_test": N_TEST,
        "n_positive_train": int(y.sum()),
        "standardization": {"mean": scaler.mean_.tolist(), "scale": scaler.scale_.tolist()},
    }

    logistic = []
    for lam, cw in [(1.0, None), (0.1, None), (0.3, "balanced")]:
        m = LogisticRegression(C=1.0 / lam, solver="newton-cholesky", tol=1e-12, max_iter=1000,
                               class_weight=cw).fit(Z, y)
        logistic.append({"lambda": lam, "balanced": cw == "balanced", "coef": m.coef_[0].tolist(),
                         "intercept": float(m.intercept_[0]),
                         "decision_test": m.decision_function(Zt).tolist(),
                         "n_iter": int(m.n_iter_[0])})
    res["logistic"] = logistic

    linear = []
    for C in [0.1, 1.0]:
        m = LinearSVC(loss="hinge", dual=True, C=C, tol=1e-10, max_iter=10_000_000, intercept_scaling=1.0,
                      random_state=0).fit(Z, y)
        linear.append({"C": C, "coef": m.coef_[0].tolist(), "intercept": float(m.intercept_[0]),
                       "decision_train": m.decision_function(Z).tolist(),
                       "decision_test": m.decision_function(Zt).tolist()})
    res["linear_svm"] = linear

    rbf = []
    for C, gamma in [(1.0, 0.02), (10.0, 0.05)]:
        m = SVC(kernel="rbf", C=C, gamma=gamma, tol=1e-8, shrinking=True, cache_size=200).fit(Z, y)
        rbf.append({"C": C, "gamma": gamma, "intercept": float(m.intercept_[0]),
                    "n_support": [int(v) for v in m.n_support_],  # [label 0, label 1]
                    "support": [int(v) for v in m.support_],
                    "dual_coef": m.dual_coef_[0].tolist(),
                    "decision_train": m.decision_function(Z).tolist(),
                    "decision_test": m.decision_function(Zt).tolist()})
    res["rbf_svm"] = rbf

    with open(os.path.join(OUT, "sklearn_results.json"), "w") as f:
        json.dump(res, f, indent=1)
        f.write("\n")
    print(f"wrote {OUT}: {N_TRAIN} train rows ({int(y.sum())} positive), {N_TEST} test rows", file=sys.stderr)


if __name__ == "__main__":
    main()
