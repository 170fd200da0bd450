// Range-sensor presets, validation and the key = value parameter file.
#include "dishload/sensor/sensor_config.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "dishload/core/error.h"
#include "dishload/core/file_util.h"

namespace dishload {

const char* ToString(RangeSensorKind kind) {
  switch (kind) {
    case RangeSensorKind::kTimeOfFlight:
      return "time_of_flight";
    case RangeSensorKind::kStereo:
      return "stereo";
    case RangeSensorKind::kLaserLine:
      return "laser_line";
  }
  return "?";
}

std::vector<std::string> RangeSensorPresetNames() { return {"swissranger", "bumblebee", "laser_line"}; }

RangeSensorConfig RangeSensorPreset(const std::string& name) {
  RangeSensorConfig c;  // the defaults are the swissranger
  if (name == "swissranger") return c;
  if (name == "bumblebee") {
    c.name = name;
    c.kind = RangeSensorKind::kStereo;
    c.width = 640;
    c.height = 480;
    c.hfov_deg = 65.5;
    c.vfov_deg = 51.5;
    c.min_range = 0.1;
    c.max_range = 8.0;
    c.noise_std_constant = 0.0;
    c.noise_std_linear = 0.0;
    c.noise_std_quadratic = 0.0017;
    c.flying_pixel_probability = 0.0;
    return c;
  }
  if (name == "laser_line") {
    c.name = name;
    c.kind = RangeSensorKind::kLaserLine;
    c.width = 640;
    c.height = 480;
    c.hfov_deg = 40.0;
    c.vfov_deg = 30.0;
    c.min_range = 0.05;
    c.max_range = 3.0;
    c.noise_std_constant = 0.0003;
    c.noise_std_linear = 0.0002;
    c.noise_std_quadratic = 0.0;
    c.flying_pixel_probability = 0.0;
    return c;
  }
  std::string known;
  for (const std::string& n : RangeSensorPresetNames()) known += (known.empty() ? "" : ", ") + n;
  throw InvalidInput("unknown range-sensor preset '" + name + "' (known: " + known + ")");
}

void ValidateRangeSensorConfig(const RangeSensorConfig& c) {
  DISHLOAD_THROW_UNLESS(c.width >= 1 && c.width <= 16384, "sensor '" << c.name << "': width must be in [1, 16384], got "
                                                                     << c.width);
  DISHLOAD_THROW_UNLESS(c.height >= 1 && c.height <= 16384,
                        "sensor '" << c.name << "': height must be in [1, 16384], got " << c.height);
  DISHLOAD_THROW_UNLESS(c.hfov_deg > 0 && c.hfov_deg < 180,
                        "sensor '" << c.name << "': hfov_deg must be in (0, 180), got " << c.hfov_deg);
  DISHLOAD_THROW_UNLESS(c.vfov_deg > 0 && c.vfov_deg < 180,
                        "sensor '" << c.name << "': vfov_deg must be in (0, 180), got " << c.vfov_deg);
  DISHLOAD_THROW_UNLESS(c.max_range > 0 && std::isfinite(c.max_range),
                        "sensor '" << c.name << "': max_range must be positive and finite, got " << c.max_range);
  DISHLOAD_THROW_UNLESS(c.min_range >= 0 && c.min_range < c.max_range,
                        "sensor '" << c.name << "': min_range must be in [0, max_range = " << c.max_range << "), got "
                                   << c.min_range);
  const std::pair<const char*, double> noise[] = {{"noise_std_constant", c.noise_std_constant},
                                                  {"noise_std_linear", c.noise_std_linear},
                                                  {"noise_std_quadratic", c.noise_std_quadratic}};
  for (const auto& [key, v] : noise) {
    DISHLOAD_THROW_UNLESS(v >= 0 && std::isfinite(v),
                          "sensor '" << c.name << "': " << key << " must be finite and >= 0, got " << v);
  }
  DISHLOAD_THROW_UNLESS(c.flying_pixel_threshold > 0 && std::isfinite(c.flying_pixel_threshold),
                        "sensor '" << c.name << "': flying_pixel_threshold must be positive and finite, got "
                                   << c.flying_pixel_threshold);
  DISHLOAD_THROW_UNLESS(c.flying_pixel_probability >= 0 && c.flying_pixel_probability <= 1,
                        "sensor '" << c.name << "': flying_pixel_probability must be in [0, 1], got "
                                   << c.flying_pixel_probability);
}

namespace {

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

bool ParseDouble(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *v = std::strtod(s.c_str(), &end);
  return errno == 0 && end == s.c_str() + s.size() && std::isfinite(*v);
}

bool ParseInt(const std::string& s, long long* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *v = std::strtoll(s.c_str(), &end, 10);
  return errno == 0 && end == s.c_str() + s.size();
}

bool ParseUint64(const std::string& s, std::uint64_t* v) {
  if (s.empty() || s[0] == '-' || s[0] == '+') return false;
  char* end = nullptr;
  errno = 0;
  *v = std::strtoull(s.c_str(), &end, 10);
  return errno == 0 && end == s.c_str() + s.size();
}

}  // namespace

RangeSensorConfig LoadRangeSensorConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open range-sensor parameter file");
  RangeSensorConfig c;
  std::set<std::string> seen;
  int line_no = 0;
  std::string line;
  auto fail = [&](const std::string& what) -> void {
    throw FileError(path, "line " + std::to_string(line_no) + ": " + what);
  };
  // Setters per key; each returns false for a malformed value.
  auto real = [&](double* field) {
    return std::function<bool(const std::string&)>([field](const std::string& s) { return ParseDouble(s, field); });
  };
  auto integer = [&](int* field) {
    return std::function<bool(const std::string&)>([field](const std::string& s) {
      long long v = 0;
      if (!ParseInt(s, &v) || v < -1000000000LL || v > 1000000000LL) return false;
      *field = static_cast<int>(v);
      return true;
    });
  };
  std::map<std::string, std::function<bool(const std::string&)>> setters = {
      {"name", [&](const std::string& s) { c.name = s; return !s.empty(); }},
      {"kind",
       [&](const std::string& s) {
         for (RangeSensorKind k : {RangeSensorKind::kTimeOfFlight, RangeSensorKind::kStereo, RangeSensorKind::kLaserLine}) {
           if (s == ToString(k)) {
             c.kind = k;
             return true;
           }
         }
         return false;
       }},
      {"width", integer(&c.width)},
      {"height", integer(&c.height)},
      {"hfov_deg", real(&c.hfov_deg)},
      {"vfov_deg", real(&c.vfov_deg)},
      {"min_range", real(&c.min_range)},
      {"max_range", real(&c.max_range)},
      {"noise_std_constant", real(&c.noise_std_constant)},
      {"noise_std_linear", real(&c.noise_std_linear)},
      {"noise_std_quadratic", real(&c.noise_std_quadratic)},
      {"flying_pixel_threshold", real(&c.flying_pixel_threshold)},
      {"flying_pixel_probability", real(&c.flying_pixel_probability)},
      {"seed", [&](const std::string& s) { return ParseUint64(s, &c.seed); }},
  };
  while (std::getline(in, line)) {
    ++line_no;
    const auto hash = line.find('#');
    const std::string body = Trim(hash == std::string::npos ? line : line.substr(0, hash));
    if (body.empty()) continue;
    const auto eq = body.find('=');
    if (eq == std::string::npos) fail("expected 'key = value', got '" + body + "'");
    const std::string key = Trim(body.substr(0, eq)), value = Trim(body.substr(eq + 1));
    if (key.empty()) fail("missing key before '='");
    if (value.empty()) fail("missing value for '" + key + "'");
    if (!seen.insert(key).second) fail("repeated key '" + key + "'");
    if (key == "preset") {
      if (seen.size() != 1) fail("'preset' must come before every other key");
      try {
        c = RangeSensorPreset(value);
      } catch (const InvalidInput& e) {
        fail(e.what());
      }
      continue;
    }
    const auto it = setters.find(key);
    if (it == setters.end()) fail("unknown key '" + key + "'");
    if (!it->second(value)) fail("malformed value '" + value + "' for '" + key + "'");
  }
  if (in.bad()) throw FileError(path, "read error");
  try {
    ValidateRangeSensorConfig(c);
  } catch (const InvalidInput& e) {
    throw FileError(path, e.what());
  }
  return c;
}

std::string FormatRangeSensorConfig(const RangeSensorConfig& c) {
  std::ostringstream os;
  os << "# range-sensor parameters (see dishload/sensor/sensor_config.h)\n"
     << "name = " << c.name << "\n"
     << "kind = " << ToString(c.kind) << "\n"
     << "width = " << c.width << "\n"
     << "height = " << c.height << "\n"
     << "hfov_deg = " << FormatRoundTrip(c.hfov_deg) << "\n"
     << "vfov_deg = " << FormatRoundTrip(c.vfov_deg) << "\n"
     << "min_range = " << FormatRoundTrip(c.min_range) << "\n"
     << "max_range = " << FormatRoundTrip(c.max_range) << "\n"
     << "noise_std_constant = " << FormatRoundTrip(c.noise_std_constant) << "\n"
     << "noise_std_linear = " << FormatRoundTrip(c.noise_std_linear) << "\n"
     << "noise_std_quadratic = " << FormatRoundTrip(c.noise_std_quadratic) << "\n"
     << "flying_pixel_threshold = " << FormatRoundTrip(c.flying_pixel_threshold) << "\n"
     << "flying_pixel_probability = " << FormatRoundTrip(c.flying_pixel_probability) << "\n"
     << "seed = " << c.seed << "\n";
  return os.str();
}

}  // namespace dishload
