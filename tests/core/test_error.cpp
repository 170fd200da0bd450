// Errors name the offending values and the file.
#include <string>

#include <catch2/catch.hpp>

#include "dishload/core/error.h"
#include "dishload/core/log.h"

TEST_CASE("error: THROW_UNLESS prints the values and the condition", "[core][error]") {
  const double h = -0.25;
  try {
    DISHLOAD_THROW_UNLESS(h > 0, "time step must be positive, got h = " << h);
    FAIL("no exception");
  } catch (const dishload::InvalidInput& e) {
    const std::string what = e.what();
    CHECK(what.find("h = -0.25") != std::string::npos);
    CHECK(what.find("h > 0") != std::string::npos);
  }
}

TEST_CASE("error: FileError starts with the path and keeps it", "[core][error]") {
  const dishload::FileError e("/tmp/plate.obj", "no triangles");
  CHECK(std::string(e.what()) == "/tmp/plate.obj: no triangles");
  CHECK(e.path() == "/tmp/plate.obj");
  const dishload::Error& base = e;
  CHECK(std::string(base.what()).find("no triangles") != std::string::npos);
}

TEST_CASE("log: warnings reach the installed sink and the default comes back", "[core][log]") {
  std::string got;
  auto previous = dishload::SetWarningSink([&](const std::string& m) { got += m; });
  dishload::Warn("mesh not watertight");
  CHECK(got == "mesh not watertight");
  dishload::SetWarningSink(previous);
  got.clear();
  dishload::Warn("to stderr");
  CHECK(got.empty());
}
