// The scan-register-segment-match tool: a small run of three views of a dinner plate writes the clouds and
// names the winner; bad files exit 1 and bad usage 2, each with a message.
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>

#include "common/run_app.h"
#include "dishload/core/file_util.h"
#include "dishload/geometry/cloud_io.h"

namespace fs = std::filesystem;

namespace {
dishload::test::AppRun RunScanObject(const std::string& args) { return dishload::test::RunApp("scan_object", args); }
}  // namespace

TEST_CASE("scan_object: three views of a dinner plate are registered, segmented and matched", "[apps][perception]") {
  const std::string prefix = dishload::test::ScratchDir() + "/scan_object_plate";
  for (const char* suffix : {"_view_0.pcd", "_view_1.pcd", "_view_2.pcd", "_merged.pcd", "_object.pcd"}) {
    fs::remove(prefix + suffix);
  }
  const auto r = RunScanObject("--object dinner_plate --views 3 --pose-error 0.03,5 --seed 2 --level-set-voxel 0.004 "
                               "--cache-dir " + std::string(DISHLOAD_BINARY_DIR) + "/scan_object_cache --out " + prefix);
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("view 2:") != std::string::npos);
  CHECK(r.output.find("winner ") != std::string::npos);
  CHECK(r.output.find("margin") != std::string::npos);
  CHECK(r.output.find("lower ones inside their footprint") != std::string::npos);
  CHECK(r.output.find("winner dinner_plate (correct)") != std::string::npos);  // with the plate's floor kept
  CHECK(r.output.find("pose error vs truth") != std::string::npos);
  CHECK(r.output.find("seen through") != std::string::npos);
  CHECK(r.output.find("(free space off)") == std::string::npos);
  for (const char* suffix : {"_view_0.pcd", "_view_1.pcd", "_view_2.pcd", "_merged.pcd", "_object.pcd"}) {
    CAPTURE(suffix);
    REQUIRE(fs::exists(prefix + suffix));
    CHECK(dishload::LoadPointCloud(prefix + suffix).size() > 100);
  }
}

TEST_CASE("scan_object: bad files exit 1, bad usage 2, with a message", "[apps][perception]") {
  const std::string dir = dishload::test::ScratchDir();
  const std::string bad_manifest = dir + "/scan_object_bad_manifest.csv";
  dishload::WriteFileAtomically(bad_manifest, "not a manifest\n");
  struct Case {
    std::string args;
    int code;
    std::string message;
  };
  const std::string out = " --out " + dir + "/scan_object_bad";
  const Case cases[] = {
      {"--manifest " + dir + "/no_such_manifest.csv" + out, 1, "no_such_manifest.csv"},
      {"--manifest " + bad_manifest + out, 1, "scan_object_bad_manifest.csv"},
      {"--object teapot" + out, 2, "no 'teapot' in the manifest"},
      {"--views 0" + out, 2, "--views"},
      {"--pose-error 0.03" + out, 2, "--pose-error"},
      {"--pose-error a,5" + out, 2, "needs a finite number, got 'a'"},
      {"--sensor kinect" + out, 2, "--sensor"},
      {"--method ndt" + out, 2, "--method"},
      {"--free-space maybe" + out, 2, "--free-space must be on or off"},
      {"--views 3", 2, "--out is required"},
      {"--bogus 1" + out, 2, "bogus"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.args);
    const auto r = RunScanObject(c.args);
    CAPTURE(r.output);
    CHECK(r.exit_code == c.code);
    CHECK(r.output.find(c.message) != std::string::npos);
  }
}
