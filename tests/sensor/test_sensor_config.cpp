// Range-sensor presets, validation of nonsense parameters, and the key = value parameter file: round trip,
// presets with overrides, and every malformed-file case naming the file and the line.
#include <cmath>
#include <fstream>
#include <limits>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/core/file_util.h"
#include "dishload/sensor/sensor_config.h"

using namespace dishload;
using Catch::Matchers::Contains;

namespace {

std::string WriteScratch(const std::string& name, const std::string& text) {
  const std::string path = test::ScratchDir() + "/" + name;
  WriteFileAtomically(path, text);
  return path;
}

bool SameConfig(const RangeSensorConfig& a, const RangeSensorConfig& b) {
  return a.name == b.name && a.kind == b.kind && a.width == b.width && a.height == b.height &&
         a.hfov_deg == b.hfov_deg && a.vfov_deg == b.vfov_deg && a.min_range == b.min_range &&
         a.max_range == b.max_range && a.noise_std_constant == b.noise_std_constant &&
         a.noise_std_linear == b.noise_std_linear && a.noise_std_quadratic == b.noise_std_quadratic &&
         a.flying_pixel_threshold == b.flying_pixel_threshold &&
         a.flying_pixel_probability == b.flying_pixel_probability && a.seed == b.seed;
}

}  // namespace

TEST_CASE("sensor config: presets", "[sensor]") {
  REQUIRE(RangeSensorPresetNames() == std::vector<std::string>{"swissranger", "bumblebee", "laser_line"});
  for (const std::string& name : RangeSensorPresetNames()) {
    CAPTURE(name);
    const RangeSensorConfig c = RangeSensorPreset(name);
    CHECK(c.name == name);
    CHECK_NOTHROW(ValidateRangeSensorConfig(c));
  }
  const RangeSensorConfig tof = RangeSensorPreset("swissranger");
  CHECK(tof.kind == RangeSensorKind::kTimeOfFlight);
  CHECK(tof.width == 176);
  CHECK(tof.height == 144);
  CHECK(tof.hfov_deg == 43.6);
  CHECK(tof.vfov_deg == 34.6);
  CHECK(tof.noise_std_linear > 0);
  CHECK(tof.flying_pixel_probability > 0);
  const RangeSensorConfig stereo = RangeSensorPreset("bumblebee");
  CHECK(stereo.kind == RangeSensorKind::kStereo);
  CHECK(stereo.width == 640);
  CHECK(stereo.height == 480);
  CHECK(stereo.noise_std_quadratic > 0);
  CHECK(stereo.noise_std_linear == 0);
  const RangeSensorConfig laser = RangeSensorPreset("laser_line");
  CHECK(laser.kind == RangeSensorKind::kLaserLine);
  CHECK(laser.CalcNoiseStd(1.0) < 0.2 * tof.CalcNoiseStd(1.0));  // low noise
  CHECK_THROWS_AS(RangeSensorPreset("kinect"), InvalidInput);
  CHECK_THROWS_WITH(RangeSensorPreset("kinect"), Contains("kinect") && Contains("bumblebee"));
  CHECK(RangeSensorPreset("swissranger").WithoutNoise().CalcNoiseStd(3.0) == 0.0);
}

TEST_CASE("sensor config: nonsense parameters are rejected by name", "[sensor]") {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    const char* key;
    void (*set)(RangeSensorConfig*, double);
    double value;
  };
  const Case cases[] = {
      {"width", [](RangeSensorConfig* c, double) { c->width = 0; }, 0},
      {"width", [](RangeSensorConfig* c, double) { c->width = -3; }, 0},
      {"height", [](RangeSensorConfig* c, double) { c->height = 0; }, 0},
      {"hfov_deg", [](RangeSensorConfig* c, double v) { c->hfov_deg = v; }, 0.0},
      {"hfov_deg", [](RangeSensorConfig* c, double v) { c->hfov_deg = v; }, -10.0},
      {"hfov_deg", [](RangeSensorConfig* c, double v) { c->hfov_deg = v; }, 180.0},
      {"hfov_deg", [](RangeSensorConfig* c, double v) { c->hfov_deg = v; }, nan},
      {"vfov_deg", [](RangeSensorConfig* c, double v) { c->vfov_deg = v; }, 0.0},
      {"vfov_deg", [](RangeSensorConfig* c, double v) { c->vfov_deg = v; }, 200.0},
      {"max_range", [](RangeSensorConfig* c, double v) { c->max_range = v; }, 0.0},
      {"max_range", [](RangeSensorConfig* c, double v) { c->max_range = v; }, -1.0},
      {"max_range", [](RangeSensorConfig* c, double v) { c->max_range = v; }, inf},
      {"min_range", [](RangeSensorConfig* c, double v) { c->min_range = v; }, -0.1},
      {"min_range", [](RangeSensorConfig* c, double v) { c->min_range = v; }, 5.0},
      {"noise_std_constant", [](RangeSensorConfig* c, double v) { c->noise_std_constant = v; }, -1e-3},
      {"noise_std_linear", [](RangeSensorConfig* c, double v) { c->noise_std_linear = v; }, -1e-3},
      {"noise_std_quadratic", [](RangeSensorConfig* c, double v) { c->noise_std_quadratic = v; }, -1e-3},
      {"noise_std_linear", [](RangeSensorConfig* c, double v) { c->noise_std_linear = v; }, nan},
      {"flying_pixel_threshold", [](RangeSensorConfig* c, double v) { c->flying_pixel_threshold = v; }, 0.0},
      {"flying_pixel_probability", [](RangeSensorConfig* c, double v) { c->flying_pixel_probability = v; }, 1.5},
      {"flying_pixel_probability", [](RangeSensorConfig* c, double v) { c->flying_pixel_probability = v; }, -0.5},
  };
  for (const Case& cs : cases) {
    CAPTURE(cs.key, cs.value);
    RangeSensorConfig c;
    cs.set(&c, cs.value);
    CHECK_THROWS_AS(ValidateRangeSensorConfig(c), InvalidInput);
    CHECK_THROWS_WITH(ValidateRangeSensorConfig(c), Contains(cs.key));
  }
  // Just inside the bounds is fine.
  RangeSensorConfig ok;
  ok.width = ok.height = 1;
  ok.hfov_deg = 179.9;
  ok.vfov_deg = 0.01;
  ok.noise_std_constant = ok.noise_std_linear = ok.noise_std_quadratic = 0;
  ok.flying_pixel_probability = 1;
  CHECK_NOTHROW(ValidateRangeSensorConfig(ok));
}

TEST_CASE("sensor config: parameter file round trip and presets with overrides", "[sensor]") {
  for (const std::string& name : RangeSensorPresetNames()) {
    CAPTURE(name);
    RangeSensorConfig c = RangeSensorPreset(name);
    c.seed = 987654321987654321ULL;
    c.hfov_deg = 0.1 + 0.2;  // not a short decimal: the file must carry every bit
    const std::string path = WriteScratch("round_trip_" + name + ".sensor", FormatRangeSensorConfig(c));
    CHECK(SameConfig(LoadRangeSensorConfig(path), c));
  }
  const std::string path = WriteScratch("override.sensor",
                                        "# a stereo camera, cropped\n"
                                        "preset = bumblebee\n"
                                        "\n"
                                        "width = 320   # half width\n"
                                        "  hfov_deg=35.0\n"
                                        "name = cropped\n"
                                        "kind = stereo\n"
                                        "seed = 42\n");
  const RangeSensorConfig c = LoadRangeSensorConfig(path);
  RangeSensorConfig expected = RangeSensorPreset("bumblebee");
  expected.width = 320;
  expected.hfov_deg = 35.0;
  expected.name = "cropped";
  expected.seed = 42;
  CHECK(SameConfig(c, expected));
  // No preset: the defaults (the swissranger).
  const RangeSensorConfig d = LoadRangeSensorConfig(WriteScratch("defaults.sensor", "max_range = 4\n"));
  RangeSensorConfig expected_d;
  expected_d.max_range = 4;
  CHECK(SameConfig(d, expected_d));
}

TEST_CASE("sensor config: missing or malformed parameter files name the file and the line", "[sensor]") {
  const std::string missing = test::ScratchDir() + "/no_such_file.sensor";
  CHECK_THROWS_AS(LoadRangeSensorConfig(missing), FileError);
  CHECK_THROWS_WITH(LoadRangeSensorConfig(missing), Contains(missing));
  struct Case {
    const char* name;
    const char* text;
    const char* expect;  // besides the path
  };
  const Case cases[] = {
      {"no_equals", "width = 10\nheight 12\n", "line 2"},
      {"unknown_key", "# c\nwidht = 10\n", "line 2: unknown key 'widht'"},
      {"bad_int", "width = ten\n", "line 1: malformed value 'ten' for 'width'"},
      {"int_with_junk", "width = 10px\n", "line 1"},
      {"bad_double", "\n\nhfov_deg = 4x\n", "line 3"},
      {"nan_double", "hfov_deg = nan\n", "line 1"},
      {"negative_seed", "seed = -1\n", "line 1"},
      {"bad_kind", "kind = sonar\n", "line 1"},
      {"missing_value", "width =\n", "line 1: missing value"},
      {"missing_key", "= 3\n", "line 1: missing key"},
      {"repeated", "width = 10\nwidth = 11\n", "line 2: repeated key 'width'"},
      {"late_preset", "width = 10\npreset = bumblebee\n", "line 2: 'preset' must come before"},
      {"bad_preset", "preset = kinect\n", "line 1: unknown range-sensor preset 'kinect'"},
      {"zero_width", "width = 0\n", "width"},
      {"fov_180", "preset = laser_line\nvfov_deg = 180\n", "vfov_deg"},
      {"negative_noise", "noise_std_linear = -0.01\n", "noise_std_linear"},
      {"zero_range", "max_range = 0\n", "max_range"},
  };
  for (const Case& cs : cases) {
    CAPTURE(cs.name);
    const std::string path = WriteScratch(std::string("bad_") + cs.name + ".sensor", cs.text);
    CHECK_THROWS_AS(LoadRangeSensorConfig(path), FileError);
    CHECK_THROWS_WITH(LoadRangeSensorConfig(path), Contains(path) && Contains(cs.expect));
  }
}
