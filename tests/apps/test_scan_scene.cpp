// The range-scan tool: writes one PNG and one organised PCD per view, and bad files or usage give a message
// and exit 1 or 2.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

#include "common/run_app.h"
#include "dishload/core/file_util.h"
#include "dishload/geometry/cloud_io.h"
#include "dishload/core/log.h"

namespace fs = std::filesystem;

namespace {
using ScanRun = dishload::test::AppRun;
ScanRun RunScanScene(const std::string& args) { return dishload::test::RunApp("scan_scene", args); }
}  // namespace

TEST_CASE("scan_scene: turntable views of a plate write PNG and PCD per view", "[apps][sensor]") {
  const std::string prefix = dishload::test::ScratchDir() + "/scan_plate";
  for (int k = 0; k < 3; ++k) {
    fs::remove(prefix + "_" + std::to_string(k) + ".png");
    fs::remove(prefix + "_" + std::to_string(k) + ".pcd");
  }
  const std::string mesh = dishload::test::SourcePath("assets/objects/dinner_plate.obj");
  const ScanRun r = RunScanScene("--sensor swissranger --mesh " + mesh + " --views 3 --threads 1 --out " + prefix);
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("view 2:") != std::string::npos);
  for (int k = 0; k < 3; ++k) {
    const std::string base = prefix + "_" + std::to_string(k);
    CHECK(fs::exists(base + ".png"));
    dishload::CloudLoadOptions options;
    options.non_finite = dishload::NonFinitePolicy::kDrop;
    const dishload::WarningSink previous = dishload::SetWarningSink([](const std::string&) {});
    const dishload::PointCloud cloud = dishload::LoadPointCloud(base + ".pcd", options);
    dishload::SetWarningSink(previous);
    CHECK(cloud.size() > 1000);  // the plate fills part of the view
  }
  // An explicit pose looking away from the plate: no return, reported, not an error.
  const ScanRun away = RunScanScene("--mesh " + mesh + " --pose 0,0,1,0,-90,0 --out " + prefix + "_away");
  CAPTURE(away.output);
  CHECK(away.exit_code == 0);
  CHECK(away.output.find("0 of 25344 pixels returned") != std::string::npos);
}

TEST_CASE("scan_scene: bad files exit 1, bad usage 2, with a message", "[apps][sensor]") {
  const std::string dir = dishload::test::ScratchDir();
  const std::string mesh = dishload::test::SourcePath("assets/objects/mug.obj");
  const std::string bad_params = dir + "/scan_bad.sensor";
  dishload::WriteFileAtomically(bad_params, "preset = bumblebee\nhfov_deg = wide\n");
  struct Case {
    std::string args;
    int code;
    std::string says;
  };
  const Case cases[] = {
      {"--mesh " + dir + "/no_such_mesh.obj --out " + dir + "/x", 1, "no_such_mesh.obj"},
      {"--sensor-file " + bad_params + " --mesh " + mesh + " --out " + dir + "/x", 1, "scan_bad.sensor: line 2"},
      {"--sensor-file " + dir + "/no_such.sensor --mesh " + mesh + " --out " + dir + "/x", 1, "no_such.sensor"},
      {"--sensor kinect --mesh " + mesh + " --out " + dir + "/x", 2, "kinect"},
      {"--mesh " + mesh + " --pose 1,2,3 --out " + dir + "/x", 2, "--pose"},
      {"--mesh " + mesh + " --views 0 --out " + dir + "/x", 2, "--views"},
      {"--mesh " + mesh, 2, "--out"},
      {"--out " + dir + "/x", 2, "--mesh"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.args);
    const ScanRun r = RunScanScene(c.args);
    CAPTURE(r.output);
    CHECK(r.exit_code == c.code);
    CHECK(r.output.find(c.says) != std::string::npos);
  }
  CHECK_FALSE(fs::exists(dir + "/x_0.png"));
}
