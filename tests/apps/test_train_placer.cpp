// train_placer's command line: a model file that LoadModel reads back, carrying the training file's
// feature definition and reproducing the training error the app prints; and bad input (a wrong schema,
// missing columns, a NaN feature, a single class, another format version, no feature definition): a
// message naming the file and the problem, exit code 1, no model written.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <catch2/catch.hpp>

#include "common/run_app.h"
#include "dishload/core/file_util.h"
#include "dishload/core/random.h"
#include "dishload/learn/metrics.h"
#include "dishload/learn/placement_model.h"
#include "dishload/learn/training_data.h"

namespace fs = std::filesystem;
using namespace dishload;

namespace {

std::string Scratch(const std::string& name) {
  const std::string p = test::ScratchDir() + "/tp_" + name;
  fs::remove(p);
  return p;
}

test::AppRun Train(const std::string& args) { return test::RunApp("train_placer", args); }

// A synthetic training file: n examples with random features (Pcg32(seed)), label 1 when feature 0 + 0.5
// feature 27 exceeds a threshold that makes about a quarter valid (a linear rule, so linear models learn it).
TrainingData Synthetic(int n, double alpha = 3.0, std::uint64_t seed = 7) {
  TrainingData d;
  d.header.seed = 1;
  d.header.count = static_cast<std::uint64_t>(n);
  d.header.config_text = "format_version = 1\ncontainer = dw1/lower\nobjects = dinner_plate\nyaw_deg = 0,45,90,135\n"
                         "features = alpha " + FormatRoundTrip(alpha) +
                         ", vertical_axis 2, empty_cell region_lowest, empty_height -1\n";
  ParseTrainingConfig(&d.header);
  Pcg32 rng(seed);
  for (int i = 0; i < n; ++i) {
    TrainingRow r;
    r.index = static_cast<std::uint64_t>(i);
    r.orientation = rng.Below(4);
    for (int k = 0; k < kNumPlacementFeatures; ++k) r.features[k] = rng.Uniform();
    r.label = r.features[0] + 0.5 * r.features[27] > 1.1 ? 1 : 0;
    r.reason = r.label ? PlacementReason::kStable : PlacementReason::kBlocked;
    r.deviation = r.label ? 0.2 : 0.0;
    d.rows.push_back(r);
  }
  return d;
}

std::string WriteCsv(const std::string& name, const std::string& text) {
  const std::string p = Scratch(name);
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// The CSV text with the first occurrence of `from` replaced by `to` (REQUIREs that it occurs).
std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("train_placer: the model file loads, carries the feature definition and reproduces the training error",
          "[apps][train_placer]") {
  const TrainingData d = Synthetic(200, 2.5);
  const std::string csv = Scratch("ok.csv"), bin = Scratch("ok.bin");
  SaveTrainingData(csv, d, TrainingFormat::kCsv);
  SaveTrainingData(bin, d, TrainingFormat::kBinary);
  Eigen::MatrixXd X(200, kNumPlacementFeatures);
  Eigen::VectorXi y(200);
  for (int i = 0; i < 200; ++i) {
    X.row(i) = d.rows[static_cast<std::size_t>(i)].features.transpose();
    y(i) = d.rows[static_cast<std::size_t>(i)].label;
  }
  REQUIRE(CountPositives(y) > 20);
  for (const std::string kind : {"logistic", "linear_svm", "rbf_svm"}) {
    for (const std::string& data : {csv, bin}) {
      CAPTURE(kind, data);
      const std::string model_path = Scratch(kind + ".json");
      const auto r = Train("--data " + data + " --out " + model_path + " --model " + kind +
                           " --C 0.1,10 --gamma 0.03 --lambda 10,0.01");
      CAPTURE(r.output);
      REQUIRE(r.exit_code == 0);
      const PlacementModel m = LoadModel(model_path);
      CHECK(ToString(m.classifier.kind) == kind);
      CHECK(m.features.alpha == 2.5);
      CHECK(m.features.vertical_axis == 2);
      CHECK(m.features.empty_cell == EmptyCellHeight::kRegionLowest);
      CHECK(m.notes.find(data) != std::string::npos);
      // The printed training error is that of the saved model on the file's examples.
      std::smatch match;
      const std::regex re("training error ([0-9.]+) \\(balanced ([0-9.]+)\\)");
      REQUIRE(std::regex_search(r.output, match, re));
      const ConfusionCounts c = Confusion(y, m.classifier.Predict(X));
      CHECK(std::stod(match[1].str()) == Approx(c.Error()).margin(1e-4));
      CHECK(std::stod(match[2].str()) == Approx(c.BalancedError()).margin(1e-4));
      // A linear rule: every model learns it well (balanced error far below the 50% of a constant guess).
      CHECK(c.BalancedError() < 0.15);
      // The grid search table lists every grid point and marks one best.
      std::size_t best = 0, rows = 0;
      for (std::size_t at = 0; (at = r.output.find("  <- best", at)) != std::string::npos; ++at) ++best;
      for (std::size_t at = 0; (at = r.output.find(kind == "logistic" ? "lambda=" : "C=", at)) != std::string::npos;
           ++at) {
        ++rows;
      }
      CHECK(best == 1);
      CHECK(rows >= 2);
    }
  }
}

TEST_CASE("train_placer: bad training files give a clear error naming the file and write no model",
          "[apps][train_placer]") {
  const std::string good = FormatTrainingCsv(Synthetic(60));
  struct Case {
    std::string name, text, message;
  };
  std::vector<Case> cases;
  cases.push_back({"schema", Replace(good, ",label,deviation,reason", ",valid,deviation,reason"),
                   "expected the column header"});
  {
    // A row with a column missing: drop its last field (the reason).
    const auto header_end = good.find("\nindex,");
    const auto row_start = good.find('\n', header_end + 1) + 1;
    const auto row_end = good.find('\n', row_start);
    std::string row = good.substr(row_start, row_end - row_start);
    const std::string cut = row.substr(0, row.rfind(','));
    cases.push_back({"missing_column", Replace(good, row, cut), "fields, expected 52"});
  }
  {
    const auto header_end = good.find("\nindex,");
    const auto row_start = good.find('\n', header_end + 1) + 1;
    const auto row_end = good.find('\n', row_start);
    const std::string row = good.substr(row_start, row_end - row_start);
    std::vector<std::string> f;
    for (std::size_t a = 0, b; a <= row.size(); a = b + 1) {
      b = row.find(',', a);
      if (b == std::string::npos) b = row.size();
      f.push_back(row.substr(a, b - a));
    }
    f[13 + 5] = "nan";  // feature 5, frac_i2_j1_k0
    std::string bad;
    for (std::size_t k = 0; k < f.size(); ++k) bad += (k ? "," : "") + f[k];
    cases.push_back({"nan", Replace(good, row, bad), "example 0: feature frac_i2_j1_k0 is nan"});
  }
  {
    TrainingData one = Synthetic(60);
    for (TrainingRow& r : one.rows) r.label = 0;
    cases.push_back({"single_class", FormatTrainingCsv(one), "all 60 examples are invalid"});
  }
  cases.push_back({"version", Replace(good, "training data, format 1", "training data, format 2"),
                   "not a dishload training file of format 1"});
  {
    // A consistent file (config hash recomputed) whose configuration lacks the feature definition.
    TrainingData d = Synthetic(60);
    d.header.config_text = Replace(d.header.config_text,
                                   "features = alpha 3, vertical_axis 2, empty_cell region_lowest, empty_height -1\n", "");
    ParseTrainingConfig(&d.header);
    cases.push_back({"no_features", FormatTrainingCsv(d), "no 'features = ...' line"});
  }
  for (const Case& c : cases) {
    CAPTURE(c.name);
    const std::string data = WriteCsv(c.name + ".csv", c.text), model = Scratch(c.name + ".json");
    const auto r = Train("--data " + data + " --out " + model);
    CAPTURE(r.output);
    CHECK(r.exit_code == 1);
    CHECK(r.output.find(data) != std::string::npos);
    CHECK(r.output.find(c.message) != std::string::npos);
    CHECK_FALSE(fs::exists(model));
  }
  // A binary file of another version: the reader names both versions.
  {
    std::string bytes = FormatTrainingBinary(Synthetic(60));
    bytes[8] = 2;
    const std::string data = WriteCsv("version.bin", bytes), model = Scratch("version_bin.json");
    const auto r = Train("--data " + data + " --out " + model);
    CAPTURE(r.output);
    CHECK(r.exit_code == 1);
    CHECK(r.output.find("binary training file of version 2") != std::string::npos);
    CHECK_FALSE(fs::exists(model));
  }
  // A missing file and bad usage.
  {
    const std::string model = Scratch("missing.json");
    const auto r = Train("--data " + Scratch("does_not_exist.csv") + " --out " + model);
    CHECK(r.exit_code == 1);
    CHECK(r.output.find("cannot open training file") != std::string::npos);
    CHECK_FALSE(fs::exists(model));
  }
  {
    const std::string data = WriteCsv("usage.csv", good), model = Scratch("usage.json");
    for (const std::string args : {"--model forest", "--C 0,1 --model linear_svm", "--folds 1", "--metric auc"}) {
      CAPTURE(args);
      const auto r = Train("--data " + data + " --out " + model + " " + args);
      CHECK(r.exit_code == 2);
      CHECK_FALSE(fs::exists(model));
    }
    CHECK(Train("--out " + model).exit_code == 2);
  }
}
