#pragma once
/// @file
/// Parameters of a simulated range sensor: named presets, validation, and a key = value parameter file.
///
/// Geometry. Every sensor is a pinhole grid of `width` x `height` rays in its optical frame S (z forward,
/// x right, y down). Pixel (u, v), u in [0, width) along x and v in [0, height) along y, looks along
///   d_S = ((u + 0.5 - cx) / fx, (v + 0.5 - cy) / fy, 1),  cx = width / 2, cy = height / 2,
///   fx = (width / 2) / tan(hfov / 2),  fy = (height / 2) / tan(vfov / 2).
/// The laser line scanner (kind kLaserLine) is swept instead: it takes `height` scan lines of `width`
/// samples each; line v is the laser sheet through S's x axis tilted down by the sweep angle
///   phi_v = (v + 0.5 - height / 2) vfov / height   (equal angle steps over vfov),
/// sampled like a pinhole row within the sheet: d_S = (x_u / cos phi_v, tan phi_v, 1), x_u = (u + 0.5 - cx) / fx.
/// fy and cy do not apply to it.
///
/// Noise. The measured depth is z + sigma(z) n with n a standard normal deviate and
///   sigma(z) = noise_std_constant + noise_std_linear z + noise_std_quadratic z^2   (metres, z in metres),
/// moving the point along its pixel ray. Flying pixels (time of flight): a pixel whose true depth differs
/// from a 4-neighbour's by more than flying_pixel_threshold becomes, with probability
/// flying_pixel_probability, a mixed return at a uniform depth between its own and that neighbour's (the
/// farthest such neighbour), before noise (sigma is then taken at the mixed depth). Noise and flying pixels are seeded: pixel i of view k draws from
/// Pcg32(seed + k * 0x9E3779B97F4A7C15, i) only, so a scan is the same whatever the thread count.

#include <cstdint>
#include <string>
#include <vector>

namespace dishload {

/// What kind of instrument the parameters describe: kLaserLine selects the swept projection above, the
/// others the pinhole grid; noise and flying pixels follow the parameters alone.
enum class RangeSensorKind { kTimeOfFlight, kStereo, kLaserLine };

const char* ToString(RangeSensorKind kind);

/// All parameters of a range sensor. The defaults are the "swissranger" preset.
struct RangeSensorConfig {
  std::string name = "swissranger";  ///< preset name, or what the parameter file calls it
  RangeSensorKind kind = RangeSensorKind::kTimeOfFlight;
  int width = 176;                    ///< pixels along x (>= 1, <= 16384)
  int height = 144;                   ///< pixels along y (>= 1, <= 16384)
  double hfov_deg = 43.6;             ///< full horizontal field of view, degrees, in (0, 180)
  double vfov_deg = 34.6;             ///< full vertical field of view, degrees, in (0, 180)
  double min_range = 0.0;             ///< m along the ray; nearer hits give no return (>= 0, < max_range)
  double max_range = 5.0;             ///< m along the ray (Euclidean); farther hits give no return (> 0)
  double noise_std_constant = 0.001;  ///< m (>= 0)
  double noise_std_linear = 0.004;    ///< m per m of depth (>= 0)
  double noise_std_quadratic = 0.0;   ///< m per m^2 of depth (>= 0)
  double flying_pixel_threshold = 0.03;   ///< m of depth jump to a neighbour (> 0)
  double flying_pixel_probability = 0.5;  ///< in [0, 1]; 0 turns flying pixels off
  std::uint64_t seed = 1;                 ///< noise seed

  /// sigma(z) in metres, as above.
  double CalcNoiseStd(double z) const {
    return noise_std_constant + noise_std_linear * z + noise_std_quadratic * z * z;
  }
  /// A copy with every noise term and flying pixels off (exact ray-cast depths).
  RangeSensorConfig WithoutNoise() const {
    RangeSensorConfig c = *this;
    c.noise_std_constant = c.noise_std_linear = c.noise_std_quadratic = 0.0;
    c.flying_pixel_probability = 0.0;
    return c;
  }
};

/// The preset names: "swissranger" (SR4000-like time of flight, 176 x 144, 43.6 x 34.6 deg, 5 m, noise
/// 1 mm + 4 mm per m, flying pixels), "bumblebee" (Bumblebee2-like stereo, 640 x 480, 65.5 x 51.5 deg,
/// 8 m, noise 1.7 mm per m^2: z^2 sigma_d / (f b) with sigma_d = 0.1 px, f = 498 px, b = 0.12 m), and
/// "laser_line" (a swept laser line scanner, 480 lines of 640 samples over 40 x 30 deg, 3 m, noise 0.3 mm +
/// 0.2 mm per m, no flying pixels).
std::vector<std::string> RangeSensorPresetNames();

/// The named preset; throws InvalidInput naming `name` and listing the presets.
RangeSensorConfig RangeSensorPreset(const std::string& name);

/// Throws InvalidInput naming the first bad parameter and its value (see the ranges above; every value
/// must be finite).
void ValidateRangeSensorConfig(const RangeSensorConfig& config);

/// Reads a parameter file: one `key = value` per line, '#' starts a comment, blank lines ignored. The
/// optional key `preset` (which must come before any other key) starts from that preset, otherwise from
/// the defaults above; every other key is a member name of RangeSensorConfig (`kind` is one of
/// time_of_flight, stereo, laser_line). Unknown, repeated or malformed keys and values throw FileError
/// ("path: line N: ..."); a missing file throws FileError naming it; the result is validated (FileError
/// naming the file and the parameter).
RangeSensorConfig LoadRangeSensorConfig(const std::string& path);

/// The config as a parameter file that LoadRangeSensorConfig reads back exactly.
std::string FormatRangeSensorConfig(const RangeSensorConfig& config);

}  // namespace dishload
