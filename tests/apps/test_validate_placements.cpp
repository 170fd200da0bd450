// The main job's command line: it runs on the default scene, and bad input gives a clear message, a non-zero
// exit and no output file.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

#include "common/run_app.h"

namespace fs = std::filesystem;

namespace {
dishload::test::AppRun RunApp(const std::string& args) { return dishload::test::RunApp("validate_placements", args); }
}  // namespace

TEST_CASE("validate_placements: runs on the default scene and writes its CSV", "[apps]") {
  const std::string out = dishload::test::ScratchDir() + "/placements_ok.csv";
  fs::remove(out);
  const dishload::test::AppRun r = RunApp("--count 2 --threads 1 --out " + out);
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("dinner_plate") != std::string::npos);
  std::ifstream f(out);
  std::string line;
  int lines = 0;
  while (std::getline(f, line)) ++lines;
  CHECK(lines == 1 + 2 * 4);  // header, then 2 points x 4 orientations
}

TEST_CASE("validate_placements: bad input exits non-zero with a message and writes nothing", "[apps]") {
  const std::string out = dishload::test::ScratchDir() + "/placements_bad.csv";
  struct Case {
    std::string args;
    int code;
    std::string says;
  };
  const std::string missing = dishload::test::ScratchDir() + "/no_such.scene";
  for (const Case& c : {Case{"--scene " + missing, 1, "no_such.scene"}, Case{"--count 0", 2, "--count"},
                        Case{"--count lots", 2, "integer"}, Case{"--bogus 1", 2, "unknown flag --bogus"},
                        Case{"--time-step -1", 1, "time_step"}, Case{"--threads -3", 2, "--threads"}}) {
    CAPTURE(c.args);
    fs::remove(out);
    const dishload::test::AppRun r = RunApp(c.args + " --out " + out);
    CAPTURE(r.output);
    CHECK(r.exit_code == c.code);
    CHECK(r.output.find(c.says) != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
}

TEST_CASE("validate_placements: --help lists every flag and exits 0", "[apps]") {
  const dishload::test::AppRun r = RunApp("--help");
  CHECK(r.exit_code == 0);
  for (const char* flag : {"--scene", "--count", "--seed", "--threads", "--clearance", "--time-step", "--out"}) {
    CHECK(r.output.find(flag) != std::string::npos);
  }
}
