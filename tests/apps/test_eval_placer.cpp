// eval_placer's command line: a small run writes JSON and Markdown with the expected fields, the random
// expected-picks figure follows (N+1)/(K+1), thread-count independence, and bad input (a message, a non-zero
// exit, no output written).
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include <catch2/catch.hpp>

#include "common/run_app.h"
#include "dishload/learn/json.h"
#include "dishload/learn/metrics.h"

namespace fs = std::filesystem;
using namespace dishload;

namespace {

std::string Scratch(const std::string& name) {
  const std::string p = test::ScratchDir() + "/ep_" + name;
  fs::remove(p);
  return p;
}

test::AppRun Eval(const std::string& args) { return test::RunApp("eval_placer", args); }

}  // namespace

TEST_CASE("eval_placer: a small run writes JSON and Markdown with the expected fields", "[apps][eval_placer]") {
  const std::string js = Scratch("small.json"), md = Scratch("small.md");
  const auto r = Eval("--count 340 --splits 2 --models logistic,linear_svm --json " + js + " --md " + md);
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  const json::Value v = json::ReadFile(js);
  CHECK(v.At("count").AsInt() == 340);
  CHECK(v.At("splits").AsInt() == 2);
  const json::Value& balance = v.At("class_balance");
  const int valid = balance.At("valid").AsInt();
  CHECK(valid + balance.At("invalid").AsInt() == 340);
  CHECK(balance.At("always_invalid_error").AsNumber() == Approx(valid / 340.0));
  CHECK(v.At("test_size").At("mean").AsNumber() == Approx(102).margin(1));
  REQUIRE(v.At("models").AsArray().size() == 2);
  for (const json::Value& m : v.At("models").AsArray()) {
    for (const char* key : {"train_error", "train_balanced_error", "prediction_error", "prediction_balanced_error",
                            "picks_classifier", "picks_random"}) {
      CAPTURE(key);
      REQUIRE(m.Has(key));
      CHECK(m.At(key).Has("mean"));
      CHECK(m.At(key).Has("std"));
    }
    const double e = m.At("prediction_error").At("mean").AsNumber();
    CHECK(e >= 0.0);
    CHECK(e <= 1.0);
  }
  CHECK(v.At("paper").At("dinner_plate").At("picks_random").AsNumber() == 5.7);
  const std::string text = test::Slurp(md);
  CHECK(text.find("| model | train err | train bal. err | pred. err | pred. bal. err |") != std::string::npos);
  CHECK(text.find("| logistic |") != std::string::npos);
  CHECK(text.find("| linear_svm |") != std::string::npos);
  CHECK(text.find("paper, bowl") != std::string::npos);
}

TEST_CASE("eval_placer: --candidates feasible reports the feasible fraction and has no blocked examples",
          "[apps][eval_placer]") {
  const std::string js = Scratch("feasible.json"), md = Scratch("feasible.md"), plain = Scratch("plain.json");
  const auto r = Eval("--count 80 --splits 1 --models logistic --placing-points upper --candidates feasible --json " +
                      js + " --md " + md);
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  const json::Value v = json::ReadFile(js);
  CHECK(v.At("candidates").AsString() == "feasible");
  const double draws = v.At("draws").AsNumber();
  CHECK(draws >= 80);
  CHECK(v.At("feasible_fraction").AsNumber() == Approx(80 / draws));
  CHECK_FALSE(v.At("class_balance").At("reasons").Has("blocked"));
  CHECK(test::Slurp(md).find("feasible fraction") != std::string::npos);
  // Without the flag the JSON has no such fields (files of earlier runs stay as they were) and, at the same
  // seed, blocked examples.
  const auto p = Eval("--count 80 --splits 1 --models logistic --placing-points upper --json " + plain);
  CAPTURE(p.output);
  REQUIRE(p.exit_code == 0);
  const json::Value w = json::ReadFile(plain);
  CHECK_FALSE(w.Has("candidates"));
  CHECK_FALSE(w.Has("feasible_fraction"));
  CHECK(w.At("class_balance").At("reasons").Has("blocked"));
}

TEST_CASE("eval_placer: the random expected picks follow (N+1)/(K+1) of the held-out set", "[apps][eval_placer]") {
  const std::string js = Scratch("random.json");
  const auto r = Eval("--count 340 --splits 1 --models logistic --json " + js);
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  const json::Value v = json::ReadFile(js);
  const int n = static_cast<int>(v.At("test_size").At("mean").AsNumber());
  const int k = static_cast<int>(v.At("test_valid").At("mean").AsNumber());
  REQUIRE(k >= 1);
  const double picks = v.At("models").AsArray()[0].At("picks_random").At("mean").AsNumber();
  CHECK(picks == Approx((n + 1.0) / (k + 1.0)));
  CHECK(picks == Approx(ExpectedPicksRandom(n, k)));
}

TEST_CASE("eval_placer: 1 and 2 threads give identical output", "[apps][eval_placer]") {
  const std::string a = Scratch("t1.json"), b = Scratch("t2.json");
  const auto r1 = Eval("--count 340 --splits 1 --models logistic --threads 1 --json " + a);
  const auto r2 = Eval("--count 340 --splits 1 --models logistic --threads 2 --json " + b);
  REQUIRE(r1.exit_code == 0);
  REQUIRE(r2.exit_code == 0);
  CHECK(test::Slurp(a) == test::Slurp(b));
}

TEST_CASE("eval_placer: bad input gives a message, a non-zero exit and no output", "[apps][eval_placer]") {
  const std::string js = Scratch("bad.json"), md = Scratch("bad.md");
  const std::string out = " --json " + js + " --md " + md;
  SECTION("missing scene") {
    const auto r = Eval("--scene /nonexistent/x.scene" + out);
    CHECK(r.exit_code != 0);
    CHECK(r.output.find("x.scene") != std::string::npos);
  }
  SECTION("--count too small for a split") {
    const auto r = Eval("--count 10" + out);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("--count") != std::string::npos);
  }
  SECTION("too few valid examples") {
    const auto r = Eval("--count 30" + out);
    CHECK(r.exit_code == 1);
    CHECK(r.output.find("too few examples of one class") != std::string::npos);
  }
  SECTION("an unknown --candidates value") {
    const auto r = Eval("--candidates blocked" + out);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("--candidates must be all or feasible") != std::string::npos);
  }
  SECTION("a data file of another schema") {
    const std::string data = Scratch("other.csv");
    std::ofstream(data) << "a,b,c\n1,2,3\n";
    const auto r = Eval("--data " + data + out);
    CHECK(r.exit_code == 1);
    CHECK(r.output.find("other.csv") != std::string::npos);
  }
  CHECK_FALSE(fs::exists(js));
  CHECK_FALSE(fs::exists(md));
}

TEST_CASE("eval_placer: --curve adds the learning curve to the JSON and --plot writes an SVG", "[apps][eval_placer]") {
  const std::string js = Scratch("curve.json"), svg = Scratch("curve.svg");
  const auto r = Eval("--count 340 --splits 1 --models logistic --curve 340 --json " + js + " --plot " + svg);
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  const json::Value v = json::ReadFile(js);
  REQUIRE(v.At("learning_curve").AsArray().size() == 1);
  CHECK(v.At("learning_curve").AsArray()[0].At("count").AsInt() == 340);
  const std::string image = test::Slurp(svg);
  CHECK(image.rfind("<svg", 0) == 0);
  CHECK(image.find("</svg>") != std::string::npos);
  const auto bad = Eval("--count 340 --plot " + svg);
  CHECK(bad.exit_code == 2);
}

namespace {

// The pixels of an RGB PNG written by our encoder (stored deflate blocks only; CRCs and Adler-32 checked).
std::vector<std::uint8_t> DecodeStoredRgbPng(const std::string& png, int* width, int* height) {
  const auto be32 = [&](std::size_t at) {
    return (static_cast<std::uint32_t>(static_cast<unsigned char>(png[at])) << 24) |
           (static_cast<std::uint32_t>(static_cast<unsigned char>(png[at + 1])) << 16) |
           (static_cast<std::uint32_t>(static_cast<unsigned char>(png[at + 2])) << 8) |
           static_cast<std::uint32_t>(static_cast<unsigned char>(png[at + 3]));
  };
  REQUIRE(png.substr(0, 8) == std::string("\x89PNG\r\n\x1a\n", 8));
  std::string idat;
  for (std::size_t at = 8; at + 12 <= png.size();) {
    const std::uint32_t len = be32(at);
    const std::string type = png.substr(at + 4, 4);
    const std::string data = png.substr(at + 8, len);
    // CRC-32 over type and data, bitwise.
    std::uint32_t crc = 0xFFFFFFFFu;
    for (char ch : type + data) {
      crc ^= static_cast<unsigned char>(ch);
      for (int k = 0; k < 8; ++k) crc = (crc & 1u) ? 0xEDB88320u ^ (crc >> 1) : crc >> 1;
    }
    CHECK((crc ^ 0xFFFFFFFFu) == be32(at + 8 + len));
    if (type == "IHDR") {
      *width = static_cast<int>(be32(at + 8));
      *height = static_cast<int>(be32(at + 12));
      CHECK(static_cast<int>(data[8]) == 8);  // bit depth
      CHECK(static_cast<int>(data[9]) == 2);  // RGB
    }
    if (type == "IDAT") idat += data;
    at += 12 + len;
  }
  std::string raw;
  std::size_t at = 2;
  for (bool last = false; !last;) {
    last = (idat[at] & 1) != 0;
    const std::size_t len = static_cast<unsigned char>(idat[at + 1]) | (static_cast<unsigned char>(idat[at + 2]) << 8);
    raw += idat.substr(at + 5, len);
    at += 5 + len;
  }
  std::uint32_t a = 1, b = 0;
  for (char ch : raw) {
    a = (a + static_cast<unsigned char>(ch)) % 65521u;
    b = (b + a) % 65521u;
  }
  std::uint32_t adler = 0;
  for (int k = 0; k < 4; ++k) adler = (adler << 8) | static_cast<unsigned char>(idat[at + k]);
  CHECK(((b << 16) | a) == adler);
  const std::size_t row = 1 + 3 * static_cast<std::size_t>(*width);
  REQUIRE(raw.size() == row * static_cast<std::size_t>(*height));
  std::vector<std::uint8_t> rgb;
  for (int y = 0; y < *height; ++y) {
    CHECK(raw[y * row] == 0);
    rgb.insert(rgb.end(), raw.begin() + static_cast<long>(y * row + 1), raw.begin() + static_cast<long>((y + 1) * row));
  }
  return rgb;
}

}  // namespace

TEST_CASE("eval_placer: --plot-png writes a valid RGB PNG with every model's colour and the random line's",
          "[apps][eval_placer]") {
  const std::string png = Scratch("curve.png");
  const auto r = Eval("--count 340 --splits 1 --models logistic,linear_svm --curve 340,500 --plot-png " + png);
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  int w = 0, h = 0;
  const std::vector<std::uint8_t> rgb = DecodeStoredRgbPng(test::Slurp(png), &w, &h);
  CHECK(w >= 600);
  CHECK(h >= 300);
  // logistic #1f77b4, linear_svm #d62728, random #7f7f7f: each drawn (lines, markers, legend).
  for (const auto& [cr, cg, cb] : std::vector<std::tuple<int, int, int>>{{0x1f, 0x77, 0xb4}, {0xd6, 0x27, 0x28},
                                                                          {0x7f, 0x7f, 0x7f}}) {
    int count = 0;
    for (std::size_t i = 0; i + 2 < rgb.size(); i += 3) {
      if (rgb[i] == cr && rgb[i + 1] == cg && rgb[i + 2] == cb) ++count;
    }
    CAPTURE(cr, cg, cb);
    CHECK(count > 100);
  }
  CHECK(Eval("--count 340 --plot-png " + png + "x").exit_code == 2);
}
