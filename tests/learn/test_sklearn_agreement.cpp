// Our trainers against scikit-learn's on the committed fixture tests/data/learn_fixture/ (made once by
// scripts/make_learn_fixture.py; this test needs no Python). Conventions are listed in that script.
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/learn/dataset.h"
#include "dishload/learn/json.h"
#include "dishload/learn/logistic_regression.h"
#include "dishload/learn/svm.h"

namespace json = dishload::json;

namespace {

struct Csv {
  Eigen::MatrixXd X;
  Eigen::VectorXi y;
};

Csv ReadCsv(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  std::vector<int> labels;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string cell;
    std::getline(ss, cell, ',');
    labels.push_back(std::stoi(cell));
    std::vector<double> r;
    while (std::getline(ss, cell, ',')) r.push_back(std::stod(cell));
    rows.push_back(r);
  }
  Csv c;
  c.X.resize(rows.size(), rows.at(0).size());
  c.y.resize(labels.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    REQUIRE(rows[i].size() == rows[0].size());
    for (std::size_t k = 0; k < rows[i].size(); ++k) c.X(i, k) = rows[i][k];
    c.y[i] = labels[i];
  }
  return c;
}

struct Fixture {
  Csv train, test;
  json::Value results;
  dishload::Standardizer standardizer;
  Eigen::MatrixXd Z, Zt;
};

const Fixture& GetFixture() {
  static const Fixture f = [] {
    Fixture x;
    const std::string dir = dishload::test::SourcePath("tests/data/learn_fixture/");
    x.train = ReadCsv(dir + "train.csv");
    x.test = ReadCsv(dir + "test.csv");
    x.results = json::ReadFile(dir + "sklearn_results.json");
    x.standardizer = dishload::Standardizer::Fit(x.train.X);
    x.Z = x.standardizer.Apply(x.train.X);
    x.Zt = x.standardizer.Apply(x.test.X);
    return x;
  }();
  return f;
}

double MaxAbs(const Eigen::VectorXd& a) { return a.cwiseAbs().maxCoeff(); }

}  // namespace

TEST_CASE("sklearn agreement: fixture shape and standardisation", "[learn][sklearn]") {
  const Fixture& f = GetFixture();
  CHECK(f.train.X.rows() == f.results.At("n_train").AsInt());
  CHECK(f.test.X.rows() == f.results.At("n_test").AsInt());
  CHECK(f.train.X.cols() == 36);
  CHECK(dishload::CountPositives(f.train.y) == f.results.At("n_positive_train").AsInt());
  const Eigen::VectorXd mean = f.results.At("standardization").At("mean").AsVector();
  const Eigen::VectorXd scale = f.results.At("standardization").At("scale").AsVector();
  CHECK(MaxAbs(f.standardizer.mean - mean) < 1e-14);
  CHECK(MaxAbs((f.standardizer.scale - scale).cwiseQuotient(scale)) < 1e-12);
}

TEST_CASE("sklearn agreement: logistic regression coefficients (1e-4 relative)", "[learn][sklearn]") {
  const Fixture& f = GetFixture();
  for (const json::Value& ref : f.results.At("logistic").AsArray()) {
    dishload::LogisticConfig cfg;
    cfg.lambda = ref.At("lambda").AsNumber();
    const bool balanced = ref.At("balanced").AsBool();
    const Eigen::VectorXd w =
        dishload::ClassWeights(f.train.y, balanced ? dishload::ClassWeighting::kBalanced : dishload::ClassWeighting::kNone);
    dishload::LogisticReport rep;
    const dishload::LogisticModel m = dishload::TrainLogistic(f.Z, f.train.y, w, cfg, &rep);
    const Eigen::VectorXd coef = ref.At("coef").AsVector();
    const double intercept = ref.At("intercept").AsNumber();
    const double rel = MaxAbs(m.weights - coef) / MaxAbs(coef);
    const double dec = MaxAbs(m.Decision(f.Zt) - ref.At("decision_test").AsVector());
    CAPTURE(cfg.lambda, balanced, rel, m.bias, intercept, dec, rep.iterations);
    WARN("logistic lambda " << cfg.lambda << (balanced ? " balanced" : "") << ": max |dw| / max |w| = " << rel
                            << ", |db| = " << std::abs(m.bias - intercept) << ", test decision |d| = " << dec);
    CHECK(rep.converged);
    CHECK(rel < 1e-4);
    CHECK(std::abs(m.bias - intercept) < 1e-4 * std::max(1.0, std::abs(intercept)));
    CHECK(dec < 1e-4);
  }
}

TEST_CASE("sklearn agreement: linear SVM (LinearSVC hinge) decision values (1e-3)", "[learn][sklearn]") {
  const Fixture& f = GetFixture();
  for (const json::Value& ref : f.results.At("linear_svm").AsArray()) {
    dishload::LinearSvmConfig cfg;
    cfg.C = ref.At("C").AsNumber();
    cfg.tolerance = 1e-9;
    dishload::SvmReport rep;
    const dishload::LinearSvmModel m = dishload::TrainLinearSvm(f.Z, f.train.y, {}, cfg, &rep);
    const double dtrain = MaxAbs(m.Decision(f.Z) - ref.At("decision_train").AsVector());
    const double dtest = MaxAbs(m.Decision(f.Zt) - ref.At("decision_test").AsVector());
    const double dw = MaxAbs(m.weights - ref.At("coef").AsVector());
    CAPTURE(cfg.C, dtrain, dtest, dw, rep.iterations, rep.gap);
    WARN("linear SVM C " << cfg.C << ": max |decision diff| train " << dtrain << ", test " << dtest
                         << ", max |dw| " << dw << " (" << rep.iterations << " epochs)");
    CHECK(rep.converged);
    CHECK(dtrain < 1e-3);
    CHECK(dtest < 1e-3);
  }
}

TEST_CASE("sklearn agreement: RBF SVM (SVC) decision values (1e-3) and support counts", "[learn][sklearn]") {
  const Fixture& f = GetFixture();
  for (const json::Value& ref : f.results.At("rbf_svm").AsArray()) {
    dishload::RbfSvmConfig cfg;
    cfg.C = ref.At("C").AsNumber();
    cfg.gamma = ref.At("gamma").AsNumber();
    cfg.tolerance = 1e-8;
    dishload::SvmReport rep;
    const dishload::KernelSvmModel m = dishload::TrainRbfSvm(f.Z, f.train.y, {}, cfg, &rep);
    const double dtrain = MaxAbs(m.Decision(f.Z) - ref.At("decision_train").AsVector());
    const double dtest = MaxAbs(m.Decision(f.Zt) - ref.At("decision_test").AsVector());
    const Eigen::VectorXd ns = ref.At("n_support").AsVector();
    CAPTURE(cfg.C, cfg.gamma, dtrain, dtest, m.num_support(0), m.num_support(1), ns[0], ns[1], rep.iterations);
    WARN("RBF SVM C " << cfg.C << " gamma " << cfg.gamma << ": max |decision diff| train " << dtrain << ", test "
                      << dtest << "; support " << m.num_support(0) << "+" << m.num_support(1) << " vs sklearn "
                      << ns[0] << "+" << ns[1] << ", bias " << m.bias << " vs "
                      << ref.At("intercept").AsNumber());
    CHECK(rep.converged);
    CHECK(dtrain < 1e-3);
    CHECK(dtest < 1e-3);
    CHECK(m.num_support(0) == static_cast<int>(ns[0]));
    CHECK(m.num_support(1) == static_cast<int>(ns[1]));
    // Same support set and dual coefficients.
    const Eigen::VectorXd support = ref.At("support").AsVector();
    const Eigen::VectorXd dual = ref.At("dual_coef").AsVector();
    double max_dual_diff = 0.0;
    for (Eigen::Index k = 0; k < support.size(); ++k) {
      const int i = static_cast<int>(support[k]);
      max_dual_diff = std::max(max_dual_diff, std::abs((f.train.y[i] == 1 ? 1.0 : -1.0) * rep.alpha[i] - dual[k]));
    }
    CHECK(max_dual_diff < 1e-3 * cfg.C);
  }
}
