// The small JSON reader / writer: exact double round trips, escapes, nesting, strict errors.
#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/learn/json.h"

namespace json = dishload::json;

TEST_CASE("json: doubles round-trip exactly", "[learn][json]") {
  dishload::Pcg32 rng(dishload::test::TestSeed(61));
  json::Value a = json::Value::Array();
  std::vector<double> values = {0.0, -0.0, 1.0, -1.5, 1e-300, 4.9e-324, 1.7976931348623157e308, 0.1, 1.0 / 3.0};
  for (int k = 0; k < 500; ++k) values.push_back(std::ldexp(rng.Uniform(-1.0, 1.0), static_cast<int>(rng.Below(200)) - 100));
  for (double v : values) a.Push(v);
  const json::Value b = json::Parse(json::Write(a));
  REQUIRE(b.AsArray().size() == values.size());
  for (std::size_t k = 0; k < values.size(); ++k) CHECK(b.AsArray()[k].AsNumber() == values[k]);
  CHECK_THROWS_AS(json::Write(json::Value(std::numeric_limits<double>::quiet_NaN())), dishload::InvalidInput);
  CHECK_THROWS_AS(json::Write(json::Value(std::numeric_limits<double>::infinity())), dishload::InvalidInput);
}

TEST_CASE("json: objects, strings, nesting", "[learn][json]") {
  json::Value o = json::Value::Object();
  o.Set("s", "quote \" backslash \\ newline \n tab \t ctrl \x01 end");
  o.Set("t", true);
  o.Set("n", json::Value());
  o.Set("m", json::Value::FromMatrix((Eigen::MatrixXd(2, 3) << 1, 2, 3, 4, 5, 6).finished()));
  json::Value inner = json::Value::Object();
  inner.Set("x", 3);
  o.Set("inner", inner);
  o.Set("t", false);  // replaces, keeps the position
  for (int indent : {0, 1, 2}) {
    const json::Value b = json::Parse(json::Write(o, indent));
    CHECK(b.At("s").AsString() == o.At("s").AsString());
    CHECK(b.At("t").AsBool() == false);
    CHECK(b.At("n").is_null());
    CHECK(b.At("m").AsMatrix() == o.At("m").AsMatrix());
    CHECK(b.At("inner").At("x").AsInt() == 3);
    CHECK(b.members().front().first == "s");
    CHECK(b.members()[1].first == "t");
  }
  CHECK(json::Parse("\"\\u00e9\\u0041\"").AsString() == "\xc3\xa9" "A");
  CHECK(json::Parse(" [ ] ").AsArray().empty());
  CHECK(json::Parse("{}").members().empty());
  CHECK(json::Parse("-1.25e-3").AsNumber() == -1.25e-3);
}

TEST_CASE("json: strict errors with offsets", "[learn][json]") {
  CHECK_THROWS_WITH(json::Parse("{\"a\": [1, 2"), Catch::Contains("truncated"));
  CHECK_THROWS_WITH(json::Parse(""), Catch::Contains("truncated"));
  CHECK_THROWS_WITH(json::Parse("[1, 2] x"), Catch::Contains("byte 7") && Catch::Contains("end of text"));
  CHECK_THROWS_AS(json::Parse("[1, 2,]"), dishload::InvalidInput);
  CHECK_THROWS_AS(json::Parse("{a: 1}"), dishload::InvalidInput);
  CHECK_THROWS_AS(json::Parse("01"), dishload::InvalidInput);
  CHECK_THROWS_AS(json::Parse("1."), dishload::InvalidInput);
  CHECK_THROWS_AS(json::Parse("nul"), dishload::InvalidInput);
  CHECK_THROWS_AS(json::Parse("1e999"), dishload::InvalidInput);
  CHECK_THROWS_AS(json::Parse("\"a\nb\""), dishload::InvalidInput);
  const json::Value v = json::Parse("{\"a\": 1.5, \"b\": [1, [2]]}");
  CHECK_THROWS_WITH(v.At("c"), Catch::Contains("missing key 'c'"));
  CHECK_THROWS_WITH(v.At("a").AsInt("a"), Catch::Contains("a must be an integer"));
  CHECK_THROWS_WITH(v.At("a").AsString("a"), Catch::Contains("a must be a string, got number"));
  CHECK_THROWS_AS(v.At("b").AsVector("b"), dishload::InvalidInput);
  CHECK_THROWS_AS(json::ReadFile(dishload::test::ScratchDir() + "/missing.json"), dishload::FileError);
}
